//! The proposed method's search over hover plans (Section III). A hover plan is a partition of
//! the targets into hover points (each within Z targets and within the sensing reach of its
//! point), their visiting order, each point's freedom in P3 (held at its start, within
//! `near_above` m of it, or free) and whether P3 plans the hover lengths that P6 needs
//! ([`super::plan::Prepared::probed`]). Algorithm 1 fixes the partition from its least
//! covering `E_in`; which partition is cheapest depends on the scenario and the array (under
//! the model of `docs/model.md` a big cluster needs a long hover: the sensing SNR falls as `d⁴`
//! (§5), the targets share `p_s`, and P6's interference lengthens the hover beyond P3's
//! estimate, §21), so the search looks at all of them:
//!
//! 1. **Family.** Every clustering of [`super::cluster::family`]: Algorithm 1 at every cluster
//!    count `E` and every capacity up to Z, and one hover point per target. A smaller Z gives
//!    a subset of the family; a shorter reach mostly does too (it can keep another restart of
//!    a count and capacity, see [`super::cluster::family`]).
//! 2. **Screen.** Each clustering in a quick Bi-TSPN order ([`super::order::OrderOptions::quick`]),
//!    held at its centroids, at P3's starting point with golden-section timed legs
//!    ([`super::plan::start_plan`]); those within `start_margin` of the least start get the
//!    hover slots a P6 probe ([`super::probe`]) adds at it: a cheap estimate of the plan.
//!    Where the tightest of `standoff_caps` binds at one of a clustering's hover points, it
//!    is screened again with its stand-off radii capped there.
//! 3. **Refine.** One hover point per target always, and up to `max_refined` clusterings of
//!    several targets whose screen is within `screen_margin` of the least, and up to
//!    `max_refined` more by the capped screen, are refined by P3
//!    (clusterings held at their centroids; one target per point held above the targets, and
//!    within `near_above` m of them with P6's hover lengths in the Bi-TSPN and the UAV-energy
//!    orders), each order in full (Held-Karp up to 16 hover points,
//!    [`super::order_search`] above). Clusterings whose probe failed at the start and whose
//!    start is within `screen_margin` of the least fill the rest, and at least
//!    `unprobed_refined` of them are refined however many pass (P3 and P5 move the USV from
//!    where the probe saw it: measured on the horizontal array, where no cluster's probe
//!    passed at Γ_c = 12 and clusters won at Γ_c = 13). Each
//!    structure is refined as it is, and again with its stand-off radii capped at each of
//!    `standoff_caps` that binds at one of its hover points.
//! 4. **Aside.** Where a held clustering comes within `tighter_margin` of the least complete
//!    figure of step 3 (a figure: P3's estimate plus the slots the P6 probe adds), the
//!    clusterings step 3 refines under every smaller Z are refined held and probed too. Where
//!    a held clustering then competes (its figure within `free_margin` of the least), the
//!    competing clusterings, the clusterings step 3 refines under every smaller Z, and for each
//!    of those the `redrawn` of least rough energy among its redrawn neighbours (its single
//!    targets kept, the rest clustered again: [`super::cluster::redrawn`]) are refined by P3
//!    free, each single target's point started aside from its target with the USV under the
//!    UAV. Measured on horizontal `paper-default`: 37.15 -> 36.72 kJ (six hover points, three
//!    of them sensing a single target from 90-133 m aside, like the plan 57b64a6's planner found
//!    at Z = 6, Γ_s = 5 dB); the horizontal `z-gamma-s` lines of the generator's layouts
//!    2 and 3 from 125 and 66 looser-dearer pairs (above 0.5%) to 3 and 2. Under the vertical
//!    array a held cluster competes on `k32` alone of the built-ins (whose clusters win; its
//!    plan was unchanged) and at Γ_c = 10 on `paper-default`'s layouts; elsewhere the step costs
//!    only the probes of step 3's candidates, which the mission reuses.
//! 5. **Again.** Every refined candidate is probed in full; each whose probe adds slots to a
//!    hover and whose figure is within `again_margin` of the least complete figure is
//!    refined by P3 again, every hover at least as long as P6 needs at its P3 solution,
//!    started there ([`super::plan::Prepared::again_with`]). Why: P3's hover model ignores the
//!    beams' interference, so where a requirement is looser it can plan a hover a slot shorter
//!    than P6 will need and time the legs around that; the stages then add the slot back, and
//!    the legs stay as P3 timed them. Measured on `paper-default`'s layout 3 at Γ_c = 10: at
//!    Γ_s^total = 10 dB P3 planned the four held clusters' legs 16, 14, 3, 20 slots with three
//!    hovers a slot short (35.54 kJ), at 12 dB 16, 12, 3, 17 with none (35.24 kJ); with the
//!    step the looser point plans 35.40 kJ. On the 48 `gamma-c` points of
//!    `tests/tests/consistent_sweeps.rs` 13 plans are cheaper and none dearer; on the
//!    horizontal `z-gamma-s` lines of the generator's layouts 1-3, 19 of 72 (with the
//!    mission's rule for hopeless candidates, [`crate::mission::plan`]); `k32` 43.20 -> 40.88
//!    kJ (13 held clusters, P3's estimate 38.27 kJ, probed 44.00, again 40.99).
//!
//! [`crate::mission::plan`] then ranks the refined candidates by P3's estimate plus the hover
//! slots the probe adds at P3's solution, plans them in that order, skips each whose estimate
//! is `skip_above` ([`models::MissionOptions`]) above a cheaper complete plan (and above
//! that plan's own estimate), abandons each once a lower bound on its energy exceeds that
//! plan, and keeps the cheapest. Every choice is a function of the scenario and its options
//! alone (fixed seeds, fixed margins, results collected in order), so the plan does not
//! depend on the number of threads.
//!
//! # The options and their defaults
//!
//! Every tuned number of the search is a field of [`SearchOptions`] (a scenario's
//! `[planner.search]` table; `docs/planner.md` says what each trades). Why the defaults are
//! what they are:
//!
//! * `near_above` (default `15.0`): radius (m) around each target within which the
//!   one-per-target structures near the targets keep their hover points: close enough above
//!   the target that P6 stays as cheap as straight above, far enough to shorten the flight.
//!
//! * `start_margin` (default `0.15`): structures whose P3 starting point alone (no probe)
//!   is more than this fraction above the least are not probed.
//!
//! * `pre_screened` (default `40`): clusterings screened at P3's start: the least by
//!   [`Prepared::rough_energy`] (with one hover point per target always).
//!
//! * `screen_margin` (default `0.04`): clusterings whose screen is within this fraction of
//!   the least are refined by P3.
//!
//! * `max_refined` (default `3`): most clusterings of several targets per hover point
//!   refined by P3 (one target per hover point is always refined).
//!
//! * `standoff_caps` (default `[100.0]`): stand-off caps (m): every structure is refined
//!   again with its stand-off radii capped at each of these that binds at one of its hover
//!   points at P3's start ([`super::plan::Prepared::standoff_capped`]).
//!
//!   Why: the stand-off rule ([`super::standoff`]) minimizes the hover's radio energy
//!   alone, which falls with the USV's distance out to the link's reach once the sensing
//!   beams are clear of it, so a looser link (a lower Γ_c) parks the USV farther (104 m at
//!   Γ_c = 10 on `paper-default`, 84-89 m at 12-13), its sailing between the wider circles
//!   is not in the rule, and P3 (a local method) keeps the radii it starts from. The caps
//!   are the same at every setting, so a looser setting searches the radii of a tighter one
//!   too. Measured on the 48 points of `gamma-c` of `tests/tests/consistent_sweeps.rs`
//!   (before the skip margin `planner.mission.skip_above`): looser points dearer by more
//!   than 0.5% than tighter ones 13 -> 2 of 192 pairs, most 2.9% -> 0.83%, the 48 plans 5.1
//!   kJ cheaper in sum, in 24% more time; caps of 100 and 90 m left 3 pairs, 95 m 10, 90 m
//!   4 (the count moves with any change, the local methods' spread). At `paper-default`'s
//!   Γ_c = 13 no cap binds.
//!
//!   The screen (step 2) ranks the clusterings at their capped starts too, and step 3
//!   refines the best of both rankings: the cap is the same at every setting, so a looser
//!   Γ_c ranks the clusterings by where a tighter link parks the USV as well. Measured on
//!   `paper-default` at Γ_c = 10 and Γ_s^total = 12 dB, which planned 35.79 kJ against
//!   35.60 at Γ_c = 11 (a held clustering of eight points of up to four targets, which the
//!   Γ_c = 11 screen ranked third at its Z and the Γ_c = 10 screen sixth): with both
//!   rankings it plans 35.71 kJ, a held clustering of eight points of up to two targets
//!   with the USV within 100 m, which the uncapped screen did not refine (its uncapped P3
//!   estimate is 43.96 kJ, the capped 37.35). On the four lines of
//!   `tests/tests/consistent_sweeps.rs` and the horizontal lines of the generator's layouts
//!   2 and 3 (228 points) 8 plans are cheaper and none dearer, and on the four no looser
//!   point is dearer than a tighter one by more than 0.5% any more (1 pair before); the
//!   plans of Γ_c = 10-12 take 30-45% longer (`paper-default`, 2.5 -> 3.5 s at Γ_c = 10),
//!   and at Γ_c = 13 nothing binds.
//!
//! * `free_margin` (default `0.03`): a clustering of several targets per point whose held
//!   figure is within this fraction of the least competes, and step 4 runs
//!   (`aside_clusterings`). At `paper-default` the held clusters' figures are 3.5-4.6%
//!   above the one-per-target plans' under the vertical array, and 0-2% under the
//!   horizontal one.
//!
//! * `redrawn` (default `2`): redrawn neighbours of each clustering refined free in step 4
//!   (by rough energy, [`super::plan::Prepared::rough_energy`]: on horizontal
//!   `paper-default` the redrawn partition that wins, 36.72 kJ, is the second of 26 by it).
//!
//! * `unprobed_refined` (default `2`): clusterings whose probe failed at the start (P6
//!   alone met no hover at the centroids) that step 3 refines at least, by their start
//!   within `screen_margin` of the least, besides the room the probed ones leave of
//!   `max_refined`.
//!
//!   Why: the probe at the start is weak evidence (P3 and P5 move the USV), and a fill that
//!   depends on how many probed clusterings pass makes the search of one setting miss what
//!   a tighter one refines. Measured on horizontal `paper-default` at Γ_c = 13: at
//!   Γ_s^total = 12 dB one probed clustering passed and the fill refined the least start
//!   (six points of up to seven targets, whose redrawn neighbour plans 36.72 kJ); at 10 dB
//!   three passed, nothing was filled, and the point planned 36.95 kJ; with two filled
//!   always, 36.30 kJ (the least start and one 0.03% above it).
//!
//! * `tighter_margin` (default `0.06`): where a held clustering's figure is within this
//!   fraction of the least complete figure, the clusterings step 3 refines under every
//!   smaller Z are refined held as well, before step 4 looks for competing clusterings
//!   among all of them.
//!
//!   Why: the search of a smaller Z refines its own best clusterings, and one of them can
//!   win there by step 4 while the larger Z's screen ranks larger clusters first. Measured
//!   on horizontal `paper-default` at Γ_s = 5 dB: at Z = 2 a held clustering of 12 points
//!   of up to two targets competed (figure 39.58 kJ against the least complete 40.26) and
//!   its free neighbour planned 38.69 kJ; at Z = 3 the only held cluster came 3.4% above
//!   the least and the point planned 39.39 kJ; refined, the Z = 2 clustering competes at Z
//!   = 3 too, and the point plans 38.69 kJ. Under the vertical array the held clusters of
//!   `paper-default` come 8% above the least, where the step costs nothing.
//!
//! * `again_margin` (default `0.03`): candidates whose figure is within this fraction of
//!   the least complete figure, and whose P6 probe adds slots to a hover, are refined again
//!   with P6's hover lengths (step 5).

