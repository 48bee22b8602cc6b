//! The full plan: hover-point selection (Section III), then every stage (Section IV): P4 for each
//! flying stage, P5 (P6 beams + P7 USV) for each hover, assembled slot by slot.
//!
//! # The options and their defaults
//!
//! The mission's tuned numbers are the fields of [`MissionOptions`] (a scenario's
//! `[planner.mission]` table; `docs/planner.md` says what each trades). Why the defaults are
//! what they are:
//!
//! * `skip_above` (default 0.03): once a candidate has planned completely, another is skipped
//!   (its stages not planned) when its probed figure (P3's estimate plus the hover slots the P6
//!   probe adds, or P3's estimate alone before the probe) is more than this fraction above both
//!   that plan's energy and that plan's own figure. The figure is an estimate, not a bound: the
//!   stages end below it, by 1-3% for one hover per target on the 48 `gamma-c` points of
//!   `tests/tests/consistent_sweeps.rs` and by up to 4.7% for clusters (P7 moves their USV), so
//!   a candidate a little above may still plan cheaper; figures are compared with figures too,
//!   so that a candidate planned first whose stages gain less than another's does not hide it.
//!   Its stages run under the cap, which abandons them by a lower bound (`StageBounds`).
//! * `max_extra_hover_slots` (default 128): the most slots a hover may be lengthened by (last
//!   resort recovery). Lengthening tries 1, 2, 4, ... extra slots, so at most eight attempts.

use crate::conic::SolveError;
use crate::hover::HoverPlan;
use crate::hover::plan::HoverOptions;
use crate::hover::probe::{
    PROBE_MAX_EXTRA, hover_params, hover_stage, hover_start_times, probe_extra_slots,
    probed_figure, resume_probe,
};
use crate::hover::refine::RefineError;
use crate::plan::{Beam, EnergySplit, Method, Mode, Plan, Slot};
use crate::progress::{Progress, Silent};
use crate::sca::ScaReport;
use crate::stage::flying::{FlyingSolution, FlyingStage};
use crate::stage::hovering::{AlternationReport, HOVER_EXCESS_TOLERANCE, HoverError};
use models::array::{power, steering};
use models::channel::{at_altitude, on_water};
use models::signal::mrt_beam;
use models::signal::mrt_sensing_snr;
use models::thresholds::comm_power_for_distance;
use models::uav_power::uav_propulsion_power;
use models::usv_energy::least_usv_energy;
use models::usv_energy::usv_slot_energy;
use models::{CurrentField, MissionOptions, PlannerOptions, Scenario};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::Instant;

/// A planning failure, naming the stage, the subproblem and the solver status.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// An option of [`PlannerOptions`] is out of its range.
    #[error(transparent)]
    Options(#[from] models::OptionsError),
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
    /// A candidate's stages were stopped once its energy passed a cheaper complete plan's
    /// (see [`plan`]); never returned by [`plan_stages`] without a cap.
    #[error("stage {stage}: abandoned at {energy_kj:.2} kJ, above a cheaper plan's {cap_kj:.2} kJ")]
    Abandoned {
        /// Stage index.
        stage: usize,
        /// Energy spent by then, counting the hover being lengthened (kJ).
        energy_kj: f64,
        /// The cheaper plan's energy (kJ).
        cap_kj: f64,
    },
    /// A candidate with a hover that P6 alone meets at no length up to [`PROBE_MAX_EXTRA`]
    /// more slots, skipped because another plan is complete at no more than its figure, with a
    /// figure no more than it either.
    #[error(
        "stage {stage} (hovering): P6 alone meets p_max at no hover length up to \
         {PROBE_MAX_EXTRA} more slots; skipped, a complete plan and its estimate cost no more \
         than this one's estimate"
    )]
    Unpromising {
        /// Stage index.
        stage: usize,
    },
    /// A candidate with a hover that P6 alone meets at no probed length, skipped because P5
    /// meets `p_max` there at no length its figure affords under a complete plan (see
    /// [`plan`]).
    #[error(
        "stage {stage} (hovering): P5 meets p_max at no hover length up to {extra} more slots, \
         the most this candidate affords ({figure_kj:.2} kJ with them, against a complete \
         plan's {cap_kj:.2} kJ); skipped"
    )]
    Unaffordable {
        /// Stage index.
        stage: usize,
        /// The most slots tried (or needed, by all such hovers together).
        extra: usize,
        /// The candidate's figure with them (kJ).
        figure_kj: f64,
        /// The complete plan's energy (kJ).
        cap_kj: f64,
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
    /// Slots added to the hover as a last resort (`docs/model.md` §21).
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
    /// The candidate hover plans the proposed method compared (empty for the baselines).
    pub candidates: Vec<CandidateReport>,
    /// Whether P3 was given the hover lengths P6 needs at its start (the scenario's
    /// `[planner] probed_hover_lengths`).
    pub hover_lengths_probed: bool,
}

