//! Stage assembly (Section IV): every stage of a hover plan optimized, P4 for each flying stage
//! and P5 (P6 beams + P7 USV) for each hover, and the plan assembled slot by slot; under a
//! cheaper plan's energy, stopped as soon as a lower bound ([`StageBounds`]) shows it cannot
//! end below it.
//!
//! # The options and their defaults
//!
//! * `max_extra_hover_slots` (default 128, [`MissionOptions`]): the most slots a hover may be
//!   lengthened by when P5 stays over budget (the last resort, `docs/model.md` §21).
//!   Lengthening tries 1, 2, 4, ... extra slots, so at most eight attempts.

use super::bounds::StageBounds;
use super::error::{PlanError, SkipRule};
use super::lengths::shortened_by_p5;
use super::report::{Mission, StageReport};
use crate::hover::HoverPlan;
use crate::hover::probe::{hover_params, hover_stage, probe_extra_slots};
use crate::plan::{Beam, EnergySplit, Method, Mode, Plan, Slot};
use crate::progress::{Progress, Silent};
use crate::stage::flying::{FlyingSolution, FlyingStage};
use crate::stage::hovering::{HOVER_EXCESS_TOLERANCE, HoverError};
use models::array::{power, steering};
use models::channel::{at_altitude, on_water};
use models::signal::mrt_beam;
use models::uav_power::uav_propulsion_power;
use models::usv_energy::usv_slot_energy;
use models::{CurrentField, MissionOptions, Scenario};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::time::Instant;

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
/// lengthened as a last resort (reported in the stage report), by at most the scenario's
/// `[planner.mission] max_extra_hover_slots`.
pub fn plan_stages(
    scenario: &Scenario,
    current: &dyn CurrentField,
    method: Method,
    hover: HoverPlan,
) -> Result<Mission, PlanError> {
    plan_stages_capped(
        scenario,
        current,
        method,
        hover,
        None,
        None,
        &scenario.planner.options.mission,
        &Silent,
    )
}

/// A stage's solution, with its wall-clock time (ms).
enum Solved {
    /// P4's solution and the time.
    Flying(FlyingSolution, f64),
    /// P5's solution, the slots added, and the time.
    Hovering(crate::stage::hovering::HoverSolution, usize, f64),
}

