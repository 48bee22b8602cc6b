//! Iterated local search for the Bi-TSPN order above Held-Karp's size: the open path from node
//! 0 to node `n − 1` through every other node on an asymmetric cost matrix (eq. (cost)).
//!
//! On asymmetric costs the moves that reverse a segment (2-opt) change the cost of every edge
//! inside it, so they are weak; the moves that keep every segment's direction are the strong
//! ones. The search uses three, each evaluated in O(1) with prefix sums of the path's forward
//! and backward edge costs:
//!
//! - **segment exchange** (the orientation-preserving 3-opt move, "or-3opt"): `A S T B → A T S B`
//!   for two adjacent segments `S`, `T` of any length (Or-opt's segment moves are the case of a
//!   short `S`);
//! - **Or-opt with reversal**: a segment of one to three nodes moved elsewhere, reversed;
//! - **2-opt**: a segment reversed in place.
//!
//! Moves are searched around "dirty" nodes only (don't-look bits), with candidate new edges
//! from each node's cheapest predecessors and successors. A local optimum is then kicked by a
//! random segment exchange of short segments (a double bridge) and searched again; the kick is
//! kept when the path is no dearer (iterated local search). The random generator has a fixed
//! seed, so the order is a function of the matrix alone.
//!
//! Measured on cost matrices of the planner's layouts and on random asymmetric Euclidean
//! instances of 17-60 nodes, against optima computed by the exact solver of [`super::dfj`]:
//! see that module's tests.

use models::rng::SplitMix64 as Rng;

/// Cost of a node sequence on `cost`.
pub fn path_cost(cost: &[Vec<f64>], sequence: &[usize]) -> f64 {
    sequence.windows(2).map(|w| cost[w[0]][w[1]]).sum()
}

/// Candidate predecessors (and successors) kept per node.
const NEIGHBOURS: usize = 12;

/// Paths of more nodes than this try segment exchanges whose free end lies within [`WINDOW`]
/// positions of the fixed ones (every position below: the measured optima of 17-60 nodes),
/// so that a move around a node costs `O(WINDOW)` instead of `O(n)`.
pub const WINDOW_ABOVE: usize = 100;

/// Positions searched on either side in a long path's segment exchanges.
pub const WINDOW: usize = 50;

/// A path with the prefix sums that price every move in O(1).
struct Path<'a> {
    cost: &'a [Vec<f64>],
    seq: Vec<usize>,
    /// `pos[node]`: its index in `seq`.
    pos: Vec<usize>,
    /// `fwd[i]`: cost of `seq[0..=i]` in its direction; `bwd[i]`: the same edges reversed.
    fwd: Vec<f64>,
    bwd: Vec<f64>,
}

impl<'a> Path<'a> {
    fn new(cost: &'a [Vec<f64>], seq: Vec<usize>) -> Self {
        let n = seq.len();
        let mut path = Path {
            cost,
            seq,
            pos: vec![0; n],
            fwd: vec![0.0; n],
            bwd: vec![0.0; n],
        };
        path.index();
        path
    }

    fn index(&mut self) {
        let n = self.seq.len();
        for (i, &v) in self.seq.iter().enumerate() {
            self.pos[v] = i;
        }
        for i in 1..n {
            let (a, b) = (self.seq[i - 1], self.seq[i]);
            self.fwd[i] = self.fwd[i - 1] + self.cost[a][b];
            self.bwd[i] = self.bwd[i - 1] + self.cost[b][a];
        }
    }

    fn total(&self) -> f64 {
        self.fwd[self.seq.len() - 1]
    }

    fn c(&self, i: usize, j: usize) -> f64 {
        self.cost[self.seq[i]][self.seq[j]]
    }

    /// Change of cost when `seq[i..j]` and `seq[j..k]` swap places (`1 ≤ i < j < k ≤ n − 1`).
    fn exchange_delta(&self, i: usize, j: usize, k: usize) -> f64 {
        self.c(i - 1, j) + self.c(k - 1, i) + self.c(j - 1, k)
            - self.c(i - 1, i)
            - self.c(j - 1, j)
            - self.c(k - 1, k)
    }

