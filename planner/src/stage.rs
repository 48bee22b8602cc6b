//! Stage optimization, the paper's Section IV: [`beams`] (P6, hovering beams for one slot).

pub mod beams;
pub mod flying;
pub mod hovering;
pub mod schedule;
pub mod usv;

/// Extra clearance (m) the planner keeps from every obstacle's safety circle, so that the
/// simulated hull's tracking error (a few decimetres) does not cross it.
pub const OBSTACLE_BUFFER: f64 = 0.5;

use crate::conic::{Affine, Problem, c, v};
use models::{Obstacle, Params};
use nalgebra::Vector2;

/// The USV's terms of one slot, shared by P4 and P7: the speed limit (p18h) on
/// `(b[n] − b[n−1]) / δ` and the energy `α δ ‖Δb/δ − v_w‖²` of (h111) with the current `water`
/// fixed (at the previous iterate), scaled by `scale` into the objective.
pub(crate) fn usv_slot_terms(
    pr: &mut Problem,
    params: &Params,
    prev: &[Affine; 2],
    cur: &[Affine; 2],
    water: &Vector2<f64>,
    scale: f64,
) {
    let dt = params.slot;
    let vel = [
        (cur[0].clone() - prev[0].clone()) * (1.0 / dt),
        (cur[1].clone() - prev[1].clone()) * (1.0 / dt),
    ];
    pr.soc(vec![c(params.v_usv_max), vel[0].clone(), vel[1].clone()]);
    pr.minimize_square(params.alpha * dt * scale, &(vel[0].clone() - water.x));
    pr.minimize_square(params.alpha * dt * scale, &(vel[1].clone() - water.y));
}

/// Whether a USV position within `reach` (m) of every one of `anchors` (center, reach) can
/// come closer to obstacle `o` than its keep-out radius (safety circle plus
/// [`OBSTACLE_BUFFER`]): if not, its keep-out constraint can never bind and is left out.
pub(crate) fn within_reach(o: &Obstacle, anchors: &[(Vector2<f64>, f64)]) -> bool {
    anchors
        .iter()
        .all(|(a, reach)| (o.center - a).norm() - (o.radius + OBSTACLE_BUFFER) <= *reach)
}

/// The obstacle keep-out (p0-3) of one USV position, shared by P4 and P7: each circle's
/// supporting half-plane at the previous iterate `around`, `n̂ · (b − o) ≥ r + buffer − slack`,
/// with the slack penalized by `penalty` (scaled by `scale`) so that a start inside an obstacle
/// still gives a solvable problem. Callers pass only the obstacles the position can reach
/// (see [`within_reach`]): a half-plane of an unreachable circle only shrinks the subproblem.
pub(crate) fn keep_out<'a>(
    pr: &mut Problem,
    b: &[Affine; 2],
    around: &Vector2<f64>,
    obstacles: impl IntoIterator<Item = &'a Obstacle>,
    penalty: f64,
) {
    for o in obstacles {
        let d = around - o.center;
        let n = if d.norm() > 1e-9 {
            d / d.norm()
        } else {
            Vector2::new(1.0, 0.0)
        };
        let slack = pr.var("obstacle_slack");
        pr.nonneg(v(slack));
        pr.nonneg(
            b[0].clone() * n.x + b[1].clone() * n.y
                - (n.x * o.center.x + n.y * o.center.y)
                - (o.radius + OBSTACLE_BUFFER)
                + v(slack),
        );
        pr.minimize(&(v(slack) * penalty));
    }
}
