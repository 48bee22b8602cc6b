//! Signal models: flying-mode SNR and rate (ccc), (com); hovering-mode communication SINR with
//! sensing interference (after (new111)) and rate (zhuanhuanrc); sensing SINR with inter-target
//! interference (sen121).
//!
//! The planner, the verifier and the simulator all evaluate S&C performance with these
//! functions (`docs/model.md` §15).

use crate::array::{CVector, inner, power, steering};
use crate::channel::{on_water, sensing_amplitude};
use crate::params::Params;
use nalgebra::{DMatrix, Vector2, Vector3};
use num_complex::Complex64;

/// Flying-mode sum SNR over one slot, eq. (ccc): `N_s t_p/δ · |h_cᴴ w_f|² / σ_c²`.
pub fn flying_snr(params: &Params, h_comm: &CVector, w: &CVector) -> f64 {
    params.duty() * inner(h_comm, w).norm_sqr() / params.noise_comm()
}

/// Achievable rate `log2(1 + γ)` (bit/s/Hz), eq. (com) and (zhuanhuanrc).
pub fn rate(snr: f64) -> f64 {
    (1.0 + snr).log2()
}

/// Hovering-mode communication SINR at the USV, the equation after (new111): the sensing beams
/// interfere, `γ_h = ρ |h_cᴴ w_h|² / (ρ Σ_k |h_cᴴ v_k|² + σ_h²)` with `ρ = N_s t_p / δ`.
pub fn hovering_comm_sinr(
    params: &Params,
    h_comm: &CVector,
    w: &CVector,
    sensing_beams: &[&CVector],
) -> f64 {
    let duty = params.duty();
    let interference: f64 = sensing_beams
        .iter()
        .map(|v| inner(h_comm, v).norm_sqr())
        .sum();
    duty * inner(h_comm, w).norm_sqr() / (duty * interference + params.noise_hover())
}

/// Sensing SINR of target k with receive combiner `u_k`, eq. (sen121):
/// `ρ |u_kᴴ H_k v_k|² / (ρ Σ_{j≠k} |u_kᴴ H_k v_j|² + σ_s² ‖u_k‖²)`.
/// The communication beam does not appear: its echo is cancelled (the paper's footnote).
pub fn sensing_sinr(
    params: &Params,
    h_sense: &DMatrix<Complex64>,
    combiner: &CVector,
    beam: &CVector,
    other_beams: &[&CVector],
) -> f64 {
    let duty = params.duty();
    let uh = combiner.adjoint() * h_sense;
    let gain = |v: &CVector| (&uh * v)[0].norm_sqr();
    let interference: f64 = other_beams.iter().map(|v| gain(v)).sum();
    duty * gain(beam) / (duty * interference + params.noise_sense() * power(combiner))
}

/// Sensing SINR of a target with the MRC combiner `u_k = a_k / ‖a_k‖`, which is optimal for the
/// rank-one channel `H_k` (the SINR depends on `u` only through `|uᴴ a_k|² / ‖u‖²`).
pub fn sensing_sinr_mrc(
    params: &Params,
    uav: &Vector3<f64>,
    target: &Vector2<f64>,
    beam: &CVector,
    other_beams: &[&CVector],
) -> f64 {
    let t = on_water(target);
    let d = (uav - t).norm();
    let a = steering(params.array, params.antennas, uav, &t);
    // uᴴ H v = c (uᴴ a)(aᴴ v) with |uᴴ a|² = M for the normalized MRC combiner.
    let c2 = sensing_amplitude(params, d).powi(2) * params.antennas as f64;
    let duty = params.duty();
    let gain = |v: &CVector| c2 * inner(&a, v).norm_sqr();
    let interference: f64 = other_beams.iter().map(|v| gain(v)).sum();
    duty * gain(beam) / (duty * interference + params.noise_sense())
}

