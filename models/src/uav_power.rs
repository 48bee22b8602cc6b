//! Rotary-wing UAV propulsion power, eq. (fly11) (Zeng et al. 2019, the source of the paper's
//! constants), and the speeds that minimize power and energy per metre.

use crate::params::Params;

/// The induced-power factor `ξ(v) = (sqrt(1 + v⁴/(4 v0⁴)) − v²/(2 v0²))^(1/2)` of (fly11),
/// the quantity the paper names ξ in (xi2). Equals 1 in hover and decreases with speed.
pub fn induced_factor(params: &Params, speed: f64) -> f64 {
    let r = (speed / params.v0).powi(2);
    // sqrt(1 + r²/4) − r/2 = 1 / (sqrt(1 + r²/4) + r/2): the second form has no cancellation.
    (1.0 / ((1.0 + r * r / 4.0).sqrt() + r / 2.0)).sqrt()
}

/// Coefficient of `v³` in (fly11): `½ d0 ρ s A`.
pub fn parasite_coefficient(params: &Params) -> f64 {
    0.5 * params.d0 * params.air_density * params.solidity * params.rotor_area
}

/// Propulsion power at horizontal speed `speed` (m/s), eq. (fly11):
/// `U0 (1 + 3v²/U_tip²) + ½ d0 ρ s A v³ + U1 ξ(v)`.
pub fn uav_propulsion_power(params: &Params, speed: f64) -> f64 {
    let v = speed.abs();
    params.u0 * (1.0 + 3.0 * v * v / (params.u_tip * params.u_tip))
        + parasite_coefficient(params) * v * v * v
        + params.u1 * induced_factor(params, v)
}

/// Golden-section minimization of a unimodal function on `[lo, hi]`.
fn golden_min(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let mut a = hi - g * (hi - lo);
    let mut b = lo + g * (hi - lo);
    let (mut fa, mut fb) = (f(a), f(b));
    while hi - lo > 1e-9 {
        if fa < fb {
            hi = b;
            b = a;
            fb = fa;
            a = hi - g * (hi - lo);
            fa = f(a);
        } else {
            lo = a;
            a = b;
            fa = fb;
            b = lo + g * (hi - lo);
            fb = f(b);
        }
    }
    0.5 * (lo + hi)
}

/// Speed of least propulsion power in `[0, v_uav_max]` (the maximum-endurance speed).
pub fn min_power_speed(params: &Params) -> f64 {
    golden_min(|v| uav_propulsion_power(params, v), 0.0, params.v_uav_max)
}

/// Speed of least energy per metre, `argmin P(v)/v` in `(0, v_uav_max]` (the maximum-range
/// speed). This is the energy-optimal flight speed of the Bi-TSPN cost (eq. (cost)).
pub fn max_range_speed(params: &Params) -> f64 {
    let lo = 1e-3 * params.v_uav_max;
    golden_min(
        |v| uav_propulsion_power(params, v) / v,
        lo,
        params.v_uav_max,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_values_of_spec() {
        let p = Params::default();
        assert!((uav_propulsion_power(&p, 0.0) - 168.63).abs() < 1e-9);
        assert!((p.hover_power() - uav_propulsion_power(&p, 0.0)).abs() < 1e-12);
        assert!((uav_propulsion_power(&p, 10.0) - 126.18).abs() < 0.01);
        assert!((uav_propulsion_power(&p, 20.0) - 178.45).abs() < 0.01);
        let v_min = min_power_speed(&p);
        assert!((v_min - 10.21).abs() < 0.01, "{v_min}");
        assert!((uav_propulsion_power(&p, v_min) - 126.15).abs() < 0.01);
        let v_range = max_range_speed(&p);
        assert!((v_range - 18.30).abs() < 0.01, "{v_range}");
        assert!((uav_propulsion_power(&p, v_range) / v_range - 8.84).abs() < 0.01);
    }

    #[test]
    fn power_curve_minimum_lies_between_10_and_20() {
        let p = Params::default();
        let samples: Vec<f64> = (0..=400)
            .map(|i| uav_propulsion_power(&p, i as f64 * 0.05))
            .collect();
        let (imin, _) = samples
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .unwrap();
        let v = imin as f64 * 0.05;
        assert!((10.0..=20.0).contains(&v), "minimum at {v}");
        assert!(samples[0] > samples[imin] && samples[400] > samples[imin]);
    }

    #[test]
    fn induced_factor_satisfies_its_defining_identity() {
        // (xi2) rewritten: 1/ξ² = ξ² + v²/v0².
        let p = Params::default();
        for v in [0.0, 1.0, 4.03, 10.0, 20.0, 35.0] {
            let xi = induced_factor(&p, v);
            let lhs = 1.0 / (xi * xi);
            let rhs = xi * xi + (v / p.v0).powi(2);
            assert!((lhs - rhs).abs() < 1e-9 * lhs, "v={v}");
        }
    }
}
