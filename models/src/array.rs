//! The UAV's array response (the equation after (Ch) in the paper).
//!
//! A uniform linear array with half-wavelength spacing, `d = λ/2`:
//! `a_m = exp(j 2π m (d/λ) cos φ) = exp(j π m cos φ)`, `m = 0..M-1`.
//! For the paper's array (vertical axis) `cos φ = H / ‖q − p‖`, so the response depends only on
//! the distance from the UAV (`docs/model.md` §3, §19). The optional horizontal array uses the
//! direction cosine along the x axis instead.
//!
//! The optional planar array (`x` by `y` elements at `λ/2` in the horizontal plane, facing down)
//! has `a_{i + x j} = exp(j π (i u_x + j u_y))` for `i = 0..x-1`, `j = 0..y-1`, where `u` is the
//! unit vector from the UAV to the point: it resolves azimuth and elevation. With `y = 1` it is
//! the horizontal ULA. Every geometry's entries have unit modulus, so `‖a‖² = M` and the MRT and
//! MRC gains `M` and `M²` of `docs/model.md` §5 and §16 hold for all of them.

use crate::params::ArrayGeometry;
use nalgebra::{DVector, Vector3};
use num_complex::Complex64;

/// A complex column vector (beams, channels, steering vectors).
pub type CVector = DVector<Complex64>;

/// Cosine of the angle between the array axis and the line of sight from `uav` to `point`.
/// For the planar array it is the direction cosine along x (its first axis); see
/// [`direction_cosines`] for both.
pub fn array_cosine(geometry: ArrayGeometry, uav: &Vector3<f64>, point: &Vector3<f64>) -> f64 {
    let d = uav - point;
    let dist = d.norm();
    if dist == 0.0 {
        return 1.0;
    }
    match geometry {
        ArrayGeometry::Vertical => d.z / dist,
        ArrayGeometry::Horizontal | ArrayGeometry::Planar { .. } => -d.x / dist,
    }
}

/// Direction cosines `(u_x, u_y)` of the line of sight from `uav` to `point` (both 0 for the
/// point straight below, or the UAV itself).
pub fn direction_cosines(uav: &Vector3<f64>, point: &Vector3<f64>) -> (f64, f64) {
    let d = point - uav;
    let dist = d.norm();
    if dist == 0.0 {
        return (0.0, 0.0);
    }
    (d.x / dist, d.y / dist)
}

/// Steering vector `a(q, p)` of an `antennas`-element half-wavelength ULA.
pub fn steering_from_cosine(antennas: usize, cosine: f64) -> CVector {
    DVector::from_fn(antennas, |m, _| {
        Complex64::from_polar(1.0, std::f64::consts::PI * m as f64 * cosine)
    })
}

/// Steering vector of an `x` by `y` half-wavelength planar array for direction cosines
/// `(u_x, u_y)`: entry `i + x j` is `exp(j π (i u_x + j u_y))`.
pub fn planar_steering(x: usize, y: usize, cosines: (f64, f64)) -> CVector {
    DVector::from_fn(x * y, |m, _| {
        let (i, j) = ((m % x) as f64, (m / x) as f64);
        Complex64::from_polar(1.0, std::f64::consts::PI * (i * cosines.0 + j * cosines.1))
    })
}