/// One candidate of [`plan`] and what became of it.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CandidateReport {
    /// What the candidate is.
    pub label: String,
    /// Hover points.
    pub hover_points: usize,
    /// P3's estimate χ_Δ (kJ).
    pub estimate_kj: f64,
    /// P3's estimate plus the hover slots the P6 probe adds ([`probe_extra_slots`]) at hover
    /// power (kJ): the figure candidates are ranked and skipped by; `None` when P3's estimate
    /// alone was enough to skip the candidate (probing only adds).
    pub probed_kj: Option<f64>,
    /// The complete plan's energy (kJ), or `None` when its stages failed.
    pub energy_kj: Option<f64>,
    /// The stage error, if any.
    pub error: Option<String>,
    /// Whether this candidate's plan was kept.
    pub chosen: bool,
}

/// One line: chosen mark, label, hover points, P3's estimate, the probed figure and the plan's
/// energy or its error (`sim plan` lists the candidates so).
impl std::fmt::Display for CandidateReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let result = match (&self.energy_kj, &self.error) {
            (Some(e), _) => format!("{e:8.2} kJ"),
            (None, Some(err)) => format!("failed: {err}"),
            (None, None) => String::new(),
        };
        write!(
            f,
            "{} {:<58} E = {:>3}  P3 {:7.2}  probed {:>7} kJ  plan {result}",
            if self.chosen { "*" } else { " " },
            self.label,
            self.hover_points,
            self.estimate_kj,
            self.probed_kj
                .map_or_else(|| "-".to_string(), |j| format!("{j:.2}"))
        )
    }
}

/// A candidate's probed figure (J), when known, and its planning result.
type Attempt = (Option<f64>, Result<Mission, PlanError>);

/// Plans a scenario with the paper's method: the stages of every candidate hover plan
/// ([`crate::hover::search`]) are optimized (in parallel) and the complete plan of least energy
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
    plan_with_progress(scenario, options, &Silent)
}

