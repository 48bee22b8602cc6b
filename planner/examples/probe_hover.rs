//! Debug probe: solve one hover stage of a scenario and print every slot.
use models::channel::at_altitude;
use models::signal::distance;
use planner::stage::hovering::HoverStage;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let s = scenarios::builtin(&args[1]).unwrap().scenario;
    let e: usize = args[2].parse().unwrap();
    let extra: usize = args.get(3).map_or(0, |x| x.parse().unwrap());
    let h = planner::plan_hover(&s, &Default::default()).unwrap();
    let p = &s.params;
    let hp = &h.points[e];
    let q = at_altitude(p, &hp.position);
    println!(
        "hover {e}: q={:?} slots={} standoff={:.1}",
        hp.position, hp.hover_slots, h.standoff[e]
    );
    for &k in &hp.targets {
        println!("   t{k} d={:.1}", distance(&q, &s.targets[k]));
    }
    println!(
        "   usv arrive d={:.1} leave d={:.1}",
        distance(&q, &hp.usv_arrive),
        distance(&q, &hp.usv_leave)
    );
    let stage = HoverStage {
        params: p,
        current: &s.current,
        obstacles: &s.obstacles,
        uav: hp.position,
        usv_from: hp.usv_arrive,
        usv_to: hp.usv_leave,
        slots: hp.hover_slots + extra,
        targets: hp
            .targets
            .iter()
            .map(|&k| (k, s.targets[k], p.gamma_s_total()))
            .collect(),
        start_time: 0.0,
    };
    let sol = stage.solve(None).unwrap();
    println!("report {:?} excess {:.2}", sol.report, sol.excess);
    for (i, b) in sol.beams.iter().enumerate() {
        let v: Vec<String> = b.v.iter().map(|(k, _)| format!("t{k}")).collect();
        println!(
            "  slot {i}: usv d={:.1} at {:?} power={:.2} excess={:.2} v={:?}",
            distance(&q, &sol.usv[i + 1]),
            sol.usv[i + 1],
            b.power,
            b.excess,
            v
        );
    }
}
