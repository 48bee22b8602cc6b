//! The slots around each broken constraint of chosen Monte Carlo runs (a link outage, a slot
//! over a limit, the USV inside an obstacle's circle or touching it): what the replanner
//! believed and designed, what the link did, and where the USV was and was sent.
//!
//! ```sh
//! cargo run --release -p sim --example fade_trace -- paper-default 1 10,25,46
//! cargo run --release -p sim --example fade_trace -- paper-default 1 51 thrust 2
//! ```
//!
//! Arguments: a built-in scenario, the study seed, the run indices (comma-separated), and
//! optionally a fault and its severity as `sim monte-carlo --fault KIND --severity S` draws it.

use sim::monte_carlo::{faults_of, run_setup};
use sim::run::simulate;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("paper-default", String::as_str);
    let seed: u64 = args.get(2).map_or(Ok(1), |s| s.parse())?;
    let runs: Vec<usize> = args
        .get(3)
        .map_or("0", String::as_str)
        .split(',')
        .map(str::parse)
        .collect::<Result<_, _>>()?;
    let mut def = scenarios::builtin(name)?;
    if let Some(kind) = args.get(4) {
        let severity: f64 = args.get(5).map_or(Ok(1.0), |s| s.parse())?;
        def.monte_carlo.faults = scenarios::FaultKind::parse(kind)?.at(severity);
    }
    for i in runs {
        let (d, mut s, options) = run_setup(&def, seed, i);
        let mission = planner::plan(&s)?;
        s.faults = faults_of(&def, &d, &mission.plan);
        if !s.faults.is_none() {
            println!("run {i}: faults {:?}", s.faults);
        }
        let (records, summary) = simulate(&s, &mission.plan, &options, None);
        println!(
            "run {i}: {} slots, {} outage slots, {} targets short, overrun {:+.2}%",
            summary.slots,
            summary.rate_outage_slots,
            summary.targets_short,
            summary.energy_overrun_pct
        );
        let bad: Vec<usize> = records
            .iter()
            .enumerate()
            .filter(|(_, r)| {
                !(r.rate_ok && r.power_ok && r.speed_ok) || r.contact || r.clearance < -1e-6
            })
            .map(|(k, _)| k)
            .collect();
        for &k in &bad {
            println!(
                "  n   mode      gain_dB design_dB margin outage   pbound kept  lost closed rate   dist_m  pc_W  ps_W  usv_speed clear_m cmd_miss_m sat thrust"
            );
            for r in &records[k.saturating_sub(6)..(k + 3).min(records.len())] {
                let d = (r.realized_uav - r.realized_usv).norm();
                println!(
                    "  {:3} {:9} {:7.2} {:9.2} {:6.2} {:8.1e} {:6} {:4.2} {:5} {:6.1} {:6.3} {:6.1} {:5.2} {:5.2} {:9.2} {:7.2} {:10.2} {:3} {:6.2}{}{}{}{}{}",
                    r.n,
                    format!("{:?}", r.mode),
                    10.0 * r.fading_gain.log10(),
                    10.0 * r.design_gain.log10(),
                    r.margin_db,
                    r.design_outage,
                    r.power_bound,
                    r.sensing_kept,
                    r.link_lost,
                    r.closed_in,
                    r.rate,
                    d,
                    r.comm_power,
                    r.sensing_power,
                    r.usv_speed,
                    r.clearance,
                    (r.commanded_usv - r.realized_usv).norm(),
                    if r.saturated { "sat" } else { "" },
                    r.thrust_fraction,
                    if r.rate_ok { "" } else { " RATE" },
                    if r.power_ok { "" } else { " POWER" },
                    if r.speed_ok { "" } else { " SPEED" },
                    if r.contact { " CONTACT" } else { "" },
                    if r.clearance < -1e-6 {
                        format!(" INSIDE {:.3} m", -r.clearance)
                    } else {
                        String::new()
                    },
                );
            }
        }
    }
    Ok(())
}
