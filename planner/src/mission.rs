//! The full plan of the paper's method: hover-point selection (Section III, the candidates of
//! `hover::search`), then every stage (Section IV): P4 for each flying stage, P5 (P6
//! beams + P7 USV) for each hover, assembled slot by slot.
//!
//! One part per file: `ranking` (which candidates' stages are planned, in which order and
//! under which cap, which are skipped: [`plan_with_progress`]), `stages` (the stages of one
//! hover plan assembled into a plan: [`plan_stages`], [`plan_stages_capped`]), `lengths` (the
//! P5 checks of hover lengths both start from), `bounds` (lower bounds on the stages' energy,
//! by which the cap abandons a candidate), `error` ([`PlanError`], [`SkipRule`]) and `report`
//! ([`Mission`], [`StageReport`], [`CandidateReport`]). The tuned numbers are the fields of
//! [`models::MissionOptions`] (a scenario's `[planner.mission]` table; `docs/planner.md` says
//! what each trades).

mod bounds;
mod error;
mod lengths;
mod ranking;
mod report;
mod stages;
#[cfg(test)]
mod testing;

pub use error::{PlanError, SkipRule};
pub use ranking::plan_with_progress;
pub use report::{CandidateReport, Mission, StageReport};
pub use stages::{plan_stages, plan_stages_capped};

use models::{PlannerOptions, Scenario};

/// Plans a scenario with the paper's method: the stages of every candidate hover plan
/// (`hover::search`) are optimized (in parallel) and the complete plan of least energy
/// is kept; the others are reported in [`Mission::candidates`]. The search, the ranking and the
/// stages' last resort are tuned by the scenario's options ([`models::PlannerChoices::options`],
/// its `[planner.search]` and `[planner.mission]` tables): [`plan_with`] with them.
pub fn plan(scenario: &Scenario) -> Result<Mission, PlanError> {
    plan_with(scenario, &scenario.planner.options)
}

/// [`plan`] with `options` instead of the scenario's own: an option out of its range is
/// [`PlanError::Options`], naming its key.
///
/// # Example
///
/// A tighter screen margin refines fewer clusterings; a value out of range names its key:
///
/// ```
/// let def = scenarios::builtin("wave3")?;
/// let mut options = planner::PlannerOptions::default();
/// options.search.screen_margin = 0.01;
/// let mission = planner::plan_with(&def.scenario, &options)?;
/// assert!(planner::verify(&def.scenario, &mission.plan).ok());
///
/// options.search.screen_margin = 2.0;
/// let err = planner::plan_with(&def.scenario, &options).unwrap_err();
/// assert_eq!(
///     err.to_string(),
///     "planner.search.screen_margin = 2: must be in [0, 1]"
/// );
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn plan_with(scenario: &Scenario, options: &PlannerOptions) -> Result<Mission, PlanError> {
    plan_with_progress(scenario, options, &crate::progress::Silent)
}
