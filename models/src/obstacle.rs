//! Obstacles on the water: circles of safety radius `r_1` around `t̃_k'`, constraint (p0-3).
//! Exposed as `parry2d` shapes for collision queries and the physics world.

use nalgebra::Vector2;
use parry2d::math::{Pose, Vector};
use parry2d::query::PointQuery;
use parry2d::shape::Ball;
use serde::{Deserialize, Serialize};

/// A circular keep-out zone for the USV.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Centre `t̃_k'` (m).
    pub center: Vector2<f64>,
    /// Safety radius `r_1` (m): the USV must stay at least this far from the centre.
    pub radius: f64,
}

impl Obstacle {
    /// The keep-out circle as a parry shape (f32, centred at the origin; see [`Obstacle::pose`]).
    pub fn shape(&self) -> Ball {
        Ball::new(self.radius as f32)
    }

    /// Placement of [`Obstacle::shape`] in the world.
    pub fn pose(&self) -> Pose {
        Pose::from_translation(Vector::new(self.center.x as f32, self.center.y as f32))
    }

    /// Signed clearance of point `b`: distance to the centre minus the radius, so the margin of
    /// (p0-3) (negative inside).
    pub fn clearance(&self, b: &Vector2<f64>) -> f64 {
        (b - self.center).norm() - self.radius
    }

    /// Whether `b` lies inside the keep-out circle or on its boundary (parry point query, f32).
    pub fn contains(&self, b: &Vector2<f64>) -> bool {
        let p = Vector::new(b.x as f32, b.y as f32);
        self.shape().contains_point(&self.pose(), p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clearance_and_containment_agree() {
        let o = Obstacle {
            center: Vector2::new(150.0, 100.0),
            radius: 10.0,
        };
        assert!((o.clearance(&Vector2::new(150.0, 120.0)) - 10.0).abs() < 1e-12);
        assert!((o.clearance(&Vector2::new(150.0, 100.0)) + 10.0).abs() < 1e-12);
        assert!(o.contains(&Vector2::new(155.0, 100.0)));
        assert!(!o.contains(&Vector2::new(161.0, 100.0)));
    }
}
