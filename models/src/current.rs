//! Water current fields.
//!
//! [`CurrentField`] is what every consumer sees: the planner evaluates the scenario's model, the
//! simulator may use a different "truth" field. The paper's wave-like field (Alvarez et al. 2004,
//! Section VI; `docs/model.md` §11) is [`Current::Wave`].

use crate::fading::{
    ChannelState, DEFAULT_CSI_NMSE_DB, DEFAULT_OUTAGE_PROBABILITY, DEFAULT_RICIAN_K_DB, LinkModel,
    RicianFading, resolve_correlation, validate_link,
};
use crate::rng::mix;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// A (possibly time-varying) horizontal current field, velocities in m/s.
pub trait CurrentField: Send + Sync {
    /// Current velocity at point `b` (m) and time `t` (s since the mission start).
    fn velocity_at(&self, b: &Vector2<f64>, t: f64) -> Vector2<f64>;

    /// An upper bound on the current's speed anywhere, at any time (m/s); infinite when unknown.
    fn max_speed(&self) -> f64 {
        f64::INFINITY
    }

    /// A box `(lo, hi)` (m/s, per axis) that holds the current's velocity anywhere, at any
    /// time; `None` when unknown. With [`CurrentField::max_speed`] it bounds what the water can
    /// do for or against the USV ([`crate::usv_energy::least_usv_energy`]).
    fn velocity_box(&self) -> Option<(Vector2<f64>, Vector2<f64>)> {
        None
    }

    /// Mean velocity and mean squared speed over the `n ≥ 1` points
    /// `from + (to − from) k / n`, `k = 0..n` (the start points of `n` equal segments), at
    /// time `t`: the sampled integrals of eq. (cost).
    fn segment_means(
        &self,
        from: &Vector2<f64>,
        to: &Vector2<f64>,
        n: usize,
        t: f64,
    ) -> (Vector2<f64>, f64) {
        let n = n.max(1);
        let mut mean = Vector2::zeros();
        let mut m2 = 0.0;
        for k in 0..n {
            let w = self.velocity_at(&(from + (to - from) * (k as f64 / n as f64)), t);
            mean += w;
            m2 += w.norm_squared();
        }
        (mean / n as f64, m2 / n as f64)
    }
}

/// The current models a scenario can name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Current {
    /// Still water.
    None,
    /// The paper's wave-like field:
    /// `v_x = vw_max (0.8 − 0.03 sin(0.06 x) cos(0.03 y))`, `v_y = −vw_max cos(0.06 x) cos(0.03 y)`.
    /// `vw_max` may be negative (reversed flow).
    Wave {
        /// Maximum flow speed `v_max^w` (m/s); the sign reverses the flow.
        vw_max: f64,
    },
}

impl Default for Current {
    fn default() -> Self {
        Current::Wave { vw_max: 1.0 }
    }
}

impl Current {
    /// Short description for tables and logs.
    pub fn describe(&self) -> String {
        match self {
            Current::None => "none".into(),
            Current::Wave { vw_max } => format!("wave, vw_max = {vw_max} m/s"),
        }
    }
}

impl CurrentField for Current {
    fn velocity_at(&self, b: &Vector2<f64>, _t: f64) -> Vector2<f64> {
        match *self {
            Current::None => Vector2::zeros(),
            Current::Wave { vw_max } => {
                let (x, y) = (b.x, b.y);
                Vector2::new(
                    vw_max * (0.8 - 0.03 * (0.06 * x).sin() * (0.03 * y).cos()),
                    -vw_max * (0.06 * x).cos() * (0.03 * y).cos(),
                )
            }
        }
    }

