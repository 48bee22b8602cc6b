//! Hover-point selection, the three-step method of the paper's Section III:
//! [`cluster`] (VBSC, Algorithm 1), [`order`] (Bi-TSPN, eq. (cost): Held-Karp, the local search
//! of [`order_search`], with the exact references of Appendix A in [`mtz`] and [`dfj`]) and
//! [`refine`] (P3, hover refinement and time allocation), assembled into a [`HoverPlan`]
//! ([`points`]) by [`plan`]. The proposed method searches over hover plans (the crate-private
//! `search`), scoring them with the P6 probe of `probe`.

pub mod cluster;
pub mod dfj;
pub mod mtz;
pub mod order;
pub mod order_search;
pub mod plan;
pub mod points;
pub(crate) mod probe;
pub mod refine;
pub(crate) mod search;
pub mod standoff;

pub use points::{HoverPlan, HoverPoint};
pub use search::plan_hover;
