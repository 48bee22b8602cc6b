//! The exact open asymmetric TSP path, for instances beyond Held-Karp's reach: the
//! Dantzig-Fulkerson-Johnson formulation of the Bi-TSPN of Appendix A (the MTZ constraints
//! (tsp5) replaced by subtour cuts, whose LP relaxation is far tighter), solved by branch and
//! cut over Clarabel LP relaxations. It is the reference that [`super::order_search`] is
//! measured against (up to 60 nodes); the planner itself does not call it.
//!
//! The open path 0 → t (t = n − 1) becomes a Hamiltonian cycle with the edge t → 0 at cost 0
//! and no other edge into 0 or out of t. Variables `x_ij ∈ [0, 1]`; one edge leaves and one
//! enters every node; for every proper node set `S`, `x(δ⁺(S)) ≥ 1`. Violated cuts are found
//! on the LP point as the components of its support graph and, when it is connected, as a
//! global minimum cut of the symmetrized weights `x_ij + x_ji` below 2 (Stoer-Wagner: with the
//! degree equations, `x(δ⁺(S)) = x(δ⁻(S))`, so that cut is below 2 exactly when `x(δ⁺(S)) < 1`).
//! Cuts are global and kept for every node of the depth-first search, which branches on the
//! most fractional edge, one side first, and prunes on the best path found so far (started from
//! the local search). Before branching, the edges whose reduced cost at the root LP lifts its
//! bound above that path leave the model, and within each node's subtree those its own LP
//! excludes get no variable (reduced-cost fixing). Measured (release, one core) on the pinned
//! instances of `tests/tests/order_optimality.rs`: 45 targets in 0.4 s against 3.4 s without,
//! 50 targets in 2.0 s against 47.7 s, the same optima; 55 and 58 targets in 7-760 s.

use super::order::path_cost;
use crate::conic::{Affine, Problem, SolveError, Var, c, v};
use clarabel::solver::SolverStatus;

/// A proven optimum.
#[derive(Debug, Clone, PartialEq)]
pub struct Exact {
    /// The optimal sequence, from node 0 to node `n − 1`.
    pub sequence: Vec<usize>,
    /// Its cost.
    pub cost: f64,
    /// Branch-and-bound nodes solved.
    pub nodes: usize,
    /// Subtour cuts added.
    pub cuts: usize,
}

/// Relative tolerance of the optimum (the LP solver's accuracy).
pub const TOLERANCE: f64 = 1e-7;

/// An LP relaxation's point, objective and reduced costs (see [`Model::relax`]).
type Relaxed = (Vec<f64>, f64, Vec<f64>);

/// The model: one variable per allowed edge.
struct Model<'a> {
    cost: &'a [Vec<f64>],
    n: usize,
    /// `(i, j)` of every allowed edge (the closing edge t → 0 included).
    edges: Vec<(usize, usize)>,
    /// Subtour cuts: the node sets `S` with `x(δ⁺(S)) ≥ 1`.
    cuts: Vec<Vec<bool>>,
}

