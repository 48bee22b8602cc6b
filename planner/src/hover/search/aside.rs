//! Step 4, aside: where a held clustering of several targets per point comes near the least
//! complete figure of step 3 (a figure: P3's estimate plus the hover slots the P6 probe adds),
//! the search looks around it. Within `tighter_margin`, the clusterings step 3 refines under
//! every smaller Z are refined held and probed too ([`refine_tighter`]): the search of a smaller
//! Z refines its own best clusterings, and one of them can win there by this step while the
//! larger Z's screen ranks larger clusters first. Where a held clustering then competes (its
//! figure within `free_margin` of the least), the competing clusterings (up to `max_refined`),
//! those of every smaller Z, and for each the `redrawn` of least rough energy among its
//! redrawn neighbours (its single targets kept, the rest clustered again,
//! [`crate::hover::cluster::redrawn`]) are refined by P3 free, each single target's point
//! started aside from its target with the USV under the UAV ([`refine_aside`]): P3, a local
//! method, keeps a single target's point near where it starts, and the plans that sense single
//! targets from aside with the USV close to the UAV (which win under the horizontal array,
//! `docs/planner.md` §3) are found only from such a start.

use super::candidate::{Refined, figure, least_complete};
use super::context::Context;
use super::refine::{full_orders, jobs, refine_probed, refined_at};
use super::screen::Screen;
use super::structure::{Job, Shape, Structure};
use crate::hover::cluster::{Clustering, redrawn};
use crate::hover::plan::{order_of, prepare_ordered};
use models::SearchOptions;
use rayon::prelude::*;
use std::time::Instant;

/// What step 3 refines under every smaller Z (from Z - 1 down to 2), each clustering once.
pub(super) fn tighter(
    search: &SearchOptions,
    family: &[Clustering],
    screen: &Screen,
    z_max: usize,
) -> Vec<usize> {
    let mut tighter: Vec<usize> = Vec::new();
    for level in (2..z_max).rev() {
        for i in refined_at(
            search,
            family,
            &screen.screens,
            &screen.capped,
            &screen.starts,
            level,
        ) {
            if !tighter.contains(&i) {
                tighter.push(i);
            }
        }
    }
    tighter
}

/// Where a held candidate of several targets per point comes within `tighter_margin` of the
/// least complete figure of `refined` (one entry per job of `jobs`), refines the clusterings
/// of `tighter` that step 3 did not (`chosen`) held and probes them, adding their jobs and
/// results to `jobs` and `refined`.
pub(super) fn refine_tighter(
    cx: &Context,
    pool: &[Clustering],
    chosen: &[usize],
    tighter: &[usize],
    jobs_so_far: &mut Vec<Job>,
    refined: &mut Vec<Refined>,
) {
    let p = &cx.scenario.params;
    let k = cx.scenario.targets.len();
    let near = least_complete(p, refined) * (1.0 + cx.search.tighter_margin);
    if !held_cluster_figures(p, k, pool, jobs_so_far, refined).any(|f| f.1 < near) {
        return;
    }
    let ids: Vec<usize> = tighter
        .iter()
        .copied()
        .filter(|i| !chosen.contains(i))
        .collect();
    let extra = jobs(cx, pool, &ids, false);
    if extra.is_empty() {
        return;
    }
    let more = refine_probed(
        cx,
        pool,
        &extra,
        &full_orders(cx, pool, &ids),
        "P3 refinement of the clusterings of every smaller Z",
        "P6 probes of the clusterings of every smaller Z",
    );
    jobs_so_far.extend(extra);
    refined.extend(more);
}

/// Where a held candidate of several targets per point competes ([`aside_clusterings`]), adds
/// the clusterings to refine free to `pool` and their refined, probed candidates to `refined`.
pub(super) fn refine_aside(
    cx: &Context,
    pool: &mut Vec<Clustering>,
    jobs: &[Job],
    tighter: &[usize],
    refined: &mut Vec<Refined>,
) {
    let aside = aside_clusterings(cx, pool, jobs, refined, tighter);
    let first_aside = pool.len();
    pool.extend(aside);
    let aside_jobs: Vec<Job> = (first_aside..pool.len())
        .map(|i| Job {
            structure: Structure {
                clustering: i,
                usv_weight: 1.0,
                shape: Shape::Free,
            },
            probed: false,
        })
        .collect();
    refined.extend(refine_probed(
        cx,
        pool,
        &aside_jobs,
        &[],
        "P3 refinement of free structures, single targets sensed aside",
        "P6 probes of the free structures",
    ));
}

/// The figures ([`figure`]) of the held candidates of fewer than `k` hover points (the
/// targets) among `refined` (one entry per job of `jobs`), with their clusterings.
fn held_cluster_figures<'a>(
    p: &'a models::Params,
    k: usize,
    pool: &'a [Clustering],
    jobs: &'a [Job],
    refined: &'a [Refined],
) -> impl Iterator<Item = (usize, f64)> + 'a {
    jobs.iter()
        .zip(refined)
        .filter(move |(job, _)| {
            job.structure.shape == Shape::Held
                && !job.probed
                && pool[job.structure.clustering].clusters.len() < k
        })
        .flat_map(move |(job, r)| {
            r.iter()
                .filter_map(|r| r.result.as_ref().ok())
                .map(move |c| (job.structure.clustering, figure(p, c).0))
        })
}

