//! Plans every point of the `z-gamma-s`, `gamma-c` and `power` sweeps of a scenario
//! independently and lists the pairs where a looser point costs more than a tighter one:
//!
//! `cargo run --release -p planner --example monotone -- paper-default [horizontal] [seed...]`
//!
//! A point is looser than another when every requirement is at most as strict (Z and p_max at
//! least as large, Γ_s, Γ_s^total and Γ_c at most as large). A plan of the tighter point is
//! feasible for the looser one, so a consistent planner never charges the looser one more.

use rayon::prelude::*;

/// One sweep point: (study, Z, Γ_s dB, Γ_c, Γ_s^total dB, p_max).
type Point = (&'static str, usize, f64, f64, f64, f64);

fn points(p: &models::Params) -> Vec<Point> {
    let mut out = Vec::new();
    for gs in [1.0, 3.0, 5.0] {
        for z in 1..=8 {
            out.push(("z-gamma-s", z, gs, p.gamma_c, p.gamma_s_total_db, p.p_max));
        }
    }
    for gst in [10.0, 12.0, 14.0] {
        for gc in [10.0, 11.0, 12.0, 13.0] {
            out.push(("gamma-c", p.z_max, p.gamma_s_db, gc, gst, p.p_max));
        }
    }
    for pm in [20.0, 15.0] {
        out.push((
            "power",
            p.z_max,
            p.gamma_s_db,
            p.gamma_c,
            p.gamma_s_total_db,
            pm,
        ));
    }
    out
}

/// Whether `a` is at most as strict as `b` in every requirement (and they differ).
fn looser(a: &Point, b: &Point) -> bool {
    a.0 == b.0
        && a.1 >= b.1
        && a.2 <= b.2
        && a.3 <= b.3
        && a.4 <= b.4
        && a.5 >= b.5
        && (a.1, a.2, a.3, a.4, a.5) != (b.1, b.2, b.3, b.4, b.5)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args
        .first()
        .cloned()
        .unwrap_or_else(|| "paper-default".into());
    let horizontal = args.iter().any(|a| a == "horizontal");
    let seeds: Vec<u64> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let def = scenarios::builtin(&name).unwrap();
    let layouts: Vec<(String, models::Scenario)> = if seeds.is_empty() {
        vec![(name.clone(), def.scenario.clone())]
    } else {
        seeds
            .iter()
            .map(|&seed| {
                let mut s = def.scenario.clone();
                s.targets = def.layout.with_seed(seed).generate();
                (format!("{name} seed {seed}"), s)
            })
            .collect()
    };
    let mut total_bad = 0;
    let mut total_pairs = 0;
    let t0 = std::time::Instant::now();
    for (label, mut base) in layouts {
        if horizontal {
            base.params.array = models::params::ArrayGeometry::Horizontal;
        }
        let pts = points(&base.params);
        let energies: Vec<f64> = pts
            .par_iter()
            .map(|pt| {
                let mut s = base.clone();
                s.params.z_max = pt.1;
                s.params.gamma_s_db = pt.2;
                s.params.gamma_c = pt.3;
                s.params.gamma_s_total_db = pt.4;
                s.params.p_max = pt.5;
                match planner::plan(&s) {
                    Ok(m) => {
                        let r = planner::verify(&s, &m.plan);
                        assert!(r.ok(), "{label} {pt:?}: plan does not verify");
                        r.energy_kj.total
                    }
                    Err(e) => {
                        eprintln!("{label} {pt:?}: {e}");
                        f64::NAN
                    }
                }
            })
            .collect();
        let mut bad = 0;
        let mut pairs = 0;
        let mut worst = (0.0, String::new());
        for (i, a) in pts.iter().enumerate() {
            for (j, b) in pts.iter().enumerate() {
                if looser(a, b) {
                    pairs += 1;
                    let r = energies[i] / energies[j] - 1.0;
                    if r > 0.005 {
                        bad += 1;
                        let what = format!(
                            "{} Z={} Γs={} Γc={} Γst={} p={}: {:.2} kJ > Z={} Γs={} Γc={} Γst={} p={}: {:.2} kJ (+{:.1}%)",
                            a.0,
                            a.1,
                            a.2,
                            a.3,
                            a.4,
                            a.5,
                            energies[i],
                            b.1,
                            b.2,
                            b.3,
                            b.4,
                            b.5,
                            energies[j],
                            100.0 * r
                        );
                        if std::env::var("ALL").is_ok() {
                            println!("  {what}");
                        }
                        if r > worst.0 {
                            worst = (r, what);
                        }
                    }
                }
            }
        }
        let sum: f64 = energies.iter().sum();
        println!(
            "{label}{}: {bad} of {pairs} pairs looser > 0.5% dearer (sum {sum:.2} kJ); worst: {}",
            if horizontal { " (horizontal)" } else { "" },
            worst.1
        );
        if std::env::var("ENERGIES").is_ok() {
            for (pt, e) in pts.iter().zip(&energies) {
                println!("  {pt:?} {e:.2}");
            }
        }
        total_bad += bad;
        total_pairs += pairs;
    }
    println!(
        "total: {total_bad} of {total_pairs} pairs; {:.1} s",
        t0.elapsed().as_secs_f64()
    );
}
