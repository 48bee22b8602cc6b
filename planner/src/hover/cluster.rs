//! VBSC and clustering, Algorithm 1 of the paper (Section III-B-1).
//!
//! Each "virtual base station" is a hover point that senses at most `Z` targets (assumption
//! A.IV). Starting from `E = ceil(K / Z)`, a capacity-constrained k-means groups the targets
//! (excess members of an over-full cluster move to the nearest cluster with room); the clustering
//! is accepted when every target lies within the sensing reach of its centroid, where the reach
//! is the horizontal radius `sqrt(D_s² − H²)` for that cluster's own size (the sensing power split
//! evenly, assumption A.II). Otherwise `E` grows, up to `E = K` (one target per hover point, which
//! always passes because scenarios are validated to sense one target).
//!
//! Several seeded restarts run for each `E`; among the accepted ones, the clustering with the
//! smallest spread (sum of squared target-centroid distances) is kept. Deterministic for a seed.

use models::Params;
use models::rng::SplitMix64 as SplitMix;
use models::thresholds::sensing_reach;
use nalgebra::Vector2;
use serde::Serialize;

/// One cluster: a rough hover point and the targets it serves.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cluster {
    /// Centroid of the members (m): the rough hover point.
    pub centroid: Vector2<f64>,
    /// Indices of the served targets (into the scenario's target list), ascending.
    pub targets: Vec<usize>,
}

/// Result of Algorithm 1.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Clustering {
    /// The clusters; every target appears in exactly one.
    pub clusters: Vec<Cluster>,
    /// `ceil(K / Z)`, where the search started.
    pub initial_count: usize,
    /// Sum of squared target-to-centroid distances (m²).
    pub spread: f64,
}

impl Clustering {
    /// The partition alone: each cluster's targets, the clusters sorted (what makes two
    /// clusterings the same hover-point choice whatever their order or centroids).
    pub fn partition(&self) -> Vec<Vec<usize>> {
        let mut key: Vec<Vec<usize>> = self.clusters.iter().map(|x| x.targets.clone()).collect();
        key.sort();
        key
    }

    /// The most targets of one cluster (0 without clusters).
    pub fn largest(&self) -> usize {
        self.clusters
            .iter()
            .map(|c| c.targets.len())
            .max()
            .unwrap_or(0)
    }
}

/// Options of the clustering.
#[derive(Debug, Clone, Copy)]
pub struct ClusterOptions {
    /// Seed of the k-means++ initializations.
    pub seed: u64,
    /// Restarts per cluster count.
    pub restarts: usize,
    /// Lloyd iterations per restart.
    pub max_iterations: usize,
}

impl Default for ClusterOptions {
    fn default() -> Self {
        Self {
            seed: 1,
            restarts: 8,
            max_iterations: 100,
        }
    }
}

/// Horizontal sensing reach (m) of a hover point serving `n` targets, `None` if out of reach.
pub fn reach(params: &Params, n: usize) -> Option<f64> {
    sensing_reach(params, n)
}

/// Runs Algorithm 1 on `targets`: the least cluster count from `E_in = ⌈K/Z⌉` up whose clusters
/// all cover their targets.
pub fn cluster(params: &Params, targets: &[Vector2<f64>], options: &ClusterOptions) -> Clustering {
    let k = targets.len();
    let mut rng = SplitMix(options.seed);
    for e in initial_count(params, k)..=k {
        if let Some(c) = cluster_count(params, targets, e, params.z_max, options, &mut rng) {
            return c;
        }
    }
    // E = K: one target per hover point. Reached only if every restart at E = K failed, which
    // cannot happen for a validated scenario (reach(1) exists); kept total for robustness.
    let assignment: Vec<usize> = (0..k).collect();
    build(targets, &assignment, k, initial_count(params, k), 0.0)
}

/// One cluster per target, its centroid the target itself (`E = K`: the UAV hovers above every
/// target).
pub fn one_per_target(targets: &[Vector2<f64>]) -> Clustering {
    Clustering {
        clusters: targets
            .iter()
            .enumerate()
            .map(|(k, t)| Cluster {
                centroid: *t,
                targets: vec![k],
            })
            .collect(),
        initial_count: targets.len(),
        spread: 0.0,
    }
}

/// `⌈K/Z⌉`, the least cluster count Algorithm 1 starts from.
pub fn initial_count(params: &Params, k: usize) -> usize {
    k.div_ceil(params.z_max.max(1)).max(1)
}

