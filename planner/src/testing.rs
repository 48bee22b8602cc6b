//! Scenarios the unit tests of several modules share.

use models::Scenario;

/// `paper-default` with its targets redrawn by its generator with `seed` (seed 1 is its own
/// layout), as a sweep's or Monte Carlo run's layout is.
pub(crate) fn paper_default_layout(seed: u64) -> Scenario {
    let def = scenarios::builtin("paper-default").unwrap();
    let mut s = def.scenario;
    s.targets = def.layout.with_seed(seed).generate();
    s
}