use super::cluster::{Clustering, family};
use super::order::Order;
use super::plan::{HoverOptions, Prepared, finish, order_of, prepare_ordered, start_plan};
use super::points::HoverPlan;
use super::probe::{probe_extra_slots, probed_figure};
use super::refine::RefineError;
use crate::progress::{Progress, Silent};
use models::{CurrentField, Scenario, SearchOptions};
use rayon::prelude::*;
use std::time::Instant;

/// A refined candidate hover plan and how it was made.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// What the candidate is, for reports.
    pub label: String,
    /// Its hover plan (P3 converged).
    pub hover: HoverPlan,
    /// Whether its hover points were held at their starts.
    pub held: bool,
    /// The slots the P6 probe adds to each hover ([`super::probe::probe_extra_slots`], in
    /// full), where the search probed it.
    pub probe: Option<Vec<Option<usize>>>,
}

/// How a structure's hover points may move in P3.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Shape {
    /// Not at all.
    Held,
    /// Within `near_above` of their starts.
    Near,
    /// Freely, each single target's point started away from its target with the USV under
    /// the UAV ([`super::plan::prepare_ordered`]'s `separate`).
    Free,
}

/// One structure of the search: a clustering of the family (or of step 4's), an order weight,
/// the starts and the shape.
#[derive(Debug, Clone, Copy)]
struct Structure {
    clustering: usize,
    /// The USV term's weight in eq. (cost): 1 (Bi-TSPN) or 0 (UAV energy).
    usv_weight: f64,
    shape: Shape,
}

