//! Human-readable summaries of scenarios for the terminal.

use models::Scenario;
use models::thresholds::{comm_distance, horizontal_reach, sensing_distance_for};
use std::fmt::Write;

/// A short description of a scenario: targets, obstacles, current, and the distance thresholds
/// `D_c` and `D_s` (3-D, with the horizontal reach at altitude H).
pub fn scenario_summary(s: &Scenario) -> String {
    let p = &s.params;
    let mut out = String::new();
    let _ = writeln!(out, "scenario   {}  ({})", s.name, s.description);
    let _ = writeln!(
        out,
        "route      [{:.1}, {:.1}] -> [{:.1}, {:.1}]   altitude {} m   current: {}",
        s.start.x,
        s.start.y,
        s.end.x,
        s.end.y,
        p.altitude,
        s.current.describe()
    );
    let _ = writeln!(out, "targets    {}", s.targets.len());
    let _ = writeln!(out, "obstacles  {}", s.obstacles.len());
    for (i, o) in s.obstacles.iter().enumerate() {
        let _ = writeln!(
            out,
            "  [{i}] centre [{:.1}, {:.1}]  radius {:.1} m",
            o.center.x, o.center.y, o.radius
        );
    }
    let reach = |d: f64| match horizontal_reach(p, d) {
        Some(r) => format!("{r:6.1} m"),
        None => "   none".to_string(),
    };
    let _ = writeln!(out, "D_c (Gamma_c = {} bit/s/Hz):", p.gamma_c);
    for (label, power) in [("p_c", p.p_comm), ("p_max", p.p_max)] {
        let d = comm_distance(p, p.gamma_c, power);
        let _ = writeln!(
            out,
            "  {label:<5} = {power:5.1} W   D_c = {d:6.1} m   horizontal reach {}",
            reach(d)
        );
    }
    let _ = writeln!(
        out,
        "D_s (Gamma_s = {} dB, p_s = {} W split over n targets):",
        p.gamma_s_db, p.p_sense
    );
    for n in 1..=p.z_max {
        let d = sensing_distance_for(p, n);
        let _ = writeln!(
            out,
            "  n = {n:<2}  D_s = {d:6.1} m   horizontal reach {}",
            reach(d)
        );
    }
    out
}