    /// Change of cost when `seq[i..=j]` is reversed in place (`1 ≤ i < j ≤ n − 2`).
    fn reversal_delta(&self, i: usize, j: usize) -> f64 {
        self.c(i - 1, j) + self.c(i, j + 1) - self.c(i - 1, i) - self.c(j, j + 1)
            + (self.bwd[j] - self.bwd[i])
            - (self.fwd[j] - self.fwd[i])
    }

    /// Change of cost when `seq[i..i + len]` is moved, reversed, to between `seq[p]` and
    /// `seq[p + 1]` (`p` outside `i − 1 ..= i + len − 1`).
    fn reversed_move_delta(&self, i: usize, len: usize, p: usize) -> f64 {
        let last = i + len - 1;
        let removed = self.c(i - 1, i) + self.c(last, last + 1) - self.c(i - 1, last + 1);
        let inner = (self.bwd[last] - self.bwd[i]) - (self.fwd[last] - self.fwd[i]);
        let added = self.c(p, last) + self.c(i, p + 1) - self.c(p, p + 1);
        added + inner - removed
    }

    fn apply_exchange(&mut self, i: usize, j: usize, k: usize) {
        self.seq[i..k].rotate_left(j - i);
        self.index();
    }

    fn apply_reversal(&mut self, i: usize, j: usize) {
        self.seq[i..=j].reverse();
        self.index();
    }

    fn apply_reversed_move(&mut self, i: usize, len: usize, p: usize) {
        let mut seg: Vec<usize> = self.seq[i..i + len].to_vec();
        seg.reverse();
        let (a, b) = (self.seq[p], self.seq[p + 1]);
        self.seq.drain(i..i + len);
        let at = self.seq.iter().position(|&v| v == a).expect("a stays") + 1;
        debug_assert_eq!(self.seq[at], b);
        self.seq.splice(at..at, seg);
        self.index();
    }
}

/// An applied move: the nodes whose neighbourhoods changed.
type Touched = Vec<usize>;

/// The cheapest `NEIGHBOURS` predecessors and successors of every node.
struct Candidates {
    pred: Vec<Vec<usize>>,
    succ: Vec<Vec<usize>>,
    /// The segment exchanges' window ([`WINDOW`] above [`WINDOW_ABOVE`] nodes), if any.
    window: Option<usize>,
}

impl Candidates {
    fn new(cost: &[Vec<f64>]) -> Self {
        let n = cost.len();
        let keep = NEIGHBOURS.min(n.saturating_sub(1));
        let nearest = |key: &dyn Fn(usize) -> f64, v: usize| {
            let mut others: Vec<usize> = (0..n).filter(|&u| u != v).collect();
            others.sort_by(|&a, &b| key(a).total_cmp(&key(b)).then(a.cmp(&b)));
            others.truncate(keep);
            others
        };
        Candidates {
            pred: (0..n).map(|v| nearest(&|u| cost[u][v], v)).collect(),
            succ: (0..n).map(|v| nearest(&|u| cost[v][u], v)).collect(),
            window: (n > WINDOW_ABOVE).then_some(WINDOW),
        }
    }
}

/// Whether `delta` improves a path of cost `total`.
fn improves(delta: f64, total: f64) -> bool {
    delta < -1e-10 * total.abs().max(1.0)
}

