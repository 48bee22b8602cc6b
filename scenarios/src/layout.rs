//! Target layouts: an explicit list, or a seeded generator (`rand_distr`).

use nalgebra::Vector2;
use rand::{RngExt, SeedableRng, rngs::StdRng};
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

/// Where the targets are, as a scenario file says it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum TargetLayout {
    /// Explicit positions (m).
    Positions {
        /// Target positions.
        positions: Vec<Vector2<f64>>,
    },
    /// `count` targets drawn from an isotropic Gaussian around `center`. `sigma` is the paper's
    /// spread of Section VI-C, `σ = sqrt(Σ‖t_k − t̄‖² / (K − 1))`, the RMS distance from the
    /// centre; each axis therefore has standard deviation `σ/√2`.
    Gaussian {
        /// Number of targets.
        count: usize,
        /// Centre (m).
        center: Vector2<f64>,
        /// Spread σ (m).
        sigma: f64,
        /// Seed of the generator.
        seed: u64,
    },
    /// `count` targets uniform in the box `[min, max]`.
    Uniform {
        /// Number of targets.
        count: usize,
        /// Lower corner (m).
        min: Vector2<f64>,
        /// Upper corner (m).
        max: Vector2<f64>,
        /// Seed of the generator.
        seed: u64,
    },
}

impl TargetLayout {
    /// The target positions. Deterministic for a given layout (and seed).
    pub fn generate(&self) -> Vec<Vector2<f64>> {
        match self {
            TargetLayout::Positions { positions } => positions.clone(),
            TargetLayout::Gaussian {
                count,
                center,
                sigma,
                seed,
            } => {
                let mut rng = StdRng::seed_from_u64(*seed);
                let axis = Normal::new(0.0, sigma / 2f64.sqrt()).expect("sigma validated >= 0");
                (0..*count)
                    .map(|_| center + Vector2::new(axis.sample(&mut rng), axis.sample(&mut rng)))
                    .collect()
            }
            TargetLayout::Uniform {
                count,
                min,
                max,
                seed,
            } => {
                let mut rng = StdRng::seed_from_u64(*seed);
                (0..*count)
                    .map(|_| {
                        Vector2::new(
                            min.x + (max.x - min.x) * rng.random::<f64>(),
                            min.y + (max.y - min.y) * rng.random::<f64>(),
                        )
                    })
                    .collect()
            }
        }
    }

    /// The same layout with another seed (explicit positions are unchanged).
    pub fn with_seed(&self, new_seed: u64) -> TargetLayout {
        let mut out = self.clone();
        match &mut out {
            TargetLayout::Positions { .. } => {}
            TargetLayout::Gaussian { seed, .. } | TargetLayout::Uniform { seed, .. } => {
                *seed = new_seed
            }
        }
        out
    }

    /// Whether the layout is drawn at random (so a Monte Carlo run may redraw it).
    pub fn is_random(&self) -> bool {
        !matches!(self, TargetLayout::Positions { .. })
    }
}

/// The paper's spread σ of a layout (Section VI-C).
pub fn spread(targets: &[Vector2<f64>]) -> f64 {
    if targets.len() < 2 {
        return 0.0;
    }
    let mean = targets.iter().sum::<Vector2<f64>>() / targets.len() as f64;
    let ss: f64 = targets.iter().map(|t| (t - mean).norm_squared()).sum();
    (ss / (targets.len() - 1) as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_is_seeded_and_has_the_requested_spread() {
        let layout = TargetLayout::Gaussian {
            count: 4000,
            center: Vector2::new(150.0, 150.0),
            sigma: 50.0,
            seed: 3,
        };
        let a = layout.generate();
        assert_eq!(a, layout.generate());
        assert_ne!(a, layout.with_seed(4).generate());
        let s = spread(&a);
        assert!((s - 50.0).abs() < 2.0, "spread {s}");
        let mean = a.iter().sum::<Vector2<f64>>() / a.len() as f64;
        assert!((mean - Vector2::new(150.0, 150.0)).norm() < 3.0);
    }

    #[test]
    fn uniform_stays_in_its_box() {
        let layout = TargetLayout::Uniform {
            count: 500,
            min: Vector2::new(10.0, 20.0),
            max: Vector2::new(30.0, 25.0),
            seed: 1,
        };
        for t in layout.generate() {
            assert!((10.0..=30.0).contains(&t.x) && (20.0..=25.0).contains(&t.y));
        }
    }
}
