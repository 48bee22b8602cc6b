//! Plans one built-in scenario with the proposed method and prints the time per call.
//! `cargo run --release -p planner --example plan -- paper-default [repeats]`; used to profile
//! the planner without the simulator's dependencies.

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "paper-default".into());
    let repeats: usize = args.next().and_then(|r| r.parse().ok()).unwrap_or(1);
    let scenario = match scenarios::builtin(&name) {
        Ok(b) => b.scenario,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    for _ in 0..repeats {
        let t = std::time::Instant::now();
        match planner::plan(&scenario) {
            Ok(m) => println!(
                "{name}: {:.2} kJ in {:.1} ms",
                m.plan.energy_kj.total,
                t.elapsed().as_secs_f64() * 1e3
            ),
            Err(e) => {
                eprintln!("{name}: {e}");
                std::process::exit(1);
            }
        }
    }
}
