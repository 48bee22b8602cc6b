//! Small-scale fading of the UAV-USV link and what the replanner knows of it: the statistical
//! model behind the in-loop outage bound. The random draws live in the simulator (its link
//! module); this module holds the distributions, the estimator and the quantile that the
//! replanner designs for, and never draws anything.
//!
//! **The process.** The coefficient ι of eq. (Ch) is Rician with K-factor `K` and unit mean
//! power, `ι[n] = μ + s[n]`, `μ = sqrt(K/(K+1))` (the line-of-sight part; its phase is carried
//! by the steering vector), and a scattered part that is a first-order Gauss-Markov process
//! from slot to slot, `s[n] = ρ s[n−1] + sqrt(1 − ρ²) σ_s u[n]`, `u[n] ~ CN(0, 1)` i.i.d.,
//! `σ_s² = 1/(K+1)`, started in its stationary law `s[1] ~ CN(0, σ_s²)`. So `E|ι|² = 1`, the
//! K-factor is `μ²/σ_s²`, and the scattered part's correlation at lag `k` slots is `ρ^k`
//! (`exp(−kδ/T_c)` for a coherence time `T_c`). `ρ = 0` is the i.i.d. draw per slot. The channel
//! is constant within a slot, as in the paper (its sum over the `N_s` rounds, eq. (ccc)).
//!
//! **What the replanner knows** ([`ChannelState`]) is a belief `ι[n] | knowledge ~ CN(m, σ²)`
//! ([`LinkBelief`]):
//!
//! * `none`: the Rician law itself, `CN(μ, σ_s²)`.
//! * `estimated`: this slot's pilots. The pilot observation is `y = ι[n] + z`,
//!   `z ~ CN(0, σ_p²)`, where `σ_p² = NMSE` is the least-squares estimate's normalized error
//!   (`E|ι|² = 1`), i.e. one over the pilot SNR. The MMSE estimate under the Rician prior is
//!   `ι̂ = μ + σ_s²/(σ_s² + σ_p²) (y − μ)` and, the model being jointly Gaussian, the error is
//!   independent of it with variance `σ_e² = σ_s² σ_p² / (σ_s² + σ_p²)` (below both).
//! * `delayed`: the previous slot's estimate, propagated one slot through the Gauss-Markov
//!   step: `CN(μ + ρ(ι̂[n−1] − μ), ρ² σ_e² + (1 − ρ²) σ_s²)`. In the first slot, the Rician law.
//!
//! **The outage bound.** The link's SNR, eq. (ccc), and its SINR with the sensing beams'
//! interference, the equation after (new111), are both of the form `|ι|² A / (|ι|² I + 1)` for
//! beams fixed before ι is revealed: increasing in the gain `|ι|²`. So
//! `P(rate < Γ_c) ≤ ε` holds exactly when the beams meet Γ_c at the gain
//! `x_ε = F⁻¹(ε)`, the ε-quantile of `|ι|²` under the belief ([`LinkBelief::gain_quantile`]).
//! Given a belief `CN(m, σ²)`, `2|ι|²/σ²` is non-central chi-square with two degrees of freedom
//! and non-centrality `2|m|²/σ²`, so `F(x) = 1 − Q₁(|m|/s, sqrt(x)/s)` with `s² = σ²/2`
//! (Marcum Q, [`crate::marcum`]). Designing the beams for the channel `sqrt(x_ε) h_c(ι = 1)`
//! is designing them with the link's noise divided by `x_ε` ([`noise_scaled_params`]); the
//! fading margin is `E[|ι|² | knowledge] / x_ε`.
//!
//! **The default estimation error** ([`DEFAULT_CSI_NMSE_DB`], −30 dB). The paper's link sums
//! the SNR of `N_s` rounds of `t_p` (eq. (ccc)); at the threshold `2^Γ_c − 1` (39.1 dB for
//! Γ_c = 13 bit/s/Hz, `N_s` = 100) each round carries an SNR of 19.1 dB. A pilot occupying
//! `L_p` rounds at that SNR has a least-squares NMSE of `N_s / (L_p (2^Γ_c − 1))`: −19.1 dB for
//! one round, −29.1 dB for ten (a 10% pilot overhead, a common one), −39.1 dB for the whole
//! `N_s t_p`. We take −30 dB: ten rounds at a link that runs a little above its threshold. The
//! MMSE combination with the K = 15 dB prior lowers it slightly further, to −30.1 dB.

