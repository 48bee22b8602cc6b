//! Debug probe: the three methods on a scenario.
fn main() {
    let name = std::env::args().nth(1).unwrap_or("paper-default".into());
    let s = scenarios::builtin(&name).unwrap().scenario;
    for m in planner::Method::ALL {
        match planner::plan_method(&s, m) {
            Ok(mi) => {
                let r = planner::verify(&s, &mi.plan);
                println!(
                    "{:<18} {:>7.2} kJ ({:.2}/{:.2}/{:.2}) {} slots E={} ok={} extra={} {:.0} ms",
                    m.name(),
                    r.energy_kj.total,
                    r.energy_kj.uav_propulsion,
                    r.energy_kj.uav_radio,
                    r.energy_kj.usv,
                    r.slots,
                    mi.plan.hover_points.len(),
                    r.ok(),
                    mi.stages.iter().map(|s| s.extra_hover_slots).sum::<usize>(),
                    mi.plan.solve_ms.total
                );
            }
            Err(e) => println!("{:<18} ERROR {e}", m.name()),
        }
    }
}