    /// The wave field's phases advance by a fixed angle per sample, so the samples' sines and
    /// cosines follow by rotation (angle addition) from the first: three `sin_cos` per leg
    /// instead of two per sample, the same values to rounding.
    fn segment_means(
        &self,
        from: &Vector2<f64>,
        to: &Vector2<f64>,
        n: usize,
        _t: f64,
    ) -> (Vector2<f64>, f64) {
        let Current::Wave { vw_max } = *self else {
            return (Vector2::zeros(), 0.0);
        };
        let n = n.max(1);
        let step = (to - from) / n as f64;
        let (mut sx, mut cx) = (0.06 * from.x).sin_cos();
        let (mut sy, mut cy) = (0.03 * from.y).sin_cos();
        let (dsx, dcx) = (0.06 * step.x).sin_cos();
        let (dsy, dcy) = (0.03 * step.y).sin_cos();
        let mut mean = Vector2::zeros();
        let mut m2 = 0.0;
        for _ in 0..n {
            let w = Vector2::new(vw_max * (0.8 - 0.03 * sx * cy), -vw_max * cx * cy);
            mean += w;
            m2 += w.norm_squared();
            (sx, cx) = (sx * dcx + cx * dsx, cx * dcx - sx * dsx);
            (sy, cy) = (sy * dcy + cy * dsy, cy * dcy - sy * dsy);
        }
        (mean / n as f64, m2 / n as f64)
    }

    fn max_speed(&self) -> f64 {
        match *self {
            Current::None => 0.0,
            // |v_x| ≤ 0.83 |vw_max|, |v_y| ≤ |vw_max|.
            Current::Wave { vw_max } => vw_max.abs() * (0.83f64.powi(2) + 1.0).sqrt(),
        }
    }

    /// The wave field's `v_x` stays within `vw_max (0.8 ± 0.03)`: the flow never stops.
    fn velocity_box(&self) -> Option<(Vector2<f64>, Vector2<f64>)> {
        match *self {
            Current::None => Some((Vector2::zeros(), Vector2::zeros())),
            Current::Wave { vw_max } => {
                let (a, b) = (0.77 * vw_max, 0.83 * vw_max);
                let y = vw_max.abs();
                Some((Vector2::new(a.min(b), -y), Vector2::new(a.max(b), y)))
            }
        }
    }
}

/// How the simulated world differs from the planner's model (the scenario's `[truth]` table):
/// the true current and, from `fading` on, the UAV-USV link's small-scale fading, what the
/// in-loop replanner knows of it and the outage probability it designs for
/// ([`crate::fading`]). The default is the model itself (no fading).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Truth {
    /// Amplitude factor of the true field relative to the model (1 = the model).
    pub scale: f64,
    /// Shift of the pattern (m): the truth at `b` is the model at `b − shift`.
    pub shift: [f64; 2],
    /// Amplitude (m/s) of a uniform sinusoidal gust added to the field.
    pub gust_amplitude: f64,
    /// Period of the gust (s).
    pub gust_period: f64,
    /// Direction of the gust (degrees from +x, counter-clockwise).
    pub gust_direction_deg: f64,
    /// Standard deviation (m/s, per axis) of a random flow, constant per 10 m cell and slot.
    pub noise: f64,
    /// Seed of the random flow (and, mixed, of the link's fading and pilot noise).
    pub seed: u64,
    /// Rician small-scale fading on the UAV-USV link; off, ι = 1 as when planning.
    pub fading: bool,
    /// K-factor of the fading (dB).
    pub rician_k_db: f64,
    /// Per-slot correlation of the fading's scattered part in [0, 1] (0: i.i.d. per slot);
    /// [`crate::fading::DEFAULT_FADING_CORRELATION`] when neither this nor `coherence_time`
    /// is given.
    pub fading_correlation: Option<f64>,
    /// Coherence time (s) instead of the correlation: `ρ = exp(−δ/T_c)`.
    pub coherence_time: Option<f64>,
    /// What the replanner knows of the link each slot: `none`, `delayed`, `estimated`.
    pub channel_state: ChannelState,
    /// NMSE of the pilot (least-squares) channel estimate (dB).
    pub csi_nmse_db: f64,
    /// Per-slot probability of the rate falling below Γ_c that the replanner designs for.
    pub outage_probability: f64,
}

