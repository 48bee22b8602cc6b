//! Step 5, again: every refined candidate is probed in full; each whose probe adds slots to a
//! hover and whose figure is within `again_margin` of the least complete figure is refined by
//! P3 again, every hover at least as long as P6 needs at its P3 solution, started there
//! ([`crate::hover::plan::Prepared::again_with`]). Why: P3's hover model ignores the beams'
//! interference (`docs/model.md` §21), so where a requirement is looser it can plan a hover a
//! slot shorter than P6 will need and time the legs around that; the stages then add the slot
//! back, and the legs stay as P3 timed them. Refined with the lengths P6 needs, P3 times the
//! legs around the hovers the stages will fly.

use super::candidate::{Candidate, CandidateKey, Refined, Refinement, figure, least_complete};
use super::context::Context;
use crate::hover::plan::{HoverOptions, Prepared, finish};

/// Every probed candidate of `refined` whose probe adds
/// slots to a hover and whose figure is within `again_margin` of the least complete figure
/// is refined by P3 again, with each hover at least as long as P6 needs at its P3 solution and
/// started there; longest first, results in order.
pub(super) fn refine_again(cx: &Context, refined: &[Refined]) -> Vec<Refinement> {
    let (scenario, current, search, progress) = (cx.scenario, cx.current, cx.search, cx.progress);
    let p = &scenario.params;
    let least = least_complete(p, refined);
    let chosen: Vec<(&CandidateKey, &Candidate, &(Prepared, HoverOptions))> = refined
        .iter()
        .flatten()
        .filter_map(|r| Some((&r.key, r.result.as_ref().ok()?, r.prepared.as_ref()?)))
        .filter(|(_, c, _)| {
            let adds = c
                .probe
                .as_deref()
                .is_some_and(|x| x.iter().any(|n| n.is_some_and(|n| n > 0)));
            adds && figure(p, c).0 <= least * (1.0 + search.again_margin)
        })
        .collect();
    if chosen.is_empty() {
        return Vec::new();
    }
    progress.phase(
        "P3 again with P6's hover lengths at the best candidates",
        chosen.len(),
    );
    let mut priority: Vec<usize> = (0..chosen.len()).collect();
    priority.sort_by_key(|&i| std::cmp::Reverse(chosen[i].2.0.hover_points()));
    crate::queue::in_priority_order(chosen, &priority, |(key, c, (pr, o))| {
        let probe = c.probe.as_deref().unwrap_or(&[]);
        let lengths: Vec<f64> = c
            .hover
            .points
            .iter()
            .zip(probe)
            .map(|(h, x)| (h.hover_slots + x.unwrap_or(0)) as f64 * p.slot)
            .collect();
        let pr = pr
            .clone()
            .again_with(lengths, c.hover.standoff.clone(), c.hover.refined.clone());
        let mut key = key.clone();
        key.again = true;
        let result = finish(scenario, current, o, pr).map(|hover| Candidate {
            label: format!("{}, P3 again with P6's hover lengths", c.label),
            hover,
            held: c.held,
            probe: None,
        });
        progress.advance(1);
        Refinement {
            key,
            result,
            prepared: None,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hover::plan::check_hover_plan;

    #[test]
    fn step_five_refines_again_with_the_hover_lengths_p6_needs() {
        // `paper-default`'s layout 3 at Γ_c = 10, Γ_s^total = 10 dB: P3 plans held clusters'
        // hovers a slot shorter than P6 needs (module documentation, step 5).
        let mut s = crate::testing::paper_default_layout(3);
        s.params.gamma_c = 10.0;
        s.params.gamma_s_total_db = 10.0;
        let list = crate::hover::search::scenario_candidates(&s);
        let suffix = ", P3 again with P6's hover lengths";
        let again: Vec<&Candidate> = list.iter().filter(|c| c.label.ends_with(suffix)).collect();
        assert!(!again.is_empty(), "step 5 ran");
        let targets = |c: &Candidate| -> Vec<Vec<usize>> {
            c.hover.points.iter().map(|h| h.targets.clone()).collect()
        };
        for a in again {
            // Its source: same label and hover target sets, probed, with a hover the probe
            // lengthens; every hover of the new candidate at least that long.
            let base = a.label.trim_end_matches(suffix);
            let covers = list.iter().any(|c| {
                let Some(probe) = c.probe.as_deref() else {
                    return false;
                };
                c.label == base
                    && targets(c) == targets(a)
                    && probe.iter().any(|x| x.is_some_and(|n| n > 0))
                    && c.hover
                        .points
                        .iter()
                        .zip(&a.hover.points)
                        .zip(probe)
                        .all(|((h, g), x)| g.hover_slots >= h.hover_slots + x.unwrap_or(0))
            });
            assert!(covers, "{}", a.label);
            assert!(check_hover_plan(&s, &a.hover).is_empty(), "{}", a.label);
        }
    }
}
