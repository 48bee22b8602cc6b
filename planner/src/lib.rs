//! The planner of the ISAC UAV-USV inspection paper: hover-point selection (Section III),
//! stage optimization (Section IV), the baselines and the independent constraint verifier.
//!
//! Every convex subproblem goes through Clarabel via the thin builder in [`conic`].

pub mod baseline;
pub mod conic;
pub mod hover;
pub mod mission;
pub mod mpc;
pub mod plan;
pub mod progress;
mod queue;
pub mod sca;
pub mod stage;
#[cfg(test)]
mod testing;
pub mod verify;

pub use baseline::{plan_method, plan_method_with_progress};
pub use hover::{HoverPlan, plan_hover};
pub use mission::{Mission, PlanError, plan, plan_with_progress};
pub use plan::{Method, Plan};
pub use verify::{VerifyReport, verify};
