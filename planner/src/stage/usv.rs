//! The USV's trajectory while the UAV hovers, problem (P7) of the paper (Section IV-B-2).
//!
//! The UAV is fixed at its hover point; the USV moves from its position at the end of the flying
//! stage to the stage end point `b^h_e` (both fixed) over the hover slots. Objective: USV energy
//! (h111), the current at the previous iterate. Constraints: speed limits (p18h), obstacles
//! (p0-3, linearized half-planes with penalized slack), and the communication constraint
//! (hovercomcst).
//!
//! The paper linearizes (hovercomcst) around the previous iterate, (p3-11), with the beams fixed.
//! Here the same first-order information enters through its price: the beams are re-optimized
//! (P6) at every USV position anyway, so the constraint is always met, and what moving the USV
//! changes is the power P6 needs. By the envelope theorem that change is the dual of
//! (hovercomcst) times its gradient, [`super::beams::SlotBeams::usv_gradient`]; P7 adds this
//! linear term to the USV energy inside a trust region. The alternation in
//! [`super::hovering`] accepts a step only when the true P5 objective decreases.

use crate::conic::{Affine, Problem, SolveError, Var, c, v};
use models::{CurrentField, Obstacle, Params};
use nalgebra::Vector2;

/// Penalty (J per metre) on obstacle intrusion.
pub const PENALTY: f64 = super::flying::PENALTY;

/// Inputs of one P7 step.
pub struct UsvStep<'a> {
    /// Parameters.
    pub params: &'a Params,
    /// Current model.
    pub current: &'a dyn CurrentField,
    /// Obstacles.
    pub obstacles: &'a [Obstacle],
    /// USV positions, `slots + 1` of them (index 0 and the last are fixed).
    pub path: &'a [Vector2<f64>],
    /// `∂(radio power)/∂b` per slot `1..=slots` (W/m); the last is unused (fixed point).
    pub price: &'a [Vector2<f64>],
    /// Trust-region radius (m).
    pub radius: f64,
    /// Mission time of slot 1 (s).
    pub start_time: f64,
}

impl UsvStep<'_> {
    /// Solves the P7 subproblem; returns the new path (same length, same fixed ends).
    pub fn solve(&self) -> Result<Vec<Vector2<f64>>, SolveError> {
        let p = self.params;
        let dt = p.slot;
        let n_slots = self.path.len() - 1;
        let scale = 1e-3;
        let mut pr = Problem::new();
        let mut b: Vec<[Affine; 2]> = Vec::with_capacity(n_slots + 1);
        let mut vars: Vec<[Var; 2]> = Vec::new();
        for (i, x) in self.path.iter().enumerate() {
            if i == 0 || i == n_slots {
                b.push([c(x.x), c(x.y)]);
            } else {
                let bb: [Var; 2] = pr.vars("b", 2).try_into().unwrap();
                b.push([v(bb[0]), v(bb[1])]);
                vars.push(bb);
                // Trust region around the previous iterate.
                pr.soc(vec![c(self.radius), v(bb[0]) - x.x, v(bb[1]) - x.y]);
                // Price of the radio power: ∂P/∂b · b (constant dropped).
                let g = self.price[i - 1];
                pr.minimize(&((v(bb[0]) * g.x + v(bb[1]) * g.y) * (dt * scale)));
                // Only the obstacles reachable within the trust region.
                let anchors = [(*x, self.radius)];
                let near = self
                    .obstacles
                    .iter()
                    .filter(|o| super::within_reach(o, &anchors));
                super::keep_out(&mut pr, &b[i], x, near, PENALTY * scale);
            }
        }
        for n in 1..=n_slots {
            let t = self.start_time + (n - 1) as f64 * dt;
            // The current fixed at the previous iterate (the paper's P7). Its first-order
            // model, which P4 uses, made k32 2.4 kJ worse here: the trust region is small and
            // the radio price dominates the step.
            let w = super::LocalCurrent::fixed(self.current, &self.path[n], t);
            super::usv_slot_terms(&mut pr, p, &b[n - 1], &b[n], &w, scale);
        }
        if vars.is_empty() {
            return Ok(self.path.to_vec());
        }
        let sol = pr.solve()?;
        let mut out = self.path.to_vec();
        for (i, bb) in vars.iter().enumerate() {
            out[i + 1] = Vector2::new(sol.get(bb[0]), sol.get(bb[1]));
        }
        Ok(out)
    }
}
