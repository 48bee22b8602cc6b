//! The sequential-access baseline (Khalili et al. 2024, as the paper's Section VI sets it up):
//! the UAV hovers directly above every target, one target per hover point, so every sensing
//! distance is the altitude H (the worst case `E = K` of Algorithm 1). The order is the same
//! exact Bi-TSPN, the time allocation the same P3 (with the hover points held fixed), and the
//! stages the same P4/P5, so only the hover-point choice differs from the proposed method.

use crate::hover::cluster::{Cluster, Clustering};
use models::Scenario;

/// One cluster per target, its centroid the target itself.
pub fn one_per_target(scenario: &Scenario) -> Clustering {
    Clustering {
        clusters: scenario
            .targets
            .iter()
            .enumerate()
            .map(|(k, t)| Cluster {
                centroid: *t,
                targets: vec![k],
            })
            .collect(),
        initial_count: scenario.targets.len(),
        spread: 0.0,
    }
}
