//! Hovers the paper's array makes hard (`docs/model.md` §19, §20) plan and verify end to end. (The
//! USV starting at a target's distance is pinned at the stage level, in
//! `planner::stage::hovering`'s tests.)

use nalgebra::Vector2;
use planner::verify::verify;

fn scenario(targets: &[[f64; 2]]) -> models::Scenario {
    let mut s = scenarios::builtin("paper-default").unwrap().scenario;
    s.targets = targets.iter().map(|t| Vector2::new(t[0], t[1])).collect();
    s.obstacles.clear();
    s.validate().unwrap();
    s
}

fn plans_and_verifies(s: &models::Scenario) -> planner::Mission {
    let m = planner::plan(s).unwrap_or_else(|e| panic!("{e}"));
    let r = verify(s, &m.plan);
    for margin in &r.margins {
        assert!(
            margin.ok(),
            "{} fails: {} {} at {}",
            margin.name,
            margin.worst,
            margin.unit,
            margin.at
        );
    }
    m
}

#[test]
fn four_targets_at_the_same_distance_from_their_hover_point() {
    let s = scenario(&[[210.0, 150.0], [90.0, 150.0], [150.0, 210.0], [150.0, 90.0]]);
    let m = plans_and_verifies(&s);
    // Equidistant targets of one hover never share a slot (they cannot be separated).
    for slot in &m.plan.slots {
        let q = slot.uav;
        let mut dists: Vec<f64> = slot
            .v
            .keys()
            .map(|&k| models::signal::distance(&q, &s.targets[k]))
            .collect();
        dists.sort_by(f64::total_cmp);
        for w in dists.windows(2) {
            assert!(
                w[1] - w[0] > 0.5,
                "slot {}: two targets at one distance",
                slot.n
            );
        }
    }
}
