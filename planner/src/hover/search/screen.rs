//! Step 2, the screen: a cheap estimate of each clustering's plan, to choose which ones P3
//! refines (step 3, [`super::refine`]). Each clustering is held at its centroids in its quick
//! order; the `pre_screened` of least rough energy ([`Prepared::rough_energy`]), and one hover
//! point per target always, get P3's starting point with golden-section timed legs
//! ([`start_plan`]); the starts within `start_margin` of the least get the hover slots a P6
//! probe ([`crate::hover::probe`]) adds at them (P3's hover model ignores the beams'
//! interference, `docs/model.md` §21, which the probe counts).
//!
//! Where the tightest of `standoff_caps` binds at one of a clustering's hover points, it is
//! screened again with its stand-off radii capped there: the stand-off rule
//! ([`crate::hover::standoff`]) minimizes the hover's radio energy alone and parks the USV at
//! the link's reach, which P3, a local method, keeps; the same cap at every setting lets a
//! looser link rank the clusterings by where a tighter one parks the USV too.

use super::context::Context;
use super::family::Family;
use super::structure::{Shape, Structure};
use crate::hover::plan::{Prepared, prepare_ordered, start_plan};
use crate::hover::points::HoverPlan;
use crate::hover::probe::{probe_extra_slots, probed_figure};
use rayon::prelude::*;

/// The screen of every clustering of the family, by index.
pub(super) struct Screen {
    /// P3's starting point, for the clusterings screened.
    pub starts: Vec<Option<HoverPlan>>,
    /// The start's figure (its estimate plus the hover slots the P6 probe adds, J), where the
    /// start is within `start_margin` of the least and the probe meets every hover.
    pub screens: Vec<Option<f64>>,
    /// The same at the start under the tightest stand-off cap, where the cap binds.
    pub capped: Vec<Option<f64>>,
}

impl Screen {
    /// Screens `family` (phases "screening the clusterings" and "P6 probes of the best
    /// starts").
    pub(super) fn new(cx: &Context, family: &Family) -> Self {
        let (scenario, current, search) = (cx.scenario, cx.current, cx.search);
        let p = &scenario.params;
        let n = family.clusterings.len();
        cx.progress
            .phase("screening the clusterings at P3's start", n);
        let held = Structure {
            clustering: 0,
            usv_weight: 1.0,
            shape: Shape::Held,
        };
        let o = held.options(cx.options);
        let prepared: Vec<Prepared> = (0..n)
            .into_par_iter()
            .with_max_len(1)
            .map(|i| {
                prepare_ordered(
                    scenario,
                    current,
                    &o,
                    family.clusterings[i].clone(),
                    family.quick[i].clone(),
                    false,
                    cx.started,
                    cx.clustered,
                )
                .held()
            })
            .collect();
        let screened = pre_screened(
            &prepared
                .iter()
                .map(|pr| pr.rough_energy(p))
                .collect::<Vec<_>>(),
            search.pre_screened,
            family.singles(),
        );
        let cap = search
            .standoff_caps
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let (starts, capped_starts): (Vec<Option<HoverPlan>>, Vec<Option<HoverPlan>>) = prepared
            .into_par_iter()
            .with_max_len(1)
            .zip(screened.par_iter())
            .map(|(pr, &screened)| {
                let capped = (screened && pr.cap_binds(cap))
                    .then(|| {
                        start_plan(scenario, current, &o, pr.clone().standoff_capped(cap)).ok()
                    })
                    .flatten();
                let start = screened
                    .then(|| start_plan(scenario, current, &o, pr).ok())
                    .flatten();
                cx.progress.advance(1);
                (start, capped)
            })
            .unzip();
        let least_start = starts
            .iter()
            .flatten()
            .map(|h| h.estimated_energy_j)
            .fold(f64::INFINITY, f64::min);
        let near_least =
            |h: &HoverPlan| h.estimated_energy_j <= least_start * (1.0 + search.start_margin);
        cx.progress.phase(
            "P6 probes of the best starts",
            [&starts, &capped_starts]
                .iter()
                .flat_map(|s| s.iter().flatten())
                .filter(|h| near_least(h))
                .count(),
        );
        let screen = |starts: &[Option<HoverPlan>]| -> Vec<Option<f64>> {
            starts
                .par_iter()
                .with_max_len(1)
                .map(|start| {
                    let start = start.as_ref()?;
                    if !near_least(start) {
                        return None;
                    }
                    let extra = probe_extra_slots(scenario, current, start, f64::INFINITY, true);
                    let hopeless =
                        extra.len() < start.points.len() || extra.iter().any(Option::is_none);
                    cx.progress.advance(1);
                    (!hopeless).then(|| probed_figure(p, start, &extra))
                })
                .collect()
        };
        let screens = screen(&starts);
        let capped = screen(&capped_starts);
        Self {
            starts,
            screens,
            capped,
        }
    }
}

