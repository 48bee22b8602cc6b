//! The hovering stage, problem (P5) of the paper (Section IV-B), solved by the alternating
//! optimization of Algorithm 2: beams (P6, [`super::beams`]) for the current USV path, then the
//! USV path (P7, [`super::usv`]) for the current beams' prices, until the objective changes by
//! less than ε or `T_max` iterations.
//!
//! The objective is P5's: the radiated energy of the hover plus the USV's energy (the UAV's hover
//! propulsion is constant). Steps are accepted only when it decreases (a trust-region
//! alternation), so the result is never worse than the first P6 on the initial path.
//!
//! When P6 cannot meet `p_max` on the current path (common, `docs/model.md` §20 and §21), the
//! stage does not fail: the budget is soft with a large penalty on the excess, so the first
//! iterations minimize the excess and P7 moves the USV where the beams are cheaper. If an excess
//! remains, the schedule is recomputed on the final path and the alternation rerun; only then
//! does the caller lengthen the hover by whole slots (the last resort), and the plan says so.

use super::beams::{Budget, SlotBeams, solve_slot};
use super::schedule::{NeedMoreSlots, schedule};
use super::usv::UsvStep;
use crate::conic::SolveError;
use crate::sca::StopReason;
use models::channel::at_altitude;
use models::usv_energy::usv_slot_energy;
use models::{CurrentField, Obstacle, Params};
use nalgebra::Vector2;

/// Penalty (per watt) on the budget excess in P6's feasibility phase.
pub const EXCESS_PENALTY: f64 = 1e3;

/// `T_max`, the most alternations.
pub const MAX_ALTERNATIONS: usize = 12;

/// Budget excess (W) up to which a hover counts as within `p_max` (solver rounding).
pub const HOVER_EXCESS_TOLERANCE: f64 = 1e-6;

/// One hover.
pub struct HoverStage<'a> {
    /// Parameters.
    pub params: &'a Params,
    /// Current model.
    pub current: &'a dyn CurrentField,
    /// Obstacles.
    pub obstacles: &'a [Obstacle],
    /// UAV hover position.
    pub uav: Vector2<f64>,
    /// USV at the start of the hover (end of the flying stage).
    pub usv_from: Vector2<f64>,
    /// USV at the last hover slot, `b^h_e`.
    pub usv_to: Vector2<f64>,
    /// Hover slots.
    pub slots: usize,
    /// Targets to sense: (index, position, remaining cumulative SNR requirement, linear).
    pub targets: Vec<(usize, Vector2<f64>, f64)>,
    /// Mission time of the first hover slot (s).
    pub start_time: f64,
}

/// Report of the alternation.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AlternationReport {
    /// P6/P7 alternations run.
    pub iterations: usize,
    /// Relative change of the objective at the last accepted step.
    pub final_change: f64,
    /// Why it stopped.
    pub stop: StopReason,
    /// Whether the first P6 exceeded the budget (the feasibility phase ran).
    pub feasibility_phase: bool,
    /// Whether the schedule was recomputed on the final path.
    pub rescheduled: bool,
    /// P5's objective at the start and after every accepted step of the kept alternation run.
    pub objective_history: Vec<f64>,
}

/// Solution of P5 for one hover.
#[derive(Debug, Clone, PartialEq)]
pub struct HoverSolution {
    /// USV positions, `slots + 1` (index 0 = the stage's start position).
    pub usv: Vec<Vector2<f64>>,
    /// Beams per hover slot.
    pub beams: Vec<SlotBeams>,
    /// Largest budget excess over the slots (W); 0 when feasible.
    pub excess: f64,
    /// Objective: radio energy + USV energy (J).
    pub objective: f64,
    /// Alternation report.
    pub report: AlternationReport,
}

/// Why a hover failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HoverError {
    /// Too few slots for the conflict groups.
    #[error(transparent)]
    Schedule(#[from] NeedMoreSlots),
    /// A solve failed.
    #[error("{subproblem}: {source}")]
    Solve {
        /// `P6 (beams)` or `P7 (USV)`.
        subproblem: &'static str,
        /// Solver error.
        #[source]
        source: SolveError,
    },
}

struct Evaluated {
    beams: Vec<SlotBeams>,
    objective: f64,
}

/// A starting USV path with its schedule and evaluation.
type Start = (
    Vec<Vector2<f64>>,
    Vec<Vec<super::beams::ScheduledTarget>>,
    Evaluated,
);

