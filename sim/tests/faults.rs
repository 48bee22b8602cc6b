//! The closed loop under each fault of `[faults]`, and the link's data buffer: what each fault
//! does to the run, what the loop does about it, and what the summary says. One plan of
//! `wave3` serves every run (the planner ignores the faults).

use models::faults::{Battery, Blockage, Dropout, ThrustLoss};
use models::{Faults, Scenario, Vehicle};
use planner::plan::{Mode, Plan};
use sim::run::{RunOptions, RunSummary, SlotRecord, simulate, slots_csv};
use std::sync::OnceLock;

fn planned() -> &'static (Scenario, Plan) {
    static PLAN: OnceLock<(Scenario, Plan)> = OnceLock::new();
    PLAN.get_or_init(|| {
        let s = scenarios::builtin("wave3").unwrap().scenario;
        let m = planner::plan(&s).unwrap();
        (s, m.plan)
    })
}

fn fly(faults: Faults, options: &RunOptions) -> (Vec<SlotRecord>, RunSummary) {
    let (s, plan) = planned();
    let s = Scenario {
        faults,
        ..s.clone()
    };
    simulate(&s, plan, options, None)
}

fn first_hover_slot(plan: &Plan, after: usize) -> usize {
    plan.slots
        .iter()
        .find(|s| s.mode == Mode::Hovering && s.n > after)
        .expect("a hover")
        .n
}

#[test]
fn without_faults_every_slot_delivers_its_data_and_the_summary_has_no_fault_report() {
    let (records, summary) = fly(Faults::default(), &RunOptions::default());
    let p = &planned().0.params;
    assert!(records.iter().all(|r| r.backlog == 0.0 && !r.drain));
    assert!(summary.data.all_delivered && summary.data.drain_slots == 0);
    let produced = p.gamma_c * p.slot * records.len() as f64;
    assert!((summary.data.produced - produced).abs() < 1e-6);
    assert!(summary.faults.is_none() && summary.mission_completed);
}

#[test]
fn a_thrust_loss_lowers_the_usv_s_limit_from_its_slot_and_the_loop_still_keeps_clear() {
    let from = 40;
    let faults = Faults {
        thrust: Some(ThrustLoss {
            from_slot: from,
            fraction: 0.3,
        }),
        ..Faults::default()
    };
    let (records, summary) = fly(faults, &RunOptions::default());
    let (_, base) = fly(Faults::default(), &RunOptions::default());
    assert!(
        records
            .iter()
            .all(|r| r.thrust_fraction == if r.n < from { 1.0 } else { 0.3 })
    );
    assert!(
        summary.saturated_slots > base.saturated_slots,
        "a third of the thrust saturates the drive more often: {} vs {}",
        summary.saturated_slots,
        base.saturated_slots
    );
    assert_eq!(summary.collisions, 0);
    let f = summary.faults.expect("a fault report");
    let first = f.first_fault.expect("the thrust loss");
    assert_eq!((first.what.as_str(), first.slot), ("thrust", from));
}

#[test]
fn without_a_fix_the_loop_dead_reckons_and_widens_the_usv_s_obstacle_margin() {
    let from = 30;
    let faults = Faults {
        dropout: Some(Dropout {
            vehicle: Vehicle::Usv,
            from_slot: from,
            slots: 10,
        }),
        ..Faults::default()
    };
    let options = RunOptions {
        measurement_noise: 0.3,
        noise_seed: 7,
        ..RunOptions::default()
    };
    let (records, summary) = fly(faults, &options);
    let lost: Vec<&SlotRecord> = records.iter().filter(|r| r.no_fix == "usv").collect();
    assert_eq!(
        lost.iter().map(|r| r.n).collect::<Vec<_>>(),
        (from..from + 10).collect::<Vec<_>>()
    );
    let f = summary.faults.expect("a fault report");
    assert!(
        f.dead_reckoning_error_m > 0.0 && f.dead_reckoning_error_m < 10.0,
        "the commands' integral drifts from the truth, but not far in 10 slots: {} m",
        f.dead_reckoning_error_m
    );
    assert_eq!(summary.collisions, 0);
    assert_eq!(summary.targets_short, 0);
}