/// [`plan_with`], telling `progress` each phase as it starts and each step as it ends.
pub fn plan_with_progress(
    scenario: &Scenario,
    options: &PlannerOptions,
    progress: &dyn Progress,
) -> Result<Mission, PlanError> {
    options.validate()?;
    let t0 = Instant::now();
    let p = &scenario.params;
    let list = crate::hover::search::candidates(
        scenario,
        &scenario.current,
        &HoverOptions::default(),
        &options.search,
        progress,
    )?;
    // P3 ignores the sensing beams' interference with the link (docs/model.md §21), so hovers
    // it plans too short are lengthened by the stages; the P6 probe finds most of that cheaply
    // and, added to P3's estimate, ranks the candidates far closer to their planned energies.
    // Probing only adds, so candidates are probed in order of P3's estimate (as many at a time
    // as there are threads) until that estimate reaches the least probed figure: the others
    // cannot come first, and are probed later only if they are planned at all.
    let figure = |i: usize, x: &[Option<usize>]| probed_figure(p, &list[i].hover, x);
    // A hover that P6 alone meets at no length: P5 may still (P7 moves the USV, and the hover
    // is lengthened as a last resort), so such a candidate comes after the others, and once
    // another plan is complete it is planned (under that plan's energy) only where its figure
    // is below that energy or below that plan's own figure. (Dropped whenever another plan was
    // complete, such a candidate made a larger Z dearer than a smaller one: on horizontal
    // layouts of the generator, at Z = 2 a hopeless one-per-target plan of 42.99 kJ lost to a
    // complete 45.64 kJ one. Compared with the energy alone, it lost on the horizontal default
    // layout at Z = 4, Γ_s = 5 dB: a held clustering of figure 38.82 kJ was skipped under a
    // complete 38.60 kJ plan of figure 39.09 kJ (one of step 5 of [`crate::hover::search`]);
    // planned, it ends at 38.17 kJ, and its own step-5 refinement at 37.72 kJ.)
    let hopeless = |x: &[Option<usize>]| x.iter().position(Option::is_none);
    // A probe the search made is complete and a function of the hover plan alone, so a probe
    // resumed from it returns what a fresh one would, without solving again.
    let probe = |i: usize, known: &[Option<usize>], stop_j: f64, stop_at_hopeless: bool| {
        let known = match &list[i].probe {
            Some(full) if full.len() > known.len() => full.as_slice(),
            _ => known,
        };
        resume_probe(
            scenario,
            &scenario.current,
            &list[i].hover,
            known,
            stop_j,
            stop_at_hopeless,
        )
    };
    let complete = |i: usize, x: &[Option<usize>]| x.len() == list[i].hover.points.len();
    let mut by_estimate: Vec<usize> = (0..list.len()).collect();
    by_estimate.sort_by(|&a, &b| {
        list[a]
            .hover
            .estimated_energy_j
            .total_cmp(&list[b].hover.estimated_energy_j)
            .then(a.cmp(&b))
    });
    let mut probed: Vec<Option<Vec<Option<usize>>>> = vec![None; list.len()];
    let mut least = f64::INFINITY;
    progress.phase("P6 probes of the refined candidates", list.len());
    for chunk in by_estimate.chunks(rayon::current_num_threads().max(1)) {
        let chunk: Vec<usize> = chunk
            .iter()
            .copied()
            .filter(|&i| list[i].hover.estimated_energy_j < least)
            .collect();
        if chunk.is_empty() {
            break;
        }
        let done: Vec<(usize, Vec<Option<usize>>)> = chunk
            .par_iter()
            .map(|&i| {
                let x = probe(i, &[], least, true);
                progress.advance(1);
                (i, x)
            })
            .collect();
        for (i, x) in done {
            if complete(i, &x) && hopeless(&x).is_none() {
                least = least.min(figure(i, &x));
            }
            probed[i] = Some(x);
        }
    }
    let probed_j: Vec<f64> = (0..list.len())
        .map(|i| {
            probed[i]
                .as_ref()
                .map_or(list[i].hover.estimated_energy_j, |x| figure(i, x))
        })
        .collect();
    let mut order: Vec<usize> = (0..list.len()).collect();
    let last_resort = |i: usize| probed[i].as_ref().is_some_and(|x| hopeless(x).is_some());
    order.sort_by(|&a, &b| {
        last_resort(a)
            .cmp(&last_resort(b))
            .then(probed_j[a].total_cmp(&probed_j[b]))
            .then(a.cmp(&b))
    });
    // In that order until one plans completely; the rest then in parallel, each under the cap
    // of that plan's energy (deterministic: the cap is fixed). A candidate whose probed estimate
    // is more than `skip_above` above the cap and above that plan's figure is skipped. That is a
    // heuristic, not a bound (P4 and P5 end below the estimate), so the skip is reported as an
    // abandonment with its figure.
    let attempt = |i: usize, cap: Option<f64>, cap_figure: f64| -> Attempt {
        // Under a cap: skipped when the figure is `skip_above` above it (and above the capping
        // plan's figure), or at or above both with a hopeless hover.
        let skip_j = cap.map_or(f64::INFINITY, |c| {
            c.max(cap_figure) * (1.0 + options.mission.skip_above)
        });
        let verdict = |figure_j: f64, x: Option<&[Option<usize>]>| match cap {
            Some(cap_j) if figure_j >= skip_j => Some(PlanError::Abandoned {
                stage: 0,
                energy_kj: figure_j / 1e3,
                cap_kj: cap_j / 1e3,
            }),
            Some(cap_j) => x
                .and_then(hopeless)
                .filter(|_| figure_j >= cap_j.max(cap_figure))
                .map(|stage| PlanError::Unpromising { stage }),
            None => None,
        };
        // What is known so far may decide it (P3's estimate alone when not probed yet).
        if let Some(err) = verdict(probed_j[i], probed[i].as_deref()) {
            return (probed[i].as_ref().map(|_| probed_j[i]), Err(err));
        }
        let x = match probed[i].clone() {
            Some(x) if complete(i, &x) => x,
            // Complete unless the figure reaches the skip threshold first (a hopeless hover does
            // not stop it: below the cap such a candidate is planned).
            known => probe(i, known.as_deref().unwrap_or(&[]), skip_j, false),
        };
        let figure_j = figure(i, &x);
        if let Some(err) = verdict(figure_j, Some(&x)) {
            return (Some(figure_j), Err(err));
        }
        let unmet: Vec<usize> = (0..x.len()).filter(|&e| x[e].is_none()).collect();
        let x: Vec<usize> = x.iter().map(|k| k.unwrap_or(0)).collect();
        let mut x = shortened_by_p5(scenario, &scenario.current, &list[i].hover, x);
        if let Some(cap_j) = cap {
            // As a hopeless candidate is planned only below the complete plan's energy or its
            // figure (`Unpromising`), so with the slots its hovers then need.
            let below = cap_j.max(cap_figure);
            let most = options.mission.max_extra_hover_slots;
            match affordable_lengths(
                scenario,
                &list[i].hover,
                &unmet,
                figure_j,
                below,
                cap_j,
                most,
            ) {
                Ok(found) => {
                    for (e, extra) in unmet.iter().zip(found) {
                        x[*e] = extra;
                    }
                }
                Err(err) => return (Some(figure_j), Err(err)),
            }
        }
        // Always under the cap, however far below it the figure is: a figure can be far too
        // low (a hover P6 alone meets at no length counts no slots), and without the cap such
        // a hover is lengthened up to `max_extra_hover_slots`. A candidate that ends below the
        // cap plans the same either way.
        let r = plan_stages_capped(
            scenario,
            &scenario.current,
            Method::Proposed,
            list[i].hover.clone(),
            cap,
            Some(&x),
            &options.mission,
            progress,
        );
        (Some(figure_j), r)
    };
    let stage_count = |i: usize| 2 * list[i].hover.points.len() + 1;
    let mut results: Vec<Option<Result<Mission, PlanError>>> = vec![None; list.len()];
    let mut figures: Vec<Option<f64>> = vec![None; list.len()];
    let mut cap: Option<f64> = None;
    let mut cap_figure = 0.0;
    let mut next = 0;
    while next < order.len() && cap.is_none() {
        progress.phase(
            &format!(
                "stages (P4, P5) of candidate {} of {}",
                next + 1,
                order.len()
            ),
            stage_count(order[next]),
        );
        let (f, r) = attempt(order[next], None, 0.0);
        if let Ok(m) = &r {
            cap = Some(m.plan.energy_kj.total * 1e3);
            cap_figure = f.unwrap_or(0.0);
        }
        results[order[next]] = Some(r);
        figures[order[next]] = f;
        next += 1;
    }
    progress.phase(
        "stages (P4, P5) of the other candidates, under the best plan's energy",
        order[next..].iter().map(|&i| stage_count(i)).sum(),
    );
    let rest: Vec<(usize, Attempt)> = order[next..]
        .par_iter()
        .map(|&i| (i, attempt(i, cap, cap_figure)))
        .collect();
    for (i, (f, r)) in rest {
        results[i] = Some(r);
        figures[i] = f;
    }
    let results: Vec<Result<Mission, PlanError>> = results
        .into_iter()
        .map(|r| r.expect("every candidate attempted"))
        .collect();
    let best = results
        .iter()
        .enumerate()
        .filter_map(|(i, r)| r.as_ref().ok().map(|m| (i, m.plan.energy_kj.total)))
        .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
        .map(|(i, _)| i);
    let reports: Vec<CandidateReport> = list
        .iter()
        .zip(&results)
        .enumerate()
        .map(|(i, (c, r))| CandidateReport {
            label: c.label.clone(),
            hover_points: c.hover.points.len(),
            estimate_kj: c.hover.estimated_energy_j / 1e3,
            probed_kj: figures[i].map(|j| j / 1e3),
            energy_kj: r.as_ref().ok().map(|m| m.plan.energy_kj.total),
            error: r.as_ref().err().map(|e| e.to_string()),
            chosen: Some(i) == best,
        })
        .collect();
    let Some(best) = best else {
        let first = results
            .into_iter()
            .find_map(|r| r.err())
            .expect("no plan means an error");
        return Err(first);
    };
    let mut mission = results
        .into_iter()
        .nth(best)
        .expect("index in range")
        .expect("chosen is Ok");
    mission.candidates = reports;
    mission.hover.order = mission.hover.order.clone().with_bound();
    mission.plan.order = crate::plan::OrderRecord::of(&mission.hover.order);
    mission.plan.solve_ms.total = t0.elapsed().as_secs_f64() * 1e3;
    mission.plan.solve_ms.stages = mission.plan.solve_ms.total
        - mission.plan.solve_ms.cluster
        - mission.plan.solve_ms.order
        - mission.plan.solve_ms.refine;
    Ok(mission)
}

