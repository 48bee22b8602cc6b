//! Hover-point selection, the three-step method of the paper's Section III:
//! [`cluster`] (VBSC, Algorithm 1), [`order`] (Bi-TSPN, eq. (cost), with the MTZ reference of
//! Appendix A in [`mtz`]) and [`refine`] (P3, hover refinement and time allocation).

pub mod cluster;
pub mod mtz;
pub mod order;
