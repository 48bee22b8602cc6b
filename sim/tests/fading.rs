//! The closed loop under fading: with a perfect channel estimate the outage-bounded beams leave
//! no outage unless `p_max` binds, a fade deeper than `p_max` can cover is traded by the stated
//! rule and reported, and the channel state is what decides the margin.

use models::ChannelState;
use num_complex::Complex64;
use sim::run::{RunOptions, SlotRecord, simulate};

fn wave3_with_fading(state: ChannelState, nmse_db: f64) -> models::Scenario {
    let mut s = scenarios::builtin("wave3").unwrap().scenario;
    s.truth.fading = true;
    s.truth.seed = 3;
    s.truth.channel_state = state;
    s.truth.csi_nmse_db = nmse_db;
    s.validate().unwrap();
    s
}

fn outages(records: &[SlotRecord]) -> Vec<usize> {
    records.iter().filter(|r| !r.rate_ok).map(|r| r.n).collect()
}

#[test]
fn with_a_perfect_estimate_the_loop_has_no_outage_unless_p_max_binds() {
    let s = wave3_with_fading(ChannelState::Estimated, -200.0);
    let m = planner::plan(&s).unwrap();
    let (records, summary) = simulate(&s, &m.plan, &RunOptions::default(), None);
    let eps = s.truth.outage_probability;
    // The fading is real: a good share of the slots fade below the mean gain by more than the
    // position margin, which a loop blind to the channel would lose.
    let faded = records.iter().filter(|r| r.fading_gain < 0.89).count();
    assert!(faded >= 10, "only {faded} deep-ish fades drawn");
    for r in &records {
        // A perfect estimate: the design gain is the true gain (or above it where p_max bound).
        if r.design_outage <= eps {
            assert!(
                r.rate_ok,
                "slot {}: outage at gain {} designed for {} with outage {}",
                r.n, r.fading_gain, r.design_gain, r.design_outage
            );
            assert!((r.design_gain / r.fading_gain - 1.0).abs() < 1e-6);
        } else {
            assert!(r.power_bound, "slot {}: relaxed without p_max binding", r.n);
        }
    }
    assert_eq!(summary.link.channel_state, "estimated");
    assert_eq!(summary.rate_outage_slots, outages(&records).len());
    assert_eq!(summary.targets_short, 0, "{:?}", summary.targets);
    assert_eq!(summary.power_violations, 0);
}

#[test]
fn a_fade_p_max_cannot_cover_is_traded_by_the_rule_and_reported() {
    // Every slot faded to -10 dB but one in three: flying slots need ten times the power, more
    // than p_max in most of them, and hovers must trade sensing or the outage bound.
    let s = wave3_with_fading(ChannelState::Estimated, -200.0);
    let m = planner::plan(&s).unwrap();
    let deep = |n: usize| {
        if n.is_multiple_of(3) {
            Complex64::new(1.0, 0.0)
        } else {
            Complex64::new(0.1f64.sqrt(), 0.0)
        }
    };
    let (records, summary) = simulate(&s, &m.plan, &RunOptions::default(), Some(&deep));
    let p = &s.params;
    let eps = s.truth.outage_probability;
    let bound: Vec<&SlotRecord> = records.iter().filter(|r| r.power_bound).collect();
    assert!(bound.len() > 20, "{} slots bound", bound.len());
    for r in &records {
        assert!(
            r.comm_power + r.sensing_power <= p.p_max * (1.0 + 1e-6),
            "slot {}: the budget is hardware",
            r.n
        );
        if r.n.is_multiple_of(3) {
            continue;
        }
        assert!((r.fading_gain - 0.1).abs() < 1e-12);
        if r.rate_ok {
            continue;
        }
        // Every outage is a slot whose link took what p_max allowed, at a reported outage
        // probability above ε, or a hover slot whose link could not close even alone at p_max
        // and that sensed instead.
        assert!(r.power_bound && r.design_outage > eps, "slot {}", r.n);
        if r.link_lost {
            assert_eq!(r.mode, planner::plan::Mode::Hovering, "slot {}", r.n);
            assert_eq!(r.design_outage, 1.0, "slot {}", r.n);
            assert!(r.comm_power < 1e-3 * p.p_max, "slot {}", r.n);
        } else {
            assert!(r.design_gain > r.fading_gain, "slot {}", r.n);
        }
    }
    assert!(
        records.iter().any(|r| r.link_lost && r.sensing_power > 0.0),
        "a -10 dB fade in a hover leaves the link lost and the slot to sensing"
    );
    assert_eq!(summary.link.power_bound_slots, bound.len());
    assert!(summary.link.outage_relaxed_slots > 0);
    assert!(summary.link.outage_relaxed_slots <= summary.link.power_bound_slots);
    assert!(
        summary.rate_outage_slots > 0,
        "a -10 dB fade at 145 m cannot close"
    );
}