/// What makes two refined candidates the same: hover target sets in order, USV under the UAV,
/// held, radius, probed hover lengths, stand-off cap, refined again with P6's hover lengths
/// at its P3 solution (step 5).
type CandidateKey = (
    Vec<Vec<usize>>,
    bool,
    bool,
    Option<u64>,
    bool,
    Option<u64>,
    bool,
);

impl Structure {
    fn label(&self, clustering: &Clustering, probed: bool, near_above: f64) -> String {
        let e = clustering.clusters.len();
        let largest = clustering.largest();
        let points = if largest == 1 {
            format!("E = {e}, one target each")
        } else {
            format!("E = {e}, up to {largest} targets each")
        };
        let order = if self.usv_weight > 0.0 {
            "Bi-TSPN order"
        } else {
            "UAV-energy order"
        };
        let shape = match (self.shape, largest == 1) {
            (Shape::Held, true) => "above every target (held)".to_string(),
            (Shape::Held, false) => "at the centroids (held)".to_string(),
            (Shape::Near, _) => format!("within {near_above} m of every target"),
            (Shape::Free, _) => "free, single targets sensed aside".to_string(),
        };
        let lengths = if probed {
            ", P3 with P6's hover lengths"
        } else {
            ""
        };
        format!("{points}, {order}, {shape}{lengths}")
    }

