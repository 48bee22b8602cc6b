//! Every built-in scenario plans and verifies; the plan's energy equals the verifier's; the
//! paper's trends hold between variants; `plan.json` round-trips.

use planner::Mission;
use planner::plan::{Mode, Plan};
use planner::verify::verify;
use std::sync::OnceLock;

/// Plans of every built-in scenario, computed once for all tests of this file (two threads).
fn plans() -> &'static Vec<(models::Scenario, Mission)> {
    static PLANS: OnceLock<Vec<(models::Scenario, Mission)>> = OnceLock::new();
    PLANS.get_or_init(|| {
        let names = scenarios::builtin_names();
        let (a, b): (Vec<_>, Vec<_>) = names.iter().enumerate().partition(|(i, _)| i % 2 == 0);
        let run = |list: Vec<(usize, &&str)>| {
            list.into_iter()
                .map(|(i, name)| {
                    let s = scenarios::builtin(name).unwrap().scenario;
                    let m = planner::plan(&s).unwrap_or_else(|e| panic!("{name}: {e}"));
                    (i, (s, m))
                })
                .collect::<Vec<_>>()
        };
        let (mut x, y) = std::thread::scope(|sc| {
            let h = sc.spawn(|| run(b));
            (run(a), h.join().unwrap())
        });
        x.extend(y);
        x.sort_by_key(|(i, _)| *i);
        x.into_iter().map(|(_, p)| p).collect()
    })
}

fn get(name: &str) -> &'static (models::Scenario, Mission) {
    plans().iter().find(|(s, _)| s.name == name).unwrap()
}

#[test]
fn every_builtin_scenario_plans_and_verifies_with_non_negative_margins() {
    for (s, m) in plans() {
        let r = verify(s, &m.plan);
        for margin in &r.margins {
            assert!(
                margin.ok(),
                "{}: {} fails: worst {} {} at {} ({:?})",
                s.name,
                margin.name,
                margin.worst,
                margin.unit,
                margin.at,
                margin.failing
            );
        }
        assert!(r.slots > 0 && r.slots == m.plan.slots.len());
    }
}

#[test]
fn plan_energy_equals_the_verifiers_recomputation() {
    for (s, m) in plans() {
        let planned = m.plan.energy_kj.total;
        let checked = verify(s, &m.plan).energy_kj.total;
        assert!(
            (planned - checked).abs() <= 1e-3 * checked,
            "{}: plan {planned} kJ vs verifier {checked} kJ",
            s.name
        );
    }
}

#[test]
fn sca_and_alternation_objectives_never_increase() {
    for (s, m) in plans() {
        for st in &m.stages {
            let h = match (&st.sca, &st.alternation) {
                (Some(sca), _) => &sca.objective_history,
                (_, Some(alt)) => &alt.objective_history,
                _ => continue,
            };
            assert!(
                h.windows(2).all(|w| w[1] <= w[0] * (1.0 + 1e-12)),
                "{} stage {} {:?}: {h:?}",
                s.name,
                st.stage,
                st.mode
            );
        }
    }
}

#[test]
fn flowing_against_the_route_costs_more_usv_energy() {
    let up = verify(&get("wave-3").0, &get("wave-3").1.plan)
        .energy_kj
        .usv;
    let down = verify(&get("wave3").0, &get("wave3").1.plan).energy_kj.usv;
    assert!(up > down, "wave-3 USV {up} kJ vs wave3 {down} kJ");
}

fn hover_slots(plan: &Plan) -> usize {
    plan.slots
        .iter()
        .filter(|s| s.mode == Mode::Hovering)
        .count()
}

#[test]
fn a_smaller_power_budget_does_not_shorten_the_hovers() {
    let base = hover_slots(&get("paper-default").1.plan);
    let small = hover_slots(&get("pmax15").1.plan);
    assert!(
        small >= base,
        "pmax15 {small} hover slots vs paper-default {base}"
    );
}

#[test]
fn plan_json_round_trips_and_reverifies() {
    let (s, m) = get("wave3");
    let text = serde_json::to_string(&m.plan).unwrap();
    let back: Plan = serde_json::from_str(&text).unwrap();
    assert_eq!(&back, &m.plan);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    for key in [
        "scenario",
        "method",
        "params",
        "order",
        "hover_points",
        "slots",
        "energy_kj",
        "solve_ms",
    ] {
        assert!(v.get(key).is_some(), "plan.json lacks {key}");
    }
    assert_eq!(v["method"], "proposed");
    assert_eq!(
        v["slots"][0]["w"][0].as_array().unwrap().len(),
        2,
        "complex as [re, im]"
    );
    assert!(verify(s, &back).ok());
}

