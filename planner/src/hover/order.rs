//! Bi-TSPN visiting order (paper Section III-B-2, eq. (cost), Appendix A).
//!
//! Nodes are the start (node 0), the cluster centroids (1..=E) and the end (E+1). The cost of a
//! leg is eq. (cost): the UAV flies it at its energy-optimal (maximum-range) speed, and the USV
//! sails it at a cruise speed `v̄_usv` through the current sampled on segments of length `d_wat`
//! (each segment costs `(d/N_d)/v̄_usv · α ‖v̄_usv û − v_w(b_k)‖²` with `b_k` its start). Going
//! upstream costs more than going downstream, so the matrix is asymmetric.
//!
//! The open path start → every centroid → end is solved exactly by a Held-Karp dynamic program
//! for up to [`HELD_KARP_MAX`] centroids; above that by the iterated local search of
//! [`super::order_search`], which reports its gap to a lower bound (the larger of the
//! assignment and the Lagrangian arborescence bounds). The exact optimum equals the MTZ MILP of
//! Appendix A ([`super::mtz`]) and the DFJ branch and cut ([`super::dfj`]) on the same matrix;
//! the local search is measured against the latter up to 60 nodes.

pub use super::order_search::path_cost;
use models::uav_power::{max_range_speed, uav_propulsion_power};
use models::{CurrentField, Params};
use nalgebra::Vector2;
use serde::Serialize;

/// Largest number of centroids solved exactly by Held-Karp.
pub const HELD_KARP_MAX: usize = 16;

/// Options of the cost matrix.
#[derive(Debug, Clone, Copy)]
pub struct OrderOptions {
    /// `d_wat`, the resolution at which the current is sampled along a leg (m).
    pub water_resolution: f64,
    /// Weight of the USV term of eq. (cost): 1 for the paper's Bi-TSPN, 0 for a TSPN that
    /// minimizes the UAV's energy alone (the leader-follower baseline).
    pub usv_weight: f64,
    /// Whether a heuristic order computes its lower bound (the Lagrangian bound costs more than
    /// the local search on large instances; candidates that may be discarded skip it, see
    /// [`Order::with_bound`]).
    pub bound: bool,
    /// A quick order for screening ([`QUICK_ABOVE`]): above that many centroids, the local
    /// search with [`super::order_search::QUICK_KICKS`] kicks instead of Held-Karp or the full
    /// search.
    pub quick: bool,
}

/// Centroids above which a quick order ([`OrderOptions::quick`]) skips Held-Karp.
pub const QUICK_ABOVE: usize = 10;

impl Default for OrderOptions {
    fn default() -> Self {
        Self {
            water_resolution: 10.0,
            usv_weight: 1.0,
            bound: true,
            quick: false,
        }
    }
}

/// How the sequence was found.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "method", rename_all = "kebab-case")]
pub enum OrderMethod {
    /// Exact (Held-Karp dynamic program).
    HeldKarp,
    /// Local search; `cost_total ≤ (1 + gap) · lower_bound`.
    Heuristic {
        /// Assignment-problem lower bound on the optimal path cost (J).
        lower_bound: f64,
        /// Relative gap `(cost − bound) / bound`.
        gap: f64,
    },
    /// Local search whose bound was not computed ([`OrderOptions::bound`]).
    LocalSearch,
}

/// A visiting order. `sequence` starts with node 0 and ends with the last node.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Order {
    /// Node 0 = start, last = end, the others are cluster centroids (m).
    pub nodes: Vec<Vector2<f64>>,
    /// Bi-TSPN cost matrix (J) between nodes, eq. (cost).
    pub cost: Vec<Vec<f64>>,
    /// Visiting sequence of node indices.
    pub sequence: Vec<usize>,
    /// Cost of the sequence (J).
    pub cost_total: f64,
    /// Exact or heuristic.
    pub method: OrderMethod,
}

/// The USV's cruise speed in the cost matrix: the common speed at which the team spends least
/// energy per metre in still water, `argmin_v (P_uav(v) + α v²) / v` on `(0, v_usv_max]`.
/// (The paper leaves `v̄_usv` open; the team moves together, so this is the natural choice.)
pub fn usv_cruise_speed(params: &Params) -> f64 {
    let f = |v: f64| (uav_propulsion_power(params, v) + params.alpha * v * v) / v;
    let (mut lo, mut hi) = (1e-3 * params.v_usv_max, params.v_usv_max);
    for _ in 0..200 {
        let a = lo + (hi - lo) / 3.0;
        let b = hi - (hi - lo) / 3.0;
        if f(a) < f(b) {
            hi = b;
        } else {
            lo = a;
        }
    }
    0.5 * (lo + hi)
}

