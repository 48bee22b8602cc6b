//! Flying-stage optimization, problem (P4) of the paper (Section IV-A).
//!
//! Between two hover points the UAV flies from `q_{e−1}` to `q_e` and the USV from `b^h_{e−1}` to
//! `b^f_e` in `N_f` slots (all four end points and `N_f` fixed by the hover plan). In flying mode
//! the UAV only communicates, so the MRT beam is optimal (Section IV-A; tested in `models`) and
//! only its power `p_c[n]` remains. Variables: `q[n]`, `b[n]`, `p_c[n]`. Objective: the team's
//! energy, UAV propulsion (fly11) + radiated `p_c[n]` + USV (h111).
//!
//! The paper calls P4 convex; it is not (`docs/model.md` §23). Here:
//! * the rate constraint (p0-1) with MRT is `d[n]⁴ ≤ K p_c[n]`, i.e. `‖q − b‖² + H² ≤ sqrt(K p_c)`
//!   with `K = ρ ρ0² M / (σ_c² (2^Γ_c − 1))`: convex as written (a convex function below a concave
//!   one), exact, no approximation;
//! * the induced-power term uses the paper's ξ trick (xi2)–(hov7): `U1 ξ[n]` with
//!   `1/ξ² ≤ ξ² + ‖v[n]‖²/v0²`, the right-hand side replaced by its first-order lower bound at the
//!   previous iterate (`ξ² g ≥ 1`), the parasite term `‖v‖³` by two rotated second-order
//!   cones (`conic::Problem::cube_le`);
//! * the current is taken to first order around the previous iterate's USV positions,
//!   `v_w(b) ≈ v_w(b⁰) + J(b⁰)(b − b⁰)` (a Gauss-Newton model of (h111): still a convex
//!   quadratic, exact in value and slope at `b⁰`). Holding it constant instead, as the paper
//!   does, ended 0.1–1 kJ higher on every built-in scenario and generated layout measured;
//! * the obstacle keep-out (p0-3) is linearized around the previous iterate (supporting
//!   half-planes), softened by slacks with an exact penalty so that a start that crosses an
//!   obstacle still gives a solvable problem; the penalty drives the slacks to zero. A slot
//!   gets only the obstacles the USV can reach by then from the stage's fixed ends at
//!   `v_usv_max`;
//! * speed limits (p18h) are second-order cones.
//!
//! The shared SCA loop (the crate-private `sca` module) accepts steps by line search on the
//! true energy plus the exact penalties, so the merit never increases.

use crate::conic::{Problem, SolveError, Var, c, v};
use crate::sca::{ScaReport, blend_points};
use models::thresholds::comm_power_for_distance;
use models::uav_power::{induced_factor, parasite_coefficient, uav_propulsion_power};
use models::usv_energy::usv_slot_energy;
use models::{CurrentField, Obstacle, Params};
use nalgebra::Vector2;

/// Penalty (J per metre) on obstacle intrusion and (J per watt) on power above the budget in
/// the merit function.
pub const PENALTY: f64 = 1e5;

/// Widest loop (m) of a loitering start ([`FlyingStage::loitering_initial`]) on a long leg.
/// Three loops over a long slow leg are hundreds of metres wide, far from the USV, and the SCA
/// took an iteration per few tens of metres to pull them in (measured: a 3 m/s leg of 400
/// slots in 9 iterations, 100 slots in 3).
pub const LOOP_RADIUS: f64 = 40.0;

/// Largest number of SCA iterations of P4.
pub const MAX_ITERATIONS: usize = 30;

/// Relative gap and feasibility tolerance of each P4 subproblem (the KKT regularization a
/// hundredth of it).
pub const ACCURACY: f64 = 1e-8;

/// One flying stage.
pub struct FlyingStage<'a> {
    /// Parameters.
    pub params: &'a Params,
    /// Current model.
    pub current: &'a dyn CurrentField,
    /// Obstacles.
    pub obstacles: &'a [Obstacle],
    /// UAV at the stage start (slot 0 of the stage).
    pub uav_from: Vector2<f64>,
    /// UAV at the last slot.
    pub uav_to: Vector2<f64>,
    /// USV at the stage start.
    pub usv_from: Vector2<f64>,
    /// USV at the last slot.
    pub usv_to: Vector2<f64>,
    /// Number of slots `N_f ≥ 1`.
    pub slots: usize,
    /// Mission time at the stage start (s), for time-varying currents.
    pub start_time: f64,
    /// SCA iteration cap ([`MAX_ITERATIONS`] when planning; fewer in the in-loop replanner).
    pub max_iterations: usize,
    /// Speed cap of the last slot (m/s), and `k` times it on the `k`-th slot from the end, so
    /// that a vehicle with finite acceleration can stop at the hover point; `None` (the paper's
    /// model) leaves only `v_uav_max`.
    pub terminal_speed: Option<f64>,
    /// Keep the UAV on its initial path (the leader-follower baseline: the UAV's trajectory is
    /// planned first, the USV follows it).
    pub fixed_uav: bool,
}

