//! Hover-point selection, the three-step method of the paper's Section III:
//! [`cluster`] (VBSC, Algorithm 1), [`order`] (Bi-TSPN, eq. (cost), with the MTZ reference of
//! Appendix A in [`mtz`]) and [`refine`] (P3, hover refinement and time allocation), assembled
//! into a [`HoverPlan`] by [`plan`](plan::plan_hover).

pub mod cluster;
pub mod mtz;
pub mod order;
pub mod plan;
pub mod refine;
pub mod select;
pub mod standoff;

pub use plan::{HoverPlan, HoverPoint, plan_hover};
