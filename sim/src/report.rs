//! Terminal tables.

use planner::HoverPlan;
use planner::hover::order::OrderMethod;
use std::fmt::Write;

fn pt(p: &nalgebra::Vector2<f64>) -> String {
    format!("[{:6.1}, {:6.1}]", p.x, p.y)
}

/// The hover plan of Section III as a table.
pub fn hover_table(h: &HoverPlan, slot: f64) -> String {
    let mut out = String::new();
    let solver = match &h.order.method {
        OrderMethod::HeldKarp => "exact (Held-Karp)".to_string(),
        OrderMethod::Heuristic { gap, lower_bound } => {
            format!(
                "heuristic, gap {:.2}% to bound {:.1} kJ",
                gap * 100.0,
                lower_bound / 1e3
            )
        }
    };
    let _ = writeln!(
        out,
        "hover points: E = {} (started at ceil(K/Z) = {}), order {solver}, cost {:.2} kJ",
        h.points.len(),
        h.clustering.initial_count,
        h.order.cost_total / 1e3
    );
    let _ = writeln!(
        out,
        "  #  position            centroid            targets              hover  slots      USV arrive          USV leave"
    );
    for (e, (p, (first, last))) in h.points.iter().zip(h.hover_slot_ranges()).enumerate() {
        let targets: Vec<String> = p.targets.iter().map(|k| k.to_string()).collect();
        let _ = writeln!(
            out,
            "  {:<2} {}  {}  {:<20} {:>5}  {:>4}-{:<4}  {}  {}",
            e + 1,
            pt(&p.position),
            pt(&p.centroid),
            targets.join(","),
            p.hover_slots,
            first,
            last,
            pt(&p.usv_arrive),
            pt(&p.usv_leave)
        );
    }
    let legs: Vec<String> = h.flying_slots.iter().map(|n| n.to_string()).collect();
    let _ = writeln!(out, "flying slots per leg: {}", legs.join(", "));
    let n = h.total_slots();
    let _ = writeln!(
        out,
        "mission: {n} slots ({:.0} s); estimated energy chi_Delta: {:.2} kJ",
        n as f64 * slot,
        h.estimated_energy_j / 1e3
    );
    let _ = writeln!(
        out,
        "P3: {} SCA iterations, {}",
        h.refine.iterations, h.refine.stop
    );
    let t = h.timing_ms;
    let _ = writeln!(
        out,
        "solve: cluster {:.2} ms, order {:.2} ms, refine {:.2} ms",
        t.cluster, t.order, t.refine
    );
    out
}