impl Default for Truth {
    fn default() -> Self {
        Truth {
            scale: 1.0,
            shift: [0.0, 0.0],
            gust_amplitude: 0.0,
            gust_period: 60.0,
            gust_direction_deg: 0.0,
            noise: 0.0,
            seed: 0,
            fading: false,
            rician_k_db: DEFAULT_RICIAN_K_DB,
            fading_correlation: None,
            coherence_time: None,
            channel_state: ChannelState::default(),
            csi_nmse_db: DEFAULT_CSI_NMSE_DB,
            outage_probability: DEFAULT_OUTAGE_PROBABILITY,
        }
    }
}

impl Truth {
    /// Whether the truth equals the model.
    pub fn is_model(&self) -> bool {
        *self == Truth::default()
    }

    /// Checks the ranges; returns the first offending field and what is allowed.
    pub fn validate(&self) -> Result<(), String> {
        let finite = [
            ("scale", self.scale),
            ("shift[0]", self.shift[0]),
            ("shift[1]", self.shift[1]),
            ("gust_amplitude", self.gust_amplitude),
            ("gust_period", self.gust_period),
            ("gust_direction_deg", self.gust_direction_deg),
            ("noise", self.noise),
        ];
        for (f, v) in finite {
            if !v.is_finite() {
                return Err(format!("truth.{f} = {v}: must be a finite number"));
            }
        }
        if self.scale < 0.0 {
            return Err(format!("truth.scale = {}: must be >= 0", self.scale));
        }
        if self.gust_period <= 0.0 {
            return Err(format!(
                "truth.gust_period = {}: must be > 0 s",
                self.gust_period
            ));
        }
        if self.noise < 0.0 || self.gust_amplitude < 0.0 {
            return Err("truth.noise and truth.gust_amplitude must be >= 0 m/s".into());
        }
        validate_link(
            "truth",
            self.rician_k_db,
            self.fading_correlation,
            self.coherence_time,
            self.csi_nmse_db,
            self.outage_probability,
        )
    }

    /// The link's fading process and channel state for slots of `slot` seconds; `None` without
    /// fading.
    pub fn link(&self, slot: f64) -> Option<LinkModel> {
        self.fading.then(|| LinkModel {
            fading: RicianFading {
                k_db: self.rician_k_db,
                correlation: resolve_correlation(
                    self.fading_correlation,
                    self.coherence_time,
                    slot,
                ),
            },
            state: self.channel_state,
            pilot_nmse: 10f64.powf(self.csi_nmse_db / 10.0),
            outage: self.outage_probability,
        })
    }
}

/// The true current of a simulation: the model field transformed by a [`Truth`].
#[derive(Debug, Clone, PartialEq)]
pub struct TrueCurrent {
    /// The planner's model.
    pub model: Current,
    /// How the truth differs.
    pub truth: Truth,
}

