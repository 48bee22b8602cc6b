//! The planner of the ISAC UAV-USV inspection paper: hover-point selection (Section III),
//! stage optimization (Section IV), the baselines and the independent constraint verifier.
//!
//! Every convex subproblem goes through Clarabel via a thin builder (the crate-private `conic`
//! module; its [`SolveError`] is public).
//!
//! The entry points: [`plan()`] (the paper's method: hover points, their order, then every stage;
//! [`plan_with`] with other [`PlannerOptions`] than the scenario's, [`plan_with_progress`]
//! reporting its phases), [`plan_method`] (the paper's two baselines as
//! well), [`plan_hover`] (Section III alone) and [`verify()`] (every constraint of (P1) evaluated
//! again with the model's functions alone); [`mpc::Mpc`] is the in-loop replanner the simulator
//! drives slot by slot.
//!
//! # Example
//!
//! ```
//! let def = scenarios::builtin("paper-default")?;
//! let mission = planner::plan(&def.scenario)?;
//! let plan = &mission.plan;
//! let report = planner::verify(&def.scenario, plan);
//! assert!(report.ok(), "every constraint of (P1) holds");
//! // The verifier recomputes the energy from the slots: it agrees with the plan's.
//! assert!((report.energy_kj.total / plan.energy_kj.total - 1.0).abs() < 1e-4);
//! println!(
//!     "{} hover points, {} slots, {:.2} kJ",
//!     plan.hover_points.len(),
//!     plan.slots.len(),
//!     plan.energy_kj.total
//! );
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub(crate) mod baseline;
pub(crate) mod conic;
pub mod hover;
pub mod memo;
pub mod mission;
pub mod mpc;
pub mod plan;
pub mod progress;
mod queue;
pub(crate) mod sca;
pub mod stage;
#[cfg(test)]
mod testing;
pub mod verify;

pub use baseline::{plan_method, plan_method_with_progress};
pub use conic::SolveError;
pub use hover::{HoverPlan, plan_hover};
pub use mission::{Mission, PlanError, plan, plan_with, plan_with_progress};
pub use models::{MissionOptions, OptionsError, PlannerOptions, ReplannerOptions, SearchOptions};
pub use plan::{Method, Plan};
pub use sca::{ScaReport, StopReason};
pub use verify::{VerifyReport, verify};

/// Turns on the memo of conic solves ([`memo`]) until the returned guard (and every other one)
/// is dropped, keeping at most `budget_bytes` of problems and solutions. For runs that plan
/// many related scenarios (a sweep, `sim findings`): a subproblem whose data a setting leaves
/// the same is solved once. Plans are the same with it as without; only faster where
/// subproblems repeat, and a little slower (the key is built on every solve) where none do.
///
/// ```
/// let def = scenarios::builtin("paper-default")?;
/// let memo = planner::share_solves(64 << 20);
/// let first = planner::plan(&def.scenario)?;
/// let solved = memo.stats().misses;
/// // The same scenario again: every subproblem is answered from the memo.
/// let again = planner::plan(&def.scenario)?;
/// assert_eq!(memo.stats().misses, solved);
/// assert!(memo.stats().hits >= solved);
/// assert_eq!(again.plan.energy_kj, first.plan.energy_kj);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn share_solves(budget_bytes: usize) -> memo::MemoGuard {
    conic::SOLVES.enable(budget_bytes)
}