/// MRT beam of power `p` along steering vector `a`: `sqrt(p) a / ‖a‖` (assumption A.I).
pub fn mrt_beam(a: &CVector, beam_power: f64) -> CVector {
    a * Complex64::from((beam_power / power(a)).sqrt())
}

/// MRC combiner `a / ‖a‖`.
pub fn mrc_combiner(a: &CVector) -> CVector {
    a * Complex64::from(1.0 / power(a).sqrt())
}

/// Distance-only closed form of the flying SNR with an MRT beam of power `p` at 3-D distance `d`:
/// `ρ ρ0² |ι|² M p / (σ_c² d⁴)` (`docs/model.md` §5, §16).
pub fn mrt_comm_snr(params: &Params, beam_power: f64, distance: f64, fading_gain: f64) -> f64 {
    params.duty() * params.rho0().powi(2) * fading_gain * params.antennas as f64 * beam_power
        / (params.noise_comm() * distance.powi(4))
}

/// Distance-only closed form of the sensing SNR with MRT beam and MRC combiner, no interference:
/// `ρ η β² p M² / (16 π σ_s² d⁴)` (`docs/model.md` §16; M squared, not M).
pub fn mrt_sensing_snr(params: &Params, beam_power: f64, distance: f64) -> f64 {
    let m = params.antennas as f64;
    params.duty() * params.rcs * params.beta().powi(2) * beam_power * m * m
        / (16.0 * std::f64::consts::PI * params.noise_sense() * distance.powi(4))
}

