//! The parameter set of the system model (paper Table I, completed as `docs/model.md` §2 says).
//!
//! All quantities are SI units; a name ending in `_db` or `_dbm` is in decibels. The linear
//! values the formulas use come from the accessor methods ([`Params::rho0`], [`Params::beta`],
//! [`Params::noise_comm`], ...), so that the conversion rule of `docs/model.md` §1 lives in one
//! place: a gain in dBm is read as the *amplitude* `10^(x/10) * 1e-3`, a noise power in dBm as
//! watts, an SNR in dB as a power ratio.

use serde::{Deserialize, Serialize};

/// A parameter outside its allowed range. Names the field, the value and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} = {value}: {allowed}")]
pub struct ParamError {
    /// Parameter name, as written in a scenario file.
    pub field: &'static str,
    /// The offending value, formatted.
    pub value: String,
    /// What would be accepted.
    pub allowed: String,
}

/// Geometry of the UAV's antenna array. Every geometry has unit-modulus steering entries, so
/// the closed forms in `M` ([`crate::thresholds`]: array gain `M` towards the USV, `M²` for a
/// sensed target) hold for each with `M` = [`Params::antennas`] elements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ArrayGeometry {
    /// The paper's array: the steering vector depends only on `cos(phi) = H / dist`
    /// (a vertical ULA). Targets at the same distance cannot be separated (`docs/model.md` §19).
    #[default]
    Vertical,
    /// A ULA along the x axis: the phase depends on the direction cosine `dx / dist`, which
    /// resolves azimuth. Off by default; an option for studies beyond the paper.
    Horizontal,
    /// A uniform planar array of `x` by `y` elements at half a wavelength in the horizontal
    /// plane, facing down: the phase of element `(i, j)` is `π (i u_x + j u_y)` with `u` the
    /// unit vector from the UAV to the point, so it resolves both azimuth and elevation.
    /// `x · y` must equal [`Params::antennas`]. A scenario file writes it
    /// `array = "planar"`, `antennas_x = x`, `antennas_y = y` (see `scenarios`); in JSON it is
    /// `{"planar": {"x": .., "y": ..}}`.
    Planar {
        /// Elements along the x axis.
        x: usize,
        /// Elements along the y axis.
        y: usize,
    },
}

impl ArrayGeometry {
    /// The name a scenario file uses: `vertical`, `horizontal` or `planar`.
    pub fn kind(&self) -> &'static str {
        match self {
            ArrayGeometry::Vertical => "vertical",
            ArrayGeometry::Horizontal => "horizontal",
            ArrayGeometry::Planar { .. } => "planar",
        }
    }

    /// A short label: `vertical`, `horizontal`, or `planar 2x2`.
    pub fn label(&self) -> String {
        match self {
            ArrayGeometry::Planar { x, y } => format!("planar {x}x{y}"),
            other => other.kind().to_string(),
        }
    }
}