#[test]
fn less_channel_knowledge_means_a_larger_margin() {
    // On the same draws: the Rician law alone needs a margin of several dB (less on average
    // than its 5.7 dB, since p_max caps it in many slots), the previous slot's estimate less,
    // this slot's the least.
    let mut margins = Vec::new();
    for state in [
        ChannelState::None,
        ChannelState::Delayed,
        ChannelState::Estimated,
    ] {
        let s = wave3_with_fading(state, -30.0);
        let m = planner::plan(&s).unwrap();
        let (_, summary) = simulate(&s, &m.plan, &RunOptions::default(), None);
        margins.push(summary.link.margin_db_mean);
    }
    assert!(margins[0] > 2.5, "{margins:?}");
    assert!(
        margins[0] > margins[1] && margins[1] > margins[2],
        "{margins:?}"
    );
    assert!(margins[2] > 0.0 && margins[2] < 1.5, "{margins:?}");
}

#[test]
fn a_hover_whose_last_slot_cannot_close_is_lengthened_and_the_slots_are_accounted() {
    // Every slot faded by 3.5 dB, deeper than the plan's reserve (2.6 dB at K = 15 dB): the
    // link alone still closes in the hovers, but not with the last slot's sensing, so the loop
    // lengthens hovers rather than relax the link.
    let s = wave3_with_fading(ChannelState::Estimated, -200.0);
    let m = planner::plan(&s).unwrap();
    let faded = |_: usize| Complex64::new(10f64.powf(-3.5 / 20.0), 0.0);
    let (records, summary) = simulate(&s, &m.plan, &RunOptions::default(), Some(&faded));
    let inserted: Vec<&SlotRecord> = records.iter().filter(|r| r.inserted).collect();
    assert!(!inserted.is_empty(), "no hover was lengthened");
    assert_eq!(summary.link.inserted_slots, inserted.len());
    assert_eq!(records.len(), m.plan.slots.len() + inserted.len());
    assert_eq!(summary.slots, records.len());
    let mut per_slot = std::collections::BTreeMap::new();
    for (i, r) in records.iter().enumerate() {
        assert_eq!(r.n, i + 1, "the mission's slots count on");
        if !r.inserted {
            continue;
        }
        // An inserted slot flies the previous slot's plan slot again, a hover slot (its last,
        // or one holding a target's last planned share), and was not planned.
        let prev = &records[i - 1];
        assert_eq!(r.plan_slot, prev.plan_slot);
        assert_eq!(r.mode, planner::plan::Mode::Hovering);
        assert_eq!(r.planned.total(), 0.0);
        let slot = &m.plan.slots[r.plan_slot - 1];
        *per_slot.entry(slot.stage).or_insert(0) += 1;
    }
    // At most `max_hover_extension` slots more per hover.
    assert!(
        per_slot
            .values()
            .all(|&k| k <= s.planner.options.replanner.max_hover_extension),
        "{per_slot:?}"
    );
    // The lengthened hovers sense what they deferred: every target is met, and within p_max.
    assert_eq!(summary.targets_short, 0, "{:?}", summary.targets);
    assert_eq!(summary.power_violations, 0);
    // The slots flown beyond the plan cost energy the plan did not have.
    let extra: f64 = inserted.iter().map(|r| r.realized.total()).sum();
    assert!(extra > 0.0);
}

#[test]
fn the_scenario_s_replanner_options_bound_the_hovers_lengthening() {
    // The fade of the test above, with `[planner.replanner] max_hover_extension = 1`: the loop
    // lengthens each hover by at most one slot, where the default lengthens one by more.
    let s = wave3_with_fading(ChannelState::Estimated, -200.0);
    let m = planner::plan(&s).unwrap();
    let faded = |_: usize| Complex64::new(10f64.powf(-3.5 / 20.0), 0.0);
    let most_per_hover = |s: &models::Scenario| {
        let (records, _) = simulate(s, &m.plan, &RunOptions::default(), Some(&faded));
        let mut per_hover = std::collections::BTreeMap::new();
        for r in records.iter().filter(|r| r.inserted) {
            *per_hover
                .entry(m.plan.slots[r.plan_slot - 1].stage)
                .or_insert(0) += 1;
        }
        per_hover.values().copied().max().unwrap_or(0)
    };
    assert!(
        most_per_hover(&s) > 1,
        "the default lengthens a hover by more"
    );
    let mut once = s.clone();
    once.planner.options.replanner.max_hover_extension = 1;
    once.validate().unwrap();
    assert_eq!(most_per_hover(&once), 1);
}

