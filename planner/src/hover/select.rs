//! The proposed method's candidate hover plans. Algorithm 1 takes its cluster count `E_in` as
//! an input (the paper's Section III-B-1 starts from a given `E_in` and raises it until every
//! target is covered, up to the worst case `E_in = K`, where the UAV hovers above every target),
//! and the Bi-TSPN's USV term models the USV's path only roughly. Which choice is cheapest
//! depends on the scenario: under SPEC.md's model a big cluster needs a long hover (the sensing
//! SNR falls as `d⁴`, the targets share `p_s`, and P6's interference lengthens the hover beyond
//! P3's estimate, SPEC.md section 7), so many small clusters can beat few large ones. The
//! candidates, each refined by P3:
//!
//! 1. Algorithm 1's least covering `E_in`, ordered by the paper's Bi-TSPN cost;
//! 2. the same clusters ordered by the UAV's energy alone (eq. (cost) without its USV term);
//! 3. the same clusters held at their centroids (P3 only allocates time and places the USV);
//! 4. `E_in = K`, held above every target, and the same refined within [`NEAR_ABOVE`] m of the
//!    targets (P3 warm-started at the held solution), and with the UAV-energy order.
//!
//! (A fifth candidate, the cluster count in between whose one-iteration P3 screened best, never
//! won on 41 generated `paper-default` layouts or the ten built-in scenarios and cost about an
//! eighth of the planning time; it was dropped.)
//!
//! Hover points refined freely by P3 often cost far more in P6 than P3 predicts: P3's hover
//! model (timeconstraint, assumption A.III) ignores interference, and with the paper's vertical
//! array sensing a target near the USV's distance costs up to hundreds of watts (SPEC.md
//! section 7). Straight above a target (distance H, the USV at a stand-off) sensing is cheap,
//! which is why the held and near-above candidates exist; the near-above one usually wins.
//!
//! [`crate::mission::plan`] ranks the candidates by P3's estimate plus the hover slots a P6 probe
//! adds, plans them in that order, skips or abandons each once it costs more than a cheaper
//! complete plan, and keeps the cheapest.

use super::cluster::Clustering;
use super::cluster::cluster;
use super::plan::{HoverOptions, HoverPlan, finish, prepare};
use super::refine::RefineError;
use models::{CurrentField, Scenario};
use std::time::Instant;

/// A refined candidate, or why P3 failed.
type CandidateResult = Result<Candidate, RefineError>;

/// A recipe's key, its candidate and the near-above one that follows the held singles.
type RecipeResult = (CandidateKey, CandidateResult, Option<CandidateResult>);

/// How a candidate's hover points may move in P3.
#[derive(Debug, Clone, Copy)]
enum Shape {
    /// Freely.
    Free,
    /// Not at all.
    Held,
    /// Within [`NEAR_ABOVE`] of their starts.
    Within,
}

/// What makes two candidates the same: hover target sets in order, USV under the UAV, held,
/// radius.
type CandidateKey = (Vec<Vec<usize>>, bool, bool, Option<u64>);

/// Radius (m) around each target within which the `E_in = K` candidates near the targets keep
/// their hover points: close enough above the target that P6 stays as cheap as straight above,
/// far enough to shorten the flight.
pub const NEAR_ABOVE: f64 = 15.0;

/// A candidate hover plan and how it was made.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// What the candidate is, for reports.
    pub label: String,
    /// Its hover plan (P3 converged).
    pub hover: HoverPlan,
    /// Whether its hover points were held at their starts.
    pub held: bool,
}