    fn options(&self, options: &HoverOptions) -> HoverOptions {
        let mut o = *options;
        o.order.usv_weight = self.usv_weight;
        // The orders' bounds are computed for the kept candidate only (mission::plan).
        o.order.bound = false;
        o
    }
}

/// One P3 job of the search: a structure, with P3's own hover times or P6's hover lengths
/// (`probed`).
#[derive(Debug, Clone, Copy)]
struct Job {
    structure: Structure,
    probed: bool,
}

/// The P3 jobs for clustering `i` of the family (module documentation, step 3). A clustering
/// of several targets per point: held at its centroids, with P3's own hover times. One target
/// per point: held above the targets (sequential access's plan), and within `near_above` m
/// of them with P6's hover lengths, in the Bi-TSPN and in the UAV-energy order.
/// (Measured on `paper-default` and its generator's layouts: free hover points and clusters
/// planned with the lengths P6 needs at P3's start never won; P6's lengths at the start are
/// pessimistic for clusters, whose USV P3 then moves, and exact for one target above.)
///
/// With `[planner] probed_hover_lengths` (`all_probed`), clusterings of several targets are
/// also refined with P6's hover lengths.
fn jobs_for(i: usize, singles: bool, all_probed: bool) -> Vec<Job> {
    let s = |usv_weight: f64, shape: Shape| Structure {
        clustering: i,
        usv_weight,
        shape,
    };
    let job = |structure: Structure, probed: bool| Job { structure, probed };
    if !singles {
        let mut jobs = vec![job(s(1.0, Shape::Held), false)];
        if all_probed {
            jobs.push(job(s(1.0, Shape::Held), true));
        }
        return jobs;
    }
    vec![
        job(s(1.0, Shape::Held), false),
        job(s(1.0, Shape::Near), true),
        job(s(0.0, Shape::Near), true),
    ]
}

