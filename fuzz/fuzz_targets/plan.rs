//! Loading, then planning what loads: the planner must return a `Mission` or a `PlanError`,
//! never panic, and never take more than 10 s.
//!
//! Time limit: [`CPU_LIMIT_S`] seconds of CPU per plan, kept by a watchdog thread that aborts
//! the process (a crash, with the input saved) when a plan goes past it, whatever the machine's
//! load; scripts/fuzz.sh's `-timeout` is the same limit in wall-clock time, which a busy machine
//! stretches (set FUZZ_TIMEOUT higher there).
//!
//! Size: planning is legitimately slower for larger scenarios, so inputs beyond a small size
//! are skipped before planning, and what this target reports is a plan slow for its size, not
//! one slow because it is big. Bounded, each above the built-in paper-default (K = 15 targets,
//! 2 obstacles, M = 4 antennas, 43 slots at least), which plans in 1.8 s of CPU in this build
//! (one planner thread):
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
//! Monte Carlo and planner tables) is left to the fuzzer.

#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use std::sync::Once;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

/// Largest target count planned.
const MAX_TARGETS: usize = 16;
/// Largest obstacle count planned.
const MAX_OBSTACLES: usize = 4;
/// Largest lower bound on the slot count planned.
const MAX_SLOTS: f64 = 60.0;
/// Largest antenna count planned.
const MAX_ANTENNAS: usize = 8;
/// CPU time one plan may take (s).
const CPU_LIMIT_S: f64 = 10.0;

/// The process's CPU time (user + system, every thread) in clock ticks, from /proc/self/stat.
fn cpu_ticks() -> u64 {
    let stat = std::fs::read_to_string("/proc/self/stat").expect("/proc/self/stat");
    // Fields after the command name (which may hold spaces): state is field 3, utime 14, stime 15.
    let rest = &stat[stat.rfind(')').expect("a command name") + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| fields[i].parse::<u64>().expect("a tick count");
    tick(11) + tick(12)
}

/// Clock ticks per second of /proc (USER_HZ: 100 on every Linux architecture but alpha and ia64).
const TICKS_PER_S: f64 = 100.0;
/// The CPU ticks at the start of the plan under way; `u64::MAX` between plans.
static PLAN_START: AtomicU64 = AtomicU64::new(u64::MAX);

/// Starts (once) the thread that aborts a plan past [`CPU_LIMIT_S`].
fn watchdog() {
    static START: Once = Once::new();
    START.call_once(|| {
        std::thread::spawn(|| {
            loop {
                std::thread::sleep(Duration::from_millis(200));
                let start = PLAN_START.load(Ordering::SeqCst);
                if start == u64::MAX {
                    continue;
                }
                let used = cpu_ticks().saturating_sub(start) as f64 / TICKS_PER_S;
                if used > CPU_LIMIT_S && PLAN_START.load(Ordering::SeqCst) == start {
                    eprintln!(
                        "plan: {used:.1} s of CPU on one plan, over the {CPU_LIMIT_S} s limit"
                    );
                    std::process::abort();
                }
            }
        });
    });
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/data"));
    let Ok(def) = scenarios::load_str(text, "fuzz.toml", dir) else {
        return;
    };
    let s = &def.scenario;
    if s.targets.len() > MAX_TARGETS
        || s.obstacles.len() > MAX_OBSTACLES
        || s.params.antennas > MAX_ANTENNAS
        || scenarios::bounds::slots_lower_bound(s) > MAX_SLOTS
    {
        return;
    }
    watchdog();
    PLAN_START.store(cpu_ticks(), Ordering::SeqCst);
    // A plan or an error (an infeasible scenario is a legitimate answer); a panic is a bug.
    let _ = planner::plan(s);
    PLAN_START.store(u64::MAX, Ordering::SeqCst);
});