use crate::marcum::{marcum_q1_complement, marcum_q1_complement_inverse};
use crate::params::Params;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};

/// Default K-factor of the link (dB).
pub const DEFAULT_RICIAN_K_DB: f64 = 15.0;
/// Default per-slot correlation of the scattered part: a coherence time of about 9.5 slots
/// (`exp(−1/9.5) = 0.9`), the time scale on which the sea surface that scatters the link
/// changes (wave periods of seconds to ten seconds). Only the `delayed` channel state depends on
/// it: `estimated` measures each slot afresh.
pub const DEFAULT_FADING_CORRELATION: f64 = 0.9;
/// Default NMSE of the pilot estimate (dB): ten of the `N_s` = 100 rounds at the link's
/// per-round SNR (module documentation).
pub const DEFAULT_CSI_NMSE_DB: f64 = -30.0;
/// The probability of a deeper fade that the offline hovers' link reserve leaves to the
/// in-loop replanner ([`crate::Scenario::hover_link_reserve_db`]): the link is planned to
/// close with all of a hover slot's sensing down to this fade quantile (2.6 dB at K = 15 dB);
/// deeper fades are met by the replanner sensing ahead in good slots, deferring in bad ones and
/// lengthening a hover (`planner::mpc`).
pub const LINK_RESERVE_QUANTILE: f64 = 0.02;
/// Default outage probability per slot that the replanner's beams are designed for.
pub const DEFAULT_OUTAGE_PROBABILITY: f64 = 1e-4;

/// What the in-loop replanner knows of the link's small-scale fading in each slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ChannelState {
    /// Nothing beyond the Rician law (the loop before channel state was modelled knew this).
    None,
    /// The previous slot's pilot estimate.
    Delayed,
    /// This slot's pilot estimate, with an NMSE.
    #[default]
    Estimated,
}

impl ChannelState {
    /// The name used in scenario files and outputs.
    pub fn name(self) -> &'static str {
        match self {
            ChannelState::None => "none",
            ChannelState::Delayed => "delayed",
            ChannelState::Estimated => "estimated",
        }
    }
}

/// The Rician fading process of the module documentation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RicianFading {
    /// K-factor (dB).
    pub k_db: f64,
    /// Per-slot correlation ρ of the scattered part, in [0, 1].
    pub correlation: f64,
}

impl RicianFading {
    /// K as a linear ratio.
    pub fn k(&self) -> f64 {
        10f64.powf(self.k_db / 10.0)
    }
    /// The line-of-sight amplitude `μ = sqrt(K/(K+1))`.
    pub fn los(&self) -> f64 {
        let k = self.k();
        (k / (k + 1.0)).sqrt()
    }
    /// The scattered power `σ_s² = 1/(K+1)`.
    pub fn scattered_power(&self) -> f64 {
        1.0 / (self.k() + 1.0)
    }
    /// The coefficient from its scattered part, `ι = μ + s`.
    pub fn coefficient(&self, scattered: Complex64) -> Complex64 {
        Complex64::new(self.los(), 0.0) + scattered
    }
    /// The Gauss-Markov step `s' = ρ s + sqrt(1 − ρ²) σ_s u` for a standard complex normal `u`
    /// (`E|u|² = 1`); with no previous state, the stationary draw `σ_s u`.
    pub fn step(&self, previous: Option<Complex64>, u: Complex64) -> Complex64 {
        let sigma = self.scattered_power().sqrt();
        match previous {
            None => u * sigma,
            Some(s) => {
                let r = self.correlation;
                s * r + u * ((1.0 - r * r).max(0.0).sqrt() * sigma)
            }
        }
    }
    /// The fade depth (dB) exceeded with probability `q`: `−10 log₁₀` of the `q`-quantile of
    /// `|ι|²` under the Rician law (`E|ι|² = 1`).
    pub fn fade_depth_db(&self, q: f64) -> f64 {
        -10.0 * self.prior().gain_quantile(q).log10()
    }
    /// The Rician law, `CN(μ, σ_s²)`: the belief with no channel state.
    pub fn prior(&self) -> LinkBelief {
        LinkBelief {
            mean: Complex64::new(self.los(), 0.0),
            variance: self.scattered_power(),
        }
    }
    /// The MMSE posterior from a pilot observation `y = ι + z`, `z ~ CN(0, pilot_nmse)`.
    pub fn estimate(&self, pilot: Complex64, pilot_nmse: f64) -> LinkBelief {
        let prior = self.prior();
        let (vs, vp) = (prior.variance, pilot_nmse.max(0.0));
        if vp == 0.0 {
            return LinkBelief::known(pilot);
        }
        let gain = vs / (vs + vp);
        LinkBelief {
            mean: prior.mean + (pilot - prior.mean) * gain,
            variance: vs * vp / (vs + vp),
        }
    }
    /// A belief carried one slot on: `CN(μ + ρ(m − μ), ρ² σ² + (1 − ρ²) σ_s²)`.
    pub fn propagate(&self, belief: &LinkBelief) -> LinkBelief {
        let prior = self.prior();
        let r = self.correlation;
        LinkBelief {
            mean: prior.mean + (belief.mean - prior.mean) * r,
            variance: r * r * belief.variance + (1.0 - r * r) * prior.variance,
        }
    }
}