/// USV energy of a straight leg `from → to` at speed `speed` through `current`, summed over
/// segments of length `resolution` (the second term of eq. (cost)).
pub fn usv_leg_energy(
    params: &Params,
    current: &dyn CurrentField,
    from: &Vector2<f64>,
    to: &Vector2<f64>,
    speed: f64,
    resolution: f64,
) -> f64 {
    let d = (to - from).norm();
    if d == 0.0 {
        return 0.0;
    }
    let u = (to - from) / d;
    let segments = (d / resolution).ceil().max(1.0) as usize;
    let seg = d / segments as f64;
    (0..segments)
        .map(|k| {
            let b = from + u * (seg * k as f64);
            let rel = u * speed - current.velocity_at(&b, 0.0);
            seg / speed * params.alpha * rel.norm_squared()
        })
        .sum()
}

/// The Bi-TSPN cost matrix of eq. (cost) between `nodes`.
pub fn cost_matrix(
    params: &Params,
    current: &dyn CurrentField,
    nodes: &[Vector2<f64>],
    options: &OrderOptions,
) -> Vec<Vec<f64>> {
    let v_uav = max_range_speed(params);
    let uav_per_metre = uav_propulsion_power(params, v_uav) / v_uav;
    let v_usv = usv_cruise_speed(params);
    let n = nodes.len();
    let mut cost = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..n {
            if i != j {
                let d = (nodes[j] - nodes[i]).norm();
                cost[i][j] = d * uav_per_metre
                    + options.usv_weight
                        * usv_leg_energy(
                            params,
                            current,
                            &nodes[i],
                            &nodes[j],
                            v_usv,
                            options.water_resolution,
                        );
            }
        }
    }
    cost
}

/// Orders `centroids` between `start` and `end`.
pub fn order(
    params: &Params,
    current: &dyn CurrentField,
    start: &Vector2<f64>,
    centroids: &[Vector2<f64>],
    end: &Vector2<f64>,
    options: &OrderOptions,
) -> Order {
    let mut nodes = Vec::with_capacity(centroids.len() + 2);
    nodes.push(*start);
    nodes.extend_from_slice(centroids);
    nodes.push(*end);
    let cost = cost_matrix(params, current, &nodes, options);
    let (sequence, method) = if options.quick && centroids.len() > QUICK_ABOVE {
        (
            super::order_search::search_kicked(&cost, super::order_search::QUICK_KICKS),
            OrderMethod::LocalSearch,
        )
    } else if centroids.len() <= HELD_KARP_MAX {
        (held_karp(&cost), OrderMethod::HeldKarp)
    } else {
        (super::order_search::search(&cost), OrderMethod::LocalSearch)
    };
    let cost_total = path_cost(&cost, &sequence);
    let order = Order {
        nodes,
        cost,
        sequence,
        cost_total,
        method,
    };
    if options.bound {
        order.with_bound()
    } else {
        order
    }
}

impl Order {
    /// The order with the lower bound and gap of a local-search sequence computed
    /// ([`OrderMethod::Heuristic`]); exact and bounded orders are returned as they are.
    pub fn with_bound(mut self) -> Order {
        if self.method == OrderMethod::LocalSearch {
            let lower_bound = lower_bound(&self.cost, self.cost_total);
            let gap = if lower_bound > 0.0 {
                (self.cost_total - lower_bound) / lower_bound
            } else {
                0.0
            };
            self.method = OrderMethod::Heuristic { lower_bound, gap };
        }
        self
    }
}