/// Whether P5 meets hover `e` of `hover` (starting at `starts[e]`) with `extra` slots more than
/// planned, within the hover budget's tolerance.
fn p5_meets(
    scenario: &Scenario,
    params: &models::Params,
    hover: &HoverPlan,
    starts: &[f64],
    e: usize,
    extra: usize,
) -> bool {
    let point = &hover.points[e];
    hover_stage(
        scenario,
        &scenario.current,
        params,
        point,
        point.usv_arrive,
        point.hover_slots + extra,
        starts[e],
    )
    .solve(None)
    .is_ok_and(|sol| sol.excess <= HOVER_EXCESS_TOLERANCE)
}

/// Under a cap, the slots to add to each hover `unmet` of a candidate, the hovers that P6
/// alone meets at no probed length, or why the candidate is skipped before its stages are
/// planned. The stages lengthen such a hover through the ladder 0, 1, 2, 4, ... extra slots
/// until P5 meets the budget; each slot at hover power adds to the candidate's figure, so
/// only the rungs that keep the figure below `skip_j` are affordable: the complete plan's
/// energy or figure, below which alone a candidate with such a hover is planned
/// ([`PlanError::Unpromising`]). Here each such hover, in the plan's order, is solved by P5
/// at the planned length and, where that misses, at the longest affordable rung: where that
/// misses too, the candidate is skipped ([`PlanError::Unaffordable`]) without solving the
/// hovers after it or planning the stages before it (a longer hover spreads the sensing over more slots,
/// so P5 meets the budget at a shorter rung only where it meets it at the planned length too,
/// which it is tried at: measured on horizontal layout 2, where one hover P5 meets at 0 and 4
/// extra slots but not at 1 or 2). Otherwise the ladder is climbed from the planned length,
/// and the stages start each hover at the first rung where P5 meets the budget, the one they
/// would find. Where the rungs of all such hovers together take the figure to the threshold,
/// the candidate is skipped too.
fn affordable_lengths(
    scenario: &Scenario,
    hover: &HoverPlan,
    unmet: &[usize],
    figure_j: f64,
    skip_j: f64,
    cap_j: f64,
    max_extra: usize,
) -> Result<Vec<usize>, PlanError> {
    let p = &scenario.params;
    let per_slot = p.slot * p.hover_power();
    let affordable = |extra: usize| figure_j + extra as f64 * per_slot < skip_j;
    // The ladder of the stages' lengthening from the planned length (`plan_stages_capped`),
    // its rungs up to the longest affordable one.
    let mut rungs = vec![0];
    while let Some(&last) = rungs.last() {
        let next = (last * 2).max(1);
        if next > max_extra || !affordable(next) {
            break;
        }
        rungs.push(next);
    }
    let params = hover_params(scenario);
    let starts = hover_start_times(scenario, hover);
    let skipped = |stage: usize, extra: usize| PlanError::Unaffordable {
        stage,
        extra,
        figure_kj: (figure_j + extra as f64 * per_slot) / 1e3,
        cap_kj: cap_j / 1e3,
    };
    // In the plan's order, stopping at the first hover that misses: that one is the reason
    // either way, and the hovers after it would be solved for nothing (the candidates are
    // planned in parallel, so the hovers of one need not be).
    let mut found = Vec::with_capacity(unmet.len());
    for &e in unmet {
        let meets = |extra: usize| p5_meets(scenario, &params, hover, &starts, e, extra);
        let longest = *rungs.last().expect("the planned length");
        if meets(0) {
            found.push(0);
        } else if longest == 0 || !meets(longest) {
            return Err(skipped(e, longest));
        } else {
            let rung = rungs[1..rungs.len() - 1]
                .iter()
                .copied()
                .find(|&k| meets(k));
            found.push(rung.unwrap_or(longest));
        }
    }
    let total: usize = found.iter().sum();
    match unmet.first() {
        Some(&e) if !affordable(total) => Err(skipped(e, total)),
        _ => Ok(found),
    }
}

