//! Planning time against the number of targets (issue 17): plans and verifies `paper-default`
//! and then layouts of `K` targets, and prints one table row per layout with the time as a
//! ratio of `paper-default`'s in the same run.
//!
//! `cargo run --release -p planner --example scale -- [uniform|gaussian] K...`
//! (default: `uniform 100 200`; `side=600` puts every uniform layout on a 600 m square)
//!
//! * `uniform`: `K` targets uniform over a square of side `2000 · sqrt(K / 1000)` m (the same
//!   density as 1000 targets over 2 km), both vehicles from one corner to the other.
//! * `gaussian`: `K` targets around the square's centre with spread `σ = 50 · sqrt(K / 15)` m
//!   (`paper-default`'s density at its centre), from `(0, 0)` to twice the centre.
//!
//! With `PHASES` set, each phase of each plan is printed to stderr with its start time and the
//! memory in use; with `CANDIDATES`, every candidate and its fate.
//!
//! Everything else is `paper-default`'s (its obstacles included). Peak memory is the process's
//! high-water mark (`VmHWM`), so it is the largest of the layouts planned so far.

use nalgebra::Vector2;
use scenarios::TargetLayout;
use std::time::Instant;

/// A memory figure of this process from `/proc/self/status` (`VmHWM` the peak, `VmRSS` now), MB.
fn status_mb(key: &str) -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with(key))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn peak_mb() -> Option<f64> {
    status_mb("VmHWM:")
}

/// With `PHASES` set: each phase of the plan on stderr, with the time and memory so far.
struct Phases(Instant);

impl planner::progress::Progress for Phases {
    fn phase(&self, name: &str, total: usize) {
        let rss = status_mb("VmRSS:").unwrap_or(f64::NAN);
        eprintln!(
            "  {:8.2} s  {rss:7.0} MB (peak {:7.0})  {name} ({total})",
            self.0.elapsed().as_secs_f64(),
            peak_mb().unwrap_or(f64::NAN)
        );
    }
    fn advance(&self, _n: usize) {}
}

struct Row {
    label: String,
    plan_s: f64,
    verify_s: f64,
    ok: bool,
    energy_kj: f64,
    hovers: usize,
    slots: usize,
    gap: Option<f64>,
    /// Clustering, order, P3, stages (s).
    phases: [f64; 4],
}

fn run(label: String, s: &models::Scenario) -> Row {
    if let Err(e) = scenarios::bounds::check(s) {
        eprintln!("{label}: refused: {e}");
        std::process::exit(2);
    }
    let t = Instant::now();
    let planned = if std::env::var_os("PHASES").is_some() {
        planner::plan_with_progress(s, &s.planner.options, &Phases(Instant::now()))
    } else {
        planner::plan(s)
    };
    let m = match planned {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{label}: {e}");
            std::process::exit(1);
        }
    };
    let plan_s = t.elapsed().as_secs_f64();
    if std::env::var_os("CANDIDATES").is_some() {
        for c in &m.candidates {
            eprintln!("  {c}");
        }
    }
    let t = Instant::now();
    let report = planner::verify(s, &m.plan);
    let verify_s = t.elapsed().as_secs_f64();
    Row {
        label,
        plan_s,
        verify_s,
        ok: report.ok(),
        energy_kj: m.plan.energy_kj.total,
        hovers: m.hover.points.len(),
        slots: m.plan.slots.len(),
        gap: m.plan.order.gap,
        phases: [
            m.plan.solve_ms.cluster / 1e3,
            m.plan.solve_ms.order / 1e3,
            m.plan.solve_ms.refine / 1e3,
            m.plan.solve_ms.stages / 1e3,
        ],
    }
}

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let kind = match args.first().map(String::as_str) {
        Some("uniform") | Some("gaussian") => args.remove(0),
        _ => "uniform".to_string(),
    };
    // `side=600`: every uniform layout over a square of that side instead (m).
    let side_override: Option<f64> = args
        .iter()
        .find_map(|a| a.strip_prefix("side=").and_then(|v| v.parse().ok()));
    let mut ks: Vec<usize> = args.iter().filter_map(|a| a.parse().ok()).collect();
    if ks.is_empty() {
        ks = vec![100, 200];
    }
    let base = scenarios::builtin("paper-default")
        .expect("built-in")
        .scenario;
    println!(
        "| layout | K | plan (s) | x paper-default | cluster / order / P3 / stages (s) | verify (s) | verified | energy (kJ) | hover points | slots | order gap | peak memory (MB) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let print = |r: &Row, k: usize, base_s: f64| {
        println!(
            "| {} | {k} | {:.2} | {:.1} | {:.2} / {:.2} / {:.2} / {:.2} | {:.2} | {} | {:.2} | {} | {} | {} | {:.0} |",
            r.label,
            r.plan_s,
            r.plan_s / base_s,
            r.phases[0],
            r.phases[1],
            r.phases[2],
            r.phases[3],
            r.verify_s,
            if r.ok { "yes" } else { "NO" },
            r.energy_kj,
            r.hovers,
            r.slots,
            r.gap
                .map_or_else(|| "exact".to_string(), |g| format!("{:.1}%", 100.0 * g)),
            peak_mb().unwrap_or(f64::NAN)
        );
    };
    let reference = run("paper-default".into(), &base);
    print(&reference, base.targets.len(), reference.plan_s);
    for k in ks {
        let side = side_override.unwrap_or(2000.0 * (k as f64 / 1000.0).sqrt());
        let mut s = base.clone();
        let (layout, label) = if kind == "gaussian" {
            let c = Vector2::new(side / 2.0, side / 2.0);
            let sigma = 50.0 * (k as f64 / 15.0).sqrt();
            (
                TargetLayout::Gaussian {
                    count: k,
                    center: c,
                    sigma,
                    seed: 1,
                },
                format!("gaussian σ = {sigma:.0} m"),
            )
        } else {
            (
                TargetLayout::Uniform {
                    count: k,
                    min: Vector2::zeros(),
                    max: Vector2::new(side, side),
                    seed: 1,
                },
                format!("uniform {side:.0} m square"),
            )
        };
        s.name = format!("{kind}-{k}");
        s.targets = layout.generate();
        s.start = Vector2::zeros();
        s.end = Vector2::new(side, side);
        let row = run(label, &s);
        print(&row, k, reference.plan_s);
    }
}
