//! The mission's ranking of the search's candidates (the paper's method, after Section III):
//! which candidates' stages are planned, in which order, under which cap, and which are skipped.
//!
//! Every candidate of [`crate::hover::search`] gets a figure, P3's estimate plus the hover slots
//! the P6 probe adds ([`probed_figure`]): P3 ignores the sensing beams' interference with the
//! link (`docs/model.md` §21), and the probe finds most of what the stages add for it. The
//! candidates are planned in the order of their figures, those with a hover that P6 alone
//! meets at no length ("hopeless", [`PlanError::Unpromising`]) last, until one plans
//! completely; the rest are then planned in parallel under that plan's energy (the stages'
//! cap, [`super::stages::plan_stages_capped`]), each skipped first where a rule says it
//! cannot win ([`PlanError::Skipped`], [`PlanError::Unpromising`],
//! [`PlanError::Unaffordable`]), and the complete plan of least energy is kept.
//!
//! # The options and their defaults
//!
//! * `skip_above` (default 0.03, [`models::MissionOptions`]): once a candidate has planned
//!   completely, another is skipped (its stages not planned) when its probed figure (or P3's
//!   estimate alone before the probe) is at least this fraction above both that plan's energy
//!   and that plan's own figure. The figure is an estimate, not a bound: the stages end below
//!   it by a few percent (more for clusters, whose USV P7 moves), so a candidate a little above
//!   may still plan cheaper; figures are compared with figures too, so that a candidate planned
//!   first whose stages gain less than another's does not hide it. Its stages run under the
//!   cap, which abandons them by a lower bound ([`super::bounds::StageBounds`]).

use super::error::{PlanError, SkipRule};
use super::lengths::{affordable_lengths, shortened_by_p5};
use super::report::{CandidateReport, Mission};
use super::stages::plan_stages_capped;
use crate::hover::plan::HoverOptions;
use crate::hover::probe::{probed_figure, resume_probe};
use crate::plan::Method;
use crate::progress::Progress;
use models::{PlannerOptions, Scenario};
use rayon::prelude::*;
use std::time::Instant;

/// A candidate's probed figure (J), when known, and its planning result.
type Attempt = (Option<f64>, Result<Mission, PlanError>);

/// [`crate::mission::plan_with`], telling `progress` each phase as it starts and each step as
/// it ends.
pub fn plan_with_progress(
    scenario: &Scenario,
    options: &PlannerOptions,
    progress: &dyn Progress,
) -> Result<Mission, PlanError> {
    options.validate()?;
    let t0 = Instant::now();
    let scenario = &*scenario.with_resolved_reserve();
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
    // is below that energy or below that plan's own figure: dropped whenever another plan is
    // complete, such a candidate can make a larger Z dearer than a smaller one (the test
    // `a_hopeless_candidate_below_a_complete_plan_is_planned`).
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
    // heuristic, not a bound (P4 and P5 end below the estimate), so the skip is reported with
    // its figure and the rule ([`SkipRule::FigureAbove`]).
    let attempt = |i: usize, cap: Option<f64>, cap_figure: f64| -> Attempt {
        // Under a cap: skipped when the figure is `skip_above` above it (and above the capping
        // plan's figure), or at or above both with a hopeless hover.
        let skip_j = cap.map_or(f64::INFINITY, |c| {
            c.max(cap_figure) * (1.0 + options.mission.skip_above)
        });
        let verdict = |figure_j: f64, x: Option<&[Option<usize>]>| match cap {
            Some(cap_j) if figure_j >= skip_j => Some(PlanError::Skipped {
                why: SkipRule::FigureAbove {
                    figure_kj: figure_j / 1e3,
                    cap_kj: cap_j / 1e3,
                    cap_figure_kj: cap_figure / 1e3,
                    skip_above: options.mission.skip_above,
                },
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hover::probe::probe_extra_slots;
    use crate::mission::plan;
    use crate::mission::testing::horizontal;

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
    fn a_candidate_the_ranking_skips_is_reported_skipped_with_its_rule() {
        let s = scenarios::builtin("paper-default").unwrap().scenario;
        let m = plan(&s).unwrap();
        let kept = m.plan.energy_kj.total;
        let skip_above = s.planner.options.mission.skip_above;
        let skipped: Vec<&CandidateReport> = m
            .candidates
            .iter()
            .filter(|c| {
                c.error
                    .as_deref()
                    .is_some_and(|e| e.starts_with("skipped: figure"))
            })
            .collect();
        assert!(!skipped.is_empty(), "{:#?}", m.candidates);
        for c in skipped {
            // Never planned, and its figure at least `skip_above` above the kept plan.
            assert!(c.energy_kj.is_none() && !c.chosen);
            let figure = c.probed_kj.unwrap_or(c.estimate_kj);
            assert!(figure >= kept * (1.0 + skip_above), "{c}");
        }
    }
}