/// Lower bounds (J) on the energy of each stage of a hover plan, whatever P4 and P5 make of
/// them (the stages' end points and lengths are fixed by the plan). A flying leg of `N` slots
/// over `Δ` costs the UAV at least the larger of `N δ min_v P(v)` (it is airborne the whole
/// leg, and no speed costs less than the least-power one) and `Δ min_v P(v)/v` (the least
/// energy per metre), plus `N δ` times the least communication power (at distance `H`, the
/// closest the USV can be); a hover of `N` slots costs the UAV `N δ` at hover power, `N δ`
/// times the least link power at `H` (with the hovers' fading reserve, interference only adds)
/// and, per target, the least energy of an MRT beam that meets Γ_s^total alone (interference
/// only adds); and the USV, on a leg or a hover, at least [`least_usv_energy`] for its
/// displacement and duration.
struct StageBounds<'a> {
    scenario: &'a Scenario,
    current: &'a dyn CurrentField,
    hover: &'a HoverPlan,
    hover_params: models::Params,
    least_power: f64,
    per_metre: f64,
    least_comm: f64,
    least_hover_comm: f64,
}

impl<'a> StageBounds<'a> {
    fn new(scenario: &'a Scenario, current: &'a dyn CurrentField, hover: &'a HoverPlan) -> Self {
        let p = &scenario.params;
        // Minima on a grid of speeds, less 1e-4 of them: a grid can miss the true minimum, but
        // P is smooth and flat there (the miss is below 1e-5 at 0.05 m/s spacing).
        let speeds = (1..=400).map(|i| p.v_uav_max * i as f64 / 400.0);
        let per_metre = speeds
            .clone()
            .map(|v| uav_propulsion_power(p, v) / v)
            .fold(f64::INFINITY, f64::min)
            * (1.0 - 1e-4);
        let least_power = speeds
            .map(|v| uav_propulsion_power(p, v))
            .fold(uav_propulsion_power(p, 0.0), f64::min)
            * (1.0 - 1e-4);
        let hp = hover_params(scenario);
        let least_comm = comm_power_for_distance(p, p.altitude);
        // The hovers' link: noise σ_h² (with the reserve) where the flying legs' has σ_c².
        let least_hover_comm = least_comm * hp.noise_hover() / p.noise_comm();
        Self {
            scenario,
            current,
            hover,
            hover_params: hp,
            least_power,
            per_metre,
            least_comm,
            least_hover_comm,
        }
    }

    /// Flying leg `leg` (0 from the start, the last to the end point).
    fn leg(&self, leg: usize) -> f64 {
        let (s, h) = (self.scenario, self.hover);
        let p = &s.params;
        let t = h.flying_slots[leg] as f64 * p.slot;
        let (q_from, b_from) = match leg {
            0 => (s.start, s.start),
            _ => (h.points[leg - 1].position, h.points[leg - 1].usv_leave),
        };
        let (q_to, b_to) = h
            .points
            .get(leg)
            .map_or((s.end, s.end), |x| (x.position, x.usv_arrive));
        let uav = (t * self.least_power).max((q_to - q_from).norm() * self.per_metre);
        uav + t * self.least_comm + least_usv_energy(p, self.current, &(b_to - b_from), t)
    }

    /// Hover `e`, `extra` slots longer than planned.
    fn hover(&self, e: usize, extra: usize) -> f64 {
        let (s, point) = (self.scenario, &self.hover.points[e]);
        let p = &s.params;
        let n = (point.hover_slots + extra) as f64;
        let q = at_altitude(p, &point.position);
        let sensing: f64 = point
            .targets
            .iter()
            .map(|&k| {
                let d = models::signal::distance(&q, &s.targets[k]);
                p.gamma_s_total() / mrt_sensing_snr(&self.hover_params, 1.0, d)
            })
            .sum();
        let usv = least_usv_energy(
            p,
            self.current,
            &(point.usv_leave - point.usv_arrive),
            n * p.slot,
        );
        p.slot * (n * (p.hover_power() + self.least_hover_comm) + sensing) + usv
    }

    /// Everything after flying stage `e`: hovers `e..` (with their `probed` extra slots) and
    /// flying legs `e + 1..`.
    fn after(&self, e: usize, probed: &[usize]) -> f64 {
        let hovers: f64 = (e..self.hover.points.len())
            .map(|h| self.hover(h, probed[h]))
            .sum();
        let legs: f64 = (e + 1..self.hover.flying_slots.len())
            .map(|leg| self.leg(leg))
            .sum();
        hovers + legs
    }