/// The first improving move that gives node `v` a new predecessor or successor from its
/// candidates, applied; the nodes whose edges it changed, or `None`.
fn improve_at(path: &mut Path<'_>, cand: &Candidates, v: usize) -> Option<Touched> {
    let n = path.seq.len();
    let last = n - 1;
    let total = path.total();
    let p = path.pos[v];
    // Segment exchanges of seq[i..j] and seq[j..k]; new edges seq[i − 1] → seq[j],
    // seq[k − 1] → seq[i] and seq[j − 1] → seq[k]. Each of the four cases fixes two of i, j, k
    // by making u → v (or v → w) one of them, and tries every value of the third.
    let mut exchanges: Vec<(usize, usize, std::ops::Range<usize>, u8)> = Vec::new();
    for &u in &cand.pred[v] {
        let pu = path.pos[u];
        if pu + 1 < p {
            // u = seq[i − 1], v = seq[j]: any k.
            exchanges.push((pu + 1, p, p + 1..last + 1, b'k'));
        } else if p >= 1 && pu > p && pu < last {
            // v = seq[i], u = seq[k − 1]: any j.
            exchanges.push((p, pu + 1, p + 1..pu + 1, b'j'));
        }
    }
    for &w in &cand.succ[v] {
        let pw = path.pos[w];
        if pw > p + 1 {
            // v = seq[j − 1], w = seq[k]: any i.
            exchanges.push((p + 1, pw, 1..p + 1, b'i'));
        } else if pw >= 1 && pw < p && p < last {
            // v = seq[k − 1], w = seq[i]: any j.
            exchanges.push((pw, p + 1, pw + 1..p + 1, b'j'));
        }
    }
    for (a, b, free, which) in exchanges {
        // The free index within WINDOW positions of the fixed ones on long paths.
        let free = if let Some(window) = cand.window {
            let (lo, hi) = match which {
                b'k' => (b, b + window),
                b'i' => (a.saturating_sub(window), a),
                _ => (a, b),
            };
            free.start.max(lo)..free.end.min(hi + 1)
        } else {
            free
        };
        for x in free {
            let (i, j, k) = match which {
                b'k' => (a, b, x),
                b'i' => (x, a, b),
                _ => (a, x, b),
            };
            if improves(path.exchange_delta(i, j, k), total) {
                let touched = [i - 1, i, j - 1, j, k - 1, k].map(|q| path.seq[q]).to_vec();
                path.apply_exchange(i, j, k);
                return Some(touched);
            }
        }
    }
    // 2-opt: reversals of seq[i..=j] that make u → v an edge, u = seq[i − 1], v = seq[j].
    if p < last {
        for &u in &cand.pred[v] {
            let pu = path.pos[u];
            if pu + 1 < p && improves(path.reversal_delta(pu + 1, p), total) {
                let touched = [pu, pu + 1, p, p + 1].map(|q| path.seq[q]).to_vec();
                path.apply_reversal(pu + 1, p);
                return Some(touched);
            }
        }
    }
    // Or-opt with reversal: a segment of one to three nodes starting or ending at v, moved
    // reversed to between seq[at] and seq[at + 1], where seq[at] → its last node or its first
    // node → seq[at + 1] is a candidate edge.
    for len in 1..=3usize {
        for i in [p, (p + 1).saturating_sub(len)] {
            if i < 1 || i + len > last || (i != p && i + len - 1 != p) {
                continue;
            }
            let (first, end) = (path.seq[i], path.seq[i + len - 1]);
            let spots = cand.pred[end]
                .iter()
                .map(|&u| Some(path.pos[u]))
                .chain(cand.succ[first].iter().map(|&u| path.pos[u].checked_sub(1)));
            for at in spots.flatten() {
                if at >= last || (at + 1 >= i && at < i + len) {
                    continue;
                }
                if improves(path.reversed_move_delta(i, len, at), total) {
                    let touched = [at, at + 1, i - 1, i, i + len - 1, i + len]
                        .map(|q| path.seq[q])
                        .to_vec();
                    path.apply_reversed_move(i, len, at);
                    return Some(touched);
                }
            }
        }
    }
    None
}

/// Local search from `path` until no move around a dirty node improves it.
fn descend(path: &mut Path<'_>, cand: &Candidates, dirty: &mut Vec<usize>, flag: &mut [bool]) {
    while let Some(v) = dirty.pop() {
        flag[v] = false;
        if let Some(touched) = improve_at(path, cand, v) {
            for u in touched.into_iter().chain(std::iter::once(v)) {
                if !flag[u] {
                    flag[u] = true;
                    dirty.push(u);
                }
            }
        }
    }
}

/// Kicks of a quick search ([`search_kicked`]), for screening many clusterings.
pub const QUICK_KICKS: usize = 20;

/// Kicks tried for a path of `n` nodes.
fn kicks(n: usize) -> usize {
    (10 * n).clamp(100, 2000)
}