/// Every parameter of the model. Field names are the scenario-file names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Params {
    /// H, UAV flight altitude (m).
    pub altitude: f64,
    /// M, number of UAV antennas.
    pub antennas: usize,
    /// Array geometry (`"vertical"`, the paper's, `"horizontal"` or `"planar"`).
    pub array: ArrayGeometry,
    /// δ, slot length (s).
    pub slot: f64,
    /// N_s, scanning rounds per slot.
    pub scan_rounds: usize,
    /// t_p, pulse duration of one scanning round (s).
    pub pulse: f64,
    /// ρ0, communication channel gain at 1 m (dBm, read as an amplitude gain).
    pub rho0_dbm: f64,
    /// β, sensing channel gain (dBm, read as an amplitude gain).
    pub beta_dbm: f64,
    /// σ_c², noise power at the USV in flying mode (dBm).
    pub noise_comm_dbm: f64,
    /// σ_s², noise power of the UAV's sensing receiver, per antenna (dBm).
    pub noise_sense_dbm: f64,
    /// σ_h², noise power at the USV in hovering mode (dBm).
    pub noise_hover_dbm: f64,
    /// v_uav^max (m/s).
    pub v_uav_max: f64,
    /// v_usv^max, speed of the USV relative to the ground (m/s).
    pub v_usv_max: f64,
    /// p_s, sensing power of assumption A.II, split evenly over the served targets (W).
    pub p_sense: f64,
    /// p_c, communication power of assumption A.I (W).
    pub p_comm: f64,
    /// p_max, the UAV's radiated power budget per slot (W).
    pub p_max: f64,
    /// α, USV drag constant (kg/s), eq. (h111).
    pub alpha: f64,
    /// η, mean radar cross section of a target (m²).
    pub rcs: f64,
    /// ε, relative convergence tolerance of every iterative method.
    pub epsilon: f64,
    /// Γ_s^total, cumulative sensing SNR each target needs over its hover (dB), eq. (p0-9).
    pub gamma_s_total_db: f64,
    /// Γ_s, per-slot sensing SNR that defines the sensing reach D_s (dB), eq. (sensingconstraint).
    pub gamma_s_db: f64,
    /// Γ_c = Γ_f = Γ_h, minimum communication rate every slot (bit/s/Hz), eq. (p0-1).
    pub gamma_c: f64,
    /// Z, the most targets sensed from one hover point, assumption A.IV.
    pub z_max: usize,
    /// r_1, safety radius of an obstacle that does not give its own (m), eq. (p0-3).
    pub obstacle_radius: f64,
    /// U0, blade profile power (W), eq. (fly11).
    pub u0: f64,
    /// U1, induced power in hover (W), eq. (fly11).
    pub u1: f64,
    /// U_tip, rotor blade tip speed (m/s).
    pub u_tip: f64,
    /// v0, mean rotor induced velocity in hover (m/s).
    pub v0: f64,
    /// d0, fuselage drag ratio.
    pub d0: f64,
    /// ρ, air density (kg/m³).
    pub air_density: f64,
    /// s, rotor solidity (the paper's φ in Table I).
    pub solidity: f64,
    /// A, rotor disc area (m²).
    pub rotor_area: f64,
}

impl Default for Params {
    /// The paper's Table I with the missing constants of `docs/model.md` §2.
    fn default() -> Self {
        Self {
            altitude: 100.0,
            antennas: 4,
            array: ArrayGeometry::Vertical,
            slot: 1.0,
            scan_rounds: 100,
            pulse: 0.005,
            rho0_dbm: 14.8,
            beta_dbm: 14.8,
            noise_comm_dbm: -110.0,
            noise_sense_dbm: -110.0,
            noise_hover_dbm: -110.0,
            v_uav_max: 20.0,
            v_usv_max: 10.0,
            p_sense: 5.0,
            p_comm: 5.0,
            p_max: 20.0,
            alpha: 20.0,
            rcs: 0.1,
            epsilon: 1e-3,
            gamma_s_total_db: 12.0,
            gamma_s_db: 3.0,
            gamma_c: 13.0,
            z_max: 8,
            obstacle_radius: 10.0,
            u0: 80.0,
            u1: 88.63,
            u_tip: 120.0,
            v0: 4.03,
            d0: 0.6,
            air_density: 1.225,
            solidity: 0.05,
            rotor_area: 0.503,
        }
    }
}

/// Converts a level in dBm to watts: `10^(x/10) * 1e-3`.
pub fn dbm_to_watt(dbm: f64) -> f64 {
    10f64.powf(dbm / 10.0) * 1e-3
}

/// Converts a ratio in dB to a linear power ratio: `10^(x/10)`.
pub fn db_to_linear(db: f64) -> f64 {
    10f64.powf(db / 10.0)
}

/// Converts a linear power ratio to dB.
pub fn linear_to_db(x: f64) -> f64 {
    10.0 * x.log10()
}

impl Params {
    /// ρ0 as a linear amplitude gain.
    pub fn rho0(&self) -> f64 {
        dbm_to_watt(self.rho0_dbm)
    }
    /// β as a linear amplitude gain.
    pub fn beta(&self) -> f64 {
        dbm_to_watt(self.beta_dbm)
    }
    /// σ_c² in watts.
    pub fn noise_comm(&self) -> f64 {
        dbm_to_watt(self.noise_comm_dbm)
    }
    /// σ_s² in watts.
    pub fn noise_sense(&self) -> f64 {
        dbm_to_watt(self.noise_sense_dbm)
    }
    /// σ_h² in watts.
    pub fn noise_hover(&self) -> f64 {
        dbm_to_watt(self.noise_hover_dbm)
    }
    /// Γ_s as a linear ratio.
    pub fn gamma_s(&self) -> f64 {
        db_to_linear(self.gamma_s_db)
    }
    /// Γ_s^total as a linear ratio.
    pub fn gamma_s_total(&self) -> f64 {
        db_to_linear(self.gamma_s_total_db)
    }
    /// The SNR (or SINR) a slot needs for rate Γ_c: `2^Γ_c - 1`.
    pub fn comm_snr_threshold(&self) -> f64 {
        2f64.powf(self.gamma_c) - 1.0
    }
    /// `N_s t_p / δ`, the fraction of each slot spent transmitting: the factor of (ccc), (sen121).
    pub fn duty(&self) -> f64 {
        self.scan_rounds as f64 * self.pulse / self.slot
    }
    /// UAV power in hover, `U0 + U1` (W).
    pub fn hover_power(&self) -> f64 {
        self.u0 + self.u1
    }

