//! The cost of one flying stage (P4) against its length: legs of 25 to 400 slots at the speed of
//! least energy per metre, the USV beside the UAV in `paper-default`'s current, timed with the
//! SCA's iterations.
//!
//! `cargo run --release -p planner --example leg_cost`

use nalgebra::Vector2;
use planner::stage::flying::{FlyingStage, MAX_ITERATIONS};
use std::time::Instant;

fn main() {
    let s = scenarios::builtin("paper-default").unwrap().scenario;
    let p = &s.params;
    for (speed, slots) in [8.0, 3.0]
        .into_iter()
        .flat_map(|v| [25usize, 50, 100, 200, 400].map(|n| (v, n)))
    {
        let length = speed * slots as f64 * p.slot;
        let dir = Vector2::new(0.96, 0.28);
        let stage = FlyingStage {
            params: p,
            current: &s.current,
            obstacles: &s.obstacles,
            uav_from: Vector2::new(20.0, 10.0),
            uav_to: Vector2::new(20.0, 10.0) + dir * length,
            usv_from: Vector2::new(0.0, 0.0),
            usv_to: dir * length,
            slots,
            start_time: 0.0,
            max_iterations: MAX_ITERATIONS,
            terminal_speed: None,
            fixed_uav: false,
        };
        let repeats = (400 / slots).max(1);
        let t = Instant::now();
        let mut report = None;
        for _ in 0..repeats {
            report = Some(stage.solve(None).expect("P4 solves").report);
        }
        let ms = t.elapsed().as_secs_f64() * 1e3 / repeats as f64;
        let report = report.unwrap();
        println!(
            "{speed} m/s, {slots:4} slots: {ms:9.1} ms, {:2} SCA iterations ({}), {:.3} ms per slot and iteration",
            report.iterations,
            report.stop,
            ms / (slots * report.iterations) as f64
        );
    }
}
