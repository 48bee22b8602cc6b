//! The UAV's array response (the equation after (Ch) in the paper).
//!
//! A uniform linear array with half-wavelength spacing, `d = λ/2`:
//! `a_m = exp(j 2π m (d/λ) cos φ) = exp(j π m cos φ)`, `m = 0..M-1`.
//! For the paper's array (vertical axis) `cos φ = H / ‖q − p‖`, so the response depends only on
//! the distance from the UAV (SPEC.md section 7). The optional horizontal array uses the direction
//! cosine along the x axis instead.

use crate::params::ArrayGeometry;
use nalgebra::{DVector, Vector3};
use num_complex::Complex64;

/// A complex column vector (beams, channels, steering vectors).
pub type CVector = DVector<Complex64>;

/// Cosine of the angle between the array axis and the line of sight from `uav` to `point`.
pub fn array_cosine(geometry: ArrayGeometry, uav: &Vector3<f64>, point: &Vector3<f64>) -> f64 {
    let d = uav - point;
    let dist = d.norm();
    if dist == 0.0 {
        return 1.0;
    }
    match geometry {
        ArrayGeometry::Vertical => d.z / dist,
        ArrayGeometry::Horizontal => -d.x / dist,
    }
}

/// Steering vector `a(q, p)` of an `antennas`-element half-wavelength ULA.
pub fn steering_from_cosine(antennas: usize, cosine: f64) -> CVector {
    DVector::from_fn(antennas, |m, _| {
        Complex64::from_polar(1.0, std::f64::consts::PI * m as f64 * cosine)
    })
}

/// Steering vector `a(q, p)` from the UAV at `uav` towards `point`.
pub fn steering(
    geometry: ArrayGeometry,
    antennas: usize,
    uav: &Vector3<f64>,
    point: &Vector3<f64>,
) -> CVector {
    steering_from_cosine(antennas, array_cosine(geometry, uav, point))
}

/// Hermitian inner product `xᴴ y`.
pub fn inner(x: &CVector, y: &CVector) -> Complex64 {
    x.iter().zip(y.iter()).map(|(a, b)| a.conj() * b).sum()
}

/// Squared norm `‖x‖²`, the power of a beam.
pub fn power(x: &CVector) -> f64 {
    x.iter().map(|c| c.norm_sqr()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steering_has_unit_modulus_entries_and_depends_on_distance_only() {
        let uav = Vector3::new(150.0, 150.0, 100.0);
        let a = steering(
            ArrayGeometry::Vertical,
            4,
            &uav,
            &Vector3::new(230.0, 150.0, 0.0),
        );
        let b = steering(
            ArrayGeometry::Vertical,
            4,
            &uav,
            &Vector3::new(150.0, 70.0, 0.0),
        );
        assert_eq!(a.len(), 4);
        for (x, y) in a.iter().zip(b.iter()) {
            assert!((x.norm() - 1.0).abs() < 1e-12);
            assert!((x - y).norm() < 1e-12, "same distance, same response");
        }
        assert!((power(&a) - 4.0).abs() < 1e-12);
        // Straight below: cos φ = 1, a_m = (-1)^m.
        let below = steering(
            ArrayGeometry::Vertical,
            4,
            &uav,
            &Vector3::new(150.0, 150.0, 0.0),
        );
        assert!((below[1] - Complex64::new(-1.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn horizontal_array_resolves_azimuth() {
        let uav = Vector3::new(150.0, 150.0, 100.0);
        let a = steering(
            ArrayGeometry::Horizontal,
            4,
            &uav,
            &Vector3::new(230.0, 150.0, 0.0),
        );
        let b = steering(
            ArrayGeometry::Horizontal,
            4,
            &uav,
            &Vector3::new(70.0, 150.0, 0.0),
        );
        assert!(inner(&a, &b).norm() < 3.9);
    }
}
