//! The `[monte_carlo]` table of a scenario: the ranges a robustness study draws from.

use models::fading::{
    ChannelState, DEFAULT_CSI_NMSE_DB, DEFAULT_OUTAGE_PROBABILITY, DEFAULT_RICIAN_K_DB,
    validate_link,
};
use serde::{Deserialize, Serialize};

/// Ranges of the perturbations of a Monte Carlo run. Every value is drawn per run from its own
/// seed; the defaults are moderate sea and sensor conditions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MonteCarloSpec {
    /// Redraw the target layout from the scenario's generator (ignored for explicit positions).
    pub redraw_layout: bool,
    /// Relative amplitude error of the true current: scale ~ U(1 − a, 1 + a).
    pub current_scale_error: f64,
    /// Largest shift of the current pattern (m), each axis ~ U(−s, s).
    pub current_shift: f64,
    /// Largest gust amplitude (m/s), ~ U(0, g).
    pub gust_amplitude: f64,
    /// Random-flow standard deviation (m/s per axis).
    pub current_noise: f64,
    /// Standard deviation of the position measurements given to the replanner (m).
    pub position_noise: f64,
    /// Draw Rician small-scale fading on the UAV-USV link.
    pub fading: bool,
    /// Rician K-factor of the link (dB).
    pub rician_k_db: f64,
    /// Per-slot correlation of the fading's scattered part in [0, 1] (0: i.i.d. per slot);
    /// [`models::fading::DEFAULT_FADING_CORRELATION`] when neither this nor `coherence_time`
    /// is given.
    pub fading_correlation: Option<f64>,
    /// Coherence time (s) of the fading instead: `ρ = exp(−δ/T_c)`.
    pub coherence_time: Option<f64>,
    /// What the replanner knows of the link each slot: `none`, `delayed`, `estimated`.
    pub channel_state: ChannelState,
    /// NMSE of the pilot channel estimate (dB).
    pub csi_nmse_db: f64,
    /// Per-slot outage probability the replanner's beams are designed for.
    pub outage_probability: f64,
    /// Lowest USV thrust limit as a fraction of nominal, ~ U(f, 1).
    pub thrust_fraction_min: f64,
}

impl Default for MonteCarloSpec {
    fn default() -> Self {
        Self {
            redraw_layout: true,
            current_scale_error: 0.2,
            current_shift: 10.0,
            gust_amplitude: 0.3,
            current_noise: 0.05,
            position_noise: 0.3,
            fading: true,
            rician_k_db: DEFAULT_RICIAN_K_DB,
            fading_correlation: None,
            coherence_time: None,
            channel_state: ChannelState::default(),
            csi_nmse_db: DEFAULT_CSI_NMSE_DB,
            outage_probability: DEFAULT_OUTAGE_PROBABILITY,
            thrust_fraction_min: 0.8,
        }
    }
}

impl MonteCarloSpec {
    /// No perturbation at all: every run flies the model.
    pub fn none() -> Self {
        Self {
            redraw_layout: false,
            current_scale_error: 0.0,
            current_shift: 0.0,
            gust_amplitude: 0.0,
            current_noise: 0.0,
            position_noise: 0.0,
            fading: false,
            thrust_fraction_min: 1.0,
            ..Self::default()
        }
    }

    /// Checks the ranges.
    pub fn validate(&self) -> Result<(), String> {
        let checks = [
            ("current_scale_error", self.current_scale_error, 0.0, 1.0),
            ("current_shift", self.current_shift, 0.0, 1e4),
            ("gust_amplitude", self.gust_amplitude, 0.0, 20.0),
            ("current_noise", self.current_noise, 0.0, 20.0),
            ("position_noise", self.position_noise, 0.0, 100.0),
            ("thrust_fraction_min", self.thrust_fraction_min, 0.05, 1.0),
        ];
        for (f, v, lo, hi) in checks {
            if !(v.is_finite() && v >= lo && v <= hi) {
                return Err(format!("monte_carlo.{f} = {v}: must be in [{lo}, {hi}]"));
            }
        }
        validate_link(
            "monte_carlo",
            self.rician_k_db,
            self.fading_correlation,
            self.coherence_time,
            self.csi_nmse_db,
            self.outage_probability,
        )
    }
}