/// The clusterings to refine free with their single targets sensed aside, from the probed
/// candidates so far. A clustering of several targets per point competes when one of its held
/// candidates' figure ([`figure`]) is within `free_margin` of the least complete figure
/// ([`least_complete`]). The competing clusterings (up to `max_refined`, least figure first),
/// then the clusterings of every smaller Z (`tighter`), each come with the `redrawn` of least
/// rough energy among their redrawn neighbours ([`crate::hover::cluster::redrawn`]), distinct
/// partitions only.
fn aside_clusterings(
    cx: &Context,
    pool: &[Clustering],
    jobs: &[Job],
    refined: &[Refined],
    tighter: &[usize],
) -> Vec<Clustering> {
    let (scenario, current, options, search) = (cx.scenario, cx.current, cx.options, cx.search);
    let p = &scenario.params;
    let k = scenario.targets.len();
    let least = least_complete(p, refined);
    let mut competing: Vec<(usize, f64)> = held_cluster_figures(p, k, pool, jobs, refined)
        .filter(|f| f.1 < least * (1.0 + search.free_margin))
        .collect();
    competing.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    let mut chosen: Vec<usize> = Vec::new();
    for (i, _) in competing {
        if !chosen.contains(&i) && chosen.len() < search.max_refined {
            chosen.push(i);
        }
    }
    if chosen.is_empty() {
        return Vec::new();
    }
    for &i in tighter {
        if !chosen.contains(&i) {
            chosen.push(i);
        }
    }
    let mut out: Vec<Clustering> = chosen.iter().map(|&i| pool[i].clone()).collect();
    let mut seen: Vec<Vec<Vec<usize>>> = out.iter().map(Clustering::partition).collect();
    let t = Instant::now();
    for &i in &chosen {
        let mut near: Vec<(f64, Clustering)> = redrawn(
            p,
            &scenario.targets,
            &pool[i],
            pool[i].largest(),
            &options.cluster,
        )
        .into_par_iter()
        .with_max_len(1)
        .map(|c| {
            let mut o = *options;
            o.order.bound = false;
            o.order.quick = true;
            let ord = order_of(scenario, current, &o, &c);
            let pr = prepare_ordered(scenario, current, &o, c, ord, true, t, t);
            (pr.rough_energy(p), pr.into_clustering())
        })
        .collect();
        near.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut taken = 0;
        for (_, c) in near {
            if taken == search.redrawn {
                break;
            }
            let partition = c.partition();
            if !seen.contains(&partition) {
                seen.push(partition);
                out.push(c);
                taken += 1;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_held_clusterings_of_a_smaller_z_are_refined_where_held_clusters_come_near() {
        // Horizontal `paper-default` at Γ_s = 5 dB (`tighter_margin`'s case): at Z = 3 the
        // screen ranks clusters of three first, and Z = 2's held clusterings (one of which
        // competes there and plans the cheaper plan by step 4) are refined at Z = 3 as well.
        let held = |z: usize| -> Vec<Vec<Vec<usize>>> {
            let mut s = scenarios::builtin("paper-default").unwrap().scenario;
            s.params.array = models::params::ArrayGeometry::Horizontal;
            s.params.gamma_s_db = 5.0;
            s.params.z_max = z;
            let list = crate::hover::search::scenario_candidates(&s);
            list.iter()
                .filter(|c| c.label.ends_with("(held)") && c.hover.points.len() < 15)
                .map(|c| {
                    let mut p: Vec<Vec<usize>> =
                        c.hover.points.iter().map(|h| h.targets.clone()).collect();
                    p.iter_mut().for_each(|t| t.sort_unstable());
                    p.sort();
                    p
                })
                .collect()
        };
        let (two, three) = (held(2), held(3));
        assert!(!two.is_empty());
        for p in &two {
            assert!(three.contains(p), "Z = 2's held {p:?} not refined at Z = 3");
        }
    }

    #[test]
    fn a_competing_held_clustering_brings_free_structures_sensing_single_targets_aside() {
        // Horizontal `paper-default`: held clusters compete with one point per target, and
        // the free structures started aside keep single targets' points away from them.
        let mut s = scenarios::builtin("paper-default").unwrap().scenario;
        s.params.array = models::params::ArrayGeometry::Horizontal;
        let list = crate::hover::search::scenario_candidates(&s);
        let free: Vec<_> = list
            .iter()
            .filter(|c| c.label.contains("single targets sensed aside"))
            .collect();
        assert!(!free.is_empty(), "step 4 refined free structures");
        let aside = free
            .iter()
            .flat_map(|c| &c.hover.points)
            .filter(|h| h.targets.len() == 1)
            .filter(|h| {
                (h.position - s.targets[h.targets[0]]).norm() >= crate::hover::refine::SEPARATION.0
            })
            .count();
        assert!(aside > 0, "a single target sensed from aside");
    }
}
