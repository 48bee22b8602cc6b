//! Step 3, refine: the clusterings P3 (hover refinement and time allocation) refines, and the
//! refinement itself. One hover point per target always (held above the targets, and within
//! `near_above` m of them with P6's hover lengths in the Bi-TSPN and the UAV-energy orders,
//! [`jobs_for`]); and up to `max_refined` clusterings of several targets whose screen is within
//! `screen_margin` of the least, up to `max_refined` more by the capped screen, and the
//! clusterings whose probe failed at the start (P6 alone met no hover at the centroids) whose
//! start is within `screen_margin` of the least: as many as the probed ones leave room for, at
//! least `unprobed_refined` ([`refined_at`]). The probe at the start is weak evidence, since
//! P3 and P5 move the USV from where it saw it; a fixed least number of them keeps the search
//! of one setting from missing what a tighter one refines.
//!
//! Each order is computed in full (Held-Karp up to 16 hover points,
//! [`crate::hover::order_search`] above), each structure refined as it is and again with its
//! stand-off radii capped at each of `standoff_caps` that binds at one of its hover points
//! (the screen's reason, [`super::screen`]), and every result probed in full.

use super::candidate::{Candidate, CandidateKey, Refined, Refinement};
use super::context::Context;
use super::screen::Screen;
use super::structure::{Job, Shape, jobs_for};
use crate::hover::cluster::Clustering;
use crate::hover::order::Order;
use crate::hover::plan::{finish, order_of, prepare_ordered};
use crate::hover::points::HoverPlan;
use crate::hover::probe::probe_extra_slots;
use models::SearchOptions;
use rayon::prelude::*;

/// The clusterings step 3 refines at Z (`z_max`): one hover point per target first, then
/// [`refined_at`] Z.
pub(super) fn chosen(
    search: &SearchOptions,
    family: &[Clustering],
    screen: &Screen,
    z_max: usize,
) -> Vec<usize> {
    let mut chosen = refined_at(
        search,
        family,
        &screen.screens,
        &screen.capped,
        &screen.starts,
        z_max,
    );
    chosen.insert(0, family.len() - 1);
    chosen
}

/// The P3 jobs of the clusterings `ids` of `pool` ([`jobs_for`]; a clustering of as many points
/// as targets is one per target).
pub(super) fn jobs(cx: &Context, pool: &[Clustering], ids: &[usize], singles: bool) -> Vec<Job> {
    let k = cx.scenario.targets.len();
    let all_probed = cx.scenario.planner.probed_hover_lengths;
    ids.iter()
        .flat_map(|&i| jobs_for(i, singles && pool[i].clusters.len() == k, all_probed))
        .collect()
}

/// The Bi-TSPN orders in full of the clusterings `ids` of `pool`.
pub(super) fn full_orders(cx: &Context, pool: &[Clustering], ids: &[usize]) -> Vec<(usize, Order)> {
    ids.par_iter()
        .with_max_len(1)
        .map(|&i| {
            let mut o = *cx.options;
            o.order.bound = false;
            (i, order_of(cx.scenario, cx.current, &o, &pool[i]))
        })
        .collect()
}

/// P3 for `jobs` (phase `refining`, reported where there are any), then every result probed
/// (phase `probing`); one entry per job, in job order.
pub(super) fn refine_probed(
    cx: &Context,
    pool: &[Clustering],
    jobs: &[Job],
    orders: &[(usize, Order)],
    refining: &str,
    probing: &str,
) -> Vec<Refined> {
    if !jobs.is_empty() {
        cx.progress.phase(refining, jobs.len());
    }
    let mut out = refine_jobs(cx, pool, jobs, orders);
    probe_all(cx, &mut out, probing);
    out
}

/// The clusterings of several targets per point that step 3 refines when every cluster has
/// at most `level` targets (the search of that Z): up to `max_refined` by screen within
/// `screen_margin` of the least, then clusterings whose probe failed at the start (P3
/// then moves the USV, and P5 moves it again) by their start within `screen_margin` of the
/// least start: as many as the probed ones leave room for, at least `unprobed_refined`;
/// and up to `max_refined` by the screen at the capped starts (`capped`).
pub(super) fn refined_at(
    search: &SearchOptions,
    family: &[Clustering],
    screens: &[Option<f64>],
    capped: &[Option<f64>],
    starts: &[Option<HoverPlan>],
    level: usize,
) -> Vec<usize> {
    let singles = family.len() - 1;
    let at = |i: usize| family[i].largest() <= level;
    let least_start = (0..family.len())
        .filter(|&i| at(i))
        .filter_map(|i| starts[i].as_ref().map(|h| h.estimated_energy_j))
        .fold(f64::INFINITY, f64::min);
    let mut chosen = screened_at(search, family, screens, level);
    let from_capped = screened_at(search, family, capped, level);
    let probed = chosen.len();
    let mut unprobed: Vec<(usize, f64)> = (0..singles)
        .filter(|&i| at(i) && screens[i].is_none())
        .filter_map(|i| starts[i].as_ref().map(|h| (i, h.estimated_energy_j)))
        .filter(|r| r.1 <= least_start * (1.0 + search.screen_margin))
        .collect();
    unprobed.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    let room = search
        .max_refined
        .saturating_sub(probed)
        .max(search.unprobed_refined);
    chosen.extend(unprobed.iter().take(room).map(|r| r.0));
    for i in from_capped {
        if !chosen.contains(&i) {
            chosen.push(i);
        }
    }
    chosen
}

