//! The MTZ mixed-integer program of the paper's Appendix A, solved by branch and bound over
//! Clarabel LP relaxations. It is the independent reference for [`super::order::held_karp`]:
//! both must give the same optimal open path on the same cost matrix. Practical for small
//! instances (about eight nodes); the planner itself uses Held-Karp.
//!
//! Variables `x_ij ∈ {0, 1}` (edge i → j used) and `u_i` (visit rank). Constraints (tsp1)–(tsp5):
//! one edge leaves the start and none enters it; one enters the end and none leaves it; every
//! other node has one edge in and one out; `u_s = 0`, `1 ≤ u_i ≤ n − 1`, and
//! `u_i − u_j + (n − 1) x_ij ≤ n − 2` for `i ≠ t`, `j ≠ s`, `i ≠ j` (no subtours).

use crate::conic::{Problem, SolveError, Var, c, v};
use clarabel::solver::SolverStatus;

/// Optimal open path 0 → n−1 through every node, and its cost.
pub fn solve_mtz(cost: &[Vec<f64>]) -> Result<(Vec<usize>, f64), SolveError> {
    let n = cost.len();
    let mut best: Option<(Vec<usize>, f64)> = None;
    let mut fixed: Vec<(usize, usize, bool)> = Vec::new();
    branch(cost, n, &mut fixed, &mut best)?;
    Ok(best.expect("a complete graph always has a Hamiltonian path"))
}

fn branch(
    cost: &[Vec<f64>],
    n: usize,
    fixed: &mut Vec<(usize, usize, bool)>,
    best: &mut Option<(Vec<usize>, f64)>,
) -> Result<(), SolveError> {
    let Some((x, bound)) = relaxation(cost, n, fixed)? else {
        return Ok(()); // infeasible branch
    };
    if best
        .as_ref()
        .is_some_and(|(_, b)| bound >= *b - 1e-7 * b.abs().max(1.0))
    {
        return Ok(());
    }
    // Most fractional edge.
    let mut pick: Option<(usize, usize, f64)> = None;
    for i in 0..n {
        for j in 0..n {
            if i != j {
                let f = (x[i][j] - 0.5).abs();
                if x[i][j] > 1e-6 && x[i][j] < 1.0 - 1e-6 && pick.is_none_or(|(_, _, g)| f < g) {
                    pick = Some((i, j, f));
                }
            }
        }
    }
    match pick {
        None => {
            let path = walk(&x, n);
            let cost_total = path.windows(2).map(|w| cost[w[0]][w[1]]).sum::<f64>();
            if best.as_ref().is_none_or(|(_, b)| cost_total < *b) {
                *best = Some((path, cost_total));
            }
        }
        Some((i, j, _)) => {
            for value in [true, false] {
                fixed.push((i, j, value));
                branch(cost, n, fixed, best)?;
                fixed.pop();
            }
        }
    }
    Ok(())
}

fn walk(x: &[Vec<f64>], n: usize) -> Vec<usize> {
    let mut path = vec![0];
    let mut here = 0;
    while here != n - 1 && path.len() <= n {
        here = (0..n)
            .find(|&j| j != here && x[here][j] > 0.5)
            .unwrap_or(n - 1);
        path.push(here);
    }
    path
}

type Relaxed = Option<(Vec<Vec<f64>>, f64)>;

/// LP relaxation with some edges fixed; `None` when infeasible.
fn relaxation(
    cost: &[Vec<f64>],
    n: usize,
    fixed: &[(usize, usize, bool)],
) -> Result<Relaxed, SolveError> {
    let (s, t) = (0, n - 1);
    let mut p = Problem::new();
    let mut x: Vec<Vec<Option<Var>>> = vec![vec![None; n]; n];
    for i in 0..n {
        for j in 0..n {
            if i != j {
                let var = p.var("x");
                p.nonneg(v(var));
                p.le(v(var), c(1.0));
                p.minimize(&(v(var) * cost[i][j]));
                x[i][j] = Some(var);
            }
        }
    }
    let u = p.vars("u", n);
    let out = |i: usize| {
        (0..n)
            .filter(|&j| j != i)
            .map(|j| v(x[i][j].unwrap()))
            .fold(c(0.0), |a, b| a + b)
    };
    let inn = |j: usize| {
        (0..n)
            .filter(|&i| i != j)
            .map(|i| v(x[i][j].unwrap()))
            .fold(c(0.0), |a, b| a + b)
    };
    p.zero(out(s) - 1.0); // (tsp1)
    p.zero(inn(s));
    p.zero(out(t)); // (tsp2)
    p.zero(inn(t) - 1.0);
    for k in (0..n).filter(|&k| k != s && k != t) {
        p.zero(inn(k) - 1.0); // (tsp3)
        p.zero(out(k) - 1.0);
    }
    p.zero(v(u[s])); // (tsp4)
    for i in (0..n).filter(|&i| i != s) {
        p.nonneg(v(u[i]) - 1.0);
        p.le(v(u[i]), c((n - 1) as f64));
    }
    for i in (0..n).filter(|&i| i != t) {
        for j in (0..n).filter(|&j| j != s && j != i) {
            // (tsp5)
            p.le(
                v(u[i]) - v(u[j]) + v(x[i][j].unwrap()) * (n - 1) as f64,
                c((n - 2) as f64),
            );
        }
    }
    for &(i, j, one) in fixed {
        p.zero(v(x[i][j].unwrap()) - if one { 1.0 } else { 0.0 });
    }
    match p.solve() {
        Ok(sol) => {
            let vals = (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| x[i][j].map_or(0.0, |var| sol.get(var)))
                        .collect()
                })
                .collect();
            Ok(Some((vals, sol.objective)))
        }
        Err(SolveError::Status {
            status: SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible,
            ..
        }) => Ok(None),
        Err(e) => Err(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hover::order::{held_karp, path_cost};

    #[test]
    fn mtz_milp_equals_held_karp() {
        let mut state = 17u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for trial in 0..24 {
            let n = 3 + trial % 5; // 3..=7 nodes
            let cost: Vec<Vec<f64>> = (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| if i == j { 0.0 } else { 1.0 + 50.0 * next() })
                        .collect()
                })
                .collect();
            let (path, milp) = solve_mtz(&cost).unwrap();
            let hk = path_cost(&cost, &held_karp(&cost));
            assert!(
                (milp - hk).abs() < 1e-6 * hk,
                "trial {trial}: MILP {milp} vs Held-Karp {hk}"
            );
            assert!((path_cost(&cost, &path) - milp).abs() < 1e-9);
            assert_eq!(path.len(), n);
        }
    }
}
