//! Full planning (hover selection + every stage) on `paper-default` and `k56`, and one P6 slot
//! solve. Run with `cargo bench -p planner --bench plan`.

use criterion::{Criterion, criterion_group, criterion_main};
use models::channel::at_altitude;
use nalgebra::Vector2;
use planner::stage::beams::{Budget, ScheduledTarget, solve_slot};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("full_plan");
    group.sample_size(10);
    for name in ["paper-default", "k56"] {
        let s = scenarios::builtin(name).unwrap().scenario;
        group.bench_function(name, |b| b.iter(|| planner::plan(black_box(&s)).unwrap()));
    }
    group.finish();
    let p = models::Params {
        beta_dbm: 11.79,
        ..models::Params::default()
    };
    let q = Vector2::new(150.0, 150.0);
    let uav = at_altitude(&p, &q);
    let usv = q + Vector2::new(10.0, 5.0);
    let targets = [
        ScheduledTarget {
            index: 0,
            position: q + Vector2::new(80.0, 0.0),
            sinr: 3.0,
        },
        ScheduledTarget {
            index: 1,
            position: q + Vector2::new(0.0, -60.0),
            sinr: 2.0,
        },
    ];
    c.bench_function("p6_slot_two_targets", |b| {
        b.iter(|| {
            solve_slot(
                &p,
                &uav,
                black_box(&usv),
                &targets,
                Budget::Soft { penalty: 1e3 },
            )
            .unwrap()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
