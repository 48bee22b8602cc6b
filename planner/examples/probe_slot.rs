//! Debug probe: one P6 slot versus the zero-forcing estimate.
use models::channel::at_altitude;
use models::signal::distance;
use nalgebra::Vector2;
use planner::stage::beams::{Budget, ScheduledTarget, solve_slot};
fn main() {
    let s = scenarios::builtin("wave3").unwrap().scenario;
    let p = &s.params;
    let qh = Vector2::new(215.7020727253674, 203.3581681510146);
    let q = at_altitude(p, &qh);
    let t0 = s.targets[0];
    for usv in [
        Vector2::new(212.09054532303216, 216.37998049103962),
        qh,
        qh + Vector2::new(5.0, 0.0),
    ] {
        for sinr in [1.0, 4.0, 7.9] {
            let t = ScheduledTarget {
                index: 0,
                position: t0,
                sinr,
            };
            let b = solve_slot(p, &q, &usv, &[t], Budget::Soft { penalty: 1e3 }).unwrap();
            let est = planner::hover::standoff::hover_radio_estimate(
                p,
                &qh,
                &[t0],
                1.0,
                (usv - qh).norm(),
                &((usv - qh)
                    .try_normalize(1e-9)
                    .unwrap_or(Vector2::new(1.0, 0.0))),
                1.0,
            );
            println!(
                "usv d={:.2} t0 d={:.2} sinr={sinr}: P6 {:.2} W; estimate (full 15.85 + 1 slot comm) {:.2}",
                distance(&q, &usv),
                distance(&q, &t0),
                b.power,
                est
            );
        }
    }
}