/// Algorithm 1 with `E_in = e` clusters exactly: the covering clustering of least spread over
/// the restarts, or `None` when no restart covers every target.
pub fn cluster_with_count(
    params: &Params,
    targets: &[Vector2<f64>],
    e: usize,
    options: &ClusterOptions,
) -> Option<Clustering> {
    let mut rng = SplitMix(options.seed ^ (e as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    cluster_count(params, targets, e, params.z_max, options, &mut rng)
}

/// Algorithm 1 with `E_in = e` clusters of at most `capacity` targets each (in place of Z),
/// seeded by `(e, capacity)` alone: the covering clustering of least spread over the restarts
/// (covering: every target within the sensing reach of its centroid for its cluster's size),
/// or `None`. Only the reach depends on the parameters.
pub fn cluster_with_capacity(
    params: &Params,
    targets: &[Vector2<f64>],
    e: usize,
    capacity: usize,
    options: &ClusterOptions,
) -> Option<Clustering> {
    let seed = options.seed
        ^ (e as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (capacity as u64).wrapping_mul(0xD1B5_4A32_D192_ED03);
    cluster_count(params, targets, e, capacity, options, &mut SplitMix(seed))
}

/// Most cluster counts [`family`] tries; above it, a geometric grid of counts.
pub const FAMILY_COUNTS: usize = 64;

/// The cluster counts [`family`] tries for `k` targets: every count up to [`FAMILY_COUNTS`]
/// targets, else a geometric grid from 1 to `k` (a function of `k` alone).
fn family_counts(k: usize) -> Vec<usize> {
    if k <= FAMILY_COUNTS {
        return (1..=k).collect();
    }
    let mut out: Vec<usize> = (0..FAMILY_COUNTS)
        .map(|i| {
            let x = (k as f64).powf(i as f64 / (FAMILY_COUNTS - 1) as f64);
            (x.round() as usize).clamp(1, k)
        })
        .collect();
    out.dedup();
    out
}

/// The clusterings the proposed method's search starts from: for every cluster count `E` below
/// `K` (every count up to [`FAMILY_COUNTS`] targets, else a geometric grid of that many counts
/// from 1 to `K`) and every capacity `c` from `⌈K/E⌉` to `Z`,
/// [`cluster_with_capacity`] where it covers; then `E = K`, one target per hover point. Distinct
/// partitions only, in that order.
///
/// Every member is a function of the targets, `E` and `c` and is kept only by the reach: under a
/// smaller `Z` the family is a subset of this one. Under a shorter sensing reach it mostly is:
/// the member of an `(E, c)` is its least-spread restart that covers, and a shorter reach can
/// leave another restart that covers (measured on `paper-default`: 2 of the 36 members at
/// Z = 6, Γ_s = 5 dB are not in the family at Z = 8, Γ_s = 3 dB). Keeping every restart that a
/// tighter reach would choose (the covering restarts on the front of spread and
/// `max slant · n^(1/4)`) made the horizontal `z-gamma-s` lines less consistent, not more (the
/// search refines the best few by screen, and more members change which), so it is not done.
pub fn family(
    params: &Params,
    targets: &[Vector2<f64>],
    options: &ClusterOptions,
) -> Vec<Clustering> {
    let k = targets.len();
    let z = params.z_max.max(1);
    let mut out: Vec<Clustering> = Vec::new();
    let mut seen: Vec<Vec<Vec<usize>>> = Vec::new();
    let mut keep = |c: Clustering, out: &mut Vec<Clustering>| {
        let key = c.partition();
        if !seen.contains(&key) {
            seen.push(key);
            out.push(c);
        }
    };
    for e in family_counts(k).into_iter().filter(|&e| e < k) {
        for capacity in k.div_ceil(e)..=z {
            if let Some(c) = cluster_with_capacity(params, targets, e, capacity, options) {
                keep(c, &mut out);
            }
        }
    }
    keep(one_per_target(targets), &mut out);
    out
}

/// `clustering` with its single-target clusters kept and the targets of its other clusters
/// clustered again: [`cluster_with_capacity`] on those targets for every count from one below
/// to one above its number of clusters of several targets and every capacity from the least
/// that fits to `capacity` (at most Z), where it covers. Distinct partitions other than
/// `clustering`'s, in that order. (A neighbourhood of the search, `hover::search`: the family
/// clusters every target at once, so a target served alone moves every other cluster of its
/// member.)
pub fn redrawn(
    params: &Params,
    targets: &[Vector2<f64>],
    clustering: &Clustering,
    capacity: usize,
    options: &ClusterOptions,
) -> Vec<Clustering> {
    let top = capacity.min(params.z_max).max(1);
    let (alone, several): (Vec<&Cluster>, Vec<&Cluster>) = clustering
        .clusters
        .iter()
        .partition(|c| c.targets.len() == 1);
    let members: Vec<usize> = several
        .iter()
        .flat_map(|c| c.targets.iter().copied())
        .collect();
    if members.is_empty() {
        return Vec::new();
    }
    let points: Vec<Vector2<f64>> = members.iter().map(|&k| targets[k]).collect();
    let m = several.len();
    let mut seen = vec![clustering.partition()];
    let mut out = Vec::new();
    for e in m.saturating_sub(1).max(1)..=(m + 1).min(members.len()) {
        for capacity in members.len().div_ceil(e)..=top {
            let Some(c) = cluster_with_capacity(params, &points, e, capacity, options) else {
                continue;
            };
            let clusters: Vec<Cluster> = c
                .clusters
                .iter()
                .map(|x| {
                    let mut targets: Vec<usize> = x.targets.iter().map(|&i| members[i]).collect();
                    targets.sort_unstable();
                    Cluster {
                        centroid: x.centroid,
                        targets,
                    }
                })
                .chain(alone.iter().map(|&x| x.clone()))
                .collect();
            let next = Clustering {
                clusters,
                initial_count: clustering.initial_count,
                spread: c.spread,
            };
            let k = next.partition();
            if !seen.contains(&k) {
                seen.push(k);
                out.push(next);
            }
        }
    }
    out
}

fn cluster_count(
    params: &Params,
    targets: &[Vector2<f64>],
    e: usize,
    capacity: usize,
    options: &ClusterOptions,
    rng: &mut SplitMix,
) -> Option<Clustering> {
    let z = capacity.max(1);
    let mut best: Option<(Vec<usize>, f64)> = None;
    for _ in 0..options.restarts.max(1) {
        let assignment = capacitated_kmeans(targets, e, z, options.max_iterations, rng);
        let centroids = centroids(targets, &assignment, e);
        if !covered(params, targets, &assignment, &centroids) {
            continue;
        }
        let spread = spread(targets, &assignment, &centroids);
        if best.as_ref().is_none_or(|(_, s)| spread < *s - 1e-9) {
            best = Some((assignment, spread));
        }
    }
    let initial = initial_count(params, targets.len());
    best.map(|(assignment, spread)| build(targets, &assignment, e, initial, spread))
}

fn build(
    targets: &[Vector2<f64>],
    assignment: &[usize],
    e: usize,
    initial: usize,
    spread: f64,
) -> Clustering {
    let cents = centroids(targets, assignment, e);
    let clusters = (0..e)
        .map(|c| Cluster {
            centroid: cents[c],
            targets: (0..targets.len()).filter(|&t| assignment[t] == c).collect(),
        })
        .filter(|c| !c.targets.is_empty())
        .collect();
    Clustering {
        clusters,
        initial_count: initial,
        spread,
    }
}

fn centroids(targets: &[Vector2<f64>], assignment: &[usize], e: usize) -> Vec<Vector2<f64>> {
    let mut sum = vec![Vector2::zeros(); e];
    let mut count = vec![0usize; e];
    for (t, &c) in assignment.iter().enumerate() {
        sum[c] += targets[t];
        count[c] += 1;
    }
    (0..e)
        .map(|c| {
            if count[c] > 0 {
                sum[c] / count[c] as f64
            } else {
                Vector2::zeros()
            }
        })
        .collect()
}

fn covered(
    params: &Params,
    targets: &[Vector2<f64>],
    assignment: &[usize],
    centroids: &[Vector2<f64>],
) -> bool {
    let mut count = vec![0usize; centroids.len()];
    for &c in assignment {
        count[c] += 1;
    }
    assignment
        .iter()
        .enumerate()
        .all(|(t, &c)| match reach(params, count[c]) {
            Some(r) => (targets[t] - centroids[c]).norm() <= r + 1e-9,
            None => false,
        })
}

fn spread(targets: &[Vector2<f64>], assignment: &[usize], centroids: &[Vector2<f64>]) -> f64 {
    assignment
        .iter()
        .enumerate()
        .map(|(t, &c)| (targets[t] - centroids[c]).norm_squared())
        .sum()
}

/// k-means++ seeding, then Lloyd iterations with a capacity of `z` per cluster.
fn capacitated_kmeans(
    targets: &[Vector2<f64>],
    e: usize,
    z: usize,
    max_iterations: usize,
    rng: &mut SplitMix,
) -> Vec<usize> {
    let k = targets.len();
    let mut cents: Vec<Vector2<f64>> = Vec::with_capacity(e);
    cents.push(targets[((rng.next_f64() * k as f64) as usize).min(k - 1)]);
    // Each target's squared distance to its nearest centre so far, updated with each new
    // centre (the minimum over all of them, as k-means++ defines it, in O(K) per centre).
    let mut d2: Vec<f64> = vec![f64::INFINITY; k];
    while cents.len() < e {
        let newest = cents[cents.len() - 1];
        for (d, t) in d2.iter_mut().zip(targets) {
            *d = d.min((t - newest).norm_squared());
        }
        let total: f64 = d2.iter().sum();
        let pick = if total > 0.0 {
            let mut r = rng.next_f64() * total;
            let mut idx = k - 1;
            for (i, d) in d2.iter().enumerate() {
                if r < *d {
                    idx = i;
                    break;
                }
                r -= d;
            }
            idx
        } else {
            ((rng.next_f64() * k as f64) as usize).min(k - 1)
        };
        cents.push(targets[pick]);
    }
    let mut assignment = vec![usize::MAX; k];
    for _ in 0..max_iterations {
        let next = assign_with_capacity(targets, &cents, z);
        let changed = next != assignment;
        assignment = next;
        let mut fresh = centroids(targets, &assignment, e);
        let mut members = vec![0usize; e];
        for &c in &assignment {
            members[c] += 1;
        }
        // An empty cluster takes the target farthest from its own centroid.
        for c in 0..e {
            if members[c] == 0 {
                let far = (0..k)
                    .max_by(|&a, &b| {
                        let da = (targets[a] - fresh[assignment[a]]).norm_squared();
                        let db = (targets[b] - fresh[assignment[b]]).norm_squared();
                        da.total_cmp(&db)
                    })
                    .unwrap_or(0);
                fresh[c] = targets[far];
            }
        }
        cents = fresh;
        if !changed {
            break;
        }
    }
    assignment
}

/// Nearest-centroid assignment; over-full clusters give their farthest members to the nearest
/// cluster with room (Algorithm 1, inner loop 1).
fn assign_with_capacity(targets: &[Vector2<f64>], cents: &[Vector2<f64>], z: usize) -> Vec<usize> {
    let e = cents.len();
    let dist = |t: usize, c: usize| (targets[t] - cents[c]).norm_squared();
    let mut assignment: Vec<usize> = (0..targets.len())
        .map(|t| {
            (0..e)
                .min_by(|&a, &b| dist(t, a).total_cmp(&dist(t, b)))
                .unwrap_or(0)
        })
        .collect();
    // Every cluster's members in increasing order (so that ties go as in a scan of all targets).
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); e];
    for (t, &c) in assignment.iter().enumerate() {
        members[c].push(t);
    }
    for c in 0..e {
        while members[c].len() > z {
            // The member whose move to a cluster with room costs least.
            let mut best: Option<(usize, usize, f64)> = None;
            for &t in &members[c] {
                for o in (0..e).filter(|&o| o != c && members[o].len() < z) {
                    let cost = dist(t, o) - dist(t, c);
                    if best.is_none_or(|(_, _, b)| cost < b) {
                        best = Some((t, o, cost));
                    }
                }
            }
            let Some((t, o, _)) = best else { break };
            assignment[t] = o;
            members[c].retain(|&m| m != t);
            let at = members[o].partition_point(|&m| m < t);
            members[o].insert(at, t);
        }
    }
    assignment
}

#[cfg(test)]
mod tests {
    use super::*;

    fn calibrated() -> Params {
        Params {
            beta_dbm: 11.79,
            ..Params::default()
        }
    }

    /// `n` targets scattered deterministically over 200 m x 200 m.
    fn scattered(n: usize) -> Vec<Vector2<f64>> {
        (0..n)
            .map(|i| Vector2::new((i * 37 % 100) as f64 * 2.0, (i * 53 % 100) as f64 * 2.0))
            .collect()
    }

    fn check(params: &Params, targets: &[Vector2<f64>], c: &Clustering) {
        let mut seen = vec![0; targets.len()];
        for cl in &c.clusters {
            assert!(cl.targets.len() <= params.z_max, "cluster over Z");
            let r = reach(params, cl.targets.len()).unwrap();
            for &t in &cl.targets {
                seen[t] += 1;
                assert!(
                    (targets[t] - cl.centroid).norm() <= r + 1e-6,
                    "target {t} out of reach"
                );
            }
        }
        assert!(
            seen.iter().all(|&s| s == 1),
            "every target served exactly once"
        );
        assert!(c.clusters.len() >= targets.len().div_ceil(params.z_max));
    }

    #[test]
    fn two_tight_far_apart_groups_give_two_hover_points() {
        let p = calibrated();
        let mut targets = Vec::new();
        for i in 0..5 {
            targets.push(Vector2::new(20.0 + i as f64, 30.0 + (i % 2) as f64 * 3.0));
            targets.push(Vector2::new(400.0 - i as f64 * 2.0, 380.0 + (i % 3) as f64));
        }
        let c = cluster(&p, &targets, &ClusterOptions::default());
        check(&p, &targets, &c);
        assert_eq!(c.clusters.len(), 2);
        assert_eq!(c.initial_count, 2);
    }

    #[test]
    fn random_layouts_satisfy_every_invariant() {
        let p = calibrated();
        let mut rng = SplitMix(99);
        for trial in 0..30 {
            let k = 1 + (rng.next_f64() * 40.0) as usize;
            let spread = 20.0 + rng.next_f64() * 150.0;
            let targets: Vec<_> = (0..k)
                .map(|_| Vector2::new(rng.next_f64() * spread, rng.next_f64() * spread))
                .collect();
            let c = cluster(
                &p,
                &targets,
                &ClusterOptions {
                    seed: trial,
                    ..Default::default()
                },
            );
            check(&p, &targets, &c);
        }
    }

    #[test]
    fn deterministic_for_a_seed() {
        let p = calibrated();
        let targets = scattered(20);
        let a = cluster(&p, &targets, &ClusterOptions::default());
        let b = cluster(&p, &targets, &ClusterOptions::default());
        assert_eq!(a, b);
    }

    #[test]
    fn tighter_reach_needs_more_hover_points() {
        let targets = scattered(15);
        let loose = cluster(
            &Params {
                gamma_s_db: 1.0,
                ..calibrated()
            },
            &targets,
            &ClusterOptions::default(),
        );
        let tight = cluster(
            &Params {
                gamma_s_db: 5.0,
                ..calibrated()
            },
            &targets,
            &ClusterOptions::default(),
        );
        assert!(tight.clusters.len() >= loose.clusters.len());
    }

    #[test]
    fn redrawn_neighbours_keep_the_single_targets_and_cover_the_rest() {
        let p = calibrated();
        let targets = scattered(15);
        let family = family(&p, &targets, &ClusterOptions::default());
        let mut tried = 0;
        for base in family.iter().filter(|c| {
            let alone = c.clusters.iter().filter(|x| x.targets.len() == 1).count();
            alone > 0 && alone < c.clusters.len()
        }) {
            let several = base.clusters.iter().filter(|x| x.targets.len() > 1).count();
            let largest = base.largest();
            let near = redrawn(&p, &targets, base, largest, &ClusterOptions::default());
            let mut seen = vec![base.partition()];
            for c in &near {
                check(&p, &targets, c);
                for x in base.clusters.iter().filter(|x| x.targets.len() == 1) {
                    assert!(c.clusters.contains(x), "single target {:?} kept", x.targets);
                }
                let alone = base.clusters.len() - several;
                let redrawn_count = c.clusters.len() - alone;
                assert!(redrawn_count >= 1 && redrawn_count <= several + 1);
                assert!(c.clusters.iter().all(|x| x.targets.len() <= largest));
                assert!(!seen.contains(&c.partition()), "distinct, and not the base");
                seen.push(c.partition());
                tried += 1;
            }
        }
        assert!(tried > 0);
    }
}
