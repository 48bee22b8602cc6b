//! Loading, then planning what loads: the planner must return a `Mission` or a `PlanError`,
//! never panic, and never take more than 10 s.
//!
//! Time limit: 10 s of CPU per input ([`cpu_limit`]), whatever the machine's load; scripts/
//! fuzz.sh's `-timeout` is the same limit in wall-clock time, which a busy machine stretches.
//!
//! Size: planning is legitimately slower for larger scenarios, so inputs beyond a small size
//! are skipped before planning, and what this target reports is a plan slow for its size, not
//! one slow because it is big. Bounded, each above the built-in paper-default (K = 15 targets,
//! 2 obstacles, M = 4 antennas, 43 slots at least), which plans in 0.65 s of CPU in this build
//! (one planner thread; `wave-3`, the slowest built-in, in 4.3 s):
//!
//! * targets `K <=` [`MAX_TARGETS`]: the clustering, ordering and one P6 per hover slot grow
//!   with `K` (`k32` and `k56` are skipped);
//! * obstacles `<=` [`MAX_OBSTACLES`]: each is a keep-out row of every slot of P4 and P7;
//! * [`scenarios::bounds::slots_lower_bound`] `<=` [`MAX_SLOTS`]: every stage's conic problems
//!   grow with the slots, and the SCA loops solve one per iteration (an end point moved from
//!   (300, 300) to (3000, 300) needs at least 302 slots, and is skipped);
//! * antennas `M <=` [`MAX_ANTENNAS`]: the beams of P6 are `M`-vectors.
//!
//! Everything else (every parameter in its range, the array geometry, the current, the truth,
//! Monte Carlo and planner tables) is left to the fuzzer. Inputs that are not planned (not
//! UTF-8, not loaded, or over a bound) are kept out of the corpus, which the load target covers:
//! without that, 319 of the 346 inputs a 300 s run kept were load errors.

#![no_main]

#[path = "cpu_limit.rs"]
mod cpu_limit;

use libfuzzer_sys::{Corpus, fuzz_target};
use std::path::Path;

/// Largest target count planned.
const MAX_TARGETS: usize = 16;
/// Largest obstacle count planned.
const MAX_OBSTACLES: usize = 4;
/// Largest lower bound on the slot count planned.
const MAX_SLOTS: f64 = 60.0;
/// Largest antenna count planned.
const MAX_ANTENNAS: usize = 8;

fuzz_target!(|data: &[u8]| -> Corpus {
    let Ok(text) = std::str::from_utf8(data) else {
        return Corpus::Reject;
    };
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/data"));
    cpu_limit::limited(|| {
        let Ok(def) = scenarios::load_str(text, "fuzz.toml", dir) else {
            return Corpus::Reject;
        };
        let s = &def.scenario;
        if s.targets.len() > MAX_TARGETS
            || s.obstacles.len() > MAX_OBSTACLES
            || s.params.antennas > MAX_ANTENNAS
            || scenarios::bounds::slots_lower_bound(s) > MAX_SLOTS
        {
            return Corpus::Reject;
        }
        // A plan or an error (an infeasible scenario is a legitimate answer); a panic is a bug.
        let _ = planner::plan(s);
        Corpus::Keep
    })
});
