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
        OrderMethod::LocalSearch => "heuristic (local search, no bound computed)".to_string(),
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

/// The full plan: energy split, the verifier's margins, and what every stage's solver did.
pub fn mission_table(m: &planner::Mission, r: &planner::VerifyReport) -> String {
    let mut out = String::new();
    let p = &m.plan;
    let _ = writeln!(
        out,
        "plan: {}, {} slots, {} hover points{}",
        p.method.name(),
        r.slots,
        p.hover_points.len(),
        if m.hover_lengths_probed {
            " (hover lengths probed with P6 before P3)"
        } else {
            ""
        }
    );
    let e = &r.energy_kj;
    let _ = writeln!(
        out,
        "energy (kJ): UAV propulsion {:.2}  UAV radio {:.2}  USV {:.2}  total {:.2}   (P3 estimate {:.2})",
        e.uav_propulsion, e.uav_radio, e.usv, e.total, p.hover_estimate_kj
    );
    let _ = writeln!(out, "constraints (verifier, models only):");
    let _ = writeln!(
        out,
        "  {:<13} {:<30} {:>12} {:<9} {:>6}  status",
        "name", "equation", "worst", "unit", "at"
    );
    for mg in &r.margins {
        let status = if mg.ok() {
            "ok".to_string()
        } else {
            format!("FAILS at {} places", mg.failing.len())
        };
        let _ = writeln!(
            out,
            "  {:<13} {:<30} {:>12.4} {:<9} {:>6}  {status}",
            mg.name, mg.equation, mg.worst, mg.unit, mg.at
        );
    }
    let _ = writeln!(out, "stages:");
    let _ = writeln!(
        out,
        "  {:>5} {:<9} {:>5} {:>6} {:>6} {:>9}  stop",
        "stage", "mode", "slots", "iters", "extra", "ms"
    );
    for s in &m.stages {
        let (iters, stop) = match (&s.sca, &s.alternation) {
            (Some(sca), _) => (sca.iterations, sca.stop.to_string()),
            (_, Some(alt)) => {
                let mut stop = alt.stop.to_string();
                if alt.feasibility_phase {
                    stop.push_str(", feasibility phase");
                }
                (alt.iterations, stop)
            }
            _ => (0, String::new()),
        };
        let extra = if s.extra_hover_slots > 0 {
            format!("+{}", s.extra_hover_slots)
        } else {
            String::new()
        };
        let _ = writeln!(
            out,
            "  {:>5} {:<9} {:>5} {:>6} {:>6} {:>9.1}  {stop}",
            s.stage,
            format!("{:?}", s.mode).to_lowercase(),
            s.slots,
            iters,
            extra,
            s.solve_ms
        );
    }
    let extra: usize = m.stages.iter().map(|s| s.extra_hover_slots).sum();
    if extra > 0 {
        let _ = writeln!(
            out,
            "recovery: {extra} hover slots added where P6 could not meet p_max in the planned hover (docs/model.md §21)"
        );
    }
    if !m.candidates.is_empty() {
        let _ = writeln!(
            out,
            "candidates (P3 estimate, plus the hover slots the P6 probe adds; the cheapest plan is kept):"
        );
        for c in &m.candidates {
            let _ = writeln!(out, "  {c}");
        }
    }
    let t = &p.solve_ms;
    let _ = writeln!(
        out,
        "solve (ms): cluster {:.1}, order {:.1}, refine {:.1}, stages {:.1}, total {:.1}",
        t.cluster, t.order, t.refine, t.stages, t.total
    );
    out
}