#[test]
fn p3_with_p6s_hover_lengths_is_searched_by_default_and_predicts_the_plan() {
    // The search refines one hover per target with the hover lengths P6 needs at P3's start;
    // on paper-default that candidate wins and the stages add (almost) nothing to P3's plan.
    let (s, m) = get("paper-default");
    let total = m.plan.energy_kj.total;
    let estimate = m.hover.estimated_energy_j / 1e3;
    assert!(
        (estimate - total).abs() < 0.01 * total,
        "P3 {estimate} kJ, plan {total} kJ"
    );
    let added: usize = m.stages.iter().map(|r| r.extra_hover_slots).sum();
    assert!(added <= 1, "{added} hover slots added by the stages");
    // `[planner] probed_hover_lengths` adds the same for clusters: a larger search, never a
    // dearer plan.
    let mut probed = s.clone();
    probed.planner.probed_hover_lengths = true;
    let p = planner::plan(&probed).unwrap();
    assert!(verify(&probed, &p.plan).ok());
    assert!(
        p.plan.energy_kj.total <= total * (1.0 + 1e-9),
        "{} kJ against {total} kJ",
        p.plan.energy_kj.total
    );
}

#[test]
fn the_hover_power_headroom_is_left_unused_in_every_hover_slot() {
    // The default plan's hovers use more than 70% of p_max somewhere, so the bound below
    // would fail if `[planner] hover_power_headroom` were not what P5 plans with.
    let (s, m) = get("paper-default");
    let p_max = s.params.p_max;
    let hover_peak = |plan: &Plan| {
        plan.slots
            .iter()
            .filter(|x| x.mode == Mode::Hovering)
            .map(planner::plan::Slot::radio_power)
            .fold(0.0, f64::max)
    };
    assert!(hover_peak(&m.plan) > 0.7 * p_max, "{}", hover_peak(&m.plan));
    let mut reserved = s.clone();
    reserved.planner.hover_power_headroom = Some(0.3);
    let r = planner::plan(&reserved).unwrap_or_else(|e| panic!("{e}"));
    for margin in &verify(&reserved, &r.plan).margins {
        assert!(margin.ok(), "{}: {}", margin.name, margin.worst);
    }
    let peak = hover_peak(&r.plan);
    assert!(peak <= 0.7 * p_max * (1.0 + 1e-6), "{peak} W > 0.7 p_max");
}

/// The worst rate margin (bit/s/Hz) over a plan's hover slots with the link faded by `fade_db`
/// (the gain `|ι|² = 10^(−fade_db/10)`).
fn worst_hover_rate_at_fade(s: &models::Scenario, plan: &Plan, fade_db: f64) -> f64 {
    use models::channel::comm_channel;
    use models::signal::{hovering_comm_sinr, rate};
    let p = &s.params;
    let iota = num_complex::Complex64::new(10f64.powf(-fade_db / 20.0), 0.0);
    plan.slots
        .iter()
        .filter(|x| x.mode == Mode::Hovering)
        .map(|x| {
            let h = comm_channel(p, &x.uav, &x.usv, iota);
            let beams: Vec<&models::CVector> = x.v.values().map(|b| &b.0).collect();
            rate(hovering_comm_sinr(p, &h, &x.w.0, &beams)) - p.gamma_c
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn the_hover_link_reserve_closes_every_hover_slot_at_its_fade() {
    // The default plan's hovers run the link at the edge of Γ_c, so a 2 dB fade opens it
    // somewhere: the bound below would fail if `[planner] hover_link_reserve_db` were not what
    // the hovers and the stand-offs plan with.
    let (s, m) = get("paper-default");
    assert_eq!(s.hover_link_reserve_db(), 0.0);
    assert!(worst_hover_rate_at_fade(s, &m.plan, 2.0) < -0.1);
    let mut reserved = s.clone();
    reserved.planner.hover_link_reserve_db = Some(2.0);
    // With a reserve and no headroom given, the hovers may use the whole p_max.
    assert_eq!(reserved.hover_power_headroom(), 0.0);
    let r = planner::plan(&reserved).unwrap_or_else(|e| panic!("{e}"));
    for margin in &verify(&reserved, &r.plan).margins {
        assert!(margin.ok(), "{}: {}", margin.name, margin.worst);
    }
    let worst = worst_hover_rate_at_fade(&reserved, &r.plan, 2.0);
    assert!(worst >= -1e-4, "a 2 dB fade leaves {worst} bit/s/Hz");
}
