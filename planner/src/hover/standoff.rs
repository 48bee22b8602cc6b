//! Where the USV should wait while the UAV hovers: the *stand-off radius*.
//!
//! Not in the paper. P3 ignores sensing interference (assumption A.III) and would park the USV
//! right under the hovering UAV; but with the paper's array the steering vector depends only on
//! the distance from the UAV (`docs/model.md` §3), and near the nadir every point looks the same
//! (`cos φ ≈ 1 − r²/2H²`), so sensing a target near the hover point while the USV sits there
//! costs hundreds of watts. The measurements of `docs/model.md` §20 show the fix: the USV must
//! keep away from the sensed targets' elevation.
//!
//! This module picks, per hover point, the horizontal UAV-USV distance `r` that minimizes a
//! closed-form estimate of the hover's radiated energy: the least MRT communication power at
//! that distance for every hover slot, plus, for each target, its cumulative requirement sensed
//! with a beam zero-forced against the USV, `Γ_s^total / (G_k (1 − ρ_k(r)))`, where `G_k` is the
//! target's MRT sensing SNR per watt and `ρ_k(r) = |a_kᴴ a_u(r)|² / M²` the steering correlation.
//! Zero forcing with MRT communication is a feasible P6 solution, so the estimate is an upper
//! bound of what P6 needs. P3 then keeps the USV's stage end points near that radius.

use models::Params;
use models::array::{inner, steering};
use models::channel::{at_altitude, on_water};
use models::signal::{distance, mrt_sensing_snr};
use models::thresholds::{comm_power_for_distance, horizontal_reach};
use nalgebra::Vector2;

/// Estimated radiated energy (W·slots) of a hover at `q` over `targets` lasting `slots`, with the
/// USV at horizontal distance `r` in direction `dir` (a unit vector) and the link planned with
/// the power factor `reserve` (≥ 1) of its fading reserve
/// ([`models::Scenario::hover_link_reserve_db`]).
pub fn hover_radio_estimate(
    params: &Params,
    q: &Vector2<f64>,
    targets: &[Vector2<f64>],
    slots: f64,
    r: f64,
    dir: &Vector2<f64>,
    reserve: f64,
) -> f64 {
    HoverEstimate::new(params, q, targets).at(slots, r, dir, reserve)
}

/// [`hover_radio_estimate`] of one hover point at many radii: what does not depend on the
/// USV's position (the targets' steering vectors and MRT gains) is computed once.
struct HoverEstimate<'a> {
    params: &'a Params,
    q: Vector2<f64>,
    uav: nalgebra::Vector3<f64>,
    /// Per target: its steering vector and its MRT sensing SNR per watt.
    targets: Vec<(models::array::CVector, f64)>,
}

impl<'a> HoverEstimate<'a> {
    fn new(params: &'a Params, q: &Vector2<f64>, targets: &[Vector2<f64>]) -> Self {
        let uav = at_altitude(params, q);
        let targets = targets
            .iter()
            .map(|t| {
                let a = steering(params.array, params.antennas, &uav, &on_water(t));
                (a, mrt_sensing_snr(params, 1.0, distance(&uav, t)))
            })
            .collect();
        Self {
            params,
            q: *q,
            uav,
            targets,
        }
    }

    fn at(&self, slots: f64, r: f64, dir: &Vector2<f64>, reserve: f64) -> f64 {
        let params = self.params;
        let usv = self.q + dir * r;
        let au = steering(params.array, params.antennas, &self.uav, &on_water(&usv));
        let m2 = (params.antennas * params.antennas) as f64;
        let comm = reserve * comm_power_for_distance(params, distance(&self.uav, &usv));
        let mut sensing = 0.0;
        for (a, g) in &self.targets {
            let rho = (inner(a, &au).norm_sqr() / m2).min(1.0 - 1e-9);
            sensing += params.gamma_s_total() / (g * (1.0 - rho));
        }
        slots * comm + sensing
    }
}

/// The stand-off radius (m) that minimizes [`hover_radio_estimate`] over `[0, r_max]`, where
/// `r_max` is the horizontal reach of the link at `(p_max − p_s) / reserve` (so sensing keeps
/// `p_s` while the link fades by its reserve).
pub fn standoff_radius(
    params: &Params,
    q: &Vector2<f64>,
    targets: &[Vector2<f64>],
    slots: f64,
    dir: &Vector2<f64>,
    reserve: f64,
) -> f64 {
    let budget = reserve_budget(params, reserve);
    let d_max = models::thresholds::comm_distance(params, params.gamma_c, budget);
    let r_max = horizontal_reach(params, d_max).unwrap_or(0.0);
    let estimate = HoverEstimate::new(params, q, targets);
    let steps = 100;
    (0..=steps)
        .map(|i| r_max * i as f64 / steps as f64)
        .map(|r| (r, estimate.at(slots, r, dir, reserve)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map_or(0.0, |(r, _)| r)
}

/// The power factor `10^(R/10)` of a scenario's hover link reserve `R`
/// ([`models::Scenario::hover_link_reserve_db`]).
pub fn link_reserve(scenario: &models::Scenario) -> f64 {
    10f64.powf(scenario.hover_link_reserve_db() / 10.0)
}

/// The power (W) a hover's link may plan for at the nominal gain: what sensing's `p_s` leaves
/// of `p_max`, divided by the fading reserve's power factor, and at least `p_c`.
pub fn reserve_budget(params: &Params, reserve: f64) -> f64 {
    ((params.p_max - params.p_sense) / reserve).max(params.p_comm)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_below_push_the_usv_out_and_far_targets_let_it_stay_close() {
        let p = Params {
            beta_dbm: 11.79,
            ..Params::default()
        };
        let q = Vector2::new(0.0, 0.0);
        let dir = Vector2::new(1.0, 0.0);
        let near = [Vector2::new(5.0, 0.0), Vector2::new(-10.0, 8.0)];
        let r_near = standoff_radius(&p, &q, &near, 6.0, &dir, 1.0);
        assert!(r_near > 40.0, "targets under the UAV: stand-off {r_near}");
        let far = [Vector2::new(0.0, 70.0), Vector2::new(-65.0, 0.0)];
        let r_far = standoff_radius(&p, &q, &far, 6.0, &dir, 1.0);
        assert!(r_far < 30.0, "targets far out: stand-off {r_far}");
        // The estimate at the chosen radius beats parking under the UAV.
        let at = |r| hover_radio_estimate(&p, &q, &near, 6.0, r, &dir, 1.0);
        assert!(at(r_near) < at(0.0) / 10.0);
    }
}