/// Exact open path from node 0 to node `n−1` through all others (Held-Karp, `O(2^m m²)` for
/// `m = n − 2` intermediate nodes).
pub fn held_karp(cost: &[Vec<f64>]) -> Vec<usize> {
    let n = cost.len();
    assert!(n >= 2, "a path needs a start and an end");
    let m = n - 2;
    if m == 0 {
        return vec![0, 1];
    }
    assert!(
        m <= 24,
        "Held-Karp on {m} intermediate nodes does not fit in memory"
    );
    let full = 1usize << m;
    // Intermediate-to-intermediate costs, flat: c[j * m + k] = cost[j+1][k+1].
    let c: Vec<f64> = (0..m)
        .flat_map(|j| (0..m).map(move |k| (j, k)))
        .map(|(j, k)| cost[j + 1][k + 1])
        .collect();
    // dp[mask * m + j]: least cost from 0 through `mask`, ending at intermediate j (node j+1);
    // parent[...] the intermediate before j (u8: m ≤ 24), u8::MAX for none.
    let mut dp = vec![f64::INFINITY; full * m];
    let mut parent = vec![u8::MAX; full * m];
    for j in 0..m {
        dp[(1 << j) * m + j] = cost[0][j + 1];
    }
    // Pulled, not pushed: each entry reads one contiguous row of the previous mask (the table
    // is megabytes, the scattered writes of the push form missed the cache). The predecessors
    // are tried in increasing order and only a strictly smaller cost replaces the best, so the
    // ties break as in the push form.
    for mask in 1..full {
        let mut ends = mask;
        while ends != 0 {
            let k = ends.trailing_zeros() as usize;
            ends &= ends - 1;
            let prev = mask ^ (1 << k);
            if prev == 0 {
                continue;
            }
            let row = &dp[prev * m..(prev + 1) * m];
            let (mut best, mut from) = (f64::INFINITY, u8::MAX);
            let mut before = prev;
            while before != 0 {
                let j = before.trailing_zeros() as usize;
                before &= before - 1;
                let cand = row[j] + c[j * m + k];
                if cand < best {
                    best = cand;
                    from = j as u8;
                }
            }
            dp[mask * m + k] = best;
            parent[mask * m + k] = from;
        }
    }
    let last = full - 1;
    let mut best = (f64::INFINITY, 0);
    for j in 0..m {
        let c = dp[last * m + j] + cost[j + 1][n - 1];
        if c < best.0 {
            best = (c, j);
        }
    }
    let mut seq = vec![n - 1];
    let (mut mask, mut j) = (last, best.1);
    loop {
        seq.push(j + 1);
        let p = parent[mask * m + j];
        mask &= !(1 << j);
        if p == u8::MAX {
            break;
        }
        j = p as usize;
    }
    seq.push(0);
    seq.reverse();
    seq
}

/// Best lower bound on the optimal open path cost: the larger of the assignment bound and the
/// Lagrangian arborescence bound. `upper` is the cost of a known path (it steers the step size).
pub fn lower_bound(cost: &[Vec<f64>], upper: f64) -> f64 {
    assignment_lower_bound(cost).max(arborescence_lower_bound(cost, upper))
}

/// Above this many nodes, [`arborescence_lower_bound`]'s subgradient steps use each node's
/// [`SPARSE_IN_EDGES`] cheapest in-edges (by reduced cost) and the root's edge to it, and the
/// bound is evaluated on every edge at the best multipliers found.
pub const SPARSE_ABOVE: usize = 100;

/// In-edges per node of a sparse subgradient step.
pub const SPARSE_IN_EDGES: usize = 12;

/// Held-Karp style Lagrangian bound for the directed open path: a path from the start is a
/// spanning arborescence rooted at the start in which every node but the end has out-degree 1.
/// Relaxing the out-degree constraints with multipliers `π`,
/// `L(π) = MSA(c_ij + π_i) − Σ_{i ≠ end} π_i` is a lower bound for every `π`; subgradient ascent
/// on `π` tightens it. MSA is the minimum spanning arborescence (Chu-Liu/Edmonds).
///
/// Above [`SPARSE_ABOVE`] nodes the ascent runs on a sparse graph (each node's cheapest
/// in-edges at the current `π`, and the root's, so that an arborescence exists): its MSA can
/// only cost more than the full graph's, so its values steer the ascent but are not bounds. The
/// bound returned is `L(π)` on every edge at the multipliers of the best sparse value and at the
/// last ones, the larger: valid for any `π`, and equal to the sparse value whenever the sparse
/// MSA is the full one (in `O(n²)` per step instead of `O(n²)` per contraction level: 1000
/// nodes in about a second where the full ascent takes minutes).
pub fn arborescence_lower_bound(cost: &[Vec<f64>], upper: f64) -> f64 {
    arborescence_bound(cost, upper, cost.len() > SPARSE_ABOVE)
}

