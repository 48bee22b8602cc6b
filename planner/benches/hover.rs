//! Hover-point selection (clustering + order + P3 refinement) on `paper-default`, `k56` and a
//! generated K = 200 layout. Run with `cargo bench -p planner --bench hover`.

use criterion::{Criterion, criterion_group, criterion_main};
use planner::hover::plan::HoverOptions;
use planner::hover::plan_hover;
use std::hint::black_box;

fn k200() -> models::Scenario {
    let text = r#"
name = "k200"
description = "generated: 200 Gaussian targets, sigma 150 m"
extends = "paper-default"
end = [600.0, 600.0]
[targets]
count = 200
center = [300.0, 300.0]
sigma = 150.0
seed = 7
"#;
    scenarios::load_str(text, "k200", std::path::Path::new("."))
        .unwrap()
        .scenario
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("hover_selection");
    group.sample_size(20);
    let cases = [
        scenarios::builtin("paper-default").unwrap().scenario,
        scenarios::builtin("k56").unwrap().scenario,
        k200(),
    ];
    for s in &cases {
        let h = plan_hover(s, &HoverOptions::default()).unwrap();
        eprintln!(
            "{}: K={} E={} order={:?} P3 iterations={}",
            s.name,
            s.targets.len(),
            h.points.len(),
            h.order.method,
            h.refine.iterations
        );
        group.bench_function(&s.name, |b| {
            b.iter(|| plan_hover(black_box(s), &HoverOptions::default()).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
