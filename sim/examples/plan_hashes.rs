//! Measurement harness: plan every built-in scenario and the eleven `paper-default` layouts
//! (seed 1 = the built-in, 2..=11 redrawn), print energy, time and a hash of plan.json.
fn hash(plan: &planner::Plan) -> u64 {
    let mut plan = plan.clone();
    plan.solve_ms = Default::default();
    let text = serde_json::to_string(&plan).expect("serializes");
    let mut h = std::collections::hash_map::DefaultHasher::new();
    std::hash::Hash::hash(&text, &mut h);
    std::hash::Hasher::finish(&h)
}
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut list: Vec<(String, models::Scenario)> = Vec::new();
    let names = [
        "paper-default",
        "wave3",
        "wave-3",
        "k32",
        "k56",
        "sigma30",
        "sigma50",
        "gs1",
        "gs5",
        "pmax15",
    ];
    let want = |n: &str| args.is_empty() || args.iter().any(|a| a == n);
    for n in names {
        if want(n) {
            list.push((n.to_string(), scenarios::builtin(n).unwrap().scenario));
        }
    }
    if want("layouts") {
        let def = scenarios::builtin("paper-default").unwrap();
        for seed in 2..12 {
            let mut s = def.scenario.clone();
            s.targets = def.layout.with_seed(seed).generate();
            list.push((format!("layout{seed}"), s));
        }
    }
    for (name, s) in &list {
        let t = std::time::Instant::now();
        match planner::plan(s) {
            Ok(m) => println!(
                "{name}: {:.4} kJ {:.2} s plan {:016x}",
                m.plan.energy_kj.total,
                t.elapsed().as_secs_f64(),
                hash(&m.plan)
            ),
            Err(e) => println!("{name}: error {e}"),
        }
    }
}
