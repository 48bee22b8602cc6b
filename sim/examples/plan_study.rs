//! Plans the runs of a Monte Carlo study (their redrawn layouts and `[truth]`) without flying
//! them, and prints one line per run: the planning time, the time of each phase the planner
//! reported, the candidates' fates and the plan's energy. Used to find where a study's
//! planning time goes.
//!
//! `cargo run --release -p sim --example plan_study -- paper-default RUNS SEED [FIRST]`

use planner::progress::Progress;
use std::sync::Mutex;
use std::time::Instant;

/// Records each phase's name and start time.
struct Phases(Mutex<Vec<(String, Instant)>>);

impl Progress for Phases {
    fn phase(&self, name: &str, _total: usize) {
        self.0
            .lock()
            .expect("not poisoned")
            .push((name.to_string(), Instant::now()));
    }
    fn advance(&self, _n: usize) {}
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args
        .first()
        .cloned()
        .unwrap_or_else(|| "paper-default".into());
    let runs: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(10);
    let seed: u64 = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(1);
    let first: usize = args.get(3).and_then(|a| a.parse().ok()).unwrap_or(0);
    let def = scenarios::builtin(&name).expect("a built-in scenario");
    for i in first..first + runs {
        let (_, scenario, _) = sim::monte_carlo::run_setup(&def, seed, i);
        let phases = Phases(Mutex::new(Vec::new()));
        let t0 = Instant::now();
        let result = planner::plan_with_progress(&scenario, &scenario.planner.options, &phases);
        let end = Instant::now();
        let total = (end - t0).as_secs_f64();
        let mut list = phases.0.into_inner().expect("not poisoned");
        list.push(("end".into(), end));
        let mut parts: Vec<String> = Vec::new();
        for w in list.windows(2) {
            let s = (w[1].1 - w[0].1).as_secs_f64();
            if s >= 0.001 {
                parts.push(format!("{:.2} {}", s, w[0].0));
            }
        }
        match result {
            Ok(m) => {
                let mut plan = m.plan.clone();
                plan.solve_ms = Default::default();
                let text = serde_json::to_string(&plan).expect("a plan serializes");
                let mut hasher = std::collections::hash_map::DefaultHasher::new();
                std::hash::Hash::hash(&text, &mut hasher);
                let hash = std::hash::Hasher::finish(&hasher);
                let planned = m
                    .candidates
                    .iter()
                    .filter(|c| c.energy_kj.is_some())
                    .count();
                println!(
                    "run {i}: {total:.2} s, {:.3} kJ, {} candidates ({planned} planned), {} hover points, plan {hash:016x} | {}",
                    m.plan.energy_kj.total,
                    m.candidates.len(),
                    m.plan.hover_points.len(),
                    parts.join("; ")
                );
                if std::env::var_os("PLAN_STUDY_CANDIDATES").is_some() {
                    for c in &m.candidates {
                        println!("  {c}");
                    }
                    for r in &m.stages {
                        println!(
                            "    stage {} {:?} {} slots {:.1} ms",
                            r.stage, r.mode, r.slots, r.solve_ms
                        );
                    }
                }
            }
            Err(e) => println!("run {i}: {total:.2} s, error: {e}"),
        }
    }
}