struct Alternated {
    path: Vec<Vector2<f64>>,
    eval: Evaluated,
    iterations: usize,
    change: f64,
    stop: StopReason,
    history: Vec<f64>,
}

impl HoverStage<'_> {
    /// P6 of one hover slot with the USV at `usv`, the budget soft (its excess penalized).
    fn slot_beams(
        &self,
        uav: &nalgebra::Vector3<f64>,
        usv: &Vector2<f64>,
        targets: &[super::beams::ScheduledTarget],
    ) -> Result<SlotBeams, HoverError> {
        solve_slot(
            self.params,
            uav,
            usv,
            targets,
            Budget::Soft {
                penalty: EXCESS_PENALTY,
            },
        )
        .map_err(|source| HoverError::Solve {
            subproblem: "P6 (beams)",
            source,
        })
    }

    fn evaluate(
        &self,
        path: &[Vector2<f64>],
        plan: &[Vec<super::beams::ScheduledTarget>],
    ) -> Result<Evaluated, HoverError> {
        let p = self.params;
        let q = at_altitude(p, &self.uav);
        let mut objective = 0.0;
        let mut beams = Vec::with_capacity(self.slots);
        for n in 1..=self.slots {
            let b = self.slot_beams(&q, &path[n], &plan[n - 1])?;
            let t = self.start_time + (n - 1) as f64 * p.slot;
            objective +=
                p.slot * b.value + usv_slot_energy(p, self.current, &path[n - 1], &path[n], t);
            for o in self.obstacles {
                objective += super::usv::PENALTY * (-o.clearance(&path[n])).max(0.0);
            }
            beams.push(b);
        }
        Ok(Evaluated { beams, objective })
    }

    fn alternate(
        &self,
        mut path: Vec<Vector2<f64>>,
        plan: &[Vec<super::beams::ScheduledTarget>],
    ) -> Result<Alternated, HoverError> {
        let mut best = self.evaluate(&path, plan)?;
        let mut history = vec![best.objective];
        let mut radius = 10.0;
        let mut change = 0.0;
        let eps = self.params.epsilon;
        let mut stop = StopReason::IterationCap;
        let mut iterations = MAX_ALTERNATIONS;
        for it in 1..=MAX_ALTERNATIONS {
            let price: Vec<Vector2<f64>> = best.beams.iter().map(|b| b.usv_gradient).collect();
            let step = UsvStep {
                params: self.params,
                current: self.current,
                obstacles: self.obstacles,
                path: &path,
                price: &price,
                radius,
                start_time: self.start_time,
            };
            let candidate = step.solve().map_err(|source| HoverError::Solve {
                subproblem: "P7 (USV)",
                source,
            })?;
            let eval = self.evaluate(&candidate, plan)?;
            if eval.objective < best.objective {
                change = (best.objective - eval.objective) / best.objective.abs().max(1e-12);
                path = candidate;
                best = eval;
                history.push(best.objective);
                radius = (radius * 2.0).min(40.0);
                if change < eps {
                    (stop, iterations) = (StopReason::Converged { change }, it);
                    break;
                }
            } else {
                radius /= 2.0;
                if radius < 0.05 {
                    (stop, iterations) = (StopReason::NoDescent, it);
                    break;
                }
            }
        }
        Ok(Alternated {
            path,
            eval: best,
            iterations,
            change,
            stop,
            history,
        })
    }

    /// The USV's starting path: around the hover point in polar coordinates, radius and angle
    /// interpolated between the two fixed ends, so that it keeps its stand-off distance instead
    /// of cutting under the UAV.
    pub fn initial_path(&self) -> Vec<Vector2<f64>> {
        let n = self.slots;
        let (a, b) = (self.usv_from - self.uav, self.usv_to - self.uav);
        let (ra, rb) = (a.norm(), b.norm());
        let (ta, tb) = (a.y.atan2(a.x), b.y.atan2(b.x));
        let mut turn = tb - ta;
        while turn > std::f64::consts::PI {
            turn -= 2.0 * std::f64::consts::PI;
        }
        while turn < -std::f64::consts::PI {
            turn += 2.0 * std::f64::consts::PI;
        }
        (0..=n)
            .map(|i| {
                let s = i as f64 / n as f64;
                if i == 0 {
                    return self.usv_from;
                }
                if i == n {
                    return self.usv_to;
                }
                let r = ra + (rb - ra) * s;
                let t = ta + turn * s;
                self.uav + Vector2::new(t.cos(), t.sin()) * r
            })
            .collect()
    }

    /// Whether P6 alone, without the alternation, meets the budget in every slot on one of the
    /// two starting USV paths (the polar arc or the straight line): a quick, pessimistic check
    /// of whether the hover is long enough (P7 can only lower the excess). A path is dropped at
    /// its first slot over budget, so a failing check costs few solves.
    pub fn probe_feasible(&self) -> Result<bool, HoverError> {
        let q = at_altitude(self.params, &self.uav);
        'paths: for path in self.start_paths() {
            let plan = schedule(self.params, &self.uav, &path[1..], &self.targets)?;
            for n in 1..=self.slots {
                let b = self.slot_beams(&q, &path[n], &plan[n - 1])?;
                if b.excess > HOVER_EXCESS_TOLERANCE {
                    continue 'paths;
                }
            }
            return Ok(true);
        }
        Ok(false)
    }

    /// The two starting USV paths: the polar arc and the straight line.
    fn start_paths(&self) -> [Vec<Vector2<f64>>; 2] {
        let n = self.slots;
        let line: Vec<Vector2<f64>> = (0..=n)
            .map(|i| self.usv_from + (self.usv_to - self.usv_from) * (i as f64 / n as f64))
            .collect();
        [self.initial_path(), line]
    }

    /// The better of the polar arc and the straight line (a USV that crosses the hover point on
    /// its way is better off sailing straight), with its schedule and evaluation.
    fn best_start(&self) -> Result<Start, HoverError> {
        let mut best: Option<Start> = None;
        for path in self.start_paths() {
            let plan = schedule(self.params, &self.uav, &path[1..], &self.targets)?;
            let eval = self.evaluate(&path, &plan)?;
            if best.as_ref().is_none_or(|b| eval.objective < b.2.objective) {
                best = Some((path, plan, eval));
            }
        }
        Ok(best.expect("two candidates"))
    }

    /// Solves P5 from the polar USV path (or `initial`, `slots + 1` points).
    pub fn solve(&self, initial: Option<Vec<Vector2<f64>>>) -> Result<HoverSolution, HoverError> {
        let (path, plan, first) = match initial {
            Some(path) => {
                let plan = schedule(self.params, &self.uav, &path[1..], &self.targets)?;
                let first = self.evaluate(&path, &plan)?;
                (path, plan, first)
            }
            None => self.best_start()?,
        };
        let feasibility_phase = first.beams.iter().any(|b| b.excess > 1e-9);
        let mut run = self.alternate(path, &plan)?;
        let mut rescheduled = false;
        let excess = |e: &Evaluated| e.beams.iter().map(|b| b.excess).fold(0.0, f64::max);
        if excess(&run.eval) > 1e-9 {
            let plan2 = schedule(self.params, &self.uav, &run.path[1..], &self.targets)?;
            if plan2 != plan {
                rescheduled = true;
                let second = self.alternate(run.path.clone(), &plan2)?;
                let spent = run.iterations;
                if second.eval.objective < run.eval.objective {
                    run = second;
                }
                run.iterations += spent;
            }
        }
        let excess = excess(&run.eval);
        let Alternated {
            path,
            eval,
            iterations,
            change,
            stop,
            history,
        } = run;
        Ok(HoverSolution {
            usv: path,
            objective: eval.objective,
            excess,
            beams: eval.beams,
            report: AlternationReport {
                iterations,
                final_change: change,
                stop,
                feasibility_phase,
                rescheduled,
                objective_history: history,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use models::CVector;
    use models::channel::comm_channel;
    use models::signal::{hovering_comm_sinr, rate, sensing_sinr_mrc};
    use num_complex::Complex64;

    /// Checks a hover solution with the models: rate every slot, cumulative SNR, budget.
    fn check(stage: &HoverStage<'_>, sol: &HoverSolution) {
        let p = stage.params;
        let q = at_altitude(p, &stage.uav);
        let mut snr = vec![0.0; stage.targets.len()];
        for (n, b) in sol.beams.iter().enumerate() {
            let usv = sol.usv[n + 1];
            let h = comm_channel(p, &q, &usv, Complex64::new(1.0, 0.0));
            let vs: Vec<&CVector> = b.v.iter().map(|(_, v)| v).collect();
            let r = rate(hovering_comm_sinr(p, &h, &b.w, &vs));
            assert!(r >= p.gamma_c * (1.0 - 1e-5), "slot {n}: rate {r}");
            assert!(
                b.power <= p.p_max * (1.0 + 1e-6),
                "slot {n}: power {}",
                b.power
            );
            for (k, (idx, v)) in b.v.iter().enumerate() {
                let others: Vec<&CVector> =
                    b.v.iter()
                        .enumerate()
                        .filter(|(j, _)| *j != k)
                        .map(|(_, (_, v))| v)
                        .collect();
                let i = stage.targets.iter().position(|t| t.0 == *idx).unwrap();
                snr[i] += sensing_sinr_mrc(p, &q, &stage.targets[i].1, v, &others);
            }
        }
        for (i, s) in snr.iter().enumerate() {
            assert!(
                *s >= p.gamma_s_total() * (1.0 - 1e-5),
                "target {i}: cumulative SNR {s}"
            );
        }
        let h = &sol.report.objective_history;
        assert!(
            h.windows(2).all(|w| w[1] <= w[0]),
            "P5 objective increased: {h:?}"
        );
    }

    fn params() -> Params {
        Params {
            beta_dbm: 11.79,
            ..Params::default()
        }
    }

    #[test]
    fn four_targets_at_the_same_distance_are_time_shared() {
        let p = params();
        let q = Vector2::new(150.0, 150.0);
        let targets: Vec<(usize, Vector2<f64>, f64)> =
            [(60.0, 0.0), (-60.0, 0.0), (0.0, 60.0), (0.0, -60.0)]
                .iter()
                .enumerate()
                .map(|(i, (dx, dy))| (i, q + Vector2::new(*dx, *dy), p.gamma_s_total()))
                .collect();
        let stage = HoverStage {
            params: &p,
            current: &models::Current::None,
            obstacles: &[],
            uav: q,
            usv_from: q + Vector2::new(5.0, 5.0),
            usv_to: q + Vector2::new(-5.0, 8.0),
            // Each target needs ~36 W·slots with the USV under the UAV: three slots apiece.
            slots: 12,
            targets,
            start_time: 0.0,
        };
        let sol = stage.solve(None).unwrap();
        assert_eq!(sol.excess, 0.0, "feasible within p_max");
        for b in &sol.beams {
            assert!(b.v.len() <= 1, "equidistant targets never share a slot");
        }
        check(&stage, &sol);
    }

    #[test]
    fn a_usv_starting_at_a_targets_distance_is_handled() {
        let p = params();
        let q = Vector2::new(0.0, 0.0);
        let target = Vector2::new(0.0, 65.0);
        let stage = HoverStage {
            params: &p,
            current: &models::Current::Wave { vw_max: 1.0 },
            obstacles: &[],
            uav: q,
            // The USV starts 65 m from the hover point, exactly the target's distance.
            usv_from: Vector2::new(65.0, 0.0),
            usv_to: Vector2::new(10.0, 5.0),
            slots: 6,
            targets: vec![(0, target, p.gamma_s_total())],
            start_time: 0.0,
        };
        let sol = stage.solve(None).unwrap();
        assert_eq!(sol.excess, 0.0);
        check(&stage, &sol);
    }

    #[test]
    fn the_feasibility_phase_recovers_a_bad_start() {
        // The USV starts right under the UAV next to a target below it (docs/model.md §20:
        // hundreds of watts) and its starting paths stay within 50 m, too close for any split of the
        // requirement over 8 slots: the soft budget lets P7 move it away, and the alternation
        // never goes uphill.
        let p = params();
        let q = Vector2::new(0.0, 0.0);
        let stage = HoverStage {
            params: &p,
            current: &models::Current::None,
            obstacles: &[],
            uav: q,
            usv_from: Vector2::new(3.0, 0.0),
            usv_to: Vector2::new(50.0, 0.0),
            slots: 8,
            targets: vec![(0, Vector2::new(0.0, 5.0), p.gamma_s_total())],
            start_time: 0.0,
        };
        let sol = stage.solve(None).unwrap();
        assert!(sol.report.feasibility_phase);
        assert_eq!(sol.excess, 0.0, "recovered: {:?}", sol.report);
        check(&stage, &sol);
    }
}