/// The clusterings of several targets per point that step 3 refines when every cluster has
/// at most `level` targets (the search of that Z): up to `max_refined` by screen within
/// `screen_margin` of the least, then clusterings whose probe failed at the start (P3
/// then moves the USV, and P5 moves it again) by their start within `screen_margin` of the
/// least start: as many as the probed ones leave room for, at least `unprobed_refined`;
/// and up to `max_refined` by the screen at the capped starts (`capped`).
fn refined_at(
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

/// One P3 refinement of the search: its key, the candidate (or why P3 failed) and what P3 was
/// given, for step 5.
struct Refinement {
    key: CandidateKey,
    result: Result<Candidate, RefineError>,
    prepared: Option<(Prepared, HoverOptions)>,
}

/// What step 3 and step 4 refine: per job, its candidates (the structure as it is, then under
/// every binding stand-off cap).
type Refined = Vec<Refinement>;

/// Refines `jobs` by P3 (module documentation, step 3), longest first (a job's work grows with
/// its hover points, and twice with the probe) so that no thread is left with a long job at
/// the end; results in job order. A job's Bi-TSPN order is taken from `orders` (clustering,
/// order) where there, else computed in full.
#[allow(clippy::too_many_arguments)]
fn refine_jobs(
    scenario: &Scenario,
    current: &(dyn CurrentField + Sync),
    options: &HoverOptions,
    search: &SearchOptions,
    pool: &[Clustering],
    jobs: &[Job],
    orders: &[(usize, Order)],
    t0: Instant,
    t1: Instant,
    progress: &dyn Progress,
) -> Vec<Refined> {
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
            t0,
            t1,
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
                let key = (
                    pr.visiting_targets(),
                    pr.separation_used() > 0,
                    pr.is_held(),
                    pr.radius().map(f64::to_bits),
                    job.probed,
                    cap.map(f64::to_bits),
                    false,
                );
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
        progress.advance(1);
        out
    })
}

