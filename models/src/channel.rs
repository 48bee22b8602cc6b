//! Communication and sensing channels, eq. (Ch) and the sensing channel `H_k` of Section II-B.
//!
//! Positions on the water are 2-D (`z = 0`); the UAV is 3-D at altitude `H`.

use crate::array::{CVector, steering};
use crate::params::Params;
use nalgebra::{DMatrix, Vector2, Vector3};
use num_complex::Complex64;

/// Lifts a point of the water plane to 3-D (`z = 0`).
pub fn on_water(p: &Vector2<f64>) -> Vector3<f64> {
    Vector3::new(p.x, p.y, 0.0)
}

/// The UAV position `q = (x, y, H)` over a horizontal point.
pub fn at_altitude(params: &Params, p: &Vector2<f64>) -> Vector3<f64> {
    Vector3::new(p.x, p.y, params.altitude)
}

/// Communication channel UAV → USV, eq. (Ch): `h_c = ρ0 ι / d² · a(q, b)`.
///
/// `fading` is the small-scale coefficient ι (1 when planning, `docs/model.md` §4, §14).
pub fn comm_channel(
    params: &Params,
    uav: &Vector3<f64>,
    usv: &Vector2<f64>,
    fading: Complex64,
) -> CVector {
    let b = on_water(usv);
    let d2 = (uav - b).norm_squared();
    let a = steering(params.array, params.antennas, uav, &b);
    a * (fading * (params.rho0() / d2))
}

/// Reflection coefficient `ε_k = sqrt(η / (4π d²))` of a target at distance `d`.
pub fn reflection_coefficient(params: &Params, distance: f64) -> f64 {
    (params.rcs / (4.0 * std::f64::consts::PI * distance * distance)).sqrt()
}

/// Scalar amplitude of the round-trip sensing channel, `β ε_k / (2 d)`, so that
/// `H_k = sensing_amplitude · a aᴴ`.
pub fn sensing_amplitude(params: &Params, distance: f64) -> f64 {
    params.beta() * reflection_coefficient(params, distance) / (2.0 * distance)
}

/// Round-trip sensing channel `H_k = β ε_k / (2 d) · a(q, t_k) a(q, t_k)ᴴ`.
pub fn sensing_channel(
    params: &Params,
    uav: &Vector3<f64>,
    target: &Vector2<f64>,
) -> DMatrix<Complex64> {
    let t = on_water(target);
    let d = (uav - t).norm();
    let a = steering(params.array, params.antennas, uav, &t);
    (&a * a.adjoint()) * Complex64::from(sensing_amplitude(params, d))
}
