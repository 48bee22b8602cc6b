//! The P5 checks of hover lengths before a candidate's stages are planned: where P5 (P6 beams
//! and P7 USV, `docs/model.md` §21) meets the hover budget one slot shorter than the P6 probe
//! says ([`shortened_by_p5`]), and, under a cheaper plan's cap, which lengths a hover that P6
//! alone meets at no probed length can afford ([`affordable_lengths`]). The ranking and the
//! stages both start each hover at the length found here.

use super::error::PlanError;
use crate::hover::HoverPlan;
use crate::hover::probe::{hover_params, hover_stage, hover_start_times};
use crate::stage::hovering::HOVER_EXCESS_TOLERANCE;
use models::{CurrentField, Scenario};
use rayon::prelude::*;

/// Whether P5 meets hover `e` of `hover` (starting at `starts[e]`) with `extra` slots more than
/// planned, within the hover budget's tolerance.
pub(super) fn p5_meets(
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
/// hovers after it or planning the stages before it (P5 is not monotone in the length: a
/// hover can be met at the planned length and at 4 extra slots but not at 1 or 2, so the
/// planned length is tried on its own). Otherwise the ladder is climbed from the planned length,
/// and the stages start each hover at the first rung where P5 meets the budget, the one they
/// would find. Where the rungs of all such hovers together take the figure to the threshold,
/// the candidate is skipped too.
pub(super) fn affordable_lengths(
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
    // The ladder of the stages' lengthening from the planned length ([`super::stages`]),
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

/// The probed extra slots of a plan about to be planned, with each hover of two or more
/// targets that needs some tried one slot shorter with the whole of P5, whose P7 moves the USV
/// where the beams are cheaper: kept one shorter where P5 meets the budget there (a single
/// target's split of the budget is P6's alone, so only clusters are tried). Done for a plan
/// about to be planned rather than in the probe that ranks the candidates, which would pay it
/// for every candidate probed. The hovers are independent and tried in parallel.
pub(super) fn shortened_by_p5(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hover::plan::HoverOptions;
    use crate::hover::probe::{probe_extra_slots, probed_figure};
    use crate::mission::testing::horizontal;
    use std::time::Instant;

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
    fn a_hover_p6_alone_cannot_meet_climbs_the_ladder_it_affords_before_the_stages() {
        // Horizontal layout 2 at Γ_s = 1 dB, Z = 1: the one-per-target candidates have hovers
        // that P6 alone meets at no probed length; P5 meets some at the planned length and
        // some only a few slots longer.
        let s = horizontal(2, 1, 1.0);
        let list = crate::hover::search::scenario_candidates(&s);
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
}