    /// The whole plan.
    fn total(&self, probed: &[usize]) -> f64 {
        self.leg(0) + self.after(0, probed)
    }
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

/// The probed extra slots of a plan about to be planned, with each hover of two or more
/// targets that needs some tried one slot shorter with the whole of P5, whose P7 moves the USV
/// where the beams are cheaper: kept one shorter where P5 meets the budget there. (Measured
/// on `k56`, whose kept plan hovers over clusters: 57.15 → 56.33 kJ. A single target's split
/// is exact, and on the built-ins and layouts measured P5 never needed fewer slots than P6
/// alone for one. Done here rather than in the probe that ranks the candidates, which would
/// pay it for every candidate probed: about 8 ms on `paper-default`, none of whose plans it
/// changes.) The hovers are independent and tried in parallel.
fn shortened_by_p5(
    scenario: &Scenario,
    current: &dyn CurrentField,
    hover: &HoverPlan,
    probed: Vec<usize>,
) -> Vec<usize> {
    let params = hover_params(scenario);
    let starts = hover_start_times(scenario, hover);
    (0..hover.points.len())
        .into_par_iter()
        .map(|e| {
            let point = &hover.points[e];
            let k = probed[e];
            let shorter = point.targets.len() > 1
                && k > 0
                && hover_stage(
                    scenario,
                    current,
                    &params,
                    point,
                    point.usv_arrive,
                    point.hover_slots + k - 1,
                    starts[e],
                )
                .solve(None)
                .is_ok_and(|sol| sol.excess <= HOVER_EXCESS_TOLERANCE);
            if shorter { k - 1 } else { k }
        })
        .collect()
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
/// power) exceeds `cap_j` (J). `probed` are the slots each hover starts with, when known:
/// [`probe_extra_slots`] of `hover`, one shorter where P5 meets the budget there. A hover is
/// lengthened by at most `options.max_extra_hover_slots`.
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
            return Err(PlanError::Abandoned {
                stage: 0,
                energy_kj: least / 1e3,
                cap_kj: cap / 1e3,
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

    #[test]
    fn a_complete_probe_has_one_entry_per_hover_even_past_a_hopeless_one() {
        // gs1's leader-follower plan has a hover that P6 alone meets at no length.
        let s = scenarios::builtin("gs1").unwrap().scenario;
        let hover = crate::baseline::leader_follower::hover_plan(&s, &s.current).unwrap();
        let full = probe_extra_slots(&s, &s.current, &hover, f64::INFINITY, false);
        assert_eq!(full.len(), hover.points.len());
        let first_none = full.iter().position(Option::is_none);
        assert!(first_none.is_some(), "{full:?}");
        let short = probe_extra_slots(&s, &s.current, &hover, f64::INFINITY, true);
        assert_eq!(short.len(), first_none.unwrap() + 1);
        assert_eq!(short[..], full[..short.len()]);
        // Resumed from the stopped probe, it completes to the same entries.
        let resumed = resume_probe(&s, &s.current, &hover, &short, f64::INFINITY, false);
        assert_eq!(resumed, full);
        // And a resumed probe stops where a fresh one with its limits would.
        let again = resume_probe(&s, &s.current, &hover, &full, f64::INFINITY, true);
        assert_eq!(again, short);
    }

    #[test]
    fn p5_shortens_cluster_hovers_only_where_it_meets_the_budget() {
        // k56's clusters (Algorithm 1) held at their centroids.
        let s = scenarios::builtin("k56").unwrap().scenario;
        let options = HoverOptions::default();
        let clustering = crate::hover::cluster::cluster(&s.params, &s.targets, &options.cluster);
        let prepared = crate::hover::plan::prepare(
            &s,
            &s.current,
            &options,
            clustering,
            false,
            Instant::now(),
        )
        .held();
        let hover = &crate::hover::plan::finish(&s, &s.current, &options, prepared).unwrap();
        let probed: Vec<usize> = probe_extra_slots(&s, &s.current, hover, f64::INFINITY, false)
            .into_iter()
            .map(|k| k.unwrap_or(0))
            .collect();
        let short = shortened_by_p5(&s, &s.current, hover, probed.clone());
        let params = hover_params(&s);
        let mut n = 0;
        let mut shortened = 0;
        for (e, point) in hover.points.iter().enumerate() {
            n += hover.flying_slots[e];
            let t = n as f64 * s.params.slot;
            n += point.hover_slots;
            if short[e] == probed[e] {
                continue;
            }
            assert_eq!(short[e] + 1, probed[e], "hover {e}: one slot at most");
            assert!(point.targets.len() > 1, "hover {e}: a cluster");
            shortened += 1;
            let stage = hover_stage(
                &s,
                &s.current,
                &params,
                point,
                point.usv_arrive,
                point.hover_slots + short[e],
                t,
            );
            let sol = stage.solve(None).unwrap();
            assert!(sol.excess <= HOVER_EXCESS_TOLERANCE, "hover {e}: {sol:?}");
        }
        assert!(shortened > 0, "P5 shortens some hover of k56");
    }

    #[test]
    fn progress_names_every_phase_in_order_and_counts_its_steps() {
        let s = scenarios::builtin("paper-default").unwrap().scenario;
        let recorder = crate::progress::record::Recorder::default();
        let m = plan_with_progress(&s, &s.planner.options, &recorder).unwrap();
        let phases = recorder.0.into_inner().unwrap();
        let names: Vec<&str> = phases.iter().map(|p| p.0.as_str()).collect();
        let at = |prefix: &str| {
            names
                .iter()
                .position(|n| n.starts_with(prefix))
                .unwrap_or_else(|| panic!("no phase {prefix}: {names:?}"))
        };
        let order = [
            at("clustering"),
            at("ordering"),
            at("screening"),
            at("P6 probes of the best"),
            at("P3 refinement"),
            at("P6 probes of the refined"),
            at("stages (P4, P5) of candidate 1"),
        ];
        assert!(order.windows(2).all(|w| w[0] < w[1]), "{names:?}");
        for (name, total, done) in &phases {
            assert!(done <= total, "{name}: {done} of {total}");
        }
        // Every P3 job and every quick order ends; the first candidate's stages all count.
        let (_, total, done) = &phases[at("P3 refinement")];
        assert_eq!(done, total);
        assert!(*total >= 3, "one target per hover point has three jobs");
        let (_, total, done) = &phases[at("ordering")];
        assert_eq!(done, total);
        let first = &phases[at("stages (P4, P5) of candidate 1")];
        assert_eq!(first.1, first.2, "{first:?}");
        // And progress changes nothing: the plan is the silent one.
        assert_eq!(m.plan.slots, plan(&s).unwrap().plan.slots);
    }

    #[test]
    fn a_candidate_a_little_above_a_complete_plan_is_still_planned() {
        // On `paper-default`'s layout 3 at Γ_c = 10, Γ_s^total = 12 dB the kept plan (four
        // held clusters, 35.24 kJ) has a figure of 37.67 kJ, above the energies of four other
        // complete plans (from 35.44 kJ): skipped at a complete plan's energy, it was lost.
        let mut s = crate::testing::paper_default_layout(3);
        s.params.gamma_c = 10.0;
        s.params.gamma_s_total_db = 12.0;
        let m = plan(&s).unwrap();
        let chosen = m.candidates.iter().find(|c| c.chosen).unwrap();
        let figure = chosen.probed_kj.expect("the kept plan was probed");
        let beaten = m
            .candidates
            .iter()
            .filter(|c| !c.chosen)
            .filter_map(|c| c.energy_kj)
            .fold(f64::INFINITY, f64::min);
        assert!(
            figure > beaten,
            "kept figure {figure} kJ, the other complete plans from {beaten} kJ: {:#?}",
            m.candidates
        );
        assert!(chosen.energy_kj.unwrap() < beaten);
        assert!(m.plan.hover_points.len() < s.targets.len(), "clusters win");
    }

    /// `paper-default` with the horizontal array, its targets redrawn with `seed`, and `z_max`
    /// and Γ_s (dB) set.
    fn horizontal(seed: u64, z_max: usize, gamma_s_db: f64) -> Scenario {
        let mut s = crate::testing::paper_default_layout(seed);
        s.params.array = models::params::ArrayGeometry::Horizontal;
        s.params.z_max = z_max;
        s.params.gamma_s_db = gamma_s_db;
        s
    }

    #[test]
    fn horizontal_paper_default_senses_single_targets_aside() {
        // Step 4 of the search: the kept plan is free, its single targets sensed from 55 m
        // aside or more with the USV closer to the UAV than to the target (37.15 kJ without).
        let s = horizontal(1, 8, 3.0);
        let m = plan(&s).unwrap();
        let e = crate::verify::verify(&s, &m.plan).energy_kj.total;
        assert!(e < 36.8, "{e} kJ: {:#?}", m.candidates);
        let chosen = m.candidates.iter().find(|c| c.chosen).unwrap();
        assert!(chosen.label.contains("sensed aside"), "{}", chosen.label);
        let aside = m
            .hover
            .points
            .iter()
            .filter(|h| h.targets.len() == 1)
            .filter(|h| {
                let to_target = (h.position - s.targets[h.targets[0]]).norm();
                to_target >= crate::hover::refine::SEPARATION.0
                    && (h.position - h.usv_arrive).norm() < to_target
            })
            .count();
        assert!(aside >= 2, "{:#?}", m.hover.points);
    }

    #[test]
    fn a_hopeless_candidate_below_a_complete_plan_is_planned() {
        // Horizontal layout 2 at Γ_s = 1 dB: the one-per-target plan has a hover that P6 alone
        // meets at no length, and P5 plans it at 42.99 kJ (the plan at Z = 1). At Z = 2 a pair
        // clustering plans first at 45.64 kJ; the one-per-target candidate, dropped as
        // hopeless once a plan was complete, made Z = 2 dearer than Z = 1.
        let single = plan(&horizontal(2, 1, 1.0)).unwrap();
        let pairs = plan(&horizontal(2, 2, 1.0)).unwrap();
        assert!(
            pairs.plan.energy_kj.total <= single.plan.energy_kj.total * (1.0 + 1e-9),
            "Z = 2: {} kJ, Z = 1: {} kJ: {:#?}",
            pairs.plan.energy_kj.total,
            single.plan.energy_kj.total,
            pairs.candidates
        );
    }

    #[test]
    fn a_hover_p6_alone_cannot_meet_climbs_the_ladder_it_affords_before_the_stages() {
        // Horizontal layout 2 at Γ_s = 1 dB, Z = 1: the one-per-target candidates have hovers
        // that P6 alone meets at no probed length; P5 meets some at the planned length and
        // some only a few slots longer.
        let s = horizontal(2, 1, 1.0);
        let list = crate::hover::search::candidates(
            &s,
            &s.current,
            &HoverOptions::default(),
            &s.planner.options.search,
            &Silent,
        )
        .unwrap();
        let params = hover_params(&s);
        let per_slot = s.params.slot * s.params.hover_power();
        let most = s.planner.options.mission.max_extra_hover_slots;
        // P5 at each rung of the ladder, as the stages would try them.
        let first_met = |hover: &HoverPlan, e: usize| {
            let starts = hover_start_times(&s, hover);
            [0, 1, 2, 4, 8, 16, 32]
                .into_iter()
                .find(|&extra| p5_meets(&s, &params, hover, &starts, e, extra))
        };
        let mut lengthened = 0;
        for c in &list {
            let x = probe_extra_slots(&s, &s.current, &c.hover, f64::INFINITY, false);
            let unmet: Vec<usize> = (0..x.len()).filter(|&e| x[e].is_none()).collect();
            if unmet.is_empty() {
                assert_eq!(
                    affordable_lengths(&s, &c.hover, &[], 0.0, 0.0, 0.0, most),
                    Ok(vec![])
                );
                continue;
            }
            let figure = probed_figure(&s.params, &c.hover, &x);
            let want: Vec<usize> = unmet
                .iter()
                .map(|&e| first_met(&c.hover, e).expect("P5 meets it by 32 more slots"))
                .collect();
            // Affording everything, each hover starts at the first rung P5 meets.
            let loose = affordable_lengths(&s, &c.hover, &unmet, figure, f64::INFINITY, 0.0, most);
            assert_eq!(loose, Ok(want.clone()), "{}", c.label);
            // Affording half a slot less than the hovers need together, it is skipped.
            let needed: usize = want.iter().sum();
            if needed > 0 {
                lengthened += 1;
                let skip = figure + (needed as f64 - 0.5) * per_slot;
                let tight = affordable_lengths(&s, &c.hover, &unmet, figure, skip, 0.0, most);
                assert!(
                    matches!(tight, Err(PlanError::Unaffordable { .. })),
                    "{}: {tight:?}",
                    c.label
                );
            }
        }
        assert!(lengthened > 0, "no candidate needs a hover lengthened");
    }

    #[test]
    fn the_stage_bounds_are_below_what_each_stage_spends() {
        let mut faded = scenarios::builtin("paper-default").unwrap().scenario;
        faded.truth.fading = true;
        assert!(faded.hover_link_reserve_db() > 0.0);
        let mut cases: Vec<(String, Scenario)> = ["paper-default", "wave3", "wave-3", "k32"]
            .iter()
            .map(|n| (n.to_string(), scenarios::builtin(n).unwrap().scenario))
            .collect();
        cases.push(("paper-default with the fading reserve".into(), faded));
        for (name, s) in &cases {
            let m = plan(s).unwrap();
            // The kept plan's hovers already hold the slots the stages added.
            let none = vec![0; m.hover.points.len()];
            let bounds = StageBounds::new(s, &s.current, &m.hover);
            let spent = |mode: Mode, stage: usize| -> f64 {
                m.plan
                    .slots
                    .iter()
                    .filter(|x| x.mode == mode && x.stage == stage)
                    .map(|x| x.energy_j.total())
                    .sum()
            };
            for leg in 0..m.hover.flying_slots.len() {
                let (bound, real) = (bounds.leg(leg), spent(Mode::Flying, leg));
                assert!(bound <= real, "{name}, leg {leg}: {bound} J > {real} J");
            }
            for e in 0..m.hover.points.len() {
                let (bound, real) = (bounds.hover(e, 0), spent(Mode::Hovering, e));
                assert!(bound <= real, "{name}, hover {e}: {bound} J > {real} J");
            }
            for e in 0..m.hover.flying_slots.len() {
                let after: f64 = m
                    .plan
                    .slots
                    .iter()
                    .filter(|x| x.stage > e || (x.stage == e && x.mode == Mode::Hovering))
                    .map(|x| x.energy_j.total())
                    .sum();
                let bound = bounds.after(e, &none);
                assert!(
                    bound <= after,
                    "{name}, after stage {e}: {bound} J > {after} J"
                );
                // And not trivially so: the UAV is airborne the whole time.
                assert!(
                    bound >= 0.5 * after,
                    "{name}, after stage {e}: {bound} J of {after} J"
                );
            }
            let total = bounds.total(&none);
            assert!(total <= m.plan.energy_kj.total * 1e3, "{name}: {total} J");
            assert!(
                total >= 0.6 * m.plan.energy_kj.total * 1e3,
                "{name}: {total} J"
            );
        }
    }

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