/// A belief about this slot's coefficient: `ι ~ CN(mean, variance)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkBelief {
    /// Conditional mean.
    pub mean: Complex64,
    /// Conditional variance `E|ι − mean|²`.
    pub variance: f64,
}

impl LinkBelief {
    /// A coefficient known exactly.
    pub fn known(iota: Complex64) -> LinkBelief {
        LinkBelief {
            mean: iota,
            variance: 0.0,
        }
    }
    /// No fading: ι = 1, the planner's model.
    pub fn unit() -> LinkBelief {
        LinkBelief::known(Complex64::new(1.0, 0.0))
    }
    /// `E[|ι|²] = |m|² + σ²`.
    pub fn mean_gain(&self) -> f64 {
        self.mean.norm_sqr() + self.variance
    }
    /// `P(|ι|² ≤ x)`, the non-central chi-square (Rice) law of the module documentation.
    pub fn gain_cdf(&self, x: f64) -> f64 {
        if x <= 0.0 {
            return 0.0;
        }
        if self.variance <= 0.0 {
            return if x >= self.mean.norm_sqr() { 1.0 } else { 0.0 };
        }
        let s = (0.5 * self.variance).sqrt();
        marcum_q1_complement(self.mean.norm() / s, x.sqrt() / s)
    }
    /// The ε-quantile of `|ι|²`: the gain the beams are designed for so that the link's
    /// outage probability is ε. A known coefficient gives `|ι|²`; `ε` outside (0, 1) is clamped
    /// to it.
    pub fn gain_quantile(&self, outage: f64) -> f64 {
        if self.variance <= 0.0 {
            return self.mean.norm_sqr();
        }
        let s = (0.5 * self.variance).sqrt();
        let p = outage.clamp(1e-300, 1.0 - 1e-16);
        match marcum_q1_complement_inverse(self.mean.norm() / s, p) {
            Some(b) => (b * s).powi(2),
            None => self.mean.norm_sqr(),
        }
    }
}

/// The resolved link truth of a simulation: the process, what the replanner knows, the NMSE
/// of its pilot estimate and the outage probability it designs for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkModel {
    /// The fading process.
    pub fading: RicianFading,
    /// What the replanner knows.
    pub state: ChannelState,
    /// Linear NMSE `σ_p²` of the least-squares pilot estimate.
    pub pilot_nmse: f64,
    /// Design outage probability ε.
    pub outage: f64,
}

/// The per-slot correlation from a scenario's `fading_correlation` or `coherence_time`
/// (`exp(−δ/T_c)`), the default when neither is given.
pub fn resolve_correlation(
    correlation: Option<f64>,
    coherence_time: Option<f64>,
    slot: f64,
) -> f64 {
    match (correlation, coherence_time) {
        (Some(r), _) => r,
        (None, Some(t)) => (-slot / t).exp(),
        (None, None) => DEFAULT_FADING_CORRELATION,
    }
}

