//! The full plan: hover-point selection (Section III), then every stage (Section IV): P4 for each
//! flying stage, P5 (P6 beams + P7 USV) for each hover, assembled slot by slot.

use crate::conic::SolveError;
use crate::hover::HoverPlan;
use crate::hover::plan::{HoverOptions, plan_hover_with};
use crate::hover::refine::RefineError;
use crate::plan::{Beam, EnergySplit, Method, Mode, Plan, Slot};
use crate::sca::ScaReport;
use crate::stage::flying::{FlyingSolution, FlyingStage};
use crate::stage::hovering::{AlternationReport, HoverError, HoverStage};
use models::array::{power, steering};
use models::channel::{at_altitude, on_water};
use models::signal::mrt_beam;
use models::uav_power::uav_propulsion_power;
use models::usv_energy::usv_slot_energy;
use models::{CurrentField, Scenario};
use nalgebra::Vector2;
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::Instant;

/// Fraction of `p_max` the offline hovering beams leave unused, so that the in-loop replanner
/// has room for its link margin and tracking errors (the plan is verified against the full
/// `p_max`).
pub const HOVER_POWER_HEADROOM: f64 = 0.1;

/// The most slots a hover may be lengthened by (last-resort recovery). Lengthening tries
/// 1, 2, 4, ... extra slots, so at most eight attempts.
pub const MAX_EXTRA_HOVER_SLOTS: usize = 128;

/// A planning failure, naming the stage, the subproblem and the solver status.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// Hover-point selection failed.
    #[error(transparent)]
    Hover(#[from] RefineError),
    /// A flying stage failed.
    #[error("stage {stage} (flying), P4 SCA iteration {iteration}: {source}")]
    Flying {
        /// Stage index.
        stage: usize,
        /// SCA iteration.
        iteration: usize,
        /// Solver error with status.
        #[source]
        source: SolveError,
    },
    /// A hover failed.
    #[error("stage {stage} (hovering), {source}")]
    Hovering {
        /// Stage index.
        stage: usize,
        /// What failed.
        #[source]
        source: HoverError,
    },
    /// A hover stayed over budget after every recovery.
    #[error(
        "stage {stage} (hovering): P6 exceeds p_max by {excess:.3} W even after lengthening the \
         hover by {extra} slots"
    )]
    HoverInfeasible {
        /// Stage index.
        stage: usize,
        /// Remaining excess (W).
        excess: f64,
        /// Slots added.
        extra: usize,
    },
}

/// What one stage's solvers did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StageReport {
    /// Stage index.
    pub stage: usize,
    /// `flying` or `hovering`.
    pub mode: Mode,
    /// Slots.
    pub slots: usize,
    /// P4's SCA report (flying stages).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sca: Option<ScaReport>,
    /// P5's alternation report (hovers).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alternation: Option<AlternationReport>,
    /// Slots added to the hover as a last resort (SPEC.md section 7).
    pub extra_hover_slots: usize,
    /// Wall-clock time (ms).
    pub solve_ms: f64,
}

/// A complete plan with the reports of every stage.
#[derive(Debug, Clone)]
pub struct Mission {
    /// The plan (`plan.json`).
    pub plan: Plan,
    /// The hover plan it was built from.
    pub hover: HoverPlan,
    /// Per-stage solver reports.
    pub stages: Vec<StageReport>,
}

/// Plans a scenario with the paper's method.
pub fn plan(scenario: &Scenario) -> Result<Mission, PlanError> {
    let t0 = Instant::now();
    let hover = plan_hover_with(scenario, &scenario.current, &HoverOptions::default())?;
    let mut mission = plan_stages(scenario, &scenario.current, Method::Proposed, hover)?;
    mission.plan.solve_ms.total = t0.elapsed().as_secs_f64() * 1e3;
    Ok(mission)
}

/// Pushes the slots of a flying stage.
fn flying_slots(
    scenario: &Scenario,
    current: &dyn CurrentField,
    stage: usize,
    sol: &FlyingSolution,
    first_n: usize,
    slots: &mut Vec<Slot>,
) {
    let p = &scenario.params;
    let x = &sol.trajectory;
    for i in 1..x.uav.len() {
        let q = at_altitude(p, &x.uav[i]);
        let a = steering(p.array, p.antennas, &q, &on_water(&x.usv[i]));
        let w = mrt_beam(&a, sol.comm_power[i - 1]);
        let n = first_n + i;
        let speed = (x.uav[i] - x.uav[i - 1]).norm() / p.slot;
        let energy_j = EnergySplit {
            uav_propulsion: p.slot * uav_propulsion_power(p, speed),
            uav_radio: p.slot * power(&w),
            usv: usv_slot_energy(
                p,
                current,
                &x.usv[i - 1],
                &x.usv[i],
                (n - 1) as f64 * p.slot,
            ),
        };
        slots.push(Slot {
            n,
            mode: Mode::Flying,
            stage,
            uav: q,
            usv: x.usv[i],
            w: Beam(w),
            v: BTreeMap::new(),
            energy_j,
        });
    }
}

