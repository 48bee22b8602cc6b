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
    /// Hard faults drawn per run (`[monte_carlo.faults]`); none by default.
    pub faults: FaultRanges,
}

/// The faults of a Monte Carlo study (`[monte_carlo.faults]`, `docs/model.md` §28): each is
/// off when its key is absent; when and where it strikes is drawn per run from the run's
/// seed, over the slots of the run's plan.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FaultRanges {
    /// USV thrust limit after a thrust loss, fraction of nominal (on top of
    /// `thrust_fraction_min`'s draw), from a slot drawn uniformly in the middle 80% of the
    /// plan's slots.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thrust_fraction: Option<f64>,
    /// Slots without a position fix, for the UAV or the USV (drawn, even odds), from a slot
    /// drawn as the thrust loss's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dropout_slots: Option<usize>,
    /// Extra path loss (dB) of a link blockage that starts in one of the plan's hover slots
    /// (drawn uniformly among them).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub blockage_db: Option<f64>,
    /// Length of the blockage (slots); 5 when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub blockage_slots: Option<usize>,
    /// UAV battery capacity above the plan's UAV energy, as a fraction of it (0.1: a battery
    /// 10% above the plan).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub battery_margin: Option<f64>,
    /// The battery's reserve as a fraction of the plan's UAV energy; 0.02 when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub battery_reserve: Option<f64>,
}

/// Blockage length (slots) when `blockage_slots` is absent.
pub const DEFAULT_BLOCKAGE_SLOTS: usize = 5;
/// Battery reserve (fraction of the plan's UAV energy) when `battery_reserve` is absent.
pub const DEFAULT_BATTERY_RESERVE: f64 = 0.02;

/// A named fault at a severity: what `sim monte-carlo --fault KIND --severity S` draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FaultKind {
    /// Thrust to `0.5^s` of nominal.
    Thrust,
    /// One vehicle's fix lost for `10 s` slots.
    Dropout,
    /// `15 s` dB for `5 s` slots during a hover.
    Blockage,
    /// A battery `10/s` % above the plan's UAV energy, 2% of it in reserve.
    Battery,
}

impl FaultKind {
    /// Every kind, in the README's order.
    pub const ALL: [FaultKind; 4] = [
        FaultKind::Thrust,
        FaultKind::Dropout,
        FaultKind::Blockage,
        FaultKind::Battery,
    ];

    /// `thrust`, `dropout`, `blockage` or `battery`.
    pub fn name(self) -> &'static str {
        match self {
            FaultKind::Thrust => "thrust",
            FaultKind::Dropout => "dropout",
            FaultKind::Blockage => "blockage",
            FaultKind::Battery => "battery",
        }
    }

    /// The kind named `name`.
    pub fn parse(name: &str) -> Result<FaultKind, String> {
        FaultKind::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| {
                format!("fault `{name}`: must be one of thrust, dropout, blockage, battery")
            })
    }

    /// The ranges of this fault alone at severity `s` (1: the moderate severity of the README's
    /// table; 2: twice as severe).
    pub fn at(self, s: f64) -> FaultRanges {
        let none = FaultRanges::default();
        match self {
            FaultKind::Thrust => FaultRanges {
                thrust_fraction: Some(0.5f64.powf(s)),
                ..none
            },
            FaultKind::Dropout => FaultRanges {
                dropout_slots: Some((10.0 * s).round().max(1.0) as usize),
                ..none
            },
            FaultKind::Blockage => FaultRanges {
                blockage_db: Some(15.0 * s),
                blockage_slots: Some((5.0 * s).round().max(1.0) as usize),
                ..none
            },
            FaultKind::Battery => FaultRanges {
                battery_margin: Some(0.1 / s),
                battery_reserve: Some(DEFAULT_BATTERY_RESERVE),
                ..none
            },
        }
    }
}

impl FaultRanges {
    /// Whether no fault is drawn.
    pub fn is_none(&self) -> bool {
        *self == FaultRanges::default()
    }

    /// Checks the ranges; the message names the key.
    pub fn validate(&self) -> Result<(), String> {
        let key = |k: &str| format!("monte_carlo.faults.{k}");
        if let Some(f) = self.thrust_fraction
            && !(f.is_finite() && f > 0.0 && f <= 1.0)
        {
            return Err(format!(
                "{} = {f}: must be a fraction of nominal in (0, 1]",
                key("thrust_fraction")
            ));
        }
        let max = models::faults::MAX_FAULT_SLOTS;
        for (k, v) in [
            ("dropout_slots", self.dropout_slots),
            ("blockage_slots", self.blockage_slots),
        ] {
            if let Some(v) = v
                && !(1..=max).contains(&v)
            {
                return Err(format!(
                    "{} = {v}: must be a number of slots in [1, {max}]",
                    key(k)
                ));
            }
        }
        if let Some(db) = self.blockage_db
            && !(db.is_finite() && db > 0.0 && db <= 60.0)
        {
            return Err(format!(
                "{} = {db}: must be a loss in dB in (0, 60]",
                key("blockage_db")
            ));
        }
        if let Some(m) = self.battery_margin
            && !(m.is_finite() && m > -0.5 && m <= 10.0)
        {
            return Err(format!(
                "{} = {m}: must be a fraction of the plan's UAV energy in (-0.5, 10]",
                key("battery_margin")
            ));
        }
        if let Some(r) = self.battery_reserve {
            let margin = self.battery_margin.unwrap_or(0.0);
            if !(r.is_finite() && r >= 0.0 && r < 1.0 + margin) {
                return Err(format!(
                    "{} = {r}: must be a fraction of the plan's UAV energy in [0, 1 + battery_margin)",
                    key("battery_reserve")
                ));
            }
        }
        Ok(())
    }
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
            faults: FaultRanges::default(),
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
        self.faults.validate()?;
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