    /// Checks every parameter against its allowed range; the first violation is returned.
    pub fn validate(&self) -> Result<(), ParamError> {
        let floats: [(&'static str, f64); 30] = [
            ("altitude", self.altitude),
            ("slot", self.slot),
            ("pulse", self.pulse),
            ("rho0_dbm", self.rho0_dbm),
            ("beta_dbm", self.beta_dbm),
            ("noise_comm_dbm", self.noise_comm_dbm),
            ("noise_sense_dbm", self.noise_sense_dbm),
            ("noise_hover_dbm", self.noise_hover_dbm),
            ("v_uav_max", self.v_uav_max),
            ("v_usv_max", self.v_usv_max),
            ("p_sense", self.p_sense),
            ("p_comm", self.p_comm),
            ("p_max", self.p_max),
            ("alpha", self.alpha),
            ("rcs", self.rcs),
            ("epsilon", self.epsilon),
            ("gamma_s_total_db", self.gamma_s_total_db),
            ("gamma_s_db", self.gamma_s_db),
            ("gamma_c", self.gamma_c),
            ("obstacle_radius", self.obstacle_radius),
            ("u0", self.u0),
            ("u1", self.u1),
            ("u_tip", self.u_tip),
            ("v0", self.v0),
            ("d0", self.d0),
            ("air_density", self.air_density),
            ("solidity", self.solidity),
            ("rotor_area", self.rotor_area),
            ("antennas", self.antennas as f64),
            ("z_max", self.z_max as f64),
        ];
        for (field, value) in floats {
            if !value.is_finite() {
                return Err(ParamError {
                    field,
                    value: value.to_string(),
                    allowed: "must be a finite number".into(),
                });
            }
        }
        let positive = [
            ("altitude", self.altitude, "m"),
            ("slot", self.slot, "s"),
            ("pulse", self.pulse, "s"),
            ("v_uav_max", self.v_uav_max, "m/s"),
            ("v_usv_max", self.v_usv_max, "m/s"),
            ("p_sense", self.p_sense, "W"),
            ("p_comm", self.p_comm, "W"),
            ("p_max", self.p_max, "W"),
            ("alpha", self.alpha, "kg/s"),
            ("rcs", self.rcs, "m^2"),
            ("gamma_c", self.gamma_c, "bit/s/Hz"),
            ("u_tip", self.u_tip, "m/s"),
            ("v0", self.v0, "m/s"),
            ("air_density", self.air_density, "kg/m^3"),
            ("solidity", self.solidity, ""),
            ("rotor_area", self.rotor_area, "m^2"),
        ];
        for (field, value, unit) in positive {
            if value <= 0.0 {
                return Err(ParamError {
                    field,
                    value: value.to_string(),
                    allowed: format!("must be > 0 {unit}").trim_end().to_string(),
                });
            }
        }
        let non_negative = [
            ("obstacle_radius", self.obstacle_radius, "m"),
            ("u0", self.u0, "W"),
            ("u1", self.u1, "W"),
            ("d0", self.d0, ""),
        ];
        for (field, value, unit) in non_negative {
            if value < 0.0 {
                return Err(ParamError {
                    field,
                    value: value.to_string(),
                    allowed: format!("must be >= 0 {unit}").trim_end().to_string(),
                });
            }
        }
        let range = |field: &'static str, value: f64, lo: f64, hi: f64, what: &str| {
            if value < lo || value > hi {
                Err(ParamError {
                    field,
                    value: value.to_string(),
                    allowed: what.to_string(),
                })
            } else {
                Ok(())
            }
        };
        range(
            "antennas",
            self.antennas as f64,
            1.0,
            64.0,
            "must be an integer in 1..=64",
        )?;
        range(
            "scan_rounds",
            self.scan_rounds as f64,
            1.0,
            1e6,
            "must be an integer in 1..=1000000",
        )?;
        range(
            "z_max",
            self.z_max as f64,
            1.0,
            64.0,
            "must be an integer in 1..=64",
        )?;
        if let ArrayGeometry::Planar { x, y } = self.array {
            range(
                "antennas_x",
                x as f64,
                1.0,
                64.0,
                "must be an integer in 1..=64",
            )?;
            range(
                "antennas_y",
                y as f64,
                1.0,
                64.0,
                "must be an integer in 1..=64",
            )?;
            if x * y != self.antennas {
                return Err(ParamError {
                    field: "antennas",
                    value: self.antennas.to_string(),
                    allowed: format!(
                        "must equal antennas_x * antennas_y = {x} * {y} = {} with array = \"planar\"",
                        x * y
                    ),
                });
            }
        }
        range("epsilon", self.epsilon, 1e-9, 0.5, "must be in [1e-9, 0.5]")?;
        range(
            "gamma_c",
            self.gamma_c,
            0.0,
            40.0,
            "must be in (0, 40] bit/s/Hz",
        )?;
        range(
            "gamma_s_db",
            self.gamma_s_db,
            -30.0,
            60.0,
            "must be in [-30, 60] dB",
        )?;
        range(
            "gamma_s_total_db",
            self.gamma_s_total_db,
            -30.0,
            80.0,
            "must be in [-30, 80] dB",
        )?;
        if self.scan_rounds as f64 * self.pulse > self.slot * (1.0 + 1e-12) {
            return Err(ParamError {
                field: "pulse",
                value: self.pulse.to_string(),
                allowed: format!(
                    "scan_rounds * pulse must fit in one slot ({} * pulse <= {} s)",
                    self.scan_rounds, self.slot
                ),
            });
        }
        if self.p_sense + self.p_comm > self.p_max * (1.0 + 1e-12) {
            return Err(ParamError {
                field: "p_max",
                value: self.p_max.to_string(),
                allowed: format!(
                    "must be >= p_sense + p_comm = {} W (assumptions A.I, A.II)",
                    self.p_sense + self.p_comm
                ),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_convert_as_spec_says() {
        let p = Params::default();
        p.validate().unwrap();
        assert!((p.rho0() - 0.0302).abs() < 1e-4);
        assert!((p.noise_comm() - 1e-14).abs() < 1e-20);
        assert!((p.gamma_s() - 1.995).abs() < 1e-3);
        assert!((p.gamma_s_total() - 15.85).abs() < 1e-2);
        assert_eq!(p.comm_snr_threshold(), 8191.0);
        assert!((p.duty() - 0.5).abs() < 1e-15);
        assert!((p.hover_power() - 168.63).abs() < 1e-9);
    }

    #[test]
    fn validation_names_the_field() {
        let bad = Params {
            p_max: -1.0,
            ..Params::default()
        };
        let e = bad.validate().unwrap_err();
        assert_eq!(e.field, "p_max");
        let bad = Params {
            antennas: 0,
            ..Params::default()
        };
        assert_eq!(bad.validate().unwrap_err().field, "antennas");
        let bad = Params {
            alpha: f64::NAN,
            ..Params::default()
        };
        let e = bad.validate().unwrap_err();
        assert_eq!(e.field, "alpha");
        assert!(e.to_string().contains("finite"));
        let bad = Params {
            p_comm: 18.0,
            ..Params::default()
        };
        assert_eq!(bad.validate().unwrap_err().field, "p_max");
    }

    #[test]
    fn a_planar_array_must_have_antennas_x_times_antennas_y_elements() {
        let planar = |x, y, antennas| Params {
            array: ArrayGeometry::Planar { x, y },
            antennas,
            ..Params::default()
        };
        planar(2, 2, 4).validate().unwrap();
        planar(4, 4, 16).validate().unwrap();
        planar(3, 1, 3).validate().unwrap();
        let e = planar(2, 3, 4).validate().unwrap_err();
        assert_eq!(e.field, "antennas");
        assert!(e.allowed.contains("2 * 3 = 6"), "{e}");
        assert_eq!(planar(0, 4, 0).validate().unwrap_err().field, "antennas");
        assert_eq!(planar(0, 4, 4).validate().unwrap_err().field, "antennas_x");
        assert_eq!(
            planar(4, 65, 64).validate().unwrap_err().field,
            "antennas_y"
        );
        // The product is bounded by the antenna count's own range.
        assert_eq!(
            planar(16, 16, 256).validate().unwrap_err().field,
            "antennas"
        );
        assert_eq!(planar(2, 2, 4).array.label(), "planar 2x2");
    }
}