impl Model<'_> {
    fn edge_cost(&self, (i, j): (usize, usize)) -> f64 {
        if i == self.n - 1 && j == 0 {
            0.0
        } else {
            self.cost[i][j]
        }
    }

    /// The LP with edges fixed to 0 or 1: its point (one value per edge), objective and the
    /// duals of the edges' bounds `x ≥ 0` (their reduced costs where `x = 0`), or `None` when
    /// infeasible.
    fn relax(&self, fixed: &[(usize, bool)]) -> Result<Option<Relaxed>, SolveError> {
        let n = self.n;
        let mut p = Problem::new();
        // Edges fixed to 0 get no variable (a smaller LP deep in the search).
        let mut zero = vec![false; self.edges.len()];
        for &(k, one) in fixed {
            zero[k] |= !one;
        }
        let x: Vec<Option<Var>> = zero.iter().map(|&z| (!z).then(|| p.var("x"))).collect();
        let term = |k: usize| x[k].map_or(Affine::constant(0.0), v);
        let mut out = vec![c(0.0); n];
        let mut inn = vec![c(0.0); n];
        for (k, &(i, j)) in self.edges.iter().enumerate() {
            let Some(xk) = x[k] else { continue };
            p.nonneg(v(xk));
            p.le(v(xk), c(1.0));
            p.minimize(&(v(xk) * self.edge_cost((i, j))));
            out[i] = std::mem::replace(&mut out[i], c(0.0)) + v(xk);
            inn[j] = std::mem::replace(&mut inn[j], c(0.0)) + v(xk);
        }
        for (o, i) in out.into_iter().zip(inn) {
            p.zero(o - 1.0);
            p.zero(i - 1.0);
        }
        for s in &self.cuts {
            let leaving = self
                .edges
                .iter()
                .enumerate()
                .filter(|(k, (i, j))| s[*i] && !s[*j] && x[*k].is_some())
                .fold(Affine::constant(0.0), |a, (k, _)| a + term(k));
            p.nonneg(leaving - 1.0);
        }
        for &(k, one) in fixed {
            if one {
                p.zero(term(k) - 1.0);
            }
        }
        p.set_accuracy(1e-9, 1e-9, 1e-10);
        match p.solve() {
            // Each edge's variable added its rows `x ≥ 0` and `x ≤ 1` first, in that order.
            Ok(sol) => {
                let mut row = 0;
                let mut point = Vec::with_capacity(x.len());
                let mut reduced = Vec::with_capacity(x.len());
                for xk in &x {
                    match xk {
                        Some(xk) => {
                            point.push(sol.get(*xk));
                            reduced.push(sol.duals[row]);
                            row += 2;
                        }
                        None => {
                            point.push(0.0);
                            reduced.push(0.0);
                        }
                    }
                }
                Ok(Some((point, sol.objective, reduced)))
            }
            Err(SolveError::Status {
                status: SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible,
                ..
            }) => Ok(None),
            Err(e) => Err(e),
        }
    }

    /// Node sets of violated subtour cuts at the LP point `x`.
    fn separate(&self, x: &[f64]) -> Vec<Vec<bool>> {
        let n = self.n;
        let mut w = vec![vec![0.0; n]; n];
        for (k, &(i, j)) in self.edges.iter().enumerate() {
            w[i][j] += x[k];
            w[j][i] += x[k];
        }
        // Components of the support graph.
        let mut comp = vec![usize::MAX; n];
        let mut count = 0;
        for s in 0..n {
            if comp[s] != usize::MAX {
                continue;
            }
            let mut stack = vec![s];
            comp[s] = count;
            while let Some(a) = stack.pop() {
                for b in 0..n {
                    if comp[b] == usize::MAX && w[a][b] > 1e-6 {
                        comp[b] = count;
                        stack.push(b);
                    }
                }
            }
            count += 1;
        }
        if count > 1 {
            return (0..count)
                .map(|k| comp.iter().map(|&ck| ck == k).collect())
                .collect();
        }
        let (value, side) = min_cut(&w);
        if value < 2.0 - 1e-6 {
            vec![side]
        } else {
            Vec::new()
        }
    }

    /// The LP with every violated cut added; `None` when infeasible.
    fn cut_loop(&mut self, fixed: &[(usize, bool)]) -> Result<Option<Relaxed>, SolveError> {
        loop {
            let Some((x, objective, reduced)) = self.relax(fixed)? else {
                return Ok(None);
            };
            let fresh: Vec<Vec<bool>> = self
                .separate(&x)
                .into_iter()
                .filter(|s| !self.cuts.contains(s))
                .collect();
            if fresh.is_empty() {
                return Ok(Some((x, objective, reduced)));
            }
            self.cuts.extend(fresh);
        }
    }
}