/// Trajectories of a flying stage: `slots + 1` points each (index 0 = stage start).
#[derive(Debug, Clone, PartialEq)]
pub struct FlyingTrajectory {
    /// UAV horizontal positions.
    pub uav: Vec<Vector2<f64>>,
    /// USV positions.
    pub usv: Vec<Vector2<f64>>,
}

/// Solution of P4.
#[derive(Debug, Clone, PartialEq)]
pub struct FlyingSolution {
    /// The trajectories.
    pub trajectory: FlyingTrajectory,
    /// Communication power per slot (W), the least that meets Γ_c at the slot's distance.
    pub comm_power: Vec<f64>,
    /// SCA report.
    pub report: ScaReport,
}

impl FlyingStage<'_> {
    /// Energy of the stage (J) with the least communication power for each slot, plus exact
    /// penalties for obstacle intrusion and power above `p_max`.
    pub fn merit(&self, x: &FlyingTrajectory) -> f64 {
        let p = self.params;
        let mut total = 0.0;
        for n in 1..=self.slots {
            let speed = (x.uav[n] - x.uav[n - 1]).norm() / p.slot;
            let t = self.start_time + (n - 1) as f64 * p.slot;
            let d = ((x.uav[n] - x.usv[n]).norm_squared() + p.altitude.powi(2)).sqrt();
            let pc = comm_power_for_distance(p, d);
            total += p.slot * (uav_propulsion_power(p, speed) + pc);
            total += usv_slot_energy(p, self.current, &x.usv[n - 1], &x.usv[n], t);
            total += PENALTY * p.slot * (pc - p.p_max).max(0.0);
            for o in self.obstacles {
                total += PENALTY * (-o.clearance(&x.usv[n])).max(0.0);
            }
        }
        total
    }

    /// Straight lines at constant speed, the USV pushed around obstacles it would cross (the
    /// UAV shifted with it so that their offset, hence the link, is unchanged).
    pub fn initial(&self) -> FlyingTrajectory {
        let n = self.slots;
        let mut uav = Vec::with_capacity(n + 1);
        let mut usv = Vec::with_capacity(n + 1);
        for i in 0..=n {
            let s = i as f64 / n as f64;
            let mut b = self.usv_from + (self.usv_to - self.usv_from) * s;
            let mut q = self.uav_from + (self.uav_to - self.uav_from) * s;
            if i > 0 && i < n {
                for o in self.obstacles {
                    if o.clearance(&b) < 0.0 {
                        let d = b - o.center;
                        let dir = if d.norm() > 1e-9 {
                            d / d.norm()
                        } else {
                            let t = self.usv_to - self.usv_from;
                            Vector2::new(-t.y, t.x).normalize()
                        };
                        let shift = o.center + dir * (o.radius + 1.0) - b;
                        b += shift;
                        if !self.fixed_uav {
                            q += shift;
                        }
                    }
                }
            }
            uav.push(q);
            usv.push(b);
        }
        FlyingTrajectory { uav, usv }
    }

    /// [`FlyingStage::initial`], or, when the UAV's straight leg is slower than its
    /// least-power speed `v_mp` (hovering costs more than cruising), the same with one to three
    /// loops added to the UAV's path so that it flies at about `v_mp`: the optimum loiters
    /// (measured: a 39 m leg of 36 slots is flown at 10 m/s), and from a straight line the SCA
    /// finds that only a few degrees of turn per iteration (10 iterations on a 28-slot leg, 3
    /// from this start). The loops bulge toward the USV's path and close on themselves, so the
    /// stage ends are kept; of the loop counts, both turning senses and the straight line, the
    /// start of least merit is used.
    pub fn loitering_initial(&self) -> FlyingTrajectory {
        let straight = self.initial();
        if self.fixed_uav || self.slots < 4 {
            return straight;
        }
        let p = self.params;
        let t = self.slots as f64 * p.slot;
        let d = (self.uav_to - self.uav_from).norm();
        let v_mp = (1..=400)
            .map(|i| p.v_uav_max * i as f64 / 400.0)
            .min_by(|a, b| uav_propulsion_power(p, *a).total_cmp(&uav_propulsion_power(p, *b)))
            .unwrap_or(p.v_uav_max);
        let extra = (v_mp * t).powi(2) - d * d;
        if extra <= 0.0 {
            return straight;
        }
        let mid = |x: &[Vector2<f64>]| x[x.len() / 2];
        let toward = mid(&straight.usv) - mid(&straight.uav);
        let dir = if toward.norm() > 1e-6 {
            toward / toward.norm()
        } else {
            let l = self.uav_to - self.uav_from;
            if l.norm() > 1e-9 {
                Vector2::new(-l.y, l.x) / l.norm()
            } else {
                Vector2::new(1.0, 0.0)
            }
        };
        let perp = Vector2::new(-dir.y, dir.x);
        let mut best = (self.merit(&straight), straight.clone());
        // One to three loops (smaller ones stay closer to the USV), either way round; on a
        // long leg, where three loops would be wider than LOOP_RADIUS, also as many loops as
        // keep each that wide or half as wide.
        let radius_of = |loops: usize| extra.sqrt() / (std::f64::consts::TAU * loops as f64);
        let mut counts = vec![1, 2, 3];
        if radius_of(3) > LOOP_RADIUS {
            for r in [LOOP_RADIUS, 0.5 * LOOP_RADIUS] {
                let loops = (extra.sqrt() / (std::f64::consts::TAU * r)).ceil() as usize;
                if loops > 3 && loops < self.slots / 2 && !counts.contains(&loops) {
                    counts.push(loops);
                }
            }
        }
        for loops in counts {
            let radius = radius_of(loops);
            for sense in [1.0, -1.0] {
                let mut x = straight.clone();
                for i in 1..self.slots {
                    let a = std::f64::consts::TAU * (loops * i) as f64 / self.slots as f64;
                    x.uav[i] += (dir * (1.0 - a.cos()) + perp * (sense * a.sin())) * radius;
                }
                let m = self.merit(&x);
                if m < best.0 {
                    best = (m, x);
                }
            }
        }
        best.1
    }

    fn subproblem(&self, x: &FlyingTrajectory) -> Result<FlyingTrajectory, SolveError> {
        let p = self.params;
        let n_slots = self.slots;
        let dt = p.slot;
        let scale = 1e-3;
        let mut pr = Problem::new();
        // Interior points are variables; the stage ends are fixed.
        let mut q: Vec<[crate::conic::Affine; 2]> = Vec::with_capacity(n_slots + 1);
        let mut b: Vec<[crate::conic::Affine; 2]> = Vec::with_capacity(n_slots + 1);
        let mut qv: Vec<[Var; 2]> = Vec::new();
        let mut bv: Vec<[Var; 2]> = Vec::new();
        for i in 0..=n_slots {
            if i == 0 || i == n_slots {
                q.push([c(x.uav[i].x), c(x.uav[i].y)]);
                b.push([c(x.usv[i].x), c(x.usv[i].y)]);
            } else {
                let qq: [Var; 2] = pr.vars("q", 2).try_into().unwrap();
                let bb: [Var; 2] = pr.vars("b", 2).try_into().unwrap();
                if self.fixed_uav {
                    pr.zero(v(qq[0]) - x.uav[i].x);
                    pr.zero(v(qq[1]) - x.uav[i].y);
                }
                q.push([v(qq[0]), v(qq[1])]);
                b.push([v(bb[0]), v(bb[1])]);
                qv.push(qq);
                bv.push(bb);
            }
        }
        let k_comm = 1.0 / comm_power_for_distance(p, 1.0); // d⁴ ≤ K p
        let sqrt_k = k_comm.sqrt();
        let h2 = p.altitude.powi(2);
        let u_quad = 3.0 * p.u0 / (p.u_tip * p.u_tip);
        let c3 = parasite_coefficient(p);
        for n in 1..=n_slots {
            let t = self.start_time + (n - 1) as f64 * dt;
            // UAV velocity v[n] = (q[n] − q[n−1]) / δ, affine.
            let vel = [
                (q[n][0].clone() - q[n - 1][0].clone()) * (1.0 / dt),
                (q[n][1].clone() - q[n - 1][1].clone()) * (1.0 / dt),
            ];
            let speed = pr.var("speed");
            pr.soc(vec![v(speed), vel[0].clone(), vel[1].clone()]);
            pr.le(v(speed), c(p.v_uav_max)); // (p18h)
            // Arrival ramp: the k-th slot from the end at most k times the terminal speed, so
            // that a vehicle with finite acceleration slows down on the way in rather than
            // turning hard in the last slot.
            if let Some(vt) = self.terminal_speed {
                let cap = vt * (n_slots - n + 1) as f64;
                if cap < p.v_uav_max {
                    pr.le(v(speed), c(cap));
                }
            }
            let cube = pr.var("speed_cubed");
            pr.cube_le(v(speed), v(cube), c(1.0)); // speed³ ≤ cube
            // ξ trick: ξ² g ≥ 1 with g the lower bound of ξ² + ‖v‖²/v0² at the previous iterate.
            let v0 = (x.uav[n] - x.uav[n - 1]) / dt;
            let xi0 = induced_factor(p, v0.norm());
            let xi = pr.var("xi");
            let g = v(xi) * (2.0 * xi0) - xi0 * xi0
                + (vel[0].clone() * (2.0 * v0.x) + vel[1].clone() * (2.0 * v0.y)
                    - v0.norm_squared())
                    * (1.0 / (p.v0 * p.v0));
            pr.cube_le(c(1.0), g, v(xi)); // 1 ≤ g ξ²
            pr.minimize(&((v(cube) * c3 + v(xi) * p.u1) * (dt * scale)));
            pr.minimize_square(u_quad * dt * scale, &vel[0]);
            pr.minimize_square(u_quad * dt * scale, &vel[1]);
            // Communication power p_c = s²: ‖q − b‖² + H² ≤ sqrt(K) s, s ≤ sqrt(p_max) (p0-1),
            // (p0-8); s² enters the objective directly.
            let s = pr.var("sqrt_p_c");
            pr.le(v(s), c(p.p_max.sqrt()));
            let off = [
                q[n][0].clone() - b[n][0].clone(),
                q[n][1].clone() - b[n][1].clone(),
            ];
            // Divided through by sqrt(K) (about 1e4 m²/√W): with those coefficients in the
            // cone Clarabel took 40-65 iterations per solve, about 15-30 without.
            let l = sqrt_k.sqrt();
            let off: Vec<_> = off.iter().map(|e| e.clone() * (1.0 / l)).collect();
            pr.rotated_soc(v(s) - h2 / sqrt_k, c(1.0), off);
            pr.minimize_square(dt * scale, &v(s));
            // USV: speed limit and energy α ‖Δb/δ − v_w(b^κ[n])‖² δ (h111).
            let w = super::LocalCurrent::new(self.current, &x.usv[n], t);
            super::usv_slot_terms(&mut pr, p, &b[n - 1], &b[n], &w, scale);
            // Obstacles (p0-3), linearized with penalized slack.
            // Only the obstacles the USV can reach by slot n from the stage's fixed ends.
            if n < n_slots {
                let reach = p.v_usv_max * dt;
                let anchors = [
                    (self.usv_from, reach * n as f64),
                    (self.usv_to, reach * (n_slots - n) as f64),
                ];
                let near = self
                    .obstacles
                    .iter()
                    .filter(|o| super::within_reach(o, &anchors));
                super::keep_out(&mut pr, &b[n], &x.usv[n], near, PENALTY * scale);
            }
        }
        // The SCA's line search compares true energies that differ by a few joules at the
        // tail, so the subproblem is solved tighter than the default (measured on 11 layouts and
        // the built-ins: lower energies on nearly all, and with the rate cone normalized no more
        // interior-point iterations).
        pr.set_accuracy(ACCURACY, ACCURACY, 1e-2 * ACCURACY);
        let sol = pr.solve()?;
        let mut out = x.clone();
        for (i, (qq, bb)) in qv.iter().zip(&bv).enumerate() {
            out.uav[i + 1] = Vector2::new(sol.get(qq[0]), sol.get(qq[1]));
            out.usv[i + 1] = Vector2::new(sol.get(bb[0]), sol.get(bb[1]));
        }
        Ok(out)
    }

    /// Solves P4 from `initial` (or [`FlyingStage::loitering_initial`]).
    pub fn solve(
        &self,
        initial: Option<FlyingTrajectory>,
    ) -> Result<FlyingSolution, (usize, SolveError)> {
        let x0 = initial.unwrap_or_else(|| self.loitering_initial());
        let (x, report) = crate::sca::run(
            x0,
            self.params.epsilon,
            self.max_iterations,
            |x| self.merit(x),
            |x, _| self.subproblem(x),
            |a, b, l| FlyingTrajectory {
                uav: blend_points(&a.uav, &b.uav, l),
                usv: blend_points(&a.usv, &b.usv, l),
            },
        )?;
        let p = self.params;
        let comm_power = (1..=self.slots)
            .map(|n| {
                let d = ((x.uav[n] - x.usv[n]).norm_squared() + p.altitude.powi(2)).sqrt();
                comm_power_for_distance(p, d)
            })
            .collect();
        Ok(FlyingSolution {
            trajectory: x,
            comm_power,
            report,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use models::Current;

    fn stage<'a>(
        p: &'a Params,
        cur: &'a Current,
        obs: &'a [Obstacle],
        slots: usize,
    ) -> FlyingStage<'a> {
        FlyingStage {
            params: p,
            current: cur,
            obstacles: obs,
            uav_from: Vector2::new(0.0, 0.0),
            uav_to: Vector2::new(120.0, 60.0),
            usv_from: Vector2::new(0.0, 0.0),
            usv_to: Vector2::new(110.0, 55.0),
            slots,
            start_time: 0.0,
            max_iterations: MAX_ITERATIONS,
            terminal_speed: None,
            fixed_uav: false,
        }
    }

    #[test]
    fn the_objective_never_increases_and_constraints_hold() {
        let p = Params::default();
        let cur = Current::Wave { vw_max: 2.0 };
        let obs = [Obstacle {
            center: Vector2::new(55.0, 28.0),
            radius: 10.0,
        }];
        let st = stage(&p, &cur, &obs, 30);
        let sol = st.solve(None).unwrap();
        let h = &sol.report.objective_history;
        assert!(h.windows(2).all(|w| w[1] <= w[0] * (1.0 + 1e-12)), "{h:?}");
        assert!(h.last().unwrap() < &h[0]);
        let x = &sol.trajectory;
        assert_eq!(x.uav[30], st.uav_to);
        assert_eq!(x.usv[0], st.usv_from);
        for n in 1..=30 {
            assert!((x.uav[n] - x.uav[n - 1]).norm() <= p.v_uav_max + 1e-6);
            assert!((x.usv[n] - x.usv[n - 1]).norm() <= p.v_usv_max + 1e-6);
            assert!(
                obs[0].clearance(&x.usv[n]) >= -1e-6,
                "slot {n} inside the obstacle"
            );
            assert!(sol.comm_power[n - 1] <= p.p_max + 1e-9);
        }
        // The straight line crossed the obstacle: the merit's penalty was paid off.
        assert!(st.merit(x) < 1e5);
    }

    #[test]
    fn a_short_slow_leg_starts_and_ends_loitering_at_cruise_speed() {
        // 40 m in 36 slots: hovering costs more than cruising, so the UAV loiters.
        let p = Params::default();
        let cur = Current::None;
        let mut st = stage(&p, &cur, &[], 36);
        st.uav_to = Vector2::new(40.0, 0.0);
        st.usv_to = Vector2::new(38.0, 5.0);
        let straight = st.initial();
        let start = st.loitering_initial();
        assert_eq!(start.uav[0], st.uav_from);
        assert!((start.uav[36] - st.uav_to).norm() < 1e-9);
        assert_eq!(start.usv, straight.usv);
        assert!(
            st.merit(&start) < st.merit(&straight),
            "a loop beats the straight start"
        );
        let sol = st.solve(None).unwrap();
        let x = &sol.trajectory;
        let mean_speed = (1..=36)
            .map(|n| (x.uav[n] - x.uav[n - 1]).norm())
            .sum::<f64>()
            / 36.0;
        assert!(mean_speed > 5.0, "mean speed {mean_speed}");
        assert!(st.merit(x) < st.merit(&straight));
        for n in 1..=36 {
            assert!(sol.comm_power[n - 1] <= p.p_max + 1e-9);
        }
    }

    #[test]
    fn still_water_and_no_obstacle_keeps_the_team_close_to_straight_lines() {
        let p = Params::default();
        let st = stage(&p, &Current::None, &[], 25);
        let sol = st.solve(None).unwrap();
        let x = &sol.trajectory;
        // The USV never strays far from its straight path in still water.
        for n in 0..=25 {
            let s = n as f64 / 25.0;
            let straight = st.usv_from + (st.usv_to - st.usv_from) * s;
            assert!((x.usv[n] - straight).norm() < 15.0, "slot {n}");
        }
        assert!(st.merit(x) <= st.merit(&st.initial()));
    }
}