#[test]
fn a_fade_the_link_cannot_close_at_the_stand_off_is_met_by_closing_in() {
    // Every slot faded by 5 dB: beside the hovers' stand-offs not even the link alone closes
    // at `p_max`, so the loop moves the UAV toward the USV for those slots; without closing in
    // (the ablation option) the same slots are outages.
    let s = wave3_with_fading(ChannelState::Estimated, -200.0);
    let p = &s.params;
    let m = planner::plan(&s).unwrap();
    let faded = |_: usize| Complex64::new(10f64.powf(-5.0 / 20.0), 0.0);
    let on = RunOptions::default();
    let mut off = RunOptions::default();
    off.mpc.close_in = false;
    let (with, summary) = simulate(&s, &m.plan, &on, Some(&faded));
    let (without, blind) = simulate(&s, &m.plan, &off, Some(&faded));
    assert!(without.iter().all(|r| r.closed_in == 0.0));
    assert_eq!(blind.link.closed_in_slots, 0);
    let closed: Vec<&SlotRecord> = with.iter().filter(|r| r.closed_in > 0.0).collect();
    assert!(!closed.is_empty(), "the loop never closed in");
    assert_eq!(summary.link.closed_in_slots, closed.len());
    for r in &closed {
        assert!(r.closed_in <= p.v_uav_max * p.slot + 1e-9, "slot {}", r.n);
        if r.mode == planner::plan::Mode::Hovering {
            // A hovering UAV's set-point left the hover point by `closed_in`, straight toward
            // the USV's set-point.
            let left = (r.commanded_uav - r.planned_uav).norm();
            assert!((left - r.closed_in).abs() < 1e-6, "slot {}: {left} m", r.n);
            let commanded = (r.commanded_uav - r.commanded_usv).norm();
            let from_hover = (r.planned_uav - r.commanded_usv).norm();
            assert!(
                (from_hover - commanded - r.closed_in).abs() < 1e-6,
                "slot {}: {commanded} m, {from_hover} m from the hover point",
                r.n
            );
        }
    }
    assert!(
        closed
            .iter()
            .any(|r| r.mode == planner::plan::Mode::Hovering),
        "no hover slot closed in"
    );
    println!(
        "outage slots: {} closing in, {} without; closed in {}; targets short {} / {}",
        summary.rate_outage_slots,
        blind.rate_outage_slots,
        closed.len(),
        summary.targets_short,
        blind.targets_short
    );
    assert!(
        summary.rate_outage_slots < blind.rate_outage_slots,
        "{} outage slots closing in, {} without",
        summary.rate_outage_slots,
        blind.rate_outage_slots
    );
    assert!(summary.targets_short <= blind.targets_short);
    assert_eq!(summary.power_violations, 0);
}

#[test]
fn a_share_its_later_slots_cannot_make_up_is_kept_and_its_slot_flown_again() {
    // Run 30 of the Monte Carlo study of seed 2 (default ranges, fading): in a hover whose USV
    // path swings in and out, a fade while the USV is near would defer a target's sensing to
    // its later slots, where the link's direction and the target's are hard to separate. Kept
    // as a last share, the good slot is flown again instead, and no target ends short.
    let def = scenarios::builtin("paper-default").unwrap();
    let (_, s, on) = sim::monte_carlo::run_setup(&def, 2, 30);
    let m = planner::plan(&s).unwrap();
    let mut off = on;
    off.mpc.keep_behind = false;
    let (_, kept) = simulate(&s, &m.plan, &on, None);
    let (_, deferred) = simulate(&s, &m.plan, &off, None);
    assert!(deferred.targets_short >= 1, "{:?}", deferred.targets);
    assert_eq!(kept.targets_short, 0, "{:?}", kept.targets);
}

#[test]
fn the_last_repeats_give_the_link_up_rather_than_end_a_target_short() {
    // Run 106 of the Monte Carlo study of seed 5 (default ranges, fading): a fade of 2 to 4
    // dB over a whole two-target hover, the USV 58 m off, leaves the link most of `p_max` in
    // slot after slot. Lengthened to its limit, the hover sharing each slot with the link
    // ends a target short; its last two repeats given to sensing with the link lost meet it.
    let def = scenarios::builtin("paper-default").unwrap();
    let (_, s, options) = sim::monte_carlo::run_setup(&def, 5, 106);
    let m = planner::plan(&s).unwrap();
    let mut sharing = s.clone();
    sharing.planner.options.replanner.lost_link_repeats = 0;
    let (records, given_up) = simulate(&s, &m.plan, &options, None);
    let (_, shared) = simulate(&sharing, &m.plan, &options, None);
    assert!(shared.targets_short >= 1, "{:?}", shared.targets);
    assert_eq!(given_up.targets_short, 0, "{:?}", given_up.targets);
    assert!(
        records.iter().any(|r| r.link_lost),
        "no slot gave the link up"
    );
}
