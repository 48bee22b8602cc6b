//! A limit on the CPU time of one input, which does not depend on the machine's load (unlike
//! libFuzzer's `-timeout`, which is wall-clock time): a watchdog thread aborts the process, which
//! libFuzzer reports as a crash with the input saved, when one input has run for more than
//! [`CPU_LIMIT_S`] seconds of CPU.

use std::sync::Once;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

/// CPU time one input may take (s).
pub const CPU_LIMIT_S: f64 = 10.0;
/// Clock ticks per second of /proc (USER_HZ: 100 on every Linux architecture but alpha and ia64).
const TICKS_PER_S: f64 = 100.0;
/// How often the watchdog looks: the limit is kept to within this much.
const PERIOD: Duration = Duration::from_millis(200);

/// The number of the input under way (from 1), 0 between inputs.
static INPUT: AtomicU64 = AtomicU64::new(0);

/// The process's CPU time (user + system, every thread) in clock ticks, from /proc/self/stat.
fn cpu_ticks() -> u64 {
    let stat = std::fs::read_to_string("/proc/self/stat").expect("/proc/self/stat");
    // The fields after the command name (which may hold spaces and parentheses): the state is
    // field 3, utime field 14, stime field 15.
    let rest = &stat[stat.rfind(')').expect("a command name") + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| fields[i].parse::<u64>().expect("a tick count");
    tick(11) + tick(12)
}

fn watchdog() {
    let (mut seen, mut since) = (0, 0);
    loop {
        std::thread::sleep(PERIOD);
        let input = INPUT.load(Ordering::SeqCst);
        if input == 0 {
            continue;
        }
        let now = cpu_ticks();
        if input != seen {
            (seen, since) = (input, now);
            continue;
        }
        let used = now.saturating_sub(since) as f64 / TICKS_PER_S;
        if used > CPU_LIMIT_S && INPUT.load(Ordering::SeqCst) == input {
            eprintln!(
                "over the CPU limit: {used:.1} s of CPU on one input (limit {CPU_LIMIT_S} s)"
            );
            std::process::abort();
        }
    }
}

/// Runs `f` (one input) under the limit.
pub fn limited<R>(f: impl FnOnce() -> R) -> R {
    static START: Once = Once::new();
    static COUNT: AtomicU64 = AtomicU64::new(0);
    START.call_once(|| {
        std::thread::spawn(watchdog);
    });
    INPUT.store(COUNT.fetch_add(1, Ordering::SeqCst) + 1, Ordering::SeqCst);
    let out = f();
    INPUT.store(0, Ordering::SeqCst);
    out
}
