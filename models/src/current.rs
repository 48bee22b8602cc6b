//! Water current fields.
//!
//! [`CurrentField`] is what every consumer sees: the planner evaluates the scenario's model, the
//! simulator may use a different "truth" field. The paper's wave-like field (Alvarez et al. 2004,
//! Section VI; SPEC.md section 4) is [`Current::Wave`].

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// A (possibly time-varying) horizontal current field, velocities in m/s.
pub trait CurrentField: Send + Sync {
    /// Current velocity at point `b` (m) and time `t` (s since the mission start).
    fn velocity_at(&self, b: &Vector2<f64>, t: f64) -> Vector2<f64>;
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
}