#[test]
fn a_blockage_is_learned_like_a_fade_and_its_data_is_delayed_not_lost() {
    let (s, plan) = planned();
    let from = first_hover_slot(plan, 20);
    let faults = Faults {
        blockage: Some(Blockage {
            from_slot: from,
            slots: 5,
            loss_db: 15.0,
        }),
        ..Faults::default()
    };
    let (records, summary) = fly(faults, &RunOptions::default());
    let blocked: Vec<&SlotRecord> = records.iter().filter(|r| r.blockage_db > 0.0).collect();
    assert_eq!(blocked.len(), 5);
    for r in &blocked {
        // Without fading the pilot sees the loss exactly: the beam is designed for it.
        assert!(
            (10.0 * r.design_gain.log10() + 15.0).abs() < 0.5 || r.power_bound,
            "slot {}: designed for {:.1} dB",
            r.n,
            10.0 * r.design_gain.log10()
        );
    }
    let d = summary.data;
    assert!(d.all_delivered, "{d:?}");
    assert!((d.delivered - d.produced).abs() < 1e-6 * d.produced);
    if summary.rate_outage_slots > 0 {
        assert!(
            d.largest_backlog > 0.0 && d.longest_delay_slots > 0,
            "{d:?}"
        );
    }
    let f = summary.faults.expect("a fault report");
    assert_eq!(f.first_fault.expect("the blockage").slot, from);
    assert!(s.params.gamma_c > 0.0);
}

#[test]
fn a_battery_too_small_for_the_plan_ends_the_hovers_and_says_so() {
    let (_, plan) = planned();
    let uav_kj: f64 = plan
        .slots
        .iter()
        .map(|s| s.energy_j.uav_propulsion + s.energy_j.uav_radio)
        .sum::<f64>()
        / 1e3;
    // Ample: nothing happens, the run is the run without a battery.
    let ample = Faults {
        battery: Some(Battery {
            capacity_kj: 2.0 * uav_kj,
            reserve_kj: 0.02 * uav_kj,
        }),
        ..Faults::default()
    };
    let (with, summary) = fly(ample, &RunOptions::default());
    let (without, _) = fly(Faults::default(), &RunOptions::default());
    assert_eq!(slots_csv(&with), slots_csv(&without));
    let b = summary.faults.unwrap().battery.unwrap();
    assert_eq!(b.hovers_ended_at_slot, None);
    assert!((b.used_kj - (b.capacity_kj - b.left_kj)).abs() < 1e-9);
    // 20% short of the plan: the loop ends the hovers early and reports the targets it left.
    let short = Faults {
        battery: Some(Battery {
            capacity_kj: 0.8 * uav_kj,
            reserve_kj: 0.02 * uav_kj,
        }),
        ..Faults::default()
    };
    let (records, summary) = fly(short, &RunOptions::default());
    let b = summary.faults.as_ref().unwrap().battery.clone().unwrap();
    let ended = b.hovers_ended_at_slot.expect("the hovers were ended");
    assert!(
        records
            .iter()
            .filter(|r| r.n >= ended && !r.drain)
            .all(|r| r.mode == Mode::Flying),
        "no hover slot flown after slot {ended}"
    );
    assert!(summary.targets_short > 0);
    let broken = summary.faults.unwrap().first_broken.expect("sensing");
    assert_eq!(broken.what, "sensing");
}

#[test]
fn the_guard_keeps_a_usv_that_cannot_follow_off_an_obstacle_ahead() {
    use nalgebra::Vector2;
    use sim::faults::{GUARD_CLEARANCE, guarded_usv_velocity};
    use sim::world::{World, WorldOptions};
    let mut s = scenarios::builtin("paper-default").unwrap().scenario;
    s.obstacles = vec![models::Obstacle {
        center: s.start + Vector2::new(11.5, 0.0),
        radius: 10.0,
    }];
    let world = World::new(&s, WorldOptions::default());
    let p = &s.params;
    let toward = Vector2::new(p.v_usv_max, 0.0);
    let end = |v: Vector2<f64>| world.predict(&s.current, Vector2::zeros(), v).usv;
    assert!(
        s.obstacles[0].clearance(&end(toward)) < 0.0,
        "unguarded it sails in"
    );
    let (v, changed) = guarded_usv_velocity(
        &world,
        &s.current,
        &s.obstacles,
        Vector2::zeros(),
        toward,
        p.slot,
        p.v_usv_max,
    );
    assert!(
        changed && v.x <= 1e-9,
        "no component toward the obstacle: {v:?}"
    );
    let c = s.obstacles[0].clearance(&end(v));
    assert!(c >= 0.5 * GUARD_CLEARANCE, "predicted clearance {c}");
    // Away from it nothing changes.
    let away = Vector2::new(-3.0, 1.0);
    let (v, changed) = guarded_usv_velocity(
        &world,
        &s.current,
        &s.obstacles,
        Vector2::zeros(),
        away,
        p.slot,
        p.v_usv_max,
    );
    assert!(!changed && v == away);
}