/// Checks the link keys of a `[truth]` or `[monte_carlo]` table (`table` names it in errors).
pub fn validate_link(
    table: &str,
    rician_k_db: f64,
    correlation: Option<f64>,
    coherence_time: Option<f64>,
    csi_nmse_db: f64,
    outage: f64,
) -> Result<(), String> {
    let k = rician_k_db;
    if !(k.is_finite() && (-30.0..=60.0).contains(&k)) {
        return Err(format!(
            "{table}.rician_k_db = {k}: must be in [-30, 60] dB"
        ));
    }
    if let (Some(_), Some(_)) = (correlation, coherence_time) {
        return Err(format!(
            "{table}: give fading_correlation or coherence_time, not both"
        ));
    }
    if let Some(r) = correlation
        && !(r.is_finite() && (0.0..=1.0).contains(&r))
    {
        return Err(format!(
            "{table}.fading_correlation = {r}: must be in [0, 1] (0: i.i.d. per slot)"
        ));
    }
    if let Some(t) = coherence_time
        && !(t.is_finite() && t > 0.0)
    {
        return Err(format!(
            "{table}.coherence_time = {t}: must be a finite number > 0 s"
        ));
    }
    let e = csi_nmse_db;
    if !(e.is_finite() && (-200.0..=30.0).contains(&e)) {
        return Err(format!(
            "{table}.csi_nmse_db = {e}: must be in [-200, 30] dB"
        ));
    }
    if !(outage.is_finite() && outage > 0.0 && outage < 0.5) {
        return Err(format!(
            "{table}.outage_probability = {outage}: must be in (0, 0.5)"
        ));
    }
    Ok(())
}