/// [`arborescence_lower_bound`] with the sparse ascent or the full one.
fn arborescence_bound(cost: &[Vec<f64>], upper: f64, sparse: bool) -> f64 {
    let n = cost.len();
    if n < 3 {
        return if n == 2 { cost[0][1] } else { 0.0 };
    }
    let end = n - 1;
    // L(π) with the MSA over `edges`, and the MSA's edges.
    let value_of = |pi: &[f64], edges: &[(usize, usize, f64)]| {
        let chosen = min_arborescence(n, 0, edges);
        let total: f64 = chosen.iter().map(|&e| edges[e].2).sum();
        let value = total - (0..n).filter(|&i| i != end).map(|i| pi[i]).sum::<f64>();
        (value, chosen)
    };
    let full_edges = |pi: &[f64]| {
        let mut edges = Vec::with_capacity(n * n);
        for i in 0..n {
            for j in 1..n {
                if i != j && i != end {
                    edges.push((i, j, cost[i][j] + pi[i]));
                }
            }
        }
        edges
    };
    let sparse_edges = |pi: &[f64]| {
        let mut edges = Vec::with_capacity(n * (SPARSE_IN_EDGES + 1));
        let mut into: Vec<(usize, f64)> = Vec::with_capacity(n);
        for j in 1..n {
            into.clear();
            into.extend(
                (1..n)
                    .filter(|&i| i != j && i != end)
                    .map(|i| (i, cost[i][j] + pi[i])),
            );
            let keep = SPARSE_IN_EDGES.min(into.len());
            if keep < into.len() {
                into.select_nth_unstable_by(keep, |a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
                into.truncate(keep);
            }
            edges.push((0, j, cost[0][j] + pi[0]));
            edges.extend(into.iter().map(|&(i, w)| (i, j, w)));
        }
        edges
    };
    let mut pi = vec![0.0; n];
    let mut best = f64::NEG_INFINITY;
    let mut best_pi = pi.clone();
    let mut lambda = 2.0;
    let mut since_improved = 0;
    for _ in 0..300 {
        let edges = if sparse {
            sparse_edges(&pi)
        } else {
            full_edges(&pi)
        };
        let (value, chosen) = value_of(&pi, &edges);
        if !best.is_finite() || value > best + 1e-12 * best.abs().max(1.0) {
            best = value;
            best_pi.clone_from(&pi);
            since_improved = 0;
        } else {
            since_improved += 1;
            if since_improved >= 10 {
                lambda /= 2.0;
                since_improved = 0;
            }
        }
        let mut out = vec![0.0; n];
        for &e in &chosen {
            out[edges[e].0] += 1.0;
        }
        let g: Vec<f64> = (0..n)
            .map(|i| if i == end { 0.0 } else { out[i] - 1.0 })
            .collect();
        let norm2: f64 = g.iter().map(|x| x * x).sum();
        if norm2 == 0.0 || lambda < 1e-6 {
            break; // the arborescence is a path: the bound is tight
        }
        let step = lambda * (upper - value).max(1e-9 * upper.abs().max(1.0)) / norm2;
        for i in 0..n {
            pi[i] += step * g[i];
        }
    }
    if !sparse {
        return best;
    }
    // The full graph's MSA by its weight alone: a million edges at 1000 nodes.
    let full_value = |pi: &[f64]| {
        min_arborescence_cost(n, 0, full_edges(pi))
            - (0..n).filter(|&i| i != end).map(|i| pi[i]).sum::<f64>()
    };
    full_value(&best_pi).max(full_value(&pi))
}

/// One level of Chu-Liu/Edmonds: every node's cheapest in-edge and the cycles they form.
struct Level {
    /// Index of each node's cheapest in-edge (`None` for the root, or a node without one).
    best_in: Vec<Option<usize>>,
    /// The cycle each node lies on, or [`UNSEEN`].
    cycle_of: Vec<usize>,
    /// The cycles, as node lists.
    cycles: Vec<Vec<usize>>,
}

/// No node, no cycle.
const UNSEEN: usize = usize::MAX;

impl Level {
    /// The cheapest in-edges of nodes `0..n` and every cycle among them (each node has at most
    /// one chosen in-edge, so the walks back from the nodes end at the root, at a node without
    /// one, or on a cycle).
    fn of(n: usize, root: usize, edges: &[(usize, usize, f64)]) -> Level {
        let mut best_in: Vec<Option<usize>> = vec![None; n];
        for (k, &(u, v, w)) in edges.iter().enumerate() {
            if u != v && v != root && best_in[v].is_none_or(|b| w < edges[b].2) {
                best_in[v] = Some(k);
            }
        }
        let mut walk = vec![UNSEEN; n];
        let mut cycle_of = vec![UNSEEN; n];
        let mut cycles: Vec<Vec<usize>> = Vec::new();
        for start in 0..n {
            let mut v = start;
            while v != root && walk[v] == UNSEEN {
                walk[v] = start;
                match best_in[v] {
                    Some(e) => v = edges[e].0,
                    None => break,
                }
            }
            if v != root && walk[v] == start && cycle_of[v] == UNSEEN && best_in[v].is_some() {
                // v is on a cycle first reached by this walk.
                let mut cycle = vec![v];
                cycle_of[v] = cycles.len();
                let mut u = edges[best_in[v].expect("on a cycle")].0;
                while u != v {
                    cycle_of[u] = cycles.len();
                    cycle.push(u);
                    u = edges[best_in[u].expect("on a cycle")].0;
                }
                cycles.push(cycle);
            }
        }
        Level {
            best_in,
            cycle_of,
            cycles,
        }
    }

    /// Every cycle contracted into one node: the new node count, each old node's new index,
    /// and the edges between different new nodes, an edge into a cycle node reduced by that
    /// node's cheapest in-edge. `kept` is told the index of every edge that stays, in order.
    fn contract(
        &self,
        edges: &[(usize, usize, f64)],
        mut kept: impl FnMut(usize),
    ) -> (usize, Vec<usize>, Vec<(usize, usize, f64)>) {
        let n = self.best_in.len();
        let mut map = vec![0usize; n];
        let mut next = 0;
        for v in 0..n {
            if self.cycle_of[v] == UNSEEN {
                map[v] = next;
                next += 1;
            }
        }
        for v in 0..n {
            if self.cycle_of[v] != UNSEEN {
                map[v] = next + self.cycle_of[v];
            }
        }
        let mut sub_edges = Vec::with_capacity(edges.len());
        for (k, &(u, v, w)) in edges.iter().enumerate() {
            let (mu, mv) = (map[u], map[v]);
            if mu == mv {
                continue;
            }
            let w2 = if self.cycle_of[v] != UNSEEN {
                w - edges[self.best_in[v].expect("cycle node")].2
            } else {
                w
            };
            sub_edges.push((mu, mv, w2));
            kept(k);
        }
        (next + self.cycles.len(), map, sub_edges)
    }
}

/// Chu-Liu/Edmonds minimum spanning arborescence of nodes `0..n` rooted at `root`; `edges` are
/// `(from, to, weight)`. Returns the indices of the chosen edges (every node reachable from the
/// root by construction of the complete graphs used here). Every cycle of the cheapest in-edges
/// is contracted at once, so each level costs `O(E)` and few levels are needed. Every level's
/// edges are held until the recursion returns: [`min_arborescence_cost`] needs two levels' only.
fn min_arborescence(n: usize, root: usize, edges: &[(usize, usize, f64)]) -> Vec<usize> {
    let level = Level::of(n, root, edges);
    if level.cycles.is_empty() {
        return level.best_in.into_iter().flatten().collect();
    }
    let mut origin = Vec::with_capacity(edges.len());
    let (m, map, sub_edges) = level.contract(edges, |k| origin.push(k));
    let sub = min_arborescence(m, map[root], &sub_edges);
    drop(sub_edges);
    let mut chosen: Vec<usize> = sub.iter().map(|&e| origin[e]).collect();
    // Each cycle keeps its chosen edges but the one into the node where the arborescence enters.
    let mut entry = vec![UNSEEN; level.cycles.len()];
    for &k in &chosen {
        let (u, v, _) = edges[k];
        if level.cycle_of[v] != UNSEEN && level.cycle_of[u] != level.cycle_of[v] {
            entry[level.cycle_of[v]] = v;
        }
    }
    for (c, cycle) in level.cycles.iter().enumerate() {
        for &v in cycle {
            if v != entry[c] {
                chosen.push(level.best_in[v].expect("cycle node"));
            }
        }
    }
    chosen
}

/// The weight of [`min_arborescence`]'s arborescence, level by level without recursion: each
/// level adds its cycles' cheapest in-edges and the last level (no cycle) all of its own; the
/// edge entering a cycle is counted at its reduced weight, so that cycle edge it replaces is
/// taken back. Holds two levels' edges at a time (a complete graph of 1000 nodes has a million
/// edges, and a dense layout needs a hundred levels).
fn min_arborescence_cost(n: usize, root: usize, edges: Vec<(usize, usize, f64)>) -> f64 {
    let (mut root, mut edges) = (root, edges);
    let mut total = 0.0;
    let mut n = n;
    loop {
        let level = Level::of(n, root, &edges);
        if level.cycles.is_empty() {
            return total
                + level
                    .best_in
                    .iter()
                    .flatten()
                    .map(|&e| edges[e].2)
                    .sum::<f64>();
        }
        total += level
            .cycles
            .iter()
            .flatten()
            .map(|&v| edges[level.best_in[v].expect("cycle node")].2)
            .sum::<f64>();
        let (m, map, sub_edges) = level.contract(&edges, |_| ());
        (n, root, edges) = (m, map[root], sub_edges);
    }
}

/// Assignment-problem lower bound of the open path: every node but the end picks a successor,
/// every node but the start a predecessor, closed by a free edge end → start. The optimal
/// assignment (a cycle cover) costs no more than the best path.
pub fn assignment_lower_bound(cost: &[Vec<f64>]) -> f64 {
    let n = cost.len();
    let big = 1e3 * cost.iter().flatten().fold(1.0f64, |a, &b| a.max(b.abs())) * n as f64;
    let mut a = vec![vec![big; n]; n];
    for i in 0..n {
        for j in 0..n {
            if i == j || j == 0 || i == n - 1 {
                continue;
            }
            a[i][j] = cost[i][j];
        }
    }
    a[n - 1][0] = 0.0;
    hungarian(&a)
}

/// Minimum-cost perfect assignment of a square matrix (Hungarian method with potentials).
fn hungarian(a: &[Vec<f64>]) -> f64 {
    let n = a.len();
    let inf = f64::INFINITY;
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; n + 1];
    let mut p = vec![0usize; n + 1];
    let mut way = vec![0usize; n + 1];
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        let mut minv = vec![inf; n + 1];
        let mut used = vec![false; n + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let mut delta = inf;
            let mut j1 = 0;
            for j in 1..=n {
                if !used[j] {
                    let cur = a[i0 - 1][j - 1] - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=n {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    (1..=n).map(|j| a[p[j] - 1][j - 1]).sum()
}

/// Seeded random cost matrices for the order modules' tests.
#[cfg(test)]
pub(crate) mod test_matrices {
    /// A linear congruential generator of uniform numbers in [0, 1).
    pub(crate) struct Lcg(pub(crate) u64);

    impl Lcg {
        pub(crate) fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// An `n` by `n` asymmetric matrix with a zero diagonal and entries uniform in [1, 100).
    pub(crate) fn random_matrix(rng: &mut Lcg, n: usize) -> Vec<Vec<f64>> {
        (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| if i == j { 0.0 } else { 1.0 + 99.0 * rng.next() })
                    .collect()
            })
            .collect()
    }

    /// Planner-like costs of `n` points uniform over a 1 km square: Euclidean distance with a
    /// drift along x (up to 30% dearer eastwards), so asymmetric.
    pub(crate) fn drift_matrix(rng: &mut Lcg, n: usize) -> Vec<Vec<f64>> {
        let pts: Vec<(f64, f64)> = (0..n)
            .map(|_| (rng.next() * 1e3, rng.next() * 1e3))
            .collect();
        (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        let (dx, dy) = (pts[j].0 - pts[i].0, pts[j].1 - pts[i].1);
                        (dx * dx + dy * dy).sqrt() * (1.0 + 0.3 * dx / 1e3)
                    })
                    .collect()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::test_matrices::{Lcg, drift_matrix, random_matrix};
    use super::*;
    use models::Current;

    fn permutations(items: &mut Vec<usize>, k: usize, out: &mut Vec<Vec<usize>>) {
        if k == items.len() {
            out.push(items.clone());
            return;
        }
        for i in k..items.len() {
            items.swap(k, i);
            permutations(items, k + 1, out);
            items.swap(k, i);
        }
    }

    fn brute_force(cost: &[Vec<f64>]) -> f64 {
        let n = cost.len();
        let mut perms = Vec::new();
        permutations(&mut (1..n - 1).collect(), 0, &mut perms);
        perms
            .into_iter()
            .map(|p| {
                let mut s = vec![0];
                s.extend(p);
                s.push(n - 1);
                path_cost(cost, &s)
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn held_karp_equals_brute_force_on_random_asymmetric_matrices() {
        let mut rng = Lcg(5);
        for trial in 0..200 {
            let n = 2 + trial % 7; // 2..=8 nodes
            let cost = random_matrix(&mut rng, n);
            let seq = held_karp(&cost);
            assert_eq!(seq.len(), n);
            assert_eq!((seq[0], seq[n - 1]), (0, n - 1));
            let mut sorted = seq.clone();
            sorted.sort();
            assert_eq!(sorted, (0..n).collect::<Vec<_>>(), "a permutation");
            let hk = path_cost(&cost, &seq);
            let bf = brute_force(&cost);
            assert!((hk - bf).abs() < 1e-9, "trial {trial}: {hk} vs {bf}");
        }
    }

    #[test]
    fn the_cost_matrix_is_asymmetric_in_a_current() {
        let p = Params::default();
        let current = Current::Wave { vw_max: 3.0 };
        let nodes = [Vector2::new(0.0, 100.0), Vector2::new(200.0, 100.0)];
        let c = cost_matrix(&p, &current, &nodes, &OrderOptions::default());
        // The flow runs along +x: going +x is downstream and cheaper.
        assert!(c[0][1] < c[1][0], "{} vs {}", c[0][1], c[1][0]);
        let still = cost_matrix(&p, &Current::None, &nodes, &OrderOptions::default());
        assert!((still[0][1] - still[1][0]).abs() < 1e-9);
    }

    /// A strong current along +x in the band y < 50, still water elsewhere.
    struct Band(f64);
    impl CurrentField for Band {
        fn velocity_at(&self, b: &Vector2<f64>, _t: f64) -> Vector2<f64> {
            if b.y < 50.0 {
                Vector2::new(self.0, 0.0)
            } else {
                Vector2::zeros()
            }
        }
    }

    #[test]
    fn a_strong_current_makes_the_order_go_downstream_first() {
        // Start and end at (0, 50); a = (200, 0) lies in the current band, b = (200, 100) in
        // still water. Both orders fly the same distance, so only the current decides: ride the
        // band downstream to a, then come back through still water past b.
        let p = Params::default();
        let home = Vector2::new(0.0, 50.0);
        let a = Vector2::new(200.0, 0.0);
        let b = Vector2::new(200.0, 100.0);
        let options = OrderOptions::default();
        let o = order(&p, &Band(4.0), &home, &[b, a], &home, &options);
        // Nodes: 0 start, 1 = b, 2 = a, 3 end.
        assert_eq!(o.sequence, vec![0, 2, 1, 3]);
        assert!(path_cost(&o.cost, &[0, 2, 1, 3]) < path_cost(&o.cost, &[0, 1, 2, 3]));
        // In still water the two orders cost the same: the preference is the current's.
        let still = order(&p, &Current::None, &home, &[b, a], &home, &options);
        let (x, y) = (
            path_cost(&still.cost, &[0, 2, 1, 3]),
            path_cost(&still.cost, &[0, 1, 2, 3]),
        );
        assert!((x - y).abs() < 1e-6 * x);
        // Reversing the flow reverses the preference.
        let back = order(&p, &Band(-4.0), &home, &[b, a], &home, &options);
        assert_eq!(back.sequence, vec![0, 1, 2, 3]);
    }

    #[test]
    fn the_heuristic_is_within_its_reported_gap_on_50_node_instances() {
        let mut rng = Lcg(11);
        for trial in 0..5 {
            let n = 50;
            let pts: Vec<Vector2<f64>> = (0..n)
                .map(|_| Vector2::new(rng.next() * 300.0, rng.next() * 300.0))
                .collect();
            let cost: Vec<Vec<f64>> = (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| {
                            let d = (pts[j] - pts[i]).norm();
                            // Asymmetric: moving +x is cheaper.
                            d * (1.0 + 0.3 * ((pts[i].x - pts[j].x) / (d + 1e-9)))
                        })
                        .collect()
                })
                .collect();
            let seq = super::super::order_search::search(&cost);
            let c = path_cost(&cost, &seq);
            let lb = lower_bound(&cost, c);
            assert!(lb <= c + 1e-9, "trial {trial}: bound {lb} above cost {c}");
            let gap = (c - lb) / lb;
            assert!(gap < 0.10, "trial {trial}: gap {gap}");
        }
        // On collinear points the optimum is known (visit in order): local search finds it.
        let pts: Vec<f64> = (0..50).map(|i| ((i * 37) % 50) as f64).collect();
        let mut nodes = vec![-1.0];
        nodes.extend(pts.iter().copied());
        nodes.push(60.0);
        let cost: Vec<Vec<f64>> = nodes
            .iter()
            .map(|a| nodes.iter().map(|b| (a - b).abs()).collect())
            .collect();
        let seq = super::super::order_search::search(&cost);
        assert!((path_cost(&cost, &seq) - 61.0).abs() < 1e-9);
        assert!(assignment_lower_bound(&cost) <= 61.0 + 1e-9);
    }

    #[test]
    fn the_level_by_level_weight_is_the_arborescence_s() {
        let mut rng = Lcg(29);
        let mut contracted = 0;
        for trial in 0..40 {
            let n = 3 + trial * 3; // 3..=120 nodes
            let cost = random_matrix(&mut rng, n);
            let edges: Vec<(usize, usize, f64)> = (0..n)
                .flat_map(|i| (1..n).filter(move |&j| j != i).map(move |j| (i, j)))
                .map(|(i, j)| (i, j, cost[i][j]))
                .collect();
            if !Level::of(n, 0, &edges).cycles.is_empty() {
                contracted += 1;
            }
            let tree: f64 = min_arborescence(n, 0, &edges)
                .iter()
                .map(|&e| edges[e].2)
                .sum();
            let weight = min_arborescence_cost(n, 0, edges);
            assert!(
                (weight - tree).abs() <= 1e-9 * tree.abs().max(1.0),
                "trial {trial}, {n} nodes: {weight} against the tree's {tree}"
            );
        }
        // The property is about contractions: most instances need them.
        assert!(contracted >= 30, "{contracted} of 40 contracted");
    }

    #[test]
    fn the_min_arborescence_is_the_cheapest_choice_of_parents() {
        let mut rng = Lcg(11);
        for trial in 0..60 {
            let n = 2 + trial % 6; // 2..=7 nodes: every choice of parents is enumerated
            let cost = random_matrix(&mut rng, n);
            let edges: Vec<(usize, usize, f64)> = (0..n)
                .flat_map(|i| (1..n).filter(move |&j| j != i).map(move |j| (i, j)))
                .map(|(i, j)| (i, j, cost[i][j]))
                .collect();
            let chosen = min_arborescence(n, 0, &edges);
            // An arborescence: one edge into every node but the root, every node reaches it.
            assert_eq!(chosen.len(), n - 1, "trial {trial}");
            let mut parent = vec![usize::MAX; n];
            for &e in &chosen {
                assert_eq!(parent[edges[e].1], usize::MAX, "trial {trial}: two parents");
                parent[edges[e].1] = edges[e].0;
            }
            for v in 1..n {
                let (mut u, mut steps) = (v, 0);
                while u != 0 && steps <= n {
                    u = parent[u];
                    steps += 1;
                }
                assert_eq!(u, 0, "trial {trial}: node {v} does not reach the root");
            }
            let weight: f64 = chosen.iter().map(|&e| edges[e].2).sum();
            // Brute force over every parent choice that reaches the root.
            let mut best = f64::INFINITY;
            let total = (n as u64).pow(n as u32 - 1);
            for code in 0..total {
                let mut p = vec![0usize; n];
                let mut c = code;
                for v in 1..n {
                    p[v] = (c % n as u64) as usize;
                    c /= n as u64;
                }
                if (1..n).any(|v| p[v] == v) {
                    continue;
                }
                let reaches = (1..n).all(|v| {
                    let (mut u, mut steps) = (v, 0);
                    while u != 0 && steps <= n {
                        u = p[u];
                        steps += 1;
                    }
                    u == 0
                });
                if reaches {
                    best = best.min((1..n).map(|v| cost[p[v]][v]).sum());
                }
            }
            assert!(
                (weight - best).abs() <= 1e-9 * best,
                "trial {trial}: {weight} vs {best}"
            );
        }
    }

    #[test]
    fn the_sparse_ascent_bounds_every_path_and_nearly_matches_the_full_one() {
        let mut rng = Lcg(5);
        let cost = drift_matrix(&mut rng, 130);
        let heur = path_cost(&cost, &super::super::order_search::search(&cost));
        let sparse = arborescence_bound(&cost, heur, true);
        let full = arborescence_bound(&cost, heur, false);
        assert!(sparse <= heur && full <= heur, "{sparse} {full} {heur}");
        assert!(sparse >= 0.99 * full, "sparse {sparse}, full {full}");
        assert!(
            (heur - sparse) / sparse < 0.05,
            "gap {}",
            (heur - sparse) / sparse
        );
        assert_eq!(arborescence_lower_bound(&cost, heur), sparse);
    }

    #[test]
    fn the_bounds_are_below_the_optimum_and_the_heuristic_within_its_gap() {
        let mut rng = Lcg(3);
        for trial in 0..40 {
            let n = 6 + trial % 11; // 6..=16 nodes: the exact optimum is known
            let cost = random_matrix(&mut rng, n);
            let opt = path_cost(&cost, &held_karp(&cost));
            let heur = path_cost(&cost, &super::super::order_search::search(&cost));
            assert!(assignment_lower_bound(&cost) <= opt + 1e-9);
            assert!(arborescence_lower_bound(&cost, heur) <= opt + 1e-9);
            let lb = lower_bound(&cost, heur);
            let gap = (heur - lb) / lb;
            assert!(
                heur <= opt * (1.0 + gap) + 1e-9,
                "trial {trial}: outside its gap"
            );
        }
    }
}
