//! The successive-convex-approximation loop shared by P3, P4 and P7.
//!
//! Each iteration solves a convex subproblem built around the current point, then accepts the
//! step through a backtracking line search on the *true* merit function (the energy evaluated
//! with the models, plus exact penalties for any constraint the subproblem softens). Because
//! every subproblem's feasible set is an inner approximation that contains the current point,
//! every blend of the two points is feasible; so the merit never increases. The loop stops when
//! the relative change is below ε, when no step lowers the merit, or at an iteration cap, and
//! reports which.

use crate::conic::SolveError;
use clarabel::solver::SolverStatus;
use serde::Serialize;

/// Why an SCA loop stopped.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "reason", rename_all = "kebab-case")]
pub enum StopReason {
    /// Relative objective change below ε.
    Converged {
        /// The last relative change.
        change: f64,
    },
    /// No step along the SCA direction lowered the true objective (a stationary point).
    NoDescent,
    /// The iteration cap was reached.
    IterationCap,
    /// A later subproblem failed numerically; the last accepted (feasible) iterate is kept.
    SolverStalled {
        /// Iteration whose subproblem failed.
        iteration: usize,
        /// Clarabel's status.
        status: String,
    },
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StopReason::Converged { change } => write!(f, "converged (change {change:.1e})"),
            StopReason::NoDescent => write!(f, "stationary (no descent)"),
            StopReason::IterationCap => write!(f, "iteration cap"),
            StopReason::SolverStalled { iteration, status } => {
                write!(
                    f,
                    "solver stalled at iteration {iteration} ({status}); previous iterate kept"
                )
            }
        }
    }
}

/// Report of an SCA loop.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScaReport {
    /// Iterations run (subproblems solved).
    pub iterations: usize,
    /// Why it stopped.
    pub stop: StopReason,
    /// True merit at the start and after every accepted step.
    pub objective_history: Vec<f64>,
}

/// Runs the loop. `step` builds and solves the subproblem around a point (given the iteration
/// number); `blend(a, b, λ)` is `a + λ (b − a)`.
pub fn run<X: Clone>(
    x0: X,
    epsilon: f64,
    max_iterations: usize,
    merit: impl Fn(&X) -> f64,
    mut step: impl FnMut(&X, usize) -> Result<X, SolveError>,
    blend: impl Fn(&X, &X, f64) -> X,
) -> Result<(X, ScaReport), (usize, SolveError)> {
    let mut x = x0;
    let mut j = merit(&x);
    let mut history = vec![j];
    for iteration in 1..=max_iterations {
        let candidate = match step(&x, iteration) {
            Ok(c) => c,
            // The first subproblem must solve; a later numerical failure (not infeasibility:
            // every subproblem contains the current feasible point) keeps the last iterate and
            // says so.
            Err(SolveError::Status { status, .. })
                if iteration > 1
                    && matches!(
                        status,
                        SolverStatus::InsufficientProgress
                            | SolverStatus::NumericalError
                            | SolverStatus::MaxIterations
                    ) =>
            {
                let stop = StopReason::SolverStalled {
                    iteration,
                    status: format!("{status:?}"),
                };
                return Ok((
                    x,
                    ScaReport {
                        iterations: iteration,
                        stop,
                        objective_history: history,
                    },
                ));
            }
            Err(e) => return Err((iteration, e)),
        };
        let mut accepted = None;
        let mut lambda = 1.0;
        while lambda >= 1.0 / 64.0 {
            let trial = if lambda == 1.0 {
                candidate.clone()
            } else {
                blend(&x, &candidate, lambda)
            };
            let jt = merit(&trial);
            if jt <= j {
                accepted = Some((trial, jt));
                break;
            }
            lambda /= 2.0;
        }
        let Some((next, jn)) = accepted else {
            let report = ScaReport {
                iterations: iteration,
                stop: StopReason::NoDescent,
                objective_history: history,
            };
            return Ok((x, report));
        };
        let change = (j - jn) / j.abs().max(1e-12);
        x = next;
        j = jn;
        history.push(j);
        if change < epsilon {
            let report = ScaReport {
                iterations: iteration,
                stop: StopReason::Converged { change },
                objective_history: history,
            };
            return Ok((x, report));
        }
    }
    Ok((
        x,
        ScaReport {
            iterations: max_iterations,
            stop: StopReason::IterationCap,
            objective_history: history,
        },
    ))
}

/// `a + λ (b − a)` for vectors of points.
pub fn blend_points(
    a: &[nalgebra::Vector2<f64>],
    b: &[nalgebra::Vector2<f64>],
    lambda: f64,
) -> Vec<nalgebra::Vector2<f64>> {
    a.iter().zip(b).map(|(x, y)| x + (y - x) * lambda).collect()
}