/// Up to `max_refined` clusterings of several targets per point, of at most `level` targets
/// each, by `screens` within `screen_margin` of the least (one target per point included
/// in the least, never chosen).
fn screened_at(
    search: &SearchOptions,
    family: &[Clustering],
    screens: &[Option<f64>],
    level: usize,
) -> Vec<usize> {
    let singles = family.len() - 1;
    let mut ranked: Vec<(usize, f64)> = (0..family.len())
        .filter(|&i| family[i].largest() <= level)
        .filter_map(|i| screens[i].map(|s| (i, s)))
        .collect();
    ranked.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    let least_screen = ranked.first().map_or(f64::INFINITY, |r| r.1);
    ranked
        .iter()
        .filter(|r| r.0 != singles && r.1 <= least_screen * (1.0 + search.screen_margin))
        .map(|r| r.0)
        .take(search.max_refined)
        .collect()
}

/// Refines `jobs` by P3, longest first (a job's work grows with
/// its hover points, and twice with the probe) so that no thread is left with a long job at
/// the end; results in job order. A job's Bi-TSPN order is taken from `orders` (clustering,
/// order) where there, else computed in full.
fn refine_jobs(
    cx: &Context,
    pool: &[Clustering],
    jobs: &[Job],
    orders: &[(usize, Order)],
) -> Vec<Refined> {
    let (scenario, current, options, search) = (cx.scenario, cx.current, cx.options, cx.search);
    let work = |j: &Job| {
        let points = pool[j.structure.clustering].clusters.len();
        points * if j.probed { 2 } else { 1 }
    };
    let mut priority: Vec<usize> = (0..jobs.len()).collect();
    priority.sort_by_key(|&i| std::cmp::Reverse(work(&jobs[i])));
    crate::queue::in_priority_order(jobs.to_vec(), &priority, |job| {
        let s = job.structure;
        let o = s.options(options);
        let known = orders
            .iter()
            .find(|(i, _)| *i == s.clustering)
            .filter(|_| s.usv_weight == options.order.usv_weight);
        let ord = match known {
            Some((_, ord)) => ord.clone(),
            None => order_of(scenario, current, &o, &pool[s.clustering]),
        };
        let pr = prepare_ordered(
            scenario,
            current,
            &o,
            pool[s.clustering].clone(),
            ord,
            s.shape == Shape::Free,
            cx.started,
            cx.clustered,
        );
        let pr = match s.shape {
            Shape::Held => pr.held(),
            Shape::Near => pr.within(search.near_above),
            Shape::Free => pr,
        };
        // The structure as it is, then under every stand-off cap that binds at a hover point.
        let variants = std::iter::once(None).chain(
            search
                .standoff_caps
                .iter()
                .filter(|&&cap| pr.cap_binds(cap))
                .map(|&cap| Some(cap)),
        );
        let out = variants
            .map(|cap| {
                let pr = match cap {
                    Some(cap) => pr.clone().standoff_capped(cap),
                    None => pr.clone(),
                };
                let key = CandidateKey {
                    targets: pr.visiting_targets(),
                    aside: pr.separation_used() > 0,
                    held: pr.is_held(),
                    radius: pr.radius().map(f64::to_bits),
                    probed: job.probed,
                    standoff_cap: cap.map(f64::to_bits),
                    again: false,
                };
                let pr = if job.probed {
                    match pr.probed(scenario, current, &o) {
                        Ok(pr) => pr,
                        Err(e) => {
                            return Refinement {
                                key,
                                result: Err(e),
                                prepared: None,
                            };
                        }
                    }
                } else {
                    pr
                };
                let held = pr.is_held();
                let mut label = s.label(&pool[s.clustering], job.probed, search.near_above);
                if let Some(cap) = cap {
                    label.push_str(&format!(", USV within {cap} m"));
                }
                let hover = finish(scenario, current, &o, pr.clone());
                Refinement {
                    key,
                    result: hover.map(|hover| Candidate {
                        label,
                        hover,
                        held,
                        probe: None,
                    }),
                    prepared: Some((pr, o)),
                }
            })
            .collect();
        cx.progress.advance(1);
        out
    })
}

