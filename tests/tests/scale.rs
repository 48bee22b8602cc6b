//! A layout above the sizes where the order search and its bound change method (windowed
//! segment exchanges and a sparse bound above 100 nodes): the proposed plan and sequential
//! access's (one hover per target: 122 order nodes) plan and verify, sequential access's order
//! is within a small gap of its lower bound, and the proposed plan is no dearer.

use nalgebra::Vector2;
use planner::hover::order_search::WINDOW_ABOVE;
use planner::plan::Mode;
use scenarios::TargetLayout;

#[test]
fn a_layout_of_120_hover_points_plans_and_verifies_with_a_bounded_order_gap() {
    let mut s = scenarios::builtin("paper-default").unwrap().scenario;
    // 120 targets over 700 m (planner example `scale`'s density would give 693 m).
    s.targets = TargetLayout::Uniform {
        count: 120,
        min: Vector2::zeros(),
        max: Vector2::new(700.0, 700.0),
        seed: 3,
    }
    .generate();
    s.end = Vector2::new(700.0, 700.0);
    scenarios::bounds::check(&s).unwrap();
    let m = planner::plan(&s).unwrap_or_else(|e| panic!("{e}"));
    let report = planner::verify(&s, &m.plan);
    assert!(report.ok(), "{:?}", report.margins);
    // Every target sensed by some hover, and the plan's slots account for its energy.
    let mut served = vec![false; s.targets.len()];
    for h in &m.hover.points {
        for &t in &h.targets {
            served[t] = true;
        }
    }
    assert!(served.iter().all(|&x| x));
    let hovering = m
        .plan
        .slots
        .iter()
        .filter(|x| x.mode == Mode::Hovering)
        .count();
    assert_eq!(
        hovering,
        m.hover.points.iter().map(|h| h.hover_slots).sum::<usize>()
    );
    // Sequential access: one hover per target, so the windowed search and the sparse bound.
    let sa = planner::plan_method(&s, planner::Method::SequentialAccess).unwrap();
    assert!(planner::verify(&s, &sa.plan).ok());
    assert!(sa.hover.points.len() + 2 > WINDOW_ABOVE);
    let gap = sa
        .plan
        .order
        .gap
        .expect("a heuristic order reports its gap");
    assert!((0.0..0.05).contains(&gap), "order gap {gap}");
    assert!(
        m.plan.energy_kj.total <= sa.plan.energy_kj.total * 1.001,
        "proposed {:.2} kJ, sequential access {:.2} kJ",
        m.plan.energy_kj.total,
        sa.plan.energy_kj.total
    );
    eprintln!(
        "proposed: {} hover points, {:.2} kJ, {:.0} ms; sequential access {:.2} kJ, gap {:.2}%",
        m.hover.points.len(),
        m.plan.energy_kj.total,
        m.plan.solve_ms.total,
        sa.plan.energy_kj.total,
        100.0 * gap
    );
}
