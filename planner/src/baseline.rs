//! The paper's baselines: [`sequential_access`] and [`leader_follower`], planned with the same
//! order, time allocation, stage optimization and verifier as the proposed method.

pub mod leader_follower;
pub mod sequential_access;

use crate::mission::{Mission, PlanError, plan_stages_capped};
use crate::plan::Method;
use crate::progress::{Progress, Silent};
use models::Scenario;
use std::time::Instant;

/// Plans a scenario with any method.
pub fn plan_method(scenario: &Scenario, method: Method) -> Result<Mission, PlanError> {
    plan_method_with_progress(scenario, method, &Silent)
}

/// [`plan_method`], telling `progress` each phase as it starts and each step as it ends.
pub fn plan_method_with_progress(
    scenario: &Scenario,
    method: Method,
    progress: &dyn Progress,
) -> Result<Mission, PlanError> {
    let t0 = Instant::now();
    if method != Method::Proposed {
        progress.phase("hover points, order and P3", 0);
    }
    let hover = match method {
        Method::Proposed => {
            return crate::mission::plan_with_progress(
                scenario,
                &scenario.planner.options,
                progress,
            );
        }
        Method::SequentialAccess => sequential_access::hover_plan(scenario, &scenario.current)?,
        Method::LeaderFollower => leader_follower::hover_plan(scenario, &scenario.current)?,
    };
    progress.phase("stages (P4, P5)", 2 * hover.points.len() + 1);
    let mut mission = plan_stages_capped(
        scenario,
        &scenario.current,
        method,
        hover,
        None,
        None,
        &scenario.planner.options.mission,
        progress,
    )?;
    mission.plan.solve_ms.total = t0.elapsed().as_secs_f64() * 1e3;
    Ok(mission)
}
