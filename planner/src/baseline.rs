//! The paper's baselines: [`sequential_access`] and [`leader_follower`], planned with the same
//! order, time allocation, stage optimization and verifier as the proposed method.

pub mod leader_follower;
pub mod sequential_access;

use crate::mission::{Mission, PlanError, plan_stages};
use crate::plan::Method;
use models::Scenario;
use std::time::Instant;

/// Plans a scenario with any method.
pub fn plan_method(scenario: &Scenario, method: Method) -> Result<Mission, PlanError> {
    let t0 = Instant::now();
    let hover = match method {
        Method::Proposed => return crate::mission::plan(scenario),
        Method::SequentialAccess => sequential_access::hover_plan(scenario, &scenario.current)?,
        Method::LeaderFollower => leader_follower::hover_plan(scenario, &scenario.current)?,
    };
    let mut mission = plan_stages(scenario, &scenario.current, method, hover)?;
    mission.plan.solve_ms.total = t0.elapsed().as_secs_f64() * 1e3;
    Ok(mission)
}
