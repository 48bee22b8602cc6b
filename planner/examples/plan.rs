//! Plans one built-in scenario with the proposed method and prints the time of each plan and
//! what became of every candidate. Used to profile the planner without the simulator's
//! dependencies:
//!
//! `cargo run --release -p planner --example plan -- paper-default [repeats] [layout seeds...]`
//! (`--probed-hover-lengths` anywhere sets the scenario's `[planner]` choice of that name)
//!
//! With layout seeds, the scenario's target generator is redrawn with each seed (as a Monte
//! Carlo run does) and each layout is planned `repeats` times.

fn main() {
    let all: Vec<String> = std::env::args().skip(1).collect();
    let probed = all.iter().any(|a| a == "--probed-hover-lengths");
    let sets: Vec<(String, f64)> = all
        .iter()
        .filter_map(|a| {
            a.split_once('=')
                .map(|(k, v)| (k.to_string(), v.parse().unwrap()))
        })
        .collect();
    let horizontal = all.iter().any(|a| a == "horizontal");
    let mut args = all
        .into_iter()
        .filter(|a| a != "--probed-hover-lengths" && a != "horizontal" && !a.contains('='));
    let name = args.next().unwrap_or_else(|| "paper-default".into());
    let repeats: usize = args.next().and_then(|r| r.parse().ok()).unwrap_or(1);
    let seeds: Vec<u64> = args.filter_map(|s| s.parse().ok()).collect();
    let def = match scenarios::builtin(&name) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let mut base = def.scenario.clone();
    base.planner.probed_hover_lengths = probed;
    if horizontal {
        base.params.array = models::params::ArrayGeometry::Horizontal;
    }
    for (k, v) in &sets {
        match k.as_str() {
            "gamma_c" => base.params.gamma_c = *v,
            "gamma_s_total_db" => base.params.gamma_s_total_db = *v,
            "gamma_s_db" => base.params.gamma_s_db = *v,
            "p_max" => base.params.p_max = *v,
            "z_max" => base.params.z_max = *v as usize,
            _ => panic!("unknown {k}"),
        }
    }
    let layouts: Vec<(String, models::Scenario)> = if seeds.is_empty() {
        vec![(name.clone(), base.clone())]
    } else {
        seeds
            .iter()
            .map(|&seed| {
                let mut s = base.clone();
                s.targets = def.layout.with_seed(seed).generate();
                (format!("{name} (layout {seed})"), s)
            })
            .collect()
    };
    for (label, scenario) in &layouts {
        for _ in 0..repeats {
            let t = std::time::Instant::now();
            match planner::plan(scenario) {
                Ok(m) => {
                    let ms = t.elapsed().as_secs_f64() * 1e3;
                    let s = &m.plan.solve_ms;
                    let mode_ms = |mode: planner::plan::Mode| -> f64 {
                        m.stages
                            .iter()
                            .filter(|r| r.mode == mode)
                            .map(|r| r.solve_ms)
                            .sum()
                    };
                    println!(
                        "{label}: {:.2} kJ in {ms:.1} ms (cluster {:.1}, refine {:.1}, stages {:.1}; \
                         the kept plan's flying {:.1}, hovering {:.1})",
                        m.plan.energy_kj.total,
                        s.cluster,
                        s.refine,
                        s.stages,
                        mode_ms(planner::plan::Mode::Flying),
                        mode_ms(planner::plan::Mode::Hovering)
                    );
                    for c in &m.candidates {
                        println!("  {c}");
                    }
                }
                Err(e) => {
                    eprintln!("{label}: {e}");
                    std::process::exit(1);
                }
            }
        }
    }
}