/// Optimizes every stage of a hover plan (P4 for flying, P5 for hovering) and assembles the
/// plan. The hover plan's points, order and timing stay fixed, except that a hover may be
/// lengthened as a last resort (reported in the stage report).
pub fn plan_stages(
    scenario: &Scenario,
    current: &dyn CurrentField,
    method: Method,
    mut hover: HoverPlan,
) -> Result<Mission, PlanError> {
    let p = &scenario.params;
    let t_stages = Instant::now();
    let mut slots: Vec<Slot> = Vec::new();
    let mut reports = Vec::new();
    let mut uav_prev = scenario.start;
    let mut usv_prev = scenario.start;
    let e_count = hover.points.len();
    for e in 0..=e_count {
        let (uav_to, usv_to) = if e < e_count {
            (hover.points[e].position, hover.points[e].usv_arrive)
        } else {
            (scenario.end, scenario.end)
        };
        let t = Instant::now();
        let stage = FlyingStage {
            params: p,
            current,
            obstacles: &scenario.obstacles,
            uav_from: uav_prev,
            uav_to,
            usv_from: usv_prev,
            usv_to,
            slots: hover.flying_slots[e],
            start_time: slots.len() as f64 * p.slot,
            max_iterations: crate::stage::flying::MAX_ITERATIONS,
            terminal_speed: None,
            fixed_uav: method == Method::LeaderFollower,
        };
        let sol = stage
            .solve(None)
            .map_err(|(iteration, source)| PlanError::Flying {
                stage: e,
                iteration,
                source,
            })?;
        let first_n = slots.len();
        flying_slots(scenario, current, e, &sol, first_n, &mut slots);
        reports.push(StageReport {
            stage: e,
            mode: Mode::Flying,
            slots: hover.flying_slots[e],
            sca: Some(sol.report.clone()),
            alternation: None,
            extra_hover_slots: 0,
            solve_ms: t.elapsed().as_secs_f64() * 1e3,
        });
        uav_prev = uav_to;
        usv_prev = usv_to;
        if e == e_count {
            break;
        }
        // Hover e: P5, lengthened by whole slots only if P6 stays over budget.
        let t = Instant::now();
        let point = hover.points[e].clone();
        let targets: Vec<(usize, Vector2<f64>, f64)> = point
            .targets
            .iter()
            .map(|&k| (k, scenario.targets[k], p.gamma_s_total()))
            .collect();
        let mut extra = 0;
        let hover_params = models::Params {
            p_max: p.p_max * (1.0 - HOVER_POWER_HEADROOM),
            ..p.clone()
        };
        let solution = loop {
            let stage = HoverStage {
                params: &hover_params,
                current,
                obstacles: &scenario.obstacles,
                uav: point.position,
                usv_from: usv_prev,
                usv_to: point.usv_leave,
                slots: point.hover_slots + extra,
                targets: targets.clone(),
                start_time: slots.len() as f64 * p.slot,
            };
            match stage.solve(None) {
                Ok(sol) if sol.excess <= 1e-6 => break sol,
                Ok(sol) if extra >= MAX_EXTRA_HOVER_SLOTS => {
                    return Err(PlanError::HoverInfeasible {
                        stage: e,
                        excess: sol.excess,
                        extra,
                    });
                }
                Ok(_) | Err(HoverError::Schedule(_)) if extra < MAX_EXTRA_HOVER_SLOTS => {
                    extra = (extra * 2).max(1)
                }
                Err(source) => return Err(PlanError::Hovering { stage: e, source }),
                Ok(_) => unreachable!("handled above"),
            }
        };
        hover.points[e].hover_slots += extra;
        let q = at_altitude(p, &point.position);
        for (i, b) in solution.beams.iter().enumerate() {
            let n = slots.len() + 1;
            let usv = solution.usv[i + 1];
            let radio = b.power;
            let energy_j = EnergySplit {
                uav_propulsion: p.slot * p.hover_power(),
                uav_radio: p.slot * radio,
                usv: usv_slot_energy(p, current, &solution.usv[i], &usv, (n - 1) as f64 * p.slot),
            };
            slots.push(Slot {
                n,
                mode: Mode::Hovering,
                stage: e,
                uav: q,
                usv,
                w: Beam(b.w.clone()),
                v: b.v.iter().map(|(k, v)| (*k, Beam(v.clone()))).collect(),
                energy_j,
            });
        }
        reports.push(StageReport {
            stage: e,
            mode: Mode::Hovering,
            slots: point.hover_slots + extra,
            sca: None,
            alternation: Some(solution.report.clone()),
            extra_hover_slots: extra,
            solve_ms: t.elapsed().as_secs_f64() * 1e3,
        });
        usv_prev = point.usv_leave;
    }
    let mut plan = Plan::from_hover(scenario, method, &hover);
    let total = slots
        .iter()
        .fold(EnergySplit::default(), |acc, s| EnergySplit {
            uav_propulsion: acc.uav_propulsion + s.energy_j.uav_propulsion,
            uav_radio: acc.uav_radio + s.energy_j.uav_radio,
            usv: acc.usv + s.energy_j.usv,
        });
    plan.slots = slots;
    plan.energy_kj = total.into();
    plan.solve_ms.stages = t_stages.elapsed().as_secs_f64() * 1e3;
    plan.solve_ms.total =
        plan.solve_ms.cluster + plan.solve_ms.order + plan.solve_ms.refine + plan.solve_ms.stages;
    Ok(Mission {
        plan,
        hover,
        stages: reports,
    })
}