impl CurrentField for TrueCurrent {
    fn velocity_at(&self, b: &Vector2<f64>, t: f64) -> Vector2<f64> {
        let tr = &self.truth;
        let shifted = b - Vector2::new(tr.shift[0], tr.shift[1]);
        let mut v = self.model.velocity_at(&shifted, t) * tr.scale;
        if tr.gust_amplitude > 0.0 {
            let a = tr.gust_direction_deg.to_radians();
            let g = tr.gust_amplitude * (2.0 * std::f64::consts::PI * t / tr.gust_period).sin();
            v += Vector2::new(a.cos(), a.sin()) * g;
        }
        if tr.noise > 0.0 {
            let cell = |x: f64| (x / 10.0).floor() as i64 as u64;
            let key = mix(tr.seed ^ mix(cell(b.x) ^ mix(cell(b.y) ^ mix(t.floor() as i64 as u64))));
            let u1 = ((mix(key) >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
            let u2 = ((mix(key ^ 0xABCD) >> 11) as f64) / (1u64 << 53) as f64;
            let r = (-2.0 * u1.ln()).sqrt() * tr.noise;
            let th = 2.0 * std::f64::consts::PI * u2;
            v += Vector2::new(r * th.cos(), r * th.sin());
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wave_field_at_two_points_by_hand() {
        let c = Current::Wave { vw_max: 1.0 };
        let v0 = c.velocity_at(&Vector2::new(0.0, 0.0), 0.0);
        assert!((v0 - Vector2::new(0.8, -1.0)).norm() < 1e-12);
        // sin(6) = -0.279415, cos(6) = 0.960170, cos(1.5) = 0.0707372.
        let v1 = c.velocity_at(&Vector2::new(100.0, 50.0), 0.0);
        assert!((v1.x - 0.8006).abs() < 1e-4, "{v1:?}");
        assert!((v1.y + 0.0679).abs() < 1e-4, "{v1:?}");
        let reversed = Current::Wave { vw_max: -3.0 }.velocity_at(&Vector2::new(100.0, 50.0), 0.0);
        assert!((reversed + v1 * 3.0).norm() < 1e-12);
        assert_eq!(
            Current::None.velocity_at(&Vector2::new(3.0, 4.0), 9.0),
            Vector2::zeros()
        );
    }

    #[test]
    fn the_wave_field_stays_in_its_box_and_under_its_speed_bound() {
        for c in [
            Current::Wave { vw_max: 1.0 },
            Current::Wave { vw_max: -3.0 },
            Current::None,
        ] {
            let (lo, hi) = c.velocity_box().unwrap();
            let mut seen_lo = Vector2::repeat(f64::INFINITY);
            let mut seen_hi = Vector2::repeat(f64::NEG_INFINITY);
            for i in 0..200 {
                for j in 0..200 {
                    let b = Vector2::new(i as f64 * 1.37 - 50.0, j as f64 * 2.11 - 80.0);
                    let w = c.velocity_at(&b, 0.0);
                    assert!(
                        w.x >= lo.x - 1e-12 && w.x <= hi.x + 1e-12,
                        "{c:?} at {b:?}: {w:?}"
                    );
                    assert!(
                        w.y >= lo.y - 1e-12 && w.y <= hi.y + 1e-12,
                        "{c:?} at {b:?}: {w:?}"
                    );
                    assert!(w.norm() <= c.max_speed() + 1e-12);
                    seen_lo = seen_lo.inf(&w);
                    seen_hi = seen_hi.sup(&w);
                }
            }
            // And the box is no wider than the field (within the grid's sampling).
            assert!(
                (seen_lo - lo).amax() < 0.01 * (1.0 + lo.amax()),
                "{c:?}: {seen_lo:?}"
            );
            assert!(
                (seen_hi - hi).amax() < 0.01 * (1.0 + hi.amax()),
                "{c:?}: {seen_hi:?}"
            );
        }
    }

    /// The trait's sampling loop, for comparison with the wave field's rotation.
    struct Sampled(Current);

    impl CurrentField for Sampled {
        fn velocity_at(&self, b: &Vector2<f64>, t: f64) -> Vector2<f64> {
            self.0.velocity_at(b, t)
        }
    }

    #[test]
    fn segment_means_by_rotation_equal_the_sampled_ones() {
        for c in [
            Current::Wave { vw_max: 1.0 },
            Current::Wave { vw_max: -3.0 },
            Current::None,
        ] {
            for (from, to, n) in [
                (Vector2::new(0.0, 0.0), Vector2::new(100.0, 50.0), 10),
                (Vector2::new(-40.0, 310.0), Vector2::new(260.0, -20.0), 45),
                (Vector2::new(5.0, 5.0), Vector2::new(5.0, 5.0), 1),
                (Vector2::new(12.0, -7.0), Vector2::new(-3.0, 90.0), 200),
            ] {
                let (mean, m2) = c.segment_means(&from, &to, n, 0.0);
                let (want_mean, want_m2) = Sampled(c.clone()).segment_means(&from, &to, n, 0.0);
                assert!(
                    (mean - want_mean).norm() < 1e-12,
                    "{mean:?} vs {want_mean:?}"
                );
                assert!((m2 - want_m2).abs() < 1e-12, "{m2} vs {want_m2}");
            }
        }
    }
}
