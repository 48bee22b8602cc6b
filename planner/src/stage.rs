//! Stage optimization, the paper's Section IV: [`beams`] (P6, hovering beams for one slot).

pub mod beams;
pub mod flying;
pub mod hovering;
pub(crate) mod schedule;

pub use schedule::NeedMoreSlots;
pub mod usv;

/// Extra clearance (m) the planner keeps from every obstacle's safety circle, so that the
/// simulated hull's tracking error (a few decimetres) does not cross it.
pub const OBSTACLE_BUFFER: f64 = 0.5;

use crate::conic::{Affine, Problem, c, v};
use models::{Obstacle, Params};
use nalgebra::Vector2;

/// The current at the previous iterate `b0` (time `t`) to first order,
/// `v_w(b) ≈ v_w(b0) + J (b − b0)`, its Jacobian `J` by central differences.
pub(crate) struct LocalCurrent {
    /// Where the current is expanded.
    pub at: Vector2<f64>,
    /// `v_w(b0)`.
    pub velocity: Vector2<f64>,
    /// `∂v_w/∂b` at `b0`.
    pub jacobian: nalgebra::Matrix2<f64>,
}

impl LocalCurrent {
    /// The expansion of `current` at `b0` and time `t`.
    pub fn new(current: &dyn models::CurrentField, b0: &Vector2<f64>, t: f64) -> Self {
        let h = 1e-3;
        let dx = Vector2::new(h, 0.0);
        let dy = Vector2::new(0.0, h);
        let col = |d: Vector2<f64>| {
            (current.velocity_at(&(b0 + d), t) - current.velocity_at(&(b0 - d), t)) / (2.0 * h)
        };
        Self {
            at: *b0,
            velocity: current.velocity_at(b0, t),
            jacobian: nalgebra::Matrix2::from_columns(&[col(dx), col(dy)]),
        }
    }

    /// The current at `b0` held constant (zero Jacobian).
    pub fn fixed(current: &dyn models::CurrentField, b0: &Vector2<f64>, t: f64) -> Self {
        Self {
            at: *b0,
            velocity: current.velocity_at(b0, t),
            jacobian: nalgebra::Matrix2::zeros(),
        }
    }

    /// The first-order current at the affine position `b`.
    fn at_point(&self, b: &[Affine; 2]) -> [Affine; 2] {
        let j = &self.jacobian;
        let d = [b[0].clone() - self.at.x, b[1].clone() - self.at.y];
        [0, 1].map(|r| d[0].clone() * j[(r, 0)] + d[1].clone() * j[(r, 1)] + self.velocity[r])
    }
}

/// The USV's terms of one slot, shared by P4 and P7: the speed limit (p18h) on
/// `(b[n] − b[n−1]) / δ` and the energy `α δ ‖Δb/δ − v_w(b[n])‖²` of (h111) with the current
/// taken around the previous iterate ([`LocalCurrent`]: to first order in P4, a Gauss-Newton
/// model, convex and exact in value and slope there; constant in P7), scaled by `scale` into
/// the objective.
pub(crate) fn usv_slot_terms(
    pr: &mut Problem,
    params: &Params,
    prev: &[Affine; 2],
    cur: &[Affine; 2],
    water: &LocalCurrent,
    scale: f64,
) {
    let dt = params.slot;
    let vel = [
        (cur[0].clone() - prev[0].clone()) * (1.0 / dt),
        (cur[1].clone() - prev[1].clone()) * (1.0 / dt),
    ];
    pr.soc(vec![c(params.v_usv_max), vel[0].clone(), vel[1].clone()]);
    let w = water.at_point(cur);
    pr.minimize_square(params.alpha * dt * scale, &(vel[0].clone() - w[0].clone()));
    pr.minimize_square(params.alpha * dt * scale, &(vel[1].clone() - w[1].clone()));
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

#[cfg(test)]
mod tests {
    use super::*;
    use models::{Current, CurrentField};

    #[test]
    fn the_local_current_has_the_wave_fields_closed_form_jacobian() {
        let vw = 2.0;
        let current = Current::Wave { vw_max: vw };
        let b0 = Vector2::new(37.0, -12.0);
        let local = LocalCurrent::new(&current, &b0, 0.0);
        let (sx, cx) = (0.06 * b0.x).sin_cos();
        let (sy, cy) = (0.03 * b0.y).sin_cos();
        // v_x = vw (0.8 − 0.03 sin(0.06 x) cos(0.03 y)), v_y = −vw cos(0.06 x) cos(0.03 y).
        let exact = nalgebra::Matrix2::new(
            -vw * 0.03 * 0.06 * cx * cy,
            vw * 0.03 * 0.03 * sx * sy,
            vw * 0.06 * sx * cy,
            vw * 0.03 * cx * sy,
        );
        assert!((local.jacobian - exact).norm() < 1e-8, "{}", local.jacobian);
        assert_eq!(local.velocity, current.velocity_at(&b0, 0.0));
        // The model at a nearby affine point is first-order exact.
        let step = Vector2::new(0.3, -0.2);
        let b = b0 + step;
        let model = local.at_point(&[c(b.x), c(b.y)]);
        let truth = current.velocity_at(&b, 0.0);
        let err = Vector2::new(model[0].constant, model[1].constant) - truth;
        assert!(err.norm() < 1e-3 * step.norm(), "{err}");
        let fixed = LocalCurrent::fixed(&current, &b0, 0.0);
        assert_eq!(
            fixed.at_point(&[c(b.x), c(b.y)])[0].constant,
            local.velocity.x
        );
    }
}
