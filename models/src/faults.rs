//! Hard faults the simulator injects into a run (a scenario's `[faults]` table,
//! `docs/model.md` §28): a USV that loses thrust, a vehicle without a position fix, a blocked
//! link and a UAV battery of finite capacity. The planner never sees them; the closed loop
//! meets them as they happen. None is configured by default, and a scenario without the table
//! flies exactly as before.
//!
//! ```
//! use models::faults::{Blockage, Faults};
//!
//! let faults = Faults {
//!     blockage: Some(Blockage { from_slot: 40, slots: 5, loss_db: 15.0 }),
//!     ..Faults::default()
//! };
//! assert!(faults.validate().is_ok());
//! assert_eq!(faults.blockage_loss_db(42), 15.0);
//! assert_eq!(faults.blockage_loss_db(45), 0.0);
//! ```

use serde::{Deserialize, Serialize};

/// A vehicle of the team.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Vehicle {
    /// The UAV.
    Uav,
    /// The USV.
    Usv,
}

impl Vehicle {
    /// `uav` or `usv`.
    pub fn name(self) -> &'static str {
        match self {
            Vehicle::Uav => "uav",
            Vehicle::Usv => "usv",
        }
    }
}

/// The USV's thrust limit falls to `fraction` of nominal from slot `from_slot` on (a fouled
/// propeller, one motor of two).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrustLoss {
    /// First slot (1-based) with the lower limit.
    pub from_slot: usize,
    /// The limit as a fraction of nominal, in (0, 1].
    pub fraction: f64,
}

/// `vehicle` has no position fix for `slots` slots from `from_slot` (a GNSS outage under a
/// bridge): the replanner dead-reckons it from its last fix.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dropout {
    /// Which vehicle loses its fix.
    pub vehicle: Vehicle,
    /// First slot (1-based) without a fix.
    pub from_slot: usize,
    /// How many slots.
    pub slots: usize,
}

/// The link loses `loss_db` more for `slots` slots from `from_slot` (a ship or a wave crest
/// between the UAV and the USV): the true coefficient is scaled by `10^(−loss_db/20)`, and the
/// replanner learns it through its channel estimate like a fade.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Blockage {
    /// First blocked slot (1-based).
    pub from_slot: usize,
    /// How many slots.
    pub slots: usize,
    /// Extra path loss (dB), in (0, 60].
    pub loss_db: f64,
}

/// The UAV's battery: the loop counts the energy it draws and keeps `reserve_kj` of
/// `capacity_kj` (the rule is the simulator's, `docs/model.md` §28).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Battery {
    /// Usable energy at the start (kJ).
    pub capacity_kj: f64,
    /// Energy the loop must not dip into (kJ), below the capacity.
    pub reserve_kj: f64,
}

/// The faults of one run; each is off when absent.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Faults {
    /// USV thrust loss (`[faults.thrust]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thrust: Option<ThrustLoss>,
    /// Position dropout (`[faults.dropout]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dropout: Option<Dropout>,
    /// Link blockage (`[faults.blockage]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub blockage: Option<Blockage>,
    /// UAV battery (`[faults.battery]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub battery: Option<Battery>,
}

/// Longest dropout or blockage (slots): longer than any mission of the format's bounds.
pub const MAX_FAULT_SLOTS: usize = 100_000;

impl Faults {
    /// Whether no fault is configured.
    pub fn is_none(&self) -> bool {
        *self == Faults::default()
    }

    /// The USV's thrust limit in slot `t` as a fraction of nominal (1 without the fault).
    pub fn thrust_fraction(&self, t: usize) -> f64 {
        match self.thrust {
            Some(f) if t >= f.from_slot => f.fraction,
            _ => 1.0,
        }
    }

    /// Whether `vehicle` has no position fix in slot `t`.
    pub fn without_fix(&self, vehicle: Vehicle, t: usize) -> bool {
        self.dropout
            .is_some_and(|d| d.vehicle == vehicle && t >= d.from_slot && t < d.from_slot + d.slots)
    }

    /// The blockage's extra path loss (dB) in slot `t` (0 outside it).
    pub fn blockage_loss_db(&self, t: usize) -> f64 {
        match self.blockage {
            Some(b) if t >= b.from_slot && t < b.from_slot + b.slots => b.loss_db,
            _ => 0.0,
        }
    }

    /// The first slot any fault acts in, with its name (`thrust`, `dropout`, `blockage`;
    /// the battery acts from the start and is not a timed fault).
    pub fn first(&self) -> Option<(&'static str, usize)> {
        [
            self.thrust.map(|f| ("thrust", f.from_slot)),
            self.dropout.map(|f| ("dropout", f.from_slot)),
            self.blockage.map(|f| ("blockage", f.from_slot)),
        ]
        .into_iter()
        .flatten()
        .min_by_key(|f| f.1)
    }