/// The candidates of the proposed method (see the module documentation), P3 refined, in a
/// fixed order; duplicates (same clusters, order and USV placement) removed.
pub fn candidates(
    scenario: &Scenario,
    current: &(dyn CurrentField + Sync),
    options: &HoverOptions,
) -> Result<Vec<Candidate>, RefineError> {
    let p = &scenario.params;
    let k = scenario.targets.len();
    let t0 = Instant::now();
    let paper = cluster(p, &scenario.targets, &options.cluster);
    // The orders' bounds are computed for the kept candidate only (mission::plan).
    let with_weight = |w: f64| {
        let mut o = *options;
        o.order.usv_weight = w;
        o.order.bound = false;
        o
    };
    let (bi, uav) = (with_weight(1.0), with_weight(0.0));
    let singles = crate::baseline::sequential_access::one_per_target(scenario);
    let held_singles_label = format!("E_in = K = {k}, above every target (held)");
    let e_paper = paper.clusters.len();
    // What each candidate is: its label, its order's options, the clustering, whether to try
    // separated starts, and held / within a radius.
    type Recipe<'a> = (String, HoverOptions, &'a Clustering, bool, Shape);
    let recipes: Vec<Recipe<'_>> = vec![
        (
            format!("Algorithm 1 (E = {e_paper}), Bi-TSPN order"),
            bi,
            &paper,
            true,
            Shape::Free,
        ),
        (
            format!("Algorithm 1 (E = {e_paper}), UAV-energy order"),
            uav,
            &paper,
            true,
            Shape::Free,
        ),
        (held_singles_label.clone(), bi, &singles, false, Shape::Held),
        (
            format!("E_in = K = {k}, UAV-energy order, within {NEAR_ABOVE} m of every target"),
            uav,
            &singles,
            false,
            Shape::Within,
        ),
        (
            format!("Algorithm 1 (E = {e_paper}), Bi-TSPN order, at the centroids (held)"),
            bi,
            &paper,
            false,
            Shape::Held,
        ),
    ];
    let t1 = Instant::now();
    let near_label = format!("E_in = K = {k}, within {NEAR_ABOVE} m of every target");
    // Each recipe is ordered (Held-Karp over the K singles is the costly part) and refined by
    // P3 in one task: the held singles and the near-above run that follows them first, then
    // the others by decreasing size, each thread taking the next one not yet started.
    let mut priority: Vec<usize> = (0..recipes.len()).collect();
    priority.sort_by_key(|&i| {
        let (label, _, clustering, _, _) = &recipes[i];
        (
            *label != held_singles_label,
            std::cmp::Reverse(clustering.clusters.len()),
        )
    });
    let done: Vec<RecipeResult> = crate::queue::in_priority_order(
        recipes,
        &priority,
        |(label, o, clustering, separate, shape)| {
            let pr = prepare(scenario, current, &o, clustering.clone(), separate, t0);
            let pr = match shape {
                Shape::Free => pr,
                Shape::Held => pr.held(),
                Shape::Within => pr.within(NEAR_ABOVE),
            };
            let key: CandidateKey = (
                pr.visiting_targets(),
                pr.separation_used() > 0,
                pr.is_held(),
                pr.radius().map(f64::to_bits),
            );
            // (P3's start, hence the probe, does not depend on the shape.)
            let pr = match pr.probed_if_chosen(scenario, current, &o) {
                Ok(pr) => pr,
                Err(e) => return (key, Err(e), None),
            };
            let held = pr.is_held();
            let chained = label == held_singles_label && k > 1;
            // Near above every target: P3 from the held plan's solution, so never worse than
            // it; refined as soon as that is done.
            let near = chained.then(|| pr.clone().unheld().within(NEAR_ABOVE));
            let first =
                finish(scenario, current, &o, pr).map(|hover| Candidate { label, hover, held });
            let second = match (&first, near) {
                (Ok(c), Some(pr)) => Some(
                    finish(scenario, current, &o, pr.warm(c.hover.refined.clone())).map(|hover| {
                        Candidate {
                            label: near_label.clone(),
                            hover,
                            held: false,
                        }
                    }),
                ),
                _ => None,
            };
            (key, first, second)
        },
    );
    // A recipe that came out the same as an earlier one (same clusters, order and USV
    // placement) is dropped.
    let mut seen: Vec<CandidateKey> = Vec::new();
    let finished: Vec<CandidateResult> = done
        .into_iter()
        .filter(|(key, _, _)| {
            let fresh = !seen.contains(key);
            seen.push(key.clone());
            fresh
        })
        .flat_map(|(_, first, second)| std::iter::once(first).chain(second))
        .collect();
    let t2 = Instant::now();
    let mut out = Vec::new();
    let mut first_error = None;
    for r in finished {
        match r {
            Ok(mut c) => {
                let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
                c.hover.timing_ms.cluster = ms(t0, t1);
                c.hover.timing_ms.order = 0.0;
                c.hover.timing_ms.refine = ms(t1, t2);
                out.push(c);
            }
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    // By estimate (the planner re-ranks them with the P6 probe).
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

/// The candidate of least P3 estimate χ_Δ (hover selection alone; the full planner compares
/// the candidates' complete plans instead, see [`crate::mission::plan`]).
pub fn select(
    scenario: &Scenario,
    current: &(dyn CurrentField + Sync),
    options: &HoverOptions,
) -> Result<HoverPlan, RefineError> {
    let list = candidates(scenario, current, options)?;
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