/// Probes every candidate of `refined` in full ([`probe_extra_slots`]) and keeps the probe
/// with it (for step 4, step 5 and [`crate::mission::plan`], which resumes from it).
fn probe_all(cx: &Context, refined: &mut [Refined], phase: &str) {
    let (scenario, current, progress) = (cx.scenario, cx.current, cx.progress);
    let count = refined
        .iter()
        .flatten()
        .filter(|r| r.result.as_ref().is_ok_and(|c| c.probe.is_none()))
        .count();
    progress.phase(phase, count);
    refined.par_iter_mut().flatten().for_each(|r| {
        if let Ok(c) = &mut r.result
            && c.probe.is_none()
        {
            c.probe = Some(probe_extra_slots(
                scenario,
                current,
                &c.hover,
                f64::INFINITY,
                false,
            ));
            progress.advance(1);
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hover::cluster::Cluster;
    use crate::hover::search::Candidate;
    use nalgebra::Vector2;

    #[test]
    fn stand_off_caps_are_tried_where_they_bind_and_kept_through_p3() {
        let mut s = scenarios::builtin("paper-default").unwrap().scenario;
        let capped = |list: &[Candidate]| -> Vec<Candidate> {
            list.iter()
                .filter(|c| c.label.contains("USV within"))
                .cloned()
                .collect()
        };
        // At Γ_c = 13 the rule's radii are within the cap: nothing to try.
        let list = crate::hover::search::scenario_candidates(&s);
        assert!(capped(&list).is_empty());
        // At Γ_c = 10 they sit at the link's reach, beyond it.
        s.params.gamma_c = 10.0;
        let list = crate::hover::search::scenario_candidates(&s);
        let cap = SearchOptions::default().standoff_caps[0];
        assert!(
            list.iter()
                .any(|c| c.hover.standoff.iter().any(|&r| r > cap)),
            "the uncapped rule goes beyond {cap} m"
        );
        let capped = capped(&list);
        assert!(!capped.is_empty());
        for c in &capped {
            let h = &c.hover;
            assert!(
                h.standoff.iter().all(|&r| r <= cap),
                "{}: {:?}",
                c.label,
                h.standoff
            );
            // P3 keeps the USV's stage end points in the band around the capped radii (up to
            // the link's reach at p_c, where the link holds at any stand-off).
            let p = &s.params;
            let d_c = models::thresholds::comm_distance(p, p.gamma_c, p.p_comm);
            let comm_reach = models::thresholds::horizontal_reach(p, d_c).unwrap_or(0.0);
            let band = crate::hover::refine::STANDOFF_BAND;
            for (point, &r) in h.points.iter().zip(&h.standoff) {
                for b in [point.usv_arrive, point.usv_leave] {
                    let d = (b - point.position).norm();
                    assert!(
                        d >= r - band - 1e-6 && d <= (r + band).max(comm_reach) + 1e-6,
                        "{}: USV {d} m from its hover point, radius {r}",
                        c.label
                    );
                }
            }
            // The uncapped structure with the same label parks the USV farther.
            let plain = c.label.replace(&format!(", USV within {cap} m"), "");
            let uncapped = list.iter().find(|u| u.label == plain);
            if let Some(u) = uncapped {
                let widest = |h: &HoverPlan| h.standoff.iter().copied().fold(0.0, f64::max);
                assert!(widest(&u.hover) > widest(h), "{plain}");
            }
        }
    }

    #[test]
    fn step_three_refines_the_best_of_the_uncapped_and_the_capped_screen() {
        // Six clusterings of two targets per point over twelve targets, then one per target.
        let pairs = |shift: usize| Clustering {
            clusters: (0..6)
                .map(|c| Cluster {
                    centroid: Vector2::zeros(),
                    targets: vec![(2 * c + shift) % 12, (2 * c + 1 + shift) % 12],
                })
                .collect(),
            initial_count: 6,
            spread: 0.0,
        };
        let singles = Clustering {
            clusters: (0..12)
                .map(|t| Cluster {
                    centroid: Vector2::zeros(),
                    targets: vec![t],
                })
                .collect(),
            initial_count: 12,
            spread: 0.0,
        };
        let mut family: Vec<Clustering> = (0..6).map(pairs).collect();
        family.push(singles);
        let screens = [100.0, 101.0, 102.0, 103.0, 103.5, 109.0, 100.5].map(Some);
        // Where no cap binds (at Γ_c = 13) the capped screen has nothing: the uncapped top.
        let none = vec![None; family.len()];
        let starts: Vec<Option<HoverPlan>> = vec![None; family.len()];
        assert_eq!(
            refined_at(
                &SearchOptions::default(),
                &family,
                &screens,
                &none,
                &starts,
                2
            ),
            [0, 1, 2]
        );
        // The capped screen ranks 4 and 3 first (0 and 5 beyond `screen_margin` of its least).
        let capped = [
            Some(104.5),
            None,
            None,
            Some(101.0),
            Some(100.0),
            Some(110.0),
            None,
        ];
        assert_eq!(
            refined_at(
                &SearchOptions::default(),
                &family,
                &screens,
                &capped,
                &starts,
                2
            ),
            [0, 1, 2, 4, 3]
        );
        // Z = 1 keeps no clustering of two targets.
        assert!(
            refined_at(
                &SearchOptions::default(),
                &family,
                &screens,
                &capped,
                &starts,
                1
            )
            .is_empty()
        );
    }
}
