use models::channel::at_altitude;
use models::signal::distance;
use planner::stage::beams::{Budget, solve_slot};
use planner::stage::schedule::schedule;
fn main() {
    let s = scenarios::builtin("paper-default").unwrap().scenario;
    let h = planner::plan_hover(&s, &Default::default()).unwrap();
    let p = &s.params;
    for (e, hp) in h.points.iter().enumerate() {
        let q = at_altitude(p, &hp.position);
        println!(
            "hover {e}: q={:?} slots={} targets:",
            hp.position, hp.hover_slots
        );
        for &k in &hp.targets {
            println!("   t{k} d={:.1}", distance(&q, &s.targets[k]));
        }
        let n = hp.hover_slots;
        let path: Vec<_> = (1..=n)
            .map(|i| hp.usv_arrive + (hp.usv_leave - hp.usv_arrive) * (i as f64 / n as f64))
            .collect();
        let targets: Vec<_> = hp
            .targets
            .iter()
            .map(|&k| (k, s.targets[k], p.gamma_s_total()))
            .collect();
        let plan = schedule(p, &hp.position, &path, &targets).unwrap();
        for (i, b) in path.iter().enumerate() {
            let r = solve_slot(p, &q, b, &plan[i], Budget::Soft { penalty: 1e3 }).unwrap();
            let sched: Vec<String> = plan[i]
                .iter()
                .map(|t| format!("t{}:{:.2}", t.index, t.sinr))
                .collect();
            println!(
                "  slot {i}: usv d={:.1} power={:.2} excess={:.2} sched={:?} grad={:?}",
                distance(&q, b),
                r.power,
                r.excess,
                sched,
                r.usv_gradient
            );
        }
    }
}
