//! Every built-in scenario plans and verifies; the plan's energy equals the verifier's.

use planner::verify::verify;

fn plan(name: &str) -> (models::Scenario, planner::Mission) {
    let s = scenarios::builtin(name).unwrap().scenario;
    let m = planner::plan(&s).unwrap_or_else(|e| panic!("{name}: {e}"));
    (s, m)
}

#[test]
fn every_builtin_scenario_plans_and_verifies() {
    for name in scenarios::builtin_names() {
        let (s, m) = plan(name);
        let r = verify(&s, &m.plan);
        for margin in &r.margins {
            assert!(
                margin.ok(),
                "{name}: {} fails: worst {} {} at {} ({:?})",
                margin.name,
                margin.worst,
                margin.unit,
                margin.at,
                margin.failing
            );
        }
        let planned = m.plan.energy_kj.total;
        let checked = r.energy_kj.total;
        assert!(
            (planned - checked).abs() <= 1e-3 * checked,
            "{name}: plan {planned} kJ vs verifier {checked} kJ"
        );
        let extra: usize = m.stages.iter().map(|s| s.extra_hover_slots).sum();
        eprintln!(
            "{name}: {} slots, {:.2} kJ (UAV {:.2} + radio {:.2} + USV {:.2}), hover estimate {:.2}, extra hover slots {extra}, {:.0} ms",
            r.slots,
            checked,
            r.energy_kj.uav_propulsion,
            r.energy_kj.uav_radio,
            r.energy_kj.usv,
            m.plan.hover_estimate_kj,
            m.plan.solve_ms.total
        );
    }
}