/// [`plan_stages`], abandoned ([`PlanError::Abandoned`]) as soon as the energy of the slots
/// planned so far plus a lower bound on the rest (with the hover being lengthened at hover
/// power) exceeds `cap_j` (J); skipped ([`SkipRule::BoundAbove`]) where the bound on the whole
/// plan already does, before any stage is solved. `probed` are the slots each hover starts
/// with, when known: `probe_extra_slots` of `hover`, one shorter where P5 meets the budget
/// there. A hover is lengthened by at most `options.max_extra_hover_slots`.
///
/// Given the hover plan every stage's end points are fixed, so without a cap the stages are
/// solved in parallel, each hover at its probed length; a stage whose start slot then moves
/// (a hover lengthened beyond its probe) is solved again at its real start, so the plan is the
/// one the sequential order gives. Under a cap they are solved a few at a time (as many as
/// there are threads) and checked in order, to stop early; a hover that needed lengthening is
/// solved again in order, with the cap checked at each length. Each stage solved counts one
/// step of `progress`'s current phase.
pub fn plan_stages_capped(
    scenario: &Scenario,
    current: &dyn CurrentField,
    method: Method,
    mut hover: HoverPlan,
    cap_j: Option<f64>,
    probed: Option<&[usize]>,
    options: &MissionOptions,
    progress: &dyn Progress,
) -> Result<Mission, PlanError> {
    let max_extra = options.max_extra_hover_slots;
    let p = &scenario.params;
    let probed: Vec<usize> = match probed {
        Some(x) => x.to_vec(),
        None => {
            let probed = probe_extra_slots(scenario, current, &hover, f64::INFINITY, false)
                .into_iter()
                .map(|k| k.unwrap_or(0))
                .collect();
            shortened_by_p5(scenario, current, &hover, probed)
        }
    };
    let t_stages = Instant::now();
    let bounds = StageBounds::new(scenario, current, &hover);
    // Under a cap, a plan that cannot end below it is not planned at all.
    if let Some(cap) = cap_j {
        let least = bounds.total(&probed);
        if least > cap {
            return Err(PlanError::Skipped {
                why: SkipRule::BoundAbove {
                    bound_kj: least / 1e3,
                    cap_kj: cap / 1e3,
                },
            });
        }
    }
    let hover_params = hover_params(scenario);
    let e_count = hover.points.len();
    // Stage `2e` is flying stage e, `2e + 1` hover e.
    let solve = |job: usize,
                 first_n: usize,
                 over: &dyn Fn(usize) -> Option<PlanError>|
     -> Result<Solved, PlanError> {
        let e = job / 2;
        let t = Instant::now();
        if job.is_multiple_of(2) {
            let (uav_from, usv_from) = match e {
                0 => (scenario.start, scenario.start),
                _ => (hover.points[e - 1].position, hover.points[e - 1].usv_leave),
            };
            let (uav_to, usv_to) = match hover.points.get(e) {
                Some(h) => (h.position, h.usv_arrive),
                None => (scenario.end, scenario.end),
            };
            let stage = FlyingStage {
                params: p,
                current,
                obstacles: &scenario.obstacles,
                uav_from,
                uav_to,
                usv_from,
                usv_to,
                slots: hover.flying_slots[e],
                start_time: first_n as f64 * p.slot,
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
            return Ok(Solved::Flying(sol, t.elapsed().as_secs_f64() * 1e3));
        }
        // Hover e: P5, lengthened by whole slots only if P6 stays over budget. Where P6 alone
        // (no P7) cannot meet the budget in the planned hover, it starts at the length where it
        // can: P5 then succeeds at once instead of after failed alternations. The remaining
        // bound already counts those slots.
        let point = &hover.points[e];
        let mut extra = probed[e];
        loop {
            if let Some(err) = over(extra) {
                return Err(err);
            }
            let stage = hover_stage(
                scenario,
                current,
                &hover_params,
                point,
                point.usv_arrive,
                point.hover_slots + extra,
                first_n as f64 * p.slot,
            );
            match stage.solve(None) {
                Ok(sol) if sol.excess <= HOVER_EXCESS_TOLERANCE => {
                    return Ok(Solved::Hovering(
                        sol,
                        extra,
                        t.elapsed().as_secs_f64() * 1e3,
                    ));
                }
                Ok(sol) if extra >= max_extra => {
                    return Err(PlanError::HoverInfeasible {
                        stage: e,
                        excess: sol.excess,
                        extra,
                    });
                }
                Ok(_) | Err(HoverError::Schedule(_)) if extra < max_extra => {
                    extra = (extra * 2).max(1)
                }
                Err(source) => return Err(PlanError::Hovering { stage: e, source }),
                Ok(_) => unreachable!("handled above"),
            }
        }
    };
    // Each stage's first slot when every hover keeps its probed length.
    let mut starts = Vec::with_capacity(2 * e_count + 1);
    let mut n = 0;
    for e in 0..=e_count {
        starts.push(n);
        n += hover.flying_slots[e];
        if let Some(h) = hover.points.get(e) {
            starts.push(n);
            n += h.hover_slots + probed[e];
        }
    }
    let mut early: Vec<Option<Result<Solved, PlanError>>> = if cap_j.is_none() {
        // The longest first, each thread taking the next, so that the cores share them evenly.
        let mut longest_first: Vec<usize> = (0..starts.len()).collect();
        longest_first.sort_by_key(|&j| {
            let e = j / 2;
            let slots = match j % 2 {
                0 => hover.flying_slots[e],
                _ => hover.points[e].hover_slots + probed[e],
            };
            std::cmp::Reverse(slots)
        });
        let all: Vec<usize> = (0..starts.len()).collect();
        crate::queue::in_priority_order(all, &longest_first, |j| {
            let r = solve(j, starts[j], &|_| None);
            progress.advance(1);
            Some(r)
        })
    } else {
        (0..starts.len()).map(|_| None).collect()
    };
    let threads = rayon::current_num_threads().max(1);
    let mut slots: Vec<Slot> = Vec::new();
    let mut reports = Vec::new();
    let mut spent = 0.0;
    let mut added = vec![0; e_count];
    for job in 0..starts.len() {
        let e = job / 2;
        let first_n = slots.len();
        let over = |stage: usize, energy_j: f64| match cap_j {
            Some(cap) if energy_j > cap => Some(PlanError::Abandoned {
                stage,
                energy_kj: energy_j / 1e3,
                cap_kj: cap / 1e3,
            }),
            _ => None,
        };
        // `spent` counts hover e at its probed length; lengthened, at the new one.
        let lengthened = |extra: usize| {
            over(
                e,
                spent - bounds.hover(e, probed[e]) + bounds.hover(e, extra),
            )
        };
        if cap_j.is_some() && early[job].is_none() {
            // Under a cap, as many stages ahead as there are threads, solved together: a stage
            // solved past the one that abandons the candidate is the price of the parallelism.
            // A hover ahead is solved at its probed length only: one that needs lengthening is
            // solved again in order anyway, where the cap is checked at each length.
            let window: Vec<usize> = (job..starts.len().min(job + threads)).collect();
            let solved: Vec<(usize, Result<Solved, PlanError>)> = window
                .par_iter()
                .with_max_len(1)
                .map(|&j| {
                    let at_probed = |extra: usize| {
                        (extra > probed[j / 2]).then_some(PlanError::Abandoned {
                            stage: j / 2,
                            energy_kj: f64::NAN,
                            cap_kj: f64::NAN,
                        })
                    };
                    (j, solve(j, starts[j], &at_probed))
                })
                .collect();
            for (j, r) in solved {
                early[j] = Some(r);
            }
        }
        // A stage solved ahead counts if it starts where it was assumed to and, under a cap, a
        // hover only if it kept its probed length (lengthening is where the cap is checked).
        let usable = |r: &Result<Solved, PlanError>| {
            starts[job] == first_n
                && (cap_j.is_none()
                    || match r {
                        Ok(Solved::Hovering(_, extra, _)) => *extra == probed[e],
                        Ok(Solved::Flying(..)) => true,
                        Err(_) => job.is_multiple_of(2),
                    })
        };
        let solved = match early[job].take() {
            Some(r) if usable(&r) => r,
            _ => solve(job, first_n, &lengthened),
        }?;
        if cap_j.is_some() {
            progress.advance(1);
        }
        match solved {
            Solved::Flying(sol, ms) => {
                flying_slots(scenario, current, e, &sol, first_n, &mut slots);
                spent = slots.iter().map(|s| s.energy_j.total()).sum::<f64>()
                    + bounds.after(e, &probed);
                if let Some(err) = over(e, spent) {
                    return Err(err);
                }
                reports.push(StageReport {
                    stage: e,
                    mode: Mode::Flying,
                    slots: hover.flying_slots[e],
                    sca: Some(sol.report),
                    alternation: None,
                    extra_hover_slots: 0,
                    solve_ms: ms,
                });
            }
            Solved::Hovering(solution, extra, ms) => {
                let q = at_altitude(p, &hover.points[e].position);
                for (i, b) in solution.beams.iter().enumerate() {
                    let n = slots.len() + 1;
                    let usv = solution.usv[i + 1];
                    let energy_j = EnergySplit {
                        uav_propulsion: p.slot * p.hover_power(),
                        uav_radio: p.slot * b.power,
                        usv: usv_slot_energy(
                            p,
                            current,
                            &solution.usv[i],
                            &usv,
                            (n - 1) as f64 * p.slot,
                        ),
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
                    slots: hover.points[e].hover_slots + extra,
                    sca: None,
                    alternation: Some(solution.report),
                    extra_hover_slots: extra,
                    solve_ms: ms,
                });
                added[e] = extra;
            }
        }
    }
    for (h, extra) in hover.points.iter_mut().zip(added) {
        h.hover_slots += extra;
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
        candidates: Vec::new(),
        hover_lengths_probed: scenario.planner.probed_hover_lengths,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hover::plan::HoverOptions;

    #[test]
    fn stages_in_parallel_give_the_plan_of_the_sequential_order() {
        // Without a cap the stages are solved in parallel; a cap no plan reaches keeps the
        // sequential order. Same plan, slot for slot.
        let s = scenarios::builtin("wave3").unwrap().scenario;
        let hover = crate::hover::plan_hover(&s, &HoverOptions::default()).unwrap();
        let run = |cap| {
            plan_stages_capped(
                &s,
                &s.current,
                Method::Proposed,
                hover.clone(),
                cap,
                None,
                &s.planner.options.mission,
                &Silent,
            )
            .unwrap()
        };
        let (parallel, sequential) = (run(None), run(Some(1e12)));
        assert_eq!(parallel.plan.slots, sequential.plan.slots);
        assert_eq!(parallel.hover.points, sequential.hover.points);
        assert_eq!(parallel.plan.energy_kj, sequential.plan.energy_kj);
        let extra = |m: &Mission| m.stages.iter().map(|r| r.extra_hover_slots).sum::<usize>();
        assert_eq!(extra(&parallel), extra(&sequential));
    }
}