/// Stoer-Wagner global minimum cut of the symmetric weights `w`: its value and one side.
fn min_cut(w: &[Vec<f64>]) -> (f64, Vec<bool>) {
    let n = w.len();
    let mut w = w.to_vec();
    // members[v]: the original nodes merged into v.
    let mut members: Vec<Vec<usize>> = (0..n).map(|v| vec![v]).collect();
    let mut alive: Vec<usize> = (0..n).collect();
    let mut best = (f64::INFINITY, vec![false; n]);
    while alive.len() > 1 {
        let mut added = vec![false; n];
        let mut key = vec![0.0f64; n];
        let (mut prev, mut last) = (alive[0], alive[0]);
        for _ in 0..alive.len() {
            let next = *alive
                .iter()
                .filter(|&&u| !added[u])
                .max_by(|&&a, &&b| key[a].total_cmp(&key[b]).then(b.cmp(&a)))
                .expect("a node is left");
            added[next] = true;
            prev = last;
            last = next;
            for &u in &alive {
                if !added[u] {
                    key[u] += w[next][u];
                }
            }
        }
        let cut: f64 = alive
            .iter()
            .filter(|&&u| u != last)
            .map(|&u| w[last][u])
            .sum();
        if cut < best.0 {
            let mut side = vec![false; n];
            for &u in &members[last] {
                side[u] = true;
            }
            best = (cut, side);
        }
        // Merge `last` into `prev`.
        let moved = std::mem::take(&mut members[last]);
        members[prev].extend(moved);
        for &u in &alive {
            w[prev][u] += w[last][u];
            w[u][prev] = w[prev][u];
        }
        w[prev][prev] = 0.0;
        alive.retain(|&u| u != last);
    }
    best
}

/// The optimal open path 0 → n − 1 through every node of `cost`, proven within
/// [`TOLERANCE`], starting the search from the path `upper`.
pub fn solve(cost: &[Vec<f64>], upper: &[usize]) -> Result<Exact, SolveError> {
    let n = cost.len();
    if n <= 3 {
        let sequence: Vec<usize> = (0..n).collect();
        let cost_total = path_cost(cost, &sequence);
        return Ok(Exact {
            sequence,
            cost: cost_total,
            nodes: 0,
            cuts: 0,
        });
    }
    let t = n - 1;
    let mut edges = vec![(t, 0)];
    for i in 0..t {
        for j in 1..n {
            if i != j {
                edges.push((i, j));
            }
        }
    }
    let mut model = Model {
        cost,
        n,
        edges,
        cuts: Vec::new(),
    };
    let mut best = (upper.to_vec(), path_cost(cost, upper));
    // Reduced-cost fixing at the root: with the root LP's duals, every path that uses edge `k`
    // costs at least the LP's objective plus `k`'s reduced cost (LP duality; the objective is
    // lowered by its accuracy to stay a bound), so an edge for which that exceeds the best
    // path known cannot be in a cheaper path and leaves the model.
    let mut nodes = 1;
    if let Some((_, objective, reduced)) = model.cut_loop(&[])? {
        let bound = objective - objective.abs() * 1e-7;
        // Edge 0 is the closing edge t → 0, in every path.
        let keep: Vec<bool> = reduced
            .iter()
            .enumerate()
            .map(|(k, &r)| k == 0 || bound + r <= best.1)
            .collect();
        model.edges = model
            .edges
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(e, _)| *e)
            .collect();
    }
    let mut stack: Vec<Vec<(usize, bool)>> = vec![Vec::new()];
    while let Some(fixed) = stack.pop() {
        nodes += 1;
        let Some((x, bound, reduced)) = model.cut_loop(&fixed)? else {
            continue;
        };
        if bound >= best.1 * (1.0 - TOLERANCE) {
            continue;
        }
        // The same fixing within this node's subtree, by its own LP.
        let lifted = bound - bound.abs() * 1e-7;
        let mut is_fixed = vec![false; x.len()];
        for f in &fixed {
            is_fixed[f.0] = true;
        }
        let mut fixed = fixed;
        for (j, &r) in reduced.iter().enumerate() {
            if j > 0 && !is_fixed[j] && x[j] < 1e-6 && lifted + r > best.1 {
                fixed.push((j, false));
            }
        }
        let pick = (0..x.len())
            .filter(|&k| x[k] > 1e-6 && x[k] < 1.0 - 1e-6)
            .min_by(|&a, &b| (x[a] - 0.5).abs().total_cmp(&(x[b] - 0.5).abs()));
        match pick {
            None => {
                let sequence = walk(&model.edges, &x, n);
                let c = path_cost(cost, &sequence);
                if c < best.1 {
                    best = (sequence, c);
                }
            }
            Some(k) => {
                // Depth first, the side the LP leans to explored first (pushed last).
                let lean = x[k] >= 0.5;
                for one in [!lean, lean] {
                    let mut f = fixed.clone();
                    f.push((k, one));
                    stack.push(f);
                }
            }
        }
    }
    Ok(Exact {
        sequence: best.0,
        cost: best.1,
        nodes,
        cuts: model.cuts.len(),
    })
}