/// Which clusterings get a start: the `count` of least `rough` energy (ties by index), and
/// `singles` (one hover point per target) always.
fn pre_screened(rough: &[f64], count: usize, singles: usize) -> Vec<bool> {
    let mut ranked: Vec<(usize, f64)> = rough.iter().copied().enumerate().collect();
    ranked.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    let mut screened = vec![false; rough.len()];
    for r in ranked.iter().take(count) {
        screened[r.0] = true;
    }
    screened[singles] = true;
    screened
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hover::plan::HoverOptions;
    use crate::progress::Silent;
    use models::SearchOptions;
    use std::time::Instant;

    fn screen(s: &models::Scenario, search: &SearchOptions) -> (Family, Screen) {
        let options = HoverOptions::default();
        let started = Instant::now();
        let family = Family::new(s, &s.current, &options, &Silent);
        let cx = Context {
            scenario: s,
            current: &s.current,
            options: &options,
            search,
            progress: &Silent,
            started,
            clustered: family.clustered,
        };
        let screen = Screen::new(&cx, &family);
        (family, screen)
    }

    #[test]
    fn the_screen_probes_the_starts_near_the_least_and_caps_where_a_cap_binds() {
        // At Γ_c = 10 the stand-off rule parks the USV beyond the 100 m cap.
        let mut s = scenarios::builtin("paper-default").unwrap().scenario;
        s.params.gamma_c = 10.0;
        let search = SearchOptions::default();
        let (family, sc) = screen(&s, &search);
        let n = family.clusterings.len();
        assert_eq!(
            (sc.starts.len(), sc.screens.len(), sc.capped.len()),
            (n, n, n)
        );
        // The pre-screened clusterings and one point per target get a start, no others.
        let started = sc.starts.iter().flatten().count();
        assert!(
            started <= search.pre_screened + 1 && started > 1,
            "{started} of {n}"
        );
        assert!(sc.starts[family.singles()].is_some());
        let least = sc
            .starts
            .iter()
            .flatten()
            .map(|h| h.estimated_energy_j)
            .fold(f64::INFINITY, f64::min);
        let mut beyond = 0;
        for (i, start) in sc.starts.iter().enumerate() {
            let Some(h) = start else {
                assert!(sc.screens[i].is_none() && sc.capped[i].is_none());
                continue;
            };
            let near = h.estimated_energy_j <= least * (1.0 + search.start_margin);
            beyond += usize::from(!near);
            // The probe only adds to the start's estimate.
            if let Some(f) = sc.screens[i] {
                assert!(near && f >= h.estimated_energy_j, "{i}: {f} J");
            }
        }
        assert!(sc.screens.iter().flatten().count() >= 2);
        assert!(
            beyond > 0,
            "some start is beyond `start_margin`, and not probed"
        );
        assert!(
            sc.capped.iter().flatten().count() > 0,
            "the cap binds at Γ_c = 10"
        );
        // Fewer pre-screened: fewer starts; no caps: no capped screen.
        let tight = SearchOptions {
            pre_screened: 1,
            standoff_caps: Vec::new(),
            ..SearchOptions::default()
        };
        let (_, sc) = screen(&s, &tight);
        assert!(sc.starts.iter().flatten().count() <= 2);
        assert!(sc.capped.iter().all(Option::is_none));
    }
}
