//! Scenarios the unit tests of the mission's modules share.

use models::Scenario;

/// `paper-default` with the horizontal array, its targets redrawn with `seed`, and `z_max`
/// and Γ_s (dB) set.
pub(super) fn horizontal(seed: u64, z_max: usize, gamma_s_db: f64) -> Scenario {
    let mut s = crate::testing::paper_default_layout(seed);
    s.params.array = models::params::ArrayGeometry::Horizontal;
    s.params.z_max = z_max;
    s.params.gamma_s_db = gamma_s_db;
    s
}