/// 3-D distance between the UAV and a point on the water.
pub fn distance(uav: &Vector3<f64>, p: &Vector2<f64>) -> f64 {
    (uav - on_water(p)).norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::channel::{at_altitude, comm_channel, sensing_channel};
    use crate::params::ArrayGeometry;
    use rand::{RngExt, SeedableRng, rngs::StdRng};

    fn random_beam(rng: &mut StdRng, m: usize, p: f64) -> CVector {
        let v = CVector::from_fn(m, |_, _| {
            Complex64::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5)
        });
        let scale = (p / power(&v)).sqrt();
        v * Complex64::from(scale)
    }

    #[test]
    fn mrt_is_optimal_in_flying_mode() {
        let params = Params::default();
        let mut rng = StdRng::seed_from_u64(7);
        for trial in 0..200 {
            let uav = Vector3::new(
                rng.random::<f64>() * 300.0,
                rng.random::<f64>() * 300.0,
                100.0,
            );
            let usv = Vector2::new(rng.random::<f64>() * 300.0, rng.random::<f64>() * 300.0);
            let h = comm_channel(&params, &uav, &usv, Complex64::new(1.0, 0.0));
            let a = steering(params.array, params.antennas, &uav, &on_water(&usv));
            let w = mrt_beam(&a, 5.0);
            let best = flying_snr(&params, &h, &w);
            let closed = mrt_comm_snr(&params, 5.0, distance(&uav, &usv), 1.0);
            assert!((best / closed - 1.0).abs() < 1e-10, "trial {trial}");
            for _ in 0..20 {
                let v = random_beam(&mut rng, params.antennas, 5.0);
                assert!(flying_snr(&params, &h, &v) <= best * (1.0 + 1e-12));
            }
        }
    }

    #[test]
    fn the_closed_forms_in_m_hold_for_every_array() {
        // D_c and D_s invert mrt_comm_snr (gain M) and mrt_sensing_snr (gain M²); both must be
        // what the channel model gives with MRT and MRC for any geometry of M elements.
        let cases = [
            (ArrayGeometry::Vertical, 4),
            (ArrayGeometry::Horizontal, 4),
            (ArrayGeometry::Planar { x: 2, y: 2 }, 4),
            (ArrayGeometry::Planar { x: 4, y: 4 }, 16),
            (ArrayGeometry::Planar { x: 3, y: 2 }, 6),
        ];
        let mut rng = StdRng::seed_from_u64(3);
        for (array, antennas) in cases {
            let params = Params {
                array,
                antennas,
                ..Params::default()
            };
            params.validate().unwrap();
            for _ in 0..50 {
                let uav = Vector3::new(
                    rng.random::<f64>() * 300.0,
                    rng.random::<f64>() * 300.0,
                    100.0,
                );
                let p = Vector2::new(rng.random::<f64>() * 300.0, rng.random::<f64>() * 300.0);
                let a = steering(params.array, params.antennas, &uav, &on_water(&p));
                let d = distance(&uav, &p);
                let h = comm_channel(&params, &uav, &p, Complex64::new(1.0, 0.0));
                let flying = flying_snr(&params, &h, &mrt_beam(&a, 5.0));
                assert!((flying / mrt_comm_snr(&params, 5.0, d, 1.0) - 1.0).abs() < 1e-10);
                let hk = sensing_channel(&params, &uav, &p);
                let sensed = sensing_sinr(&params, &hk, &mrc_combiner(&a), &mrt_beam(&a, 5.0), &[]);
                assert!((sensed / mrt_sensing_snr(&params, 5.0, d) - 1.0).abs() < 1e-10);
                let mrc = sensing_sinr_mrc(&params, &uav, &p, &mrt_beam(&a, 5.0), &[]);
                assert!((mrc / sensed - 1.0).abs() < 1e-10);
            }
        }
    }

    #[test]
    fn sensing_snr_straight_below_matches_spec() {
        let params = Params::default();
        let uav = Vector3::new(0.0, 0.0, 100.0);
        let t = Vector2::new(0.0, 0.0);
        let a = steering(ArrayGeometry::Vertical, 4, &uav, &on_water(&t));
        let v = mrt_beam(&a, 5.0);
        let snr = sensing_sinr_mrc(&params, &uav, &t, &v, &[]);
        assert!((snr - 72.58).abs() < 0.01, "{snr}");
        assert!((10.0 * snr.log10() - 18.61).abs() < 0.01);
        // The general form of (sen121) with H_k and an MRC combiner agrees.
        let hk = sensing_channel(&params, &uav, &t);
        let general = sensing_sinr(&params, &hk, &mrc_combiner(&a), &v, &[]);
        assert!((general / snr - 1.0).abs() < 1e-10);
        assert!((mrt_sensing_snr(&params, 5.0, 100.0) / snr - 1.0).abs() < 1e-10);
    }

    #[test]
    fn sensing_interference_and_comm_interference_lower_the_sinr() {
        let params = Params::default();
        let uav = at_altitude(&params, &Vector2::new(150.0, 150.0));
        let t1 = Vector2::new(180.0, 150.0);
        let t2 = Vector2::new(150.0, 90.0);
        let a1 = steering(params.array, 4, &uav, &on_water(&t1));
        let a2 = steering(params.array, 4, &uav, &on_water(&t2));
        let v1 = mrt_beam(&a1, 5.0);
        let v2 = mrt_beam(&a2, 5.0);
        let alone = sensing_sinr_mrc(&params, &uav, &t1, &v1, &[]);
        let with = sensing_sinr_mrc(&params, &uav, &t1, &v1, &[&v2]);
        assert!(with < alone);
        let usv = Vector2::new(160.0, 160.0);
        let h = comm_channel(&params, &uav, &usv, Complex64::new(1.0, 0.0));
        let au = steering(params.array, 4, &uav, &on_water(&usv));
        let w = mrt_beam(&au, 5.0);
        let clean = hovering_comm_sinr(&params, &h, &w, &[]);
        let flying = flying_snr(&params, &h, &w);
        assert!(
            (clean / flying - 1.0).abs() < 1e-12,
            "same noise level, no interference"
        );
        assert!(hovering_comm_sinr(&params, &h, &w, &[&v1, &v2]) < clean);
    }
}