/// Probes every candidate of `refined` in full ([`probe_extra_slots`]) and keeps the probe
/// with it (for step 4, step 5 and [`crate::mission::plan`], which resumes from it).
fn probe_all(
    scenario: &Scenario,
    current: &(dyn CurrentField + Sync),
    refined: &mut [Refined],
    phase: &str,
    progress: &dyn Progress,
) {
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

/// A probed candidate's figure (J): P3's estimate plus the hover slots the probe adds at hover
/// power; and whether P6 meets every hover (the probe found a length for each).
fn figure(p: &models::Params, c: &Candidate) -> (f64, bool) {
    let x = c.probe.as_deref().unwrap_or(&[]);
    (probed_figure(p, &c.hover, x), x.iter().all(Option::is_some))
}

/// The least figure ([`figure`]) of the probed candidates of `refined` whose every hover P6
/// meets.
fn least_complete(p: &models::Params, refined: &[Refined]) -> f64 {
    refined
        .iter()
        .flatten()
        .filter_map(|r| r.result.as_ref().ok())
        .filter(|c| c.probe.is_some())
        .map(|c| figure(p, c))
        .filter(|f| f.1)
        .map(|f| f.0)
        .fold(f64::INFINITY, f64::min)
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

/// Step 4 of the module documentation: the clusterings to refine free with their single
/// targets sensed aside, from step 3's probed candidates. A clustering of several targets per
/// point competes when one of its held candidates' figure ([`figure`]) is within
/// `free_margin` of the least complete figure ([`least_complete`]). The
/// competing clusterings (up to `max_refined`, least figure first) each come with the
/// `redrawn` of least rough energy among their redrawn neighbours
/// ([`super::cluster::redrawn`]), distinct partitions only.
fn aside_clusterings(
    scenario: &Scenario,
    current: &(dyn CurrentField + Sync),
    options: &HoverOptions,
    search: &SearchOptions,
    pool: &[Clustering],
    jobs: &[Job],
    refined: &[Refined],
    tighter: &[usize],
) -> Vec<Clustering> {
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
        let mut near: Vec<(f64, Clustering)> = super::cluster::redrawn(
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

/// Step 5 of the module documentation: every probed candidate of `refined` whose probe adds
/// slots to a hover and whose figure is within `again_margin` of the least complete figure
/// is refined by P3 again, with each hover at least as long as P6 needs at its P3 solution and
/// started there; longest first, results in order.
fn refine_again(
    scenario: &Scenario,
    current: &(dyn CurrentField + Sync),
    search: &SearchOptions,
    refined: &[Refined],
    progress: &dyn Progress,
) -> Vec<Refinement> {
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
        key.6 = true;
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

/// The candidates of the proposed method (see the module documentation), P3 refined, in
/// increasing order of P3's estimate; duplicates removed. Each step is reported to `progress`
/// as a phase.
pub fn candidates(
    scenario: &Scenario,
    current: &(dyn CurrentField + Sync),
    options: &HoverOptions,
    search: &SearchOptions,
    progress: &dyn Progress,
) -> Result<Vec<Candidate>, RefineError> {
    let p = &scenario.params;
    let k = scenario.targets.len();
    let t0 = Instant::now();
    progress.phase("clustering (Algorithm 1 at every E and capacity)", 0);
    let family = family(p, &scenario.targets, &options.cluster);
    let t1 = Instant::now();
    progress.phase("ordering the clusterings (quick Bi-TSPN)", family.len());
    // Orders, once per clustering and weight: the Bi-TSPN order of every clustering (the
    // screen's), the UAV-energy order where a refined structure asks for it (below).
    let bi = *options;
    let quick: Vec<Order> = family
        .par_iter()
        .with_max_len(1)
        .map(|c| {
            let mut o = bi;
            o.order.bound = false;
            o.order.quick = true;
            let mut order = order_of(scenario, current, &o, c);
            // The screen needs the sequence alone; the refined candidates get their full
            // orders again below. (The matrices of a 1000-target family held 4 GB.)
            order.cost = Vec::new();
            progress.advance(1);
            order
        })
        .collect();
    let t2 = Instant::now();
    progress.phase("screening the clusterings at P3's start", family.len());
    // Step 3: every clustering held at its centroids, at P3's starting point with timed legs,
    // then the P6 probe of those within `search.start_margin` of the least.
    let held = Structure {
        clustering: 0,
        usv_weight: 1.0,
        shape: Shape::Held,
    };
    let prepared: Vec<Prepared> = (0..family.len())
        .into_par_iter()
        .with_max_len(1)
        .map(|i| {
            let o = held.options(options);
            prepare_ordered(
                scenario,
                current,
                &o,
                family[i].clone(),
                quick[i].clone(),
                false,
                t0,
                t1,
            )
            .held()
        })
        .collect();
    // The `search.pre_screened` clusterings of least rough energy (and one hover per target) get a start.
    let mut rough: Vec<(usize, f64)> = prepared
        .iter()
        .map(|pr| pr.rough_energy(p))
        .enumerate()
        .collect();
    rough.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    let mut screened = vec![false; family.len()];
    for r in rough.iter().take(search.pre_screened) {
        screened[r.0] = true;
    }
    screened[family.len() - 1] = true;
    // Each screened clustering's start, and where the stand-off cap binds at one of its
    // hover points, its start under the (tightest) cap too.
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
            let o = held.options(options);
            let capped = (screened && pr.cap_binds(cap))
                .then(|| start_plan(scenario, current, &o, pr.clone().standoff_capped(cap)).ok())
                .flatten();
            let start = screened
                .then(|| start_plan(scenario, current, &o, pr).ok())
                .flatten();
            progress.advance(1);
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
    progress.phase(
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
                progress.advance(1);
                (!hopeless).then(|| probed_figure(p, start, &extra))
            })
            .collect()
    };
    let screens = screen(&starts);
    let capped_screens = screen(&capped_starts);
    // Step 3: the clusterings to refine, by screen; one target per hover point always.
    let singles = family.len() - 1;
    let mut chosen = refined_at(search, &family, &screens, &capped_screens, &starts, p.z_max);
    chosen.insert(0, singles);
    // What step 3 refines under every smaller Z, for step 4.
    let mut tighter: Vec<usize> = Vec::new();
    for level in (2..p.z_max).rev() {
        for i in refined_at(search, &family, &screens, &capped_screens, &starts, level) {
            if !tighter.contains(&i) {
                tighter.push(i);
            }
        }
    }
    // The refined clusterings' Bi-TSPN orders in full (Held-Karp up to 16 hover points).
    let full_orders = |pool: &[Clustering], ids: &[usize]| -> Vec<(usize, Order)> {
        ids.par_iter()
            .with_max_len(1)
            .map(|&i| {
                let mut o = bi;
                o.order.bound = false;
                (i, order_of(scenario, current, &o, &pool[i]))
            })
            .collect()
    };
    let orders = full_orders(&family, &chosen);
    let mut jobs: Vec<Job> = chosen
        .iter()
        .flat_map(|&i| {
            let singles = family[i].clusters.len() == k;
            jobs_for(i, singles, scenario.planner.probed_hover_lengths)
        })
        .collect();
    // P3 for `jobs` (its phase reported where there are any), then every result probed.
    let refine_probed = |pool: &[Clustering],
                         jobs: &[Job],
                         orders: &[(usize, Order)],
                         refining: &str,
                         probing: &str|
     -> Vec<Refined> {
        if !jobs.is_empty() {
            progress.phase(refining, jobs.len());
        }
        let mut out = refine_jobs(
            scenario, current, options, search, pool, jobs, orders, t0, t1, progress,
        );
        probe_all(scenario, current, &mut out, probing, progress);
        out
    };
    let mut pool = family;
    let mut refined = refine_probed(
        &pool,
        &jobs,
        &orders,
        "P3 refinement of the candidates",
        "P6 probes of the held and near candidates",
    );
    // Step 4: where a held cluster comes near, what step 3 refines under every smaller Z;
    // where one competes, free structures with single targets sensed aside.
    let near = least_complete(p, &refined) * (1.0 + search.tighter_margin);
    if held_cluster_figures(p, k, &pool, &jobs, &refined).any(|f| f.1 < near) {
        let ids: Vec<usize> = tighter
            .iter()
            .copied()
            .filter(|i| !chosen.contains(i))
            .collect();
        let extra: Vec<Job> = ids
            .iter()
            .flat_map(|&i| jobs_for(i, false, scenario.planner.probed_hover_lengths))
            .collect();
        if !extra.is_empty() {
            let more = refine_probed(
                &pool,
                &extra,
                &full_orders(&pool, &ids),
                "P3 refinement of the clusterings of every smaller Z",
                "P6 probes of the clusterings of every smaller Z",
            );
            jobs.extend(extra);
            refined.extend(more);
        }
    }
    let aside = aside_clusterings(
        scenario, current, options, search, &pool, &jobs, &refined, &tighter,
    );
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
        &pool,
        &aside_jobs,
        &[],
        "P3 refinement of free structures, single targets sensed aside",
        "P6 probes of the free structures",
    ));
    let again = refine_again(scenario, current, search, &refined, progress);
    let refined: Vec<Refinement> = refined.into_iter().flatten().chain(again).collect();
    let t3 = Instant::now();
    let mut seen: Vec<CandidateKey> = Vec::new();
    let mut out = Vec::new();
    let mut first_error = None;
    for Refinement { key, result, .. } in refined {
        if seen.contains(&key) {
            continue;
        }
        seen.push(key);
        match result {
            Ok(mut c) => {
                let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
                c.hover.timing_ms.cluster = ms(t0, t1);
                c.hover.timing_ms.order = ms(t1, t2);
                c.hover.timing_ms.refine = ms(t2, t3);
                out.push(c);
            }
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    out.sort_by(|a, b| {
        a.hover
            .estimated_energy_j
            .total_cmp(&b.hover.estimated_energy_j)
    });
    match (out.is_empty(), first_error) {
        (true, Some(e)) => Err(e),
        (true, None) => Err(RefineError::Infeasible("no candidate hover plan".into())),
        _ => Ok(out),
    }
}

/// Hover-point selection of the proposed method (Section III) on a scenario: [`select`] with
/// the scenario's current.
pub fn plan_hover(scenario: &Scenario, options: &HoverOptions) -> Result<HoverPlan, RefineError> {
    select(scenario, &scenario.current, options)
}

/// The candidate of least P3 estimate χ_Δ (hover selection alone; the full planner compares
/// the candidates' complete plans instead, see [`crate::mission::plan`]).
pub fn select(
    scenario: &Scenario,
    current: &(dyn CurrentField + Sync),
    options: &HoverOptions,
) -> Result<HoverPlan, RefineError> {
    let list = candidates(
        scenario,
        current,
        options,
        &scenario.planner.options.search,
        &Silent,
    )?;
    Ok(list
        .into_iter()
        .min_by(|a, b| {
            a.hover
                .estimated_energy_j
                .total_cmp(&b.hover.estimated_energy_j)
        })
        .map(|c| {
            let mut hover = c.hover;
            hover.order = hover.order.with_bound();
            hover
        })
        .expect("candidates returns at least one"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hover::cluster::Cluster;
    use crate::hover::plan::{check_hover_plan, slots};
    use models::channel::at_altitude;
    use models::signal::{distance, mrt_sensing_snr};
    use nalgebra::Vector2;

    fn plan(name: &str) -> (Scenario, HoverPlan) {
        let s = scenarios::builtin(name).unwrap().scenario;
        let h = plan_hover(&s, &HoverOptions::default()).unwrap();
        (s, h)
    }

    #[test]
    fn builtin_hover_plans_satisfy_their_constraints() {
        for name in ["paper-default", "wave3", "wave-3", "gs5", "pmax15", "k32"] {
            let (s, h) = plan(name);
            let bad = check_hover_plan(&s, &h);
            assert!(bad.is_empty(), "{name}: {bad:?}");
            assert!(h.points.len() >= s.targets.len().div_ceil(s.params.z_max));
            eprintln!(
                "{name}: E={} slots={} energy={:.1} kJ iters={} {:?} ms={:?}",
                h.points.len(),
                h.total_slots(),
                h.estimated_energy_j / 1e3,
                h.refine.iterations,
                h.refine.stop,
                h.timing_ms
            );
        }
    }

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
        let list = candidates(
            &s,
            &s.current,
            &HoverOptions::default(),
            &SearchOptions::default(),
            &Silent,
        )
        .unwrap();
        assert!(capped(&list).is_empty());
        // At Γ_c = 10 they sit at the link's reach, beyond it.
        s.params.gamma_c = 10.0;
        let list = candidates(
            &s,
            &s.current,
            &HoverOptions::default(),
            &SearchOptions::default(),
            &Silent,
        )
        .unwrap();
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
    fn the_objective_never_increases_across_sca_iterations() {
        for name in ["paper-default", "wave-3", "k56"] {
            let (_, h) = plan(name);
            let hist = &h.refine.objective_history;
            assert!(hist.len() >= 2, "{name}: at least one step");
            for w in hist.windows(2) {
                assert!(w[1] <= w[0] + 1e-9 * w[0], "{name}: {hist:?}");
            }
            assert!(
                hist.last().unwrap() < &hist[0],
                "{name}: refinement improves on the start"
            );
        }
    }

    #[test]
    fn step_five_refines_again_with_the_hover_lengths_p6_needs() {
        // `paper-default`'s layout 3 at Γ_c = 10, Γ_s^total = 10 dB: P3 plans held clusters'
        // hovers a slot shorter than P6 needs (module documentation, step 5).
        let mut s = crate::testing::paper_default_layout(3);
        s.params.gamma_c = 10.0;
        s.params.gamma_s_total_db = 10.0;
        let list = candidates(
            &s,
            &s.current,
            &HoverOptions::default(),
            &SearchOptions::default(),
            &Silent,
        )
        .unwrap();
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
            let list = candidates(
                &s,
                &s.current,
                &HoverOptions::default(),
                &SearchOptions::default(),
                &Silent,
            )
            .unwrap();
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

    #[test]
    fn a_single_target_hovers_ceil_of_total_over_per_slot_snr() {
        for (target, beta) in [
            ([150.0, 150.0], 11.79),
            ([40.0, 260.0], 11.79),
            ([90.0, 200.0], 14.8),
        ] {
            let mut s = scenarios::builtin("paper-default").unwrap().scenario;
            s.targets = vec![Vector2::new(target[0], target[1])];
            s.params.beta_dbm = beta;
            let h = plan_hover(&s, &HoverOptions::default()).unwrap();
            assert!(check_hover_plan(&s, &h).is_empty());
            assert_eq!(h.points.len(), 1);
            let hp = &h.points[0];
            let d = distance(&at_altitude(&s.params, &hp.position), &s.targets[0]);
            let gamma = mrt_sensing_snr(&s.params, s.params.p_sense, d);
            let want = (s.params.gamma_s_total() / gamma).ceil().max(1.0) as usize;
            // P3 may hover longer than sensing needs (to let the USV sail during the hover);
            // then its time, rounded up to whole slots, decides.
            let p3 = slots(h.refined.hover_time[0], s.params.slot);
            assert_eq!(
                hp.hover_slots,
                want.max(p3),
                "target {target:?}, beta {beta}: γ = {gamma}, P3 {} s",
                h.refined.hover_time[0]
            );
        }
    }
}
