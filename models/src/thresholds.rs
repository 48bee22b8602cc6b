//! Distance thresholds `D_c` and `D_s`, obtained by inverting the signal model of
//! [`crate::signal`] (`docs/model.md` §6, §16). The paper's closed forms (comconstraint) and
//! (sensingconstraint) are not consistent with its own channel model; these are.

use crate::params::Params;
use crate::signal::{mrt_comm_snr, mrt_sensing_snr};

/// `D_c(Γ_c, p)`: the largest 3-D UAV-USV distance at which an MRT beam of power `p` gives rate
/// `rate` (bit/s/Hz) with planning fading `ι = 1`:
/// `(ρ ρ0² M p / (σ_c² (2^Γ_c − 1)))^(1/4)`.
pub fn comm_distance(params: &Params, rate: f64, beam_power: f64) -> f64 {
    let threshold = 2f64.powf(rate) - 1.0;
    (mrt_comm_snr(params, beam_power, 1.0, 1.0) / threshold).powf(0.25)
}

/// Least MRT power that gives rate Γ_c at 3-D distance `d` (inverse of [`comm_distance`]).
pub fn comm_power_for_distance(params: &Params, distance: f64) -> f64 {
    params.comm_snr_threshold() / mrt_comm_snr(params, 1.0, distance, 1.0)
}

/// `D_s(Γ, p)`: the largest 3-D distance at which an MRT sensing beam of power `p` gives the
/// per-slot sensing SNR `snr` (linear): `(ρ η β² p M² / (16 π σ_s² Γ))^(1/4)`.
pub fn sensing_distance(params: &Params, snr: f64, beam_power: f64) -> f64 {
    (mrt_sensing_snr(params, beam_power, 1.0) / snr).powf(0.25)
}

/// `D_s` for a hover point that serves `n` targets: the power `p_s` split evenly (A.II), the
/// per-slot requirement Γ_s.
pub fn sensing_distance_for(params: &Params, n: usize) -> f64 {
    sensing_distance(params, params.gamma_s(), params.p_sense / n.max(1) as f64)
}

/// Horizontal radius reached by a 3-D distance threshold at altitude `H`:
/// `sqrt(D² − H²)`, or `None` when `D < H` (no point of the water is within reach).
pub fn horizontal_reach(params: &Params, distance: f64) -> Option<f64> {
    let h = params.altitude;
    (distance >= h).then(|| (distance * distance - h * h).sqrt())
}

/// Horizontal sensing reach of a hover point serving `n` targets.
pub fn sensing_reach(params: &Params, n: usize) -> Option<f64> {
    horizontal_reach(params, sensing_distance_for(params, n))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn comm_distance_matches_spec() {
        let p = Params::default();
        assert!((comm_distance(&p, 13.0, 5.0) - 102.7).abs() < 0.1);
        assert!((comm_distance(&p, 13.0, 20.0) - 145.3).abs() < 0.1);
        let d = comm_distance(&p, 13.0, 7.5);
        assert!((comm_power_for_distance(&p, d) - 7.5).abs() < 1e-9);
    }

    #[test]
    fn sensing_distance_matches_spec_reference_values() {
        let p = Params::default();
        let expected = [245.6, 206.5, 186.6, 173.7, 164.2, 156.9, 151.0, 146.0];
        for (n, want) in (1..=8).zip(expected) {
            let got = sensing_distance_for(&p, n);
            assert!((got - want).abs() < 0.1, "n={n}: {got} vs {want}");
        }
        let cal = Params {
            beta_dbm: 11.79,
            ..Params::default()
        };
        for (n, want) in [(1, 173.7), (2, 146.0), (4, 122.8), (8, 103.3)] {
            let got = sensing_distance_for(&cal, n);
            assert!(
                (got - want).abs() < 0.1,
                "calibrated n={n}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn horizontal_reach_is_none_below_altitude() {
        let p = Params::default();
        assert_eq!(horizontal_reach(&p, 99.0), None);
        assert!((horizontal_reach(&p, 125.0).unwrap() - 75.0).abs() < 1e-12);
    }

    proptest! {
        #[test]
        fn inverting_ds_returns_the_snr_threshold(
            snr_db in -10.0f64..30.0,
            power in 0.01f64..50.0,
            beta_dbm in 0.0f64..20.0,
            antennas in 1usize..16,
        ) {
            let p = Params { beta_dbm, antennas, ..Params::default() };
            let snr = 10f64.powf(snr_db / 10.0);
            let d = sensing_distance(&p, snr, power);
            let back = mrt_sensing_snr(&p, power, d);
            prop_assert!((back / snr - 1.0).abs() < 1e-9);
        }

        #[test]
        fn inverting_dc_returns_the_rate(rate in 1.0f64..20.0, power in 0.01f64..50.0) {
            let p = Params::default();
            let d = comm_distance(&p, rate, power);
            let snr = mrt_comm_snr(&p, power, d, 1.0);
            prop_assert!((crate::signal::rate(snr) - rate).abs() < 1e-9);
        }
    }
}