/// Parameters whose communication noise powers (σ_c², σ_h²) are divided by the design gain
/// `x`: beams designed with them meet Γ_c exactly when the link's gain is `x` (eq. (ccc) and the
/// equation after (new111) depend on the gain only through `|ι|² / σ²`).
pub fn noise_scaled_params(params: &Params, gain: f64) -> Params {
    if gain == 1.0 {
        return params.clone();
    }
    let db = 10.0 * gain.log10();
    Params {
        noise_comm_dbm: params.noise_comm_dbm - db,
        noise_hover_dbm: params.noise_hover_dbm - db,
        ..params.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::channel::{at_altitude, comm_channel};
    use crate::signal::{flying_snr, mrt_beam};
    use nalgebra::Vector2;

    fn k15() -> RicianFading {
        RicianFading {
            k_db: 15.0,
            correlation: 0.9,
        }
    }

    #[test]
    fn the_prior_has_unit_power_and_the_stated_k_factor() {
        let f = k15();
        let p = f.prior();
        assert!((p.mean_gain() - 1.0).abs() < 1e-12);
        let k = p.mean.norm_sqr() / p.variance;
        assert!((10.0 * k.log10() - 15.0).abs() < 1e-9);
    }

    #[test]
    fn the_mmse_error_is_below_prior_and_pilot_and_a_perfect_pilot_is_known() {
        let f = k15();
        let e = f.estimate(Complex64::new(0.9, 0.1), 1e-3);
        assert!(e.variance < 1e-3 && e.variance < f.scattered_power());
        let want = f.scattered_power() * 1e-3 / (f.scattered_power() + 1e-3);
        assert!((e.variance - want).abs() < 1e-15);
        let exact = f.estimate(Complex64::new(0.9, 0.1), 0.0);
        assert_eq!(exact, LinkBelief::known(Complex64::new(0.9, 0.1)));
        assert_eq!(exact.gain_quantile(1e-4), 0.9f64.powi(2) + 0.1f64.powi(2));
    }

    #[test]
    fn propagation_forgets_towards_the_prior() {
        let f = k15();
        let known = LinkBelief::known(Complex64::new(0.5, 0.0));
        let one = f.propagate(&known);
        assert!((one.variance - (1.0 - 0.81) * f.scattered_power()).abs() < 1e-15);
        let independent = RicianFading {
            correlation: 0.0,
            ..f
        };
        assert_eq!(independent.propagate(&known), f.prior());
    }

    #[test]
    fn the_quantile_matches_the_cdf_and_a_gaussian_approximation() {
        let b = LinkBelief {
            mean: Complex64::new(0.95, 0.2),
            variance: 0.002,
        };
        for eps in [1e-6, 1e-4, 0.01, 0.2] {
            let x = b.gain_quantile(eps);
            assert!((b.gain_cdf(x) / eps - 1.0).abs() < 1e-7, "{eps}");
            assert!(x < b.mean.norm_sqr());
        }
        // Small error: |ι| ≈ |m| + N(0, σ²/2), so the 1e-4 quantile of |ι| is about
        // |m| − 3.719 σ/√2.
        let x = b.gain_quantile(1e-4).sqrt();
        let approx = b.mean.norm() - 3.719 * (0.5 * b.variance).sqrt();
        assert!((x - approx).abs() < 2e-3, "{x} vs {approx}");
    }

    #[test]
    fn designing_with_the_scaled_noise_meets_the_threshold_at_the_design_gain() {
        let p = Params::default();
        let uav = at_altitude(&p, &Vector2::new(0.0, 0.0));
        let usv = Vector2::new(40.0, 10.0);
        let x = 0.6;
        let scaled = noise_scaled_params(&p, x);
        let d = crate::signal::distance(&uav, &usv);
        let power = crate::thresholds::comm_power_for_distance(&scaled, d);
        assert!((power * x / crate::thresholds::comm_power_for_distance(&p, d) - 1.0).abs() < 1e-9);
        let a = crate::array::steering(p.array, p.antennas, &uav, &crate::channel::on_water(&usv));
        let w = mrt_beam(&a, power);
        // At |ι|² = x the SNR is the threshold; at any larger gain it is above.
        let h = comm_channel(&p, &uav, &usv, Complex64::new(x.sqrt(), 0.0));
        let snr = flying_snr(&p, &h, &w);
        assert!((snr / p.comm_snr_threshold() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn the_fade_depth_is_the_quantile_in_db_and_rayleigh_in_the_limit() {
        let f = k15();
        for q in [0.02, 0.05, 0.2] {
            let depth = f.fade_depth_db(q);
            let cdf = f.prior().gain_cdf(10f64.powf(-depth / 10.0));
            assert!((cdf / q - 1.0).abs() < 1e-7, "{q}: {cdf}");
        }
        // K = 15 dB: the 2% fade is 2.6 dB deep (a sampled estimate gave 2.63 dB).
        let d = f.fade_depth_db(LINK_RESERVE_QUANTILE);
        assert!((d - 2.63).abs() < 0.03, "{d}");
        // Without a line of sight, |ι|² is exponential with mean 1: the q-quantile is
        // −ln(1 − q).
        let rayleigh = RicianFading {
            k_db: -100.0,
            correlation: 0.0,
        };
        for q in [0.01f64, 0.1, 0.5] {
            let want = -10.0 * (-(1.0 - q).ln()).log10();
            let got = rayleigh.fade_depth_db(q);
            assert!((got - want).abs() < 1e-4, "{q}: {got} vs {want}");
        }
    }

    #[test]
    fn bad_link_keys_are_named() {
        let ok = validate_link("truth", 15.0, Some(0.9), None, -30.0, 1e-4);
        assert!(ok.is_ok());
        let e = validate_link("truth", 15.0, Some(1.5), None, -30.0, 1e-4).unwrap_err();
        assert!(e.contains("truth.fading_correlation = 1.5"), "{e}");
        let e = validate_link("monte_carlo", 15.0, Some(0.5), Some(3.0), -30.0, 1e-4).unwrap_err();
        assert!(e.contains("not both"), "{e}");
        let e = validate_link("truth", 15.0, None, Some(-1.0), -30.0, 1e-4).unwrap_err();
        assert!(e.contains("coherence_time"), "{e}");
        let e = validate_link("truth", 15.0, None, None, f64::NAN, 1e-4).unwrap_err();
        assert!(e.contains("csi_nmse_db"), "{e}");
        let e = validate_link("truth", 15.0, None, None, -30.0, 0.0).unwrap_err();
        assert!(e.contains("outage_probability = 0"), "{e}");
        assert!((resolve_correlation(None, Some(9.5), 1.0) - (-1.0f64 / 9.5).exp()).abs() < 1e-15);
        assert_eq!(
            resolve_correlation(None, None, 1.0),
            DEFAULT_FADING_CORRELATION
        );
    }
}