/// The path of an integral LP point.
fn walk(edges: &[(usize, usize)], x: &[f64], n: usize) -> Vec<usize> {
    let mut next = vec![usize::MAX; n];
    for (k, &(i, j)) in edges.iter().enumerate() {
        if x[k] > 0.5 {
            next[i] = j;
        }
    }
    let mut seq = vec![0];
    while *seq.last().expect("starts at 0") != n - 1 && seq.len() <= n {
        seq.push(next[*seq.last().expect("not empty")]);
    }
    seq
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hover::order::held_karp;
    use crate::hover::order::test_matrices::{Lcg, drift_matrix, random_matrix};

    #[test]
    fn branch_and_cut_equals_held_karp() {
        let mut rng = Lcg(23);
        for trial in 0..12 {
            let n = 5 + trial;
            let cost = random_matrix(&mut rng, n);
            let hk = path_cost(&cost, &held_karp(&cost));
            // From a poor path, from the optimum itself (where reduced-cost fixing removes every
            // edge it can) and from the optimum with two neighbours swapped (a near-optimal
            // bound, which a fixing that removes too much turns into the answer).
            let poor: Vec<usize> = (0..n).collect();
            let best = held_karp(&cost);
            let mut near = best.clone();
            near.swap(1, 2);
            for start in [poor, best, near] {
                let exact = solve(&cost, &start).unwrap();
                assert_eq!(exact.sequence.len(), n);
                assert!(
                    (exact.cost - hk).abs() <= 1e-6 * hk,
                    "trial {trial}: {} vs {hk}",
                    exact.cost
                );
                assert!((path_cost(&cost, &exact.sequence) - exact.cost).abs() <= 1e-9 * hk);
            }
        }
    }

    #[test]
    fn reduced_cost_fixing_keeps_the_optimum_of_fractional_relaxations() {
        // Geometric costs with a drift: root relaxations with fractional points, so the
        // search branches and the fixing acts at the root and inside the tree. Started from a
        // near-optimal path, a fixing that removed an edge of the optimum would return that
        // path instead.
        let mut rng = Lcg(7);
        let mut branched = 0;
        for trial in 0..10 {
            let n = 12 + trial % 5;
            let cost = drift_matrix(&mut rng, n);
            let best = held_karp(&cost);
            let hk = path_cost(&cost, &best);
            let mut near = best.clone();
            near.swap(1, 2);
            near.swap(n - 3, n - 2);
            let exact = solve(&cost, &near).unwrap();
            assert!(
                (exact.cost - hk).abs() <= 1e-6 * hk,
                "trial {trial}: {} vs {hk}",
                exact.cost
            );
            branched += usize::from(exact.nodes > 2);
        }
        assert!(branched >= 3, "only {branched} instances branched");
    }

    #[test]
    fn the_minimum_cut_of_two_joined_cliques_is_the_bridge() {
        let n = 6;
        let mut w = vec![vec![0.0; n]; n];
        for a in 0..n {
            for b in 0..n {
                if a != b && (a < 3) == (b < 3) {
                    w[a][b] = 1.0;
                }
            }
        }
        w[2][3] = 0.5;
        w[3][2] = 0.5;
        let (value, side) = min_cut(&w);
        assert!((value - 0.5).abs() < 1e-12);
        assert!(side[0] == side[1] && side[1] == side[2] && side[2] != side[3]);
    }
}