    /// Checks the ranges; the message names the key (`faults.thrust.fraction = 0: ...`).
    pub fn validate(&self) -> Result<(), String> {
        let slot = |key: &str, v: usize| {
            if v >= 1 {
                Ok(())
            } else {
                Err(format!("faults.{key} = {v}: must be a slot number >= 1"))
            }
        };
        let length = |key: &str, v: usize| {
            if (1..=MAX_FAULT_SLOTS).contains(&v) {
                Ok(())
            } else {
                Err(format!(
                    "faults.{key} = {v}: must be a number of slots in [1, {MAX_FAULT_SLOTS}]"
                ))
            }
        };
        if let Some(f) = self.thrust {
            slot("thrust.from_slot", f.from_slot)?;
            if !(f.fraction.is_finite() && f.fraction > 0.0 && f.fraction <= 1.0) {
                return Err(format!(
                    "faults.thrust.fraction = {}: must be a fraction of nominal in (0, 1]",
                    f.fraction
                ));
            }
        }
        if let Some(d) = self.dropout {
            slot("dropout.from_slot", d.from_slot)?;
            length("dropout.slots", d.slots)?;
        }
        if let Some(b) = self.blockage {
            slot("blockage.from_slot", b.from_slot)?;
            length("blockage.slots", b.slots)?;
            if !(b.loss_db.is_finite() && b.loss_db > 0.0 && b.loss_db <= 60.0) {
                return Err(format!(
                    "faults.blockage.loss_db = {}: must be a loss in dB in (0, 60]",
                    b.loss_db
                ));
            }
        }
        if let Some(b) = self.battery {
            if !(b.capacity_kj.is_finite() && b.capacity_kj > 0.0 && b.capacity_kj <= 1e6) {
                return Err(format!(
                    "faults.battery.capacity_kj = {}: must be an energy in kJ in (0, 1e6]",
                    b.capacity_kj
                ));
            }
            if !(b.reserve_kj.is_finite() && b.reserve_kj >= 0.0 && b.reserve_kj < b.capacity_kj) {
                return Err(format!(
                    "faults.battery.reserve_kj = {}: must be an energy in kJ in [0, capacity_kj = {})",
                    b.reserve_kj, b.capacity_kj
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_fault_acts_in_its_slots_only() {
        let f = Faults {
            thrust: Some(ThrustLoss {
                from_slot: 10,
                fraction: 0.5,
            }),
            dropout: Some(Dropout {
                vehicle: Vehicle::Usv,
                from_slot: 20,
                slots: 3,
            }),
            blockage: Some(Blockage {
                from_slot: 5,
                slots: 2,
                loss_db: 15.0,
            }),
            battery: None,
        };
        assert_eq!(f.thrust_fraction(9), 1.0);
        assert_eq!(f.thrust_fraction(10), 0.5);
        assert_eq!(f.thrust_fraction(500), 0.5);
        assert!(!f.without_fix(Vehicle::Usv, 19));
        assert!(f.without_fix(Vehicle::Usv, 22));
        assert!(!f.without_fix(Vehicle::Usv, 23));
        assert!(!f.without_fix(Vehicle::Uav, 21));
        assert_eq!(f.blockage_loss_db(4), 0.0);
        assert_eq!(f.blockage_loss_db(6), 15.0);
        assert_eq!(f.blockage_loss_db(7), 0.0);
        assert_eq!(f.first(), Some(("blockage", 5)));
        assert!(Faults::default().is_none() && !f.is_none());
    }

    #[test]
    fn out_of_range_values_name_their_key() {
        let bad = |f: Faults| f.validate().unwrap_err();
        let e = bad(Faults {
            thrust: Some(ThrustLoss {
                from_slot: 1,
                fraction: 0.0,
            }),
            ..Faults::default()
        });
        assert!(e.starts_with("faults.thrust.fraction = 0: "), "{e}");
        let e = bad(Faults {
            dropout: Some(Dropout {
                vehicle: Vehicle::Uav,
                from_slot: 0,
                slots: 3,
            }),
            ..Faults::default()
        });
        assert!(e.starts_with("faults.dropout.from_slot = 0: "), "{e}");
        let e = bad(Faults {
            blockage: Some(Blockage {
                from_slot: 3,
                slots: 2,
                loss_db: 90.0,
            }),
            ..Faults::default()
        });
        assert!(e.starts_with("faults.blockage.loss_db = 90: "), "{e}");
        let e = bad(Faults {
            battery: Some(Battery {
                capacity_kj: 10.0,
                reserve_kj: 10.0,
            }),
            ..Faults::default()
        });
        assert!(e.starts_with("faults.battery.reserve_kj = 10: "), "{e}");
    }
}