/// Nearest-neighbour path from node 0, ending at node `n − 1`.
fn nearest_neighbour(cost: &[Vec<f64>]) -> Vec<usize> {
    let n = cost.len();
    let mut seq = vec![0];
    let mut left: Vec<usize> = (1..n - 1).collect();
    while !left.is_empty() {
        let last = *seq.last().expect("starts with node 0");
        let (pos, _) = left
            .iter()
            .enumerate()
            .min_by(|a, b| {
                cost[last][*a.1]
                    .total_cmp(&cost[last][*b.1])
                    .then(a.1.cmp(b.1))
            })
            .expect("left is not empty");
        seq.push(left.remove(pos));
    }
    seq.push(n - 1);
    seq
}

/// Starts of [`search`] on paths of at most [`WINDOW_ABOVE`] nodes: the nearest-neighbour path
/// and seeded random ones, the kicks shared among them. One local search's kicks repair short
/// segments; a path that needs a long stretch rebuilt can stay above the optimum for any number
/// of kicks (measured: a 60-node layout at +1.43% with 600 kicks and with 20 000), where another
/// start finds it. Four starts sharing the kicks reach every optimum of the 19-60 node
/// instances of `tests/tests/order_optimality.rs` within 0.26% (17 of 20 exactly) in about the
/// time of one start with all of them.
pub const STARTS: usize = 4;

/// The open path 0 → n − 1 through every node found by iterated local search (module
/// documentation): from [`STARTS`] starts up to [`WINDOW_ABOVE`] nodes (the least path, the
/// first of equals), from the nearest-neighbour path above. Deterministic.
pub fn search(cost: &[Vec<f64>]) -> Vec<usize> {
    let n = cost.len();
    if n <= 3 || n > WINDOW_ABOVE {
        return search_from(cost, nearest_neighbour(cost));
    }
    let per = kicks(n).div_ceil(STARTS);
    let cand = Candidates::new(cost);
    let mut rng = Rng(0x57A7 ^ n as u64);
    let mut best = run_with(cost, nearest_neighbour(cost), per, &cand);
    let mut best_cost = path_cost(cost, &best);
    for _ in 1..STARTS {
        let mut inner: Vec<usize> = (1..n - 1).collect();
        for i in (1..inner.len()).rev() {
            inner.swap(i, rng.below(i + 1));
        }
        let mut start = vec![0];
        start.extend(inner);
        start.push(n - 1);
        let path = run_with(cost, start, per, &cand);
        let c = path_cost(cost, &path);
        if c < best_cost {
            best = path;
            best_cost = c;
        }
    }
    best
}

/// [`search`] with `kicks` kicks instead of the size's default.
pub fn search_kicked(cost: &[Vec<f64>], kicks: usize) -> Vec<usize> {
    run(cost, nearest_neighbour(cost), kicks)
}

/// [`search`] started from `start` (a path from node 0 to node `n − 1` through every node).
pub fn search_from(cost: &[Vec<f64>], start: Vec<usize>) -> Vec<usize> {
    run(cost, start, kicks(cost.len()))
}

fn run(cost: &[Vec<f64>], start: Vec<usize>, kicks: usize) -> Vec<usize> {
    run_with(cost, start, kicks, &Candidates::new(cost))
}