/// Steering vector `a(q, p)` from the UAV at `uav` towards `point`. `antennas` is `M`; for the
/// planar array it must be `x · y` ([`crate::Params::validate`] checks it).
pub fn steering(
    geometry: ArrayGeometry,
    antennas: usize,
    uav: &Vector3<f64>,
    point: &Vector3<f64>,
) -> CVector {
    match geometry {
        ArrayGeometry::Planar { x, y } => {
            debug_assert_eq!(x * y, antennas, "planar array: antennas = x * y");
            planar_steering(x, y, direction_cosines(uav, point))
        }
        _ => steering_from_cosine(antennas, array_cosine(geometry, uav, point)),
    }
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

    /// `|a_1ᴴ a_2|² / M²`, 1 for inseparable points.
    fn correlation(a: &CVector, b: &CVector) -> f64 {
        inner(a, b).norm_sqr() / (power(a) * power(b))
    }

    #[test]
    fn planar_response_has_unit_modulus_entries_and_norm_m() {
        let uav = Vector3::new(150.0, 150.0, 100.0);
        for (x, y) in [(2, 2), (4, 4), (3, 2), (1, 5)] {
            let geometry = ArrayGeometry::Planar { x, y };
            for t in [
                Vector3::new(230.0, 150.0, 0.0),
                Vector3::new(150.0, 150.0, 0.0),
                Vector3::new(40.0, 310.0, 0.0),
            ] {
                let a = steering(geometry, x * y, &uav, &t);
                assert_eq!(a.len(), x * y);
                for e in a.iter() {
                    assert!((e.norm() - 1.0).abs() < 1e-12);
                }
                assert!((power(&a) - (x * y) as f64).abs() < 1e-9);
            }
        }
        // Straight below every element is in phase.
        let below = steering(
            ArrayGeometry::Planar { x: 2, y: 2 },
            4,
            &uav,
            &Vector3::new(150.0, 150.0, 0.0),
        );
        for e in below.iter() {
            assert!((e - Complex64::new(1.0, 0.0)).norm() < 1e-12);
        }
    }

    #[test]
    fn planar_array_resolves_two_targets_at_one_distance() {
        // Four targets 80 m from the hover point in four directions: one distance, so the
        // paper's vertical array sees one steering vector (docs/model.md §19), the horizontal
        // ULA cannot tell +y from −y, and the planar array separates every pair.
        let uav = Vector3::new(150.0, 150.0, 100.0);
        let targets = [
            Vector3::new(230.0, 150.0, 0.0),
            Vector3::new(70.0, 150.0, 0.0),
            Vector3::new(150.0, 230.0, 0.0),
            Vector3::new(150.0, 70.0, 0.0),
        ];
        let steer = |g: ArrayGeometry, m: usize| -> Vec<CVector> {
            targets.iter().map(|t| steering(g, m, &uav, t)).collect()
        };
        let vertical = steer(ArrayGeometry::Vertical, 4);
        let horizontal = steer(ArrayGeometry::Horizontal, 4);
        let planar = steer(ArrayGeometry::Planar { x: 2, y: 2 }, 4);
        let big = steer(ArrayGeometry::Planar { x: 4, y: 4 }, 16);
        for i in 0..4 {
            for j in i + 1..4 {
                assert!(correlation(&vertical[i], &vertical[j]) > 1.0 - 1e-12);
                assert!(correlation(&planar[i], &planar[j]) < 0.5, "2x2: {i} {j}");
                assert!(
                    correlation(&big[i], &big[j]) < correlation(&planar[i], &planar[j]),
                    "4x4 separates better: {i} {j}"
                );
            }
        }
        // The horizontal ULA sees only u_x: the targets at ±y (u_x = 0) coincide.
        assert!(correlation(&horizontal[2], &horizontal[3]) > 1.0 - 1e-12);
        // A beam towards one target puts far less power on the other than on itself.
        let (a, b) = (&planar[2], &planar[3]);
        assert!(inner(a, b).norm_sqr() < 0.5 * inner(a, a).norm_sqr());
    }

    #[test]
    fn planar_array_with_one_row_is_the_ula() {
        let uav = Vector3::new(10.0, -20.0, 100.0);
        let points = [
            Vector3::new(230.0, 150.0, 0.0),
            Vector3::new(-70.0, 15.0, 0.0),
            Vector3::new(10.0, -20.0, 0.0),
        ];
        for p in &points {
            // x by 1: the horizontal ULA along x.
            let a = steering(ArrayGeometry::Planar { x: 4, y: 1 }, 4, &uav, p);
            let ula = steering(ArrayGeometry::Horizontal, 4, &uav, p);
            assert!((a - ula).norm() < 1e-12);
            // 1 by y: the same ULA along y (the x axis mapped onto y).
            let a = steering(ArrayGeometry::Planar { x: 1, y: 4 }, 4, &uav, p);
            let swap = |v: &Vector3<f64>| Vector3::new(v.y, v.x, v.z);
            let ula = steering(ArrayGeometry::Horizontal, 4, &swap(&uav), &swap(p));
            assert!((a - ula).norm() < 1e-12);
        }
    }
}
