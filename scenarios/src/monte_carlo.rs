//! The `[monte_carlo]` table of a scenario: the ranges a robustness study draws from.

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
            rician_k_db: 15.0,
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
            rician_k_db: 15.0,
            thrust_fraction_min: 1.0,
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
        let k = self.rician_k_db;
        if !(k.is_finite() && (-30.0..=60.0).contains(&k)) {
            return Err(format!(
                "monte_carlo.rician_k_db = {k}: must be in [-30, 60] dB"
            ));
        }
        Ok(())
    }
}