fn run_with(cost: &[Vec<f64>], start: Vec<usize>, kicks: usize, cand: &Candidates) -> Vec<usize> {
    let n = cost.len();
    if n <= 3 {
        return start;
    }
    let mut path = Path::new(cost, start);
    let mut flag = vec![true; n];
    let mut dirty: Vec<usize> = (0..n).rev().collect();
    descend(&mut path, cand, &mut dirty, &mut flag);
    let mut best = path.seq.clone();
    let mut best_cost = path.total();
    let inner = n - 2;
    if inner < 4 {
        return best;
    }
    let mut rng = Rng(0x5EED ^ n as u64);
    // Short segments: a local perturbation that the search can repair or improve.
    let span = (inner / 3).clamp(1, 30);
    for _ in 0..kicks {
        let i = 1 + rng.below(inner - 1);
        let a = 1 + rng.below(span);
        let b = 1 + rng.below(span);
        let (j, k) = (i + a, i + a + b);
        if k > n - 1 {
            continue;
        }
        let touched = [
            path.seq[i - 1],
            path.seq[i],
            path.seq[j - 1],
            path.seq[j],
            path.seq[k - 1],
            path.seq[k],
        ];
        path.apply_exchange(i, j, k);
        for u in touched {
            if !flag[u] {
                flag[u] = true;
                dirty.push(u);
            }
        }
        descend(&mut path, cand, &mut dirty, &mut flag);
        let c = path.total();
        if c <= best_cost * (1.0 + 1e-12) {
            if c < best_cost {
                best_cost = c;
            }
            best.clone_from(&path.seq);
        } else {
            path = Path::new(cost, best.clone());
        }
    }
    debug_assert!((path_cost(cost, &best) - best_cost).abs() <= 1e-9 * best_cost.abs().max(1.0));
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hover::order::held_karp;
    use crate::hover::order::test_matrices::{Lcg, drift_matrix, random_matrix};

    fn brute(cost: &[Vec<f64>], seq: &[usize]) -> f64 {
        path_cost(cost, seq)
    }

    #[test]
    fn every_move_is_priced_exactly() {
        let mut rng = Lcg(7);
        let n = 12;
        let cost = random_matrix(&mut rng, n);
        let seq: Vec<usize> = (0..n).collect();
        let path = Path::new(&cost, seq.clone());
        let base = path.total();
        for i in 1..n - 1 {
            for j in i + 1..n - 1 {
                for k in j + 1..n {
                    let mut s = seq.clone();
                    s[i..k].rotate_left(j - i);
                    let want = brute(&cost, &s) - base;
                    assert!((path.exchange_delta(i, j, k) - want).abs() < 1e-9);
                }
                let mut s = seq.clone();
                s[i..=j].reverse();
                let want = brute(&cost, &s) - base;
                assert!((path.reversal_delta(i, j) - want).abs() < 1e-9);
            }
            for len in 1..=3 {
                if i + len > n - 1 {
                    continue;
                }
                for at in 0..n - 1 {
                    if at + 1 >= i && at < i + len {
                        continue;
                    }
                    let mut p = Path::new(&cost, seq.clone());
                    let d = p.reversed_move_delta(i, len, at);
                    p.apply_reversed_move(i, len, at);
                    let got = brute(&cost, &p.seq) - base;
                    assert!((d - got).abs() < 1e-9, "i {i} len {len} at {at}");
                    let mut sorted = p.seq.clone();
                    sorted.sort();
                    assert_eq!(sorted, (0..n).collect::<Vec<_>>());
                    assert_eq!((p.seq[0], p.seq[n - 1]), (0, n - 1));
                }
            }
        }
    }

    #[test]
    fn the_windowed_search_is_within_two_percent_of_the_unwindowed_one() {
        // Planner-like costs (Euclidean with a drift) above WINDOW_ABOVE nodes.
        let mut rng = Lcg(9);
        for n in [130, 180] {
            let cost = drift_matrix(&mut rng, n);
            let windowed = path_cost(&cost, &search(&cost));
            let mut cand = Candidates::new(&cost);
            assert_eq!(cand.window, Some(WINDOW));
            cand.window = None;
            let full = path_cost(
                &cost,
                &run_with(&cost, nearest_neighbour(&cost), kicks(n), &cand),
            );
            assert!(windowed <= 1.02 * full, "n {n}: {windowed} vs {full}");
        }
    }

    #[test]
    fn the_search_finds_the_held_karp_optimum_on_small_asymmetric_instances() {
        let mut rng = Lcg(17);
        for trial in 0..30 {
            let n = 6 + trial % 11;
            let pts: Vec<(f64, f64)> = (0..n).map(|_| (rng.next(), rng.next())).collect();
            let cost: Vec<Vec<f64>> = (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| {
                            let (dx, dy) = (pts[j].0 - pts[i].0, pts[j].1 - pts[i].1);
                            let d = (dx * dx + dy * dy).sqrt();
                            d * (1.0 + 0.4 * dx / (d + 1e-12))
                        })
                        .collect()
                })
                .collect();
            let opt = path_cost(&cost, &held_karp(&cost));
            let seq = search(&cost);
            assert_eq!((seq[0], seq[n - 1]), (0, n - 1));
            let mut sorted = seq.clone();
            sorted.sort();
            assert_eq!(sorted, (0..n).collect::<Vec<_>>());
            let got = path_cost(&cost, &seq);
            assert!(got <= opt * (1.0 + 1e-9), "trial {trial}: {got} vs {opt}");
        }
    }
}
