//! The slot loop: measure, re-plan (or follow the offline plan), step the physics, account.
//!
//! Every S&C quantity and energy of a slot is evaluated with the `models` functions on the
//! *realized* state (positions at the end of the slot, the beams actually used), the USV's energy
//! with the *true* current: the same functions the verifier applies to the plan, so planned and
//! realized numbers are comparable term by term. The link's rate uses the slot's true fading
//! coefficient (the crate's `link` module); the replanner is told only what the scenario's
//! channel state gives it.

use crate::buffer::{DataBuffer, DataReport};
use crate::faults::{
    AtSlot, BatteryMonitor, DEAD_RECKONING_SIGMAS, DeadReckoning, FaultReport, IMPAIRED_MISS,
    SlotFlags, first_broken, guarded_usv_velocity, skip_hovers,
};
use crate::link::LinkProcess;
use crate::world::{State, World, WorldOptions};
use models::LinkBelief;
use models::array::power;
use models::channel::{at_altitude, comm_channel};
use models::rng::normal;
use models::signal::{flying_snr, hovering_comm_sinr, rate, sensing_sinr_mrc};
use models::uav_power::uav_propulsion_power;
use models::usv_energy::usv_slot_energy;
use models::{CVector, CurrentField, Scenario, Vehicle};
use nalgebra::Vector2;
use num_complex::Complex64;
use planner::mpc::{Command, LinkDesign, Mpc, MpcOptions, MpcStatus};
use planner::plan::{EnergyKj, EnergySplit, Mode, Plan};
use serde::Serialize;
use std::time::Instant;

/// Distance (m) between the predicted and commanded end-of-slot positions above which the
/// beams are re-designed for the prediction.
pub const PREDICTION_TOLERANCE: f64 = 0.05;

/// Options of a simulation.
#[derive(Debug, Clone, Copy)]
pub struct RunOptions {
    /// Re-plan every slot (closed loop); `false` runs the offline plan open loop.
    pub replan: bool,
    /// Physics.
    pub world: WorldOptions,
    /// Replanner.
    pub mpc: MpcOptions,
    /// Standard deviation (m) of the position measurements handed to the replanner.
    pub measurement_noise: f64,
    /// Seed of the measurement noise.
    pub noise_seed: u64,
    /// Growth (m/s) of the dead-reckoning error's standard deviation while a vehicle has no
    /// position fix (`[faults] dropout`): the USV's obstacle margin widens by
    /// [`crate::faults::DEAD_RECKONING_SIGMAS`] times it per second without a fix.
    pub dead_reckoning_drift: f64,
    /// Most slots the loop spends at the end point sending the data still in the buffer
    /// (the crate's `buffer` module).
    pub max_drain_slots: usize,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            replan: true,
            world: WorldOptions::default(),
            mpc: MpcOptions::default(),
            measurement_noise: 0.0,
            noise_seed: 0,
            dead_reckoning_drift: 0.2,
            max_drain_slots: 20,
        }
    }
}

/// The replanner keeps the USV's set-points this many standard deviations of the position
/// measurements' noise beyond the obstacles' safety circles (`MpcOptions::obstacle_margin`;
/// 1.5 m at the Monte Carlo study's 0.3 m): a measured position inside the margin is pushed
/// out, so the margin has to exceed the noise, and the USV's tracking error in a slot of gusts
/// on top of it (10/3 left three of 400 runs, seeds 1 and 2, up to 0.45 m inside a circle).
pub const OBSTACLE_NOISE_SIGMAS: f64 = 5.0;

/// One slot, planned and realized.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SlotRecord {
    /// Slot index of the mission (1-based): the plan's slot index plus the slots the loop
    /// inserted into hovers before it.
    pub n: usize,
    /// The plan's slot this slot flies.
    pub plan_slot: usize,
    /// The loop inserted this slot: it flies the previous slot's plan slot again, because that
    /// slot lengthened its hover ([`planner::mpc::LinkDesign::extends_hover`]). Its planned
    /// energy is zero.
    pub inserted: bool,
    /// Flying or hovering.
    pub mode: Mode,
    /// Stage index.
    pub stage: usize,
    /// Planned UAV position.
    pub planned_uav: Vector2<f64>,
    /// Realized UAV position.
    pub realized_uav: Vector2<f64>,
    /// Planned USV position.
    pub planned_usv: Vector2<f64>,
    /// Realized USV position.
    pub realized_usv: Vector2<f64>,
    /// Where the replanner (or the plan) wanted the UAV at the end of the slot.
    pub commanded_uav: Vector2<f64>,
    /// Where it wanted the USV.
    pub commanded_usv: Vector2<f64>,
    /// Realized UAV speed (m/s).
    pub uav_speed: f64,
    /// Realized USV speed (m/s).
    pub usv_speed: f64,
    /// Planned energy of the slot (J).
    pub planned: EnergySplit,
    /// Realized energy of the slot (J), USV with the true current.
    pub realized: EnergySplit,
    /// Communication power used (W).
    pub comm_power: f64,
    /// Sensing power used (W).
    pub sensing_power: f64,
    /// Realized rate (bit/s/Hz).
    pub rate: f64,
    /// Realized sensing SINR of the targets sensed in the slot.
    pub sensing: Vec<(usize, f64)>,
    /// Rate at least Γ_c.
    pub rate_ok: bool,
    /// Radiated power within p_max.
    pub power_ok: bool,
    /// Both speeds within their limits.
    pub speed_ok: bool,
    /// The slot's true small-scale fading gain `|ι|²` (1 without fading).
    pub fading_gain: f64,
    /// The gain the communication beam was designed for (the ε-quantile of the replanner's
    /// belief, or above it where `p_max` bound).
    pub design_gain: f64,
    /// The fading margin: the belief's mean gain over the design gain (dB).
    pub margin_db: f64,
    /// Outage probability of the design under the replanner's belief.
    pub design_outage: f64,
    /// `p_max` could not cover the outage-bounded link with all of the slot's sensing.
    pub power_bound: bool,
    /// Fraction of the slot's scheduled sensing SINR that was kept (above 1 where the slot
    /// sensed ahead).
    pub sensing_kept: f64,
    /// The link could not close even alone at `p_max`: the slot's power went to sensing
    /// ([`planner::mpc::LinkDesign::link_lost`]).
    pub link_lost: bool,
    /// How far (m) the UAV's set-point closed in on the USV's for the link
    /// ([`planner::mpc::LinkDesign::closed_in`]); 0 when it did not.
    pub closed_in: f64,
    /// Least obstacle clearance of the USV (m).
    pub clearance: f64,
    /// Hull contact with an obstacle during the slot.
    pub contact: bool,
    /// USV thrust saturated during the slot.
    pub saturated: bool,
    /// `replanned`, `open-loop` or `fallback: <reason>`.
    pub replan: String,
    /// Replan wall time (ms); not written to `slots.csv`, which stays deterministic.
    #[serde(skip)]
    pub solve_ms: f64,
    /// Sensed data the slot delivered, old and new (bit/Hz; the crate's `buffer` module).
    pub delivered: f64,
    /// Sensed data waiting after the slot (bit/Hz).
    pub backlog: f64,
    /// A slot at the end point after the plan, sending the buffer's data.
    pub drain: bool,
    /// Which vehicle had no position fix (`uav`, `usv`; empty with both fixed).
    pub no_fix: &'static str,
    /// A link blockage's extra loss in the slot (dB; 0 without one).
    pub blockage_db: f64,
    /// The USV's thrust limit as a fraction of nominal under a thrust loss (1 without one).
    pub thrust_fraction: f64,
    /// The USV's velocity command was guarded against an obstacle (the crate's `faults`
    /// module: the USV could not follow its set-points).
    pub guarded: bool,
}

/// Statistics of the replan times (ms).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Timing {
    /// Mean.
    pub mean: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Largest.
    pub max: f64,
}

impl Timing {
    /// Statistics of a sample.
    pub fn of(mut xs: Vec<f64>) -> Timing {
        if xs.is_empty() {
            return Timing::default();
        }
        xs.sort_by(f64::total_cmp);
        let q = |f: f64| xs[((xs.len() - 1) as f64 * f).round() as usize];
        Timing {
            mean: xs.iter().sum::<f64>() / xs.len() as f64,
            p50: q(0.5),
            p95: q(0.95),
            p99: q(0.99),
            max: xs[xs.len() - 1],
        }
    }
}

/// One target's sensing outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TargetOutcome {
    /// Target index.
    pub index: usize,
    /// Realized cumulative SNR (dB).
    pub snr_db: f64,
    /// Planned cumulative SNR (dB).
    pub planned_snr_db: f64,
    /// Requirement Γ_s^total (dB).
    pub required_db: f64,
    /// Whether the requirement was met.
    pub met: bool,
}

/// The accounting of a run (`summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSummary {
    /// Scenario name.
    pub scenario: String,
    /// Closed loop (MPC) or open loop.
    pub closed_loop: bool,
    /// Mission slots.
    pub slots: usize,
    /// Planned total energy (kJ).
    pub planned_total_kj: f64,
    /// Realized total energy (kJ).
    pub realized_total_kj: f64,
    /// Realized minus planned, relative (%).
    pub energy_overrun_pct: f64,
    /// Planned split (kJ).
    pub planned_kj: EnergyKj,
    /// Realized split (kJ).
    pub realized_kj: EnergyKj,
    /// Slots whose realized rate fell below Γ_c.
    pub rate_outage_slots: usize,
    /// Worst realized rate margin (bit/s/Hz).
    pub worst_rate_margin: f64,
    /// Slots over the power budget.
    pub power_violations: usize,
    /// Slots over a speed limit.
    pub speed_violations: usize,
    /// Slots with the USV inside a safety circle.
    pub obstacle_violations: usize,
    /// Slots with a hull contact.
    pub collisions: usize,
    /// Slots where the USV drive saturated.
    pub saturated_slots: usize,
    /// Slots where every constraint held.
    pub slots_all_ok: usize,
    /// Targets short of Γ_s^total.
    pub targets_short: usize,
    /// Every target's outcome.
    pub targets: Vec<TargetOutcome>,
    /// Slots that fell back to the offline plan.
    pub fallbacks: usize,
    /// Final UAV and USV distance to the end point (m), at the last slot before the end
    /// point's drain slots.
    pub end_error_m: [f64; 2],
    /// Replan times (ms).
    pub replan_ms: Timing,
    /// Planning time (ms).
    pub plan_ms: f64,
    /// Wall time of the loop (ms).
    pub loop_ms: f64,
    /// The link: fading, channel state, outages and the margins used.
    pub link: LinkReport,
    /// The true current differs from the model.
    pub truth: models::Truth,
    /// The sensed data on the link: produced, delivered, the buffer's largest backlog and
    /// longest delay.
    pub data: DataReport,
    /// The loop flew to the end (the battery, if any, did not run flat).
    pub mission_completed: bool,
    /// The faults, when the scenario has any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub faults: Option<FaultReport>,
}

/// The link's fading in a run, and what the outage-bounded beams did about it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinkReport {
    /// `off` without fading, else what the replanner knew: `none`, `delayed`, `estimated`.
    pub channel_state: String,
    /// Per-slot correlation of the fading's scattered part (NaN without fading).
    pub correlation: f64,
    /// Design outage probability per slot ε.
    pub outage_probability: f64,
    /// Slots with the rate below Γ_c over all slots: the per-slot outage rate.
    pub outage_rate: f64,
    /// Sum over the slots of the design's outage probability: the outage slots the replanner
    /// expected.
    pub expected_outage_slots: f64,
    /// Mean fading margin used (dB; the belief's mean gain over the design gain).
    pub margin_db_mean: f64,
    /// Largest fading margin used (dB).
    pub margin_db_max: f64,
    /// Slots where `p_max` could not cover the outage-bounded link with all of the sensing.
    pub power_bound_slots: usize,
    /// Of those, slots where the link's outage probability was relaxed above ε.
    pub outage_relaxed_slots: usize,
    /// Mean fraction of the scheduled sensing kept in the power-bound slots (1 when none).
    pub sensing_kept_when_bound: f64,
    /// Power the offline hovers reserved for the loop (W): the resolved `[planner]
    /// hover_power_headroom` ([`models::Scenario::hover_power_headroom`]) of `p_max`.
    pub hover_reserve_w: f64,
    /// Least power the plan's hover slots left unused (W).
    pub hover_reserve_min_w: f64,
    /// Fading reserve (dB) the offline hovers planned their link with
    /// ([`models::Scenario::hover_link_reserve_db`]).
    pub hover_link_reserve_db: f64,
    /// Slots the loop inserted into hovers (each lengthened its hover by a slot rather than
    /// relax the link in its last slot).
    pub inserted_slots: usize,
    /// Slots where the link could not close even alone at `p_max` and the slot sensed instead.
    pub link_lost_slots: usize,
    /// Slots where the UAV closed in on the USV for the link.
    pub closed_in_slots: usize,
}

/// A given sequence of true fading coefficients by slot, instead of the draws of the scenario's
/// fading process (tests that need a given fade). The replanner's belief still follows the
/// scenario's channel state: its pilots observe these coefficients.
pub type Fading = dyn Fn(usize) -> Complex64;

/// Flies `plan` through the physics world with the scenario's true current and link fading
/// (`[truth]`; `fading` overrides the coefficients) and its faults (`[faults]`, the crate's
/// `faults` module), carrying the sensed data over the link (the crate's `buffer` module).
pub fn simulate(
    scenario: &Scenario,
    plan: &Plan,
    options: &RunOptions,
    fading: Option<&Fading>,
) -> (Vec<SlotRecord>, RunSummary) {
    let t_loop = Instant::now();
    let p = &scenario.params;
    let truth = scenario.true_current();
    let faults = scenario.faults;
    let mut world = World::new(scenario, options.world);
    let mpc_options = MpcOptions {
        obstacle_margin: options
            .mpc
            .obstacle_margin
            .max(OBSTACLE_NOISE_SIGMAS * options.measurement_noise),
        ..options.mpc
    };
    let base_margin = mpc_options.obstacle_margin;
    let mut mpc = Mpc::new(scenario, plan, mpc_options);
    let mut sensed = vec![0.0; scenario.targets.len()];
    let mut records = Vec::with_capacity(plan.slots.len());
    let mut prev = world.state();
    let mut link = LinkProcess::new(scenario);
    let mut buffer = DataBuffer::default();
    let mut battery = BatteryMonitor::of(&faults);
    let mut reckoned = [DeadReckoning::starting_at(scenario.start); 2];
    let mut reckoning_error: f64 = 0.0;
    let mut depleted = false;
    // The USV ended the last slot far from its set-point: its commands are guarded.
    let mut impaired = false;
    // The plan's slots in order; a hover slot whose command lengthens the hover is flown again
    // (the mission then runs a slot behind the plan: `t` counts the slots flown).
    let mut i = 0;
    loop {
        let t = records.len() + 1;
        if let Some(b) = battery.as_mut()
            && b.ends_hovers(plan, i, t)
        {
            i = skip_hovers(plan, i);
        }
        let Some(slot) = plan.slots.get(i) else {
            break;
        };
        let n = slot.n;
        let inserted = records
            .last()
            .is_some_and(|r: &SlotRecord| r.plan_slot == n);
        if faults.thrust.is_some() {
            world.set_usv_thrust_fraction(faults.thrust_fraction(t));
        }
        // What the replanner measures: the true positions plus sensor noise, or, without a
        // fix, the dead-reckoned position.
        let sigma = options.measurement_noise;
        let noisy = |p: Vector2<f64>, which: u64| {
            if sigma > 0.0 {
                p + Vector2::new(
                    normal(options.noise_seed, t as u64, 4 * which),
                    normal(options.noise_seed, t as u64, 4 * which + 1),
                ) * sigma
            } else {
                p
            }
        };
        let no_fix = [Vehicle::Uav, Vehicle::Usv].map(|v| faults.without_fix(v, t));
        let uav_meas = reckoned[0].position((!no_fix[0]).then(|| noisy(prev.uav, 0)));
        let usv_meas = reckoned[1].position((!no_fix[1]).then(|| noisy(prev.usv, 1)));
        if no_fix[0] {
            reckoning_error = reckoning_error.max((uav_meas - prev.uav).norm());
        }
        if no_fix[1] {
            reckoning_error = reckoning_error.max((usv_meas - prev.usv).norm());
        }
        if faults.dropout.is_some() {
            let spread = options.dead_reckoning_drift * reckoned[1].since_fix() as f64 * p.slot;
            mpc.set_obstacle_margin(base_margin + DEAD_RECKONING_SIGMAS * spread);
        }
        let blockage_db = faults.blockage_loss_db(t);
        let fade = link.slot_blocked(t, fading.map(|f| f(t)), blockage_db);
        let cmd = if options.replan {
            let mut c = mpc.step(n, uav_meas, usv_meas, &sensed, &fade.belief);
            // Beams for where the vehicles will actually be: predict the slot with the model
            // current and re-design if the prediction misses the command's targets.
            let clock = std::time::Instant::now();
            beams_for_prediction(&world, scenario, &mut mpc, n, &mut c, &sensed, &fade.belief);
            c.solve_ms += clock.elapsed().as_secs_f64() * 1e3;
            c
        } else {
            let mut c = mpc.offline(n, uav_meas, usv_meas, false);
            c.link = LinkDesign::offline(&fade.belief);
            c
        };
        if cmd.link.extends_hover {
            mpc.extend_hover(n);
        } else {
            i += 1;
        }
        let (usv_velocity, guarded) = if impaired {
            guarded_usv_velocity(
                &world,
                &scenario.current,
                &scenario.obstacles,
                cmd.uav_velocity,
                cmd.usv_velocity,
                p.slot,
                p.v_usv_max,
            )
        } else {
            (cmd.usv_velocity, false)
        };
        reckoned[0].advance(cmd.uav_velocity, p.slot);
        reckoned[1].advance(usv_velocity, p.slot);
        let physics = world.step_slot(&truth, cmd.uav_velocity, usv_velocity);
        let now = world.state();
        let q3 = at_altitude(p, &now.uav);
        let h = comm_channel(p, &q3, &now.usv, fade.iota);
        let beams: Vec<&CVector> = cmd.v.values().collect();
        let snr = match slot.mode {
            Mode::Flying => flying_snr(p, &h, &cmd.w),
            Mode::Hovering => hovering_comm_sinr(p, &h, &cmd.w, &beams),
        };
        let r = rate(snr);
        let mut sensing = Vec::new();
        for (&k, v) in &cmd.v {
            let others: Vec<&CVector> = cmd
                .v
                .iter()
                .filter(|(j, _)| **j != k)
                .map(|(_, b)| b)
                .collect();
            let g = sensing_sinr_mrc(p, &q3, &scenario.targets[k], v, &others);
            sensed[k] += g;
            sensing.push((k, g));
        }
        let comm_power = power(&cmd.w);
        let sensing_power: f64 = beams.iter().map(|b| power(b)).sum();
        let account = account_slot(
            scenario,
            &truth,
            &prev,
            &now,
            t,
            comm_power + sensing_power,
            r,
        );
        // A slot the loop inserted into a hover was not planned.
        let planned = if inserted {
            EnergySplit::default()
        } else {
            slot.energy_j
        };
        let data = buffer.slot(t, p.gamma_c * p.slot, r * p.slot);
        if let Some(b) = battery.as_mut() {
            let uav = |e: &EnergySplit| e.uav_propulsion + e.uav_radio;
            depleted = b.draw(t, uav(&account.realized), uav(&planned));
        }
        impaired = (cmd.usv_target - now.usv).norm() > IMPAIRED_MISS;
        records.push(SlotRecord {
            n: t,
            plan_slot: n,
            inserted,
            mode: slot.mode,
            stage: slot.stage,
            planned_uav: Vector2::new(slot.uav.x, slot.uav.y),
            realized_uav: now.uav,
            planned_usv: slot.usv,
            realized_usv: now.usv,
            commanded_uav: cmd.uav_target,
            commanded_usv: cmd.usv_target,
            uav_speed: account.uav_speed,
            usv_speed: account.usv_speed,
            planned,
            realized: account.realized,
            comm_power,
            sensing_power,
            rate: r,
            sensing,
            rate_ok: account.rate_ok,
            power_ok: account.power_ok,
            speed_ok: account.speed_ok,
            fading_gain: fade.iota.norm_sqr(),
            design_gain: cmd.link.design_gain,
            margin_db: cmd.link.margin_db,
            design_outage: cmd.link.outage,
            power_bound: cmd.link.power_bound,
            sensing_kept: cmd.link.sensing_kept,
            link_lost: cmd.link.link_lost,
            closed_in: cmd.link.closed_in,
            clearance: account.clearance,
            contact: physics.contact,
            saturated: physics.usv_saturated,
            replan: match &cmd.status {
                MpcStatus::Replanned => "replanned".into(),
                MpcStatus::OpenLoop => "open-loop".into(),
                MpcStatus::Fallback(why) => format!("fallback: {why}"),
            },
            solve_ms: cmd.solve_ms,
            delivered: data.delivered,
            backlog: data.backlog,
            drain: false,
            no_fix: fix_lost(no_fix),
            blockage_db,
            thrust_fraction: faults.thrust_fraction(t),
            guarded,
        });
        prev = now;
        if depleted {
            break;
        }
    }
    let drain = if depleted {
        0
    } else {
        drain_buffer(
            scenario,
            &truth,
            &mut world,
            &mut link,
            fading,
            &mut buffer,
            &mut battery,
            options,
            &mut records,
        )
    };
    let mut summary = summarize(
        scenario,
        plan,
        &records,
        &sensed,
        options.replan,
        &truth,
        t_loop,
    );
    summary.data = DataReport::of(&buffer, drain, records.len(), options.max_drain_slots);
    summary.mission_completed = battery.as_ref().is_none_or(|b| b.depleted_at.is_none());
    if !faults.is_none() {
        summary.faults = Some(fault_report(
            &faults,
            battery.as_ref(),
            &records,
            &summary,
            reckoning_error,
        ));
    }
    (records, summary)
}

/// `uav`, `usv` or empty: which vehicle the slot dead-reckoned.
fn fix_lost(no_fix: [bool; 2]) -> &'static str {
    match no_fix {
        [true, true] => "uav+usv",
        [true, false] => "uav",
        [false, true] => "usv",
        [false, false] => "",
    }
}

/// After the plan's last slot, slots at the end point until the buffer is empty (at most
/// `options.max_drain_slots`): both vehicles hold there, the UAV at hover power, and the whole
/// `p_max` goes to an MRT beam at the USV below, the strongest link the geometry allows.
/// Returns how many it flew.
#[allow(clippy::too_many_arguments)]
fn drain_buffer(
    scenario: &Scenario,
    truth: &dyn CurrentField,
    world: &mut World,
    link: &mut LinkProcess,
    fading: Option<&Fading>,
    buffer: &mut DataBuffer,
    battery: &mut Option<BatteryMonitor>,
    options: &RunOptions,
    records: &mut Vec<SlotRecord>,
) -> usize {
    let p = &scenario.params;
    let Some(last) = records.last().cloned() else {
        return 0;
    };
    let mut drained = 0;
    let mut prev = world.state();
    while !buffer.is_empty() && drained < options.max_drain_slots {
        let t = records.len() + 1;
        let blockage_db = scenario.faults.blockage_loss_db(t);
        let fade = link.slot_blocked(t, fading.map(|f| f(t)), blockage_db);
        let toward = |from: Vector2<f64>, max: f64| {
            let v = (scenario.end - from) / p.slot;
            if v.norm() > max {
                v * (max / v.norm())
            } else {
                v
            }
        };
        let (vu, vs) = (toward(prev.uav, p.v_uav_max), toward(prev.usv, p.v_usv_max));
        let design = comm_channel(
            p,
            &at_altitude(p, &prev.uav),
            &prev.usv,
            Complex64::new(1.0, 0.0),
        );
        let w = models::signal::mrt_beam(&design, p.p_max);
        let physics = world.step_slot(truth, vu, vs);
        let now = world.state();
        let h = comm_channel(p, &at_altitude(p, &now.uav), &now.usv, fade.iota);
        let r = rate(flying_snr(p, &h, &w));
        let account = account_slot(scenario, truth, &prev, &now, t, power(&w), r);
        let data = buffer.slot(t, 0.0, r * p.slot);
        let flat = battery.as_mut().is_some_and(|b| {
            let e = &account.realized;
            b.draw(t, e.uav_propulsion + e.uav_radio, 0.0)
        });
        records.push(SlotRecord {
            n: t,
            inserted: false,
            mode: Mode::Hovering,
            planned_uav: scenario.end,
            realized_uav: now.uav,
            planned_usv: scenario.end,
            realized_usv: now.usv,
            commanded_uav: prev.uav + vu * p.slot,
            commanded_usv: prev.usv + vs * p.slot,
            uav_speed: account.uav_speed,
            usv_speed: account.usv_speed,
            planned: EnergySplit::default(),
            realized: account.realized,
            comm_power: power(&w),
            sensing_power: 0.0,
            rate: r,
            sensing: Vec::new(),
            rate_ok: true,
            power_ok: account.power_ok,
            speed_ok: account.speed_ok,
            fading_gain: fade.iota.norm_sqr(),
            design_gain: 1.0,
            margin_db: 0.0,
            design_outage: 0.0,
            power_bound: false,
            sensing_kept: 1.0,
            link_lost: false,
            closed_in: 0.0,
            clearance: account.clearance,
            contact: physics.contact,
            saturated: physics.usv_saturated,
            replan: "drain".into(),
            solve_ms: 0.0,
            delivered: data.delivered,
            backlog: data.backlog,
            drain: true,
            no_fix: "",
            blockage_db,
            thrust_fraction: scenario.faults.thrust_fraction(t),
            guarded: false,
            ..last.clone()
        });
        prev = now;
        drained += 1;
        if flat {
            break;
        }
    }
    drained
}

/// The faults' part of `summary.json`.
fn fault_report(
    faults: &models::Faults,
    battery: Option<&BatteryMonitor>,
    records: &[SlotRecord],
    summary: &RunSummary,
    reckoning_error: f64,
) -> FaultReport {
    let battery_at = battery.and_then(|b| b.hovers_ended_at.or(b.reserve_broken_at));
    let timed = faults.first().map(|(what, slot)| AtSlot {
        what: what.to_string(),
        slot,
    });
    let first_fault = match (timed, battery_at) {
        (Some(f), Some(b)) if b < f.slot => Some(AtSlot {
            what: "battery".into(),
            slot: b,
        }),
        (Some(f), _) => Some(f),
        (None, Some(b)) => Some(AtSlot {
            what: "battery".into(),
            slot: b,
        }),
        (None, None) => None,
    };
    let flags: Vec<SlotFlags> = records
        .iter()
        .map(|r| SlotFlags {
            n: r.n,
            rate_ok: r.rate_ok,
            power_ok: r.power_ok,
            speed_ok: r.speed_ok,
            clearance: r.clearance,
            contact: r.contact,
        })
        .collect();
    let end = records.last().map_or(0, |r| r.n);
    let first_broken = first_fault.as_ref().and_then(|f| {
        first_broken(
            &flags,
            f.slot,
            end,
            !summary.mission_completed,
            summary.targets_short,
            !summary.data.all_delivered,
        )
    });
    FaultReport {
        configured: *faults,
        first_fault,
        first_broken,
        dead_reckoning_error_m: reckoning_error,
        battery: battery.map(BatteryMonitor::report),
    }
}

/// The loop's beams for where the vehicles will actually be: the slot is predicted with the
/// model current, and the command's beams are re-designed for the prediction when it misses the
/// command's targets by more than [`PREDICTION_TOLERANCE`].
pub(crate) fn beams_for_prediction(
    world: &World,
    scenario: &Scenario,
    mpc: &mut Mpc<'_>,
    n: usize,
    c: &mut Command,
    sensed: &[f64],
    belief: &LinkBelief,
) {
    let pred = world.predict(&scenario.current, c.uav_velocity, c.usv_velocity);
    if (pred.uav - c.uav_target).norm() > PREDICTION_TOLERANCE
        || (pred.usv - c.usv_target).norm() > PREDICTION_TOLERANCE
    {
        mpc.redesign_beams(n, c, pred.uav, pred.usv, sensed, belief);
    }
}

/// A slot's realized energy and whether it kept its limits: what the loop and the learning
/// environment ([`crate::env`]) both report of a slot.
pub(crate) struct SlotAccount {
    /// Realized energy (J), the USV's with the true current.
    pub realized: EnergySplit,
    /// Realized UAV speed (m/s).
    pub uav_speed: f64,
    /// Realized USV speed (m/s).
    pub usv_speed: f64,
    /// Least obstacle clearance of the USV (m).
    pub clearance: f64,
    /// Rate at least Γ_c.
    pub rate_ok: bool,
    /// Radiated power within `p_max`.
    pub power_ok: bool,
    /// Both speeds within their limits.
    pub speed_ok: bool,
}

/// Accounts slot `t` (1-based), flown from `prev` to `now` through `truth` with `radiated` W
/// at rate `rate`.
pub(crate) fn account_slot(
    scenario: &Scenario,
    truth: &dyn CurrentField,
    prev: &State,
    now: &State,
    t: usize,
    radiated: f64,
    rate: f64,
) -> SlotAccount {
    let p = &scenario.params;
    let uav_speed = (now.uav - prev.uav).norm() / p.slot;
    let usv_speed = (now.usv - prev.usv).norm() / p.slot;
    let tol = 1e-4;
    SlotAccount {
        realized: EnergySplit {
            uav_propulsion: p.slot * uav_propulsion_power(p, uav_speed),
            uav_radio: p.slot * radiated,
            usv: usv_slot_energy(p, truth, &prev.usv, &now.usv, (t - 1) as f64 * p.slot),
        },
        uav_speed,
        usv_speed,
        clearance: scenario
            .obstacles
            .iter()
            .map(|o| o.clearance(&now.usv))
            .fold(f64::INFINITY, f64::min),
        rate_ok: rate >= p.gamma_c * (1.0 - 1e-6),
        power_ok: radiated <= p.p_max * (1.0 + 1e-6),
        speed_ok: uav_speed <= p.v_uav_max * (1.0 + tol) && usv_speed <= p.v_usv_max * (1.0 + tol),
    }
}

fn summarize(
    scenario: &Scenario,
    plan: &Plan,
    records: &[SlotRecord],
    sensed: &[f64],
    closed_loop: bool,
    truth: &dyn CurrentField,
    t_loop: Instant,
) -> RunSummary {
    let _ = truth;
    let p = &scenario.params;
    let sum = |f: &dyn Fn(&SlotRecord) -> EnergySplit| {
        records
            .iter()
            .map(f)
            .fold(EnergySplit::default(), |a, e| EnergySplit {
                uav_propulsion: a.uav_propulsion + e.uav_propulsion,
                uav_radio: a.uav_radio + e.uav_radio,
                usv: a.usv + e.usv,
            })
    };
    let planned: EnergyKj = sum(&|r| r.planned).into();
    let realized: EnergyKj = sum(&|r| r.realized).into();
    // Planned cumulative SNR, from the plan's beams at the planned positions.
    let mut planned_snr = vec![0.0; scenario.targets.len()];
    for s in &plan.slots {
        for (&k, v) in &s.v {
            let others: Vec<&CVector> =
                s.v.iter()
                    .filter(|(j, _)| **j != k)
                    .map(|(_, b)| &b.0)
                    .collect();
            planned_snr[k] += sensing_sinr_mrc(p, &s.uav, &scenario.targets[k], &v.0, &others);
        }
    }
    let db = |x: f64| if x > 0.0 { 10.0 * x.log10() } else { -300.0 };
    let required = p.gamma_s_total();
    let targets: Vec<TargetOutcome> = (0..scenario.targets.len())
        .map(|k| TargetOutcome {
            index: k,
            snr_db: db(sensed[k]),
            planned_snr_db: db(planned_snr[k]),
            required_db: p.gamma_s_total_db,
            met: sensed[k] >= required * (1.0 - 1e-6),
        })
        .collect();
    // Where the mission arrived: the last slot before the end point's drain slots.
    let last = records.iter().rev().find(|r| !r.drain);
    let count = |f: &dyn Fn(&SlotRecord) -> bool| records.iter().filter(|r| f(r)).count();
    RunSummary {
        scenario: scenario.name.clone(),
        closed_loop,
        slots: records.len(),
        planned_total_kj: planned.total,
        realized_total_kj: realized.total,
        energy_overrun_pct: 100.0 * (realized.total - planned.total) / planned.total,
        planned_kj: planned,
        realized_kj: realized,
        rate_outage_slots: count(&|r| !r.rate_ok),
        worst_rate_margin: records
            .iter()
            .map(|r| r.rate - p.gamma_c)
            .fold(f64::INFINITY, f64::min),
        power_violations: count(&|r| !r.power_ok),
        speed_violations: count(&|r| !r.speed_ok),
        obstacle_violations: count(&|r| r.clearance < -1e-6),
        collisions: count(&|r| r.contact),
        saturated_slots: count(&|r| r.saturated),
        slots_all_ok: count(&|r| {
            r.rate_ok && r.power_ok && r.speed_ok && r.clearance >= -1e-6 && !r.contact
        }),
        targets_short: targets.iter().filter(|t| !t.met).count(),
        targets,
        fallbacks: count(&|r| r.replan.starts_with("fallback")),
        end_error_m: last.map_or([0.0; 2], |r| {
            [
                (r.realized_uav - scenario.end).norm(),
                (r.realized_usv - scenario.end).norm(),
            ]
        }),
        replan_ms: Timing::of(
            records
                .iter()
                .filter(|r| r.replan == "replanned")
                .map(|r| r.solve_ms)
                .collect(),
        ),
        plan_ms: plan.solve_ms.total,
        loop_ms: t_loop.elapsed().as_secs_f64() * 1e3,
        link: link_report(scenario, plan, records),
        truth: scenario.truth.clone(),
        data: DataReport::default(),
        mission_completed: true,
        faults: None,
    }
}

fn link_report(scenario: &Scenario, plan: &Plan, records: &[SlotRecord]) -> LinkReport {
    let p = &scenario.params;
    let slots = records.len().max(1) as f64;
    let bound: Vec<&SlotRecord> = records.iter().filter(|r| r.power_bound).collect();
    let eps = scenario.truth.outage_probability;
    let hover_reserve_min_w = plan
        .slots
        .iter()
        .filter(|s| s.mode == Mode::Hovering)
        .map(|s| p.p_max - s.energy_j.uav_radio / p.slot)
        .fold(f64::INFINITY, f64::min);
    LinkReport {
        channel_state: if scenario.truth.fading {
            scenario.truth.channel_state.name().to_string()
        } else {
            "off".to_string()
        },
        correlation: scenario
            .truth
            .link(p.slot)
            .map_or(f64::NAN, |m| m.fading.correlation),
        outage_probability: eps,
        outage_rate: records.iter().filter(|r| !r.rate_ok).count() as f64 / slots,
        expected_outage_slots: records.iter().map(|r| r.design_outage).sum(),
        margin_db_mean: records.iter().map(|r| r.margin_db).sum::<f64>() / slots,
        margin_db_max: records
            .iter()
            .map(|r| r.margin_db)
            .fold(f64::NEG_INFINITY, f64::max)
            .max(0.0),
        power_bound_slots: bound.len(),
        outage_relaxed_slots: bound
            .iter()
            .filter(|r| r.design_outage > eps * (1.0 + 1e-6))
            .count(),
        sensing_kept_when_bound: if bound.is_empty() {
            1.0
        } else {
            bound.iter().map(|r| r.sensing_kept).sum::<f64>() / bound.len() as f64
        },
        hover_reserve_w: scenario.hover_power_headroom() * p.p_max,
        hover_reserve_min_w: if hover_reserve_min_w.is_finite() {
            hover_reserve_min_w
        } else {
            p.p_max
        },
        hover_link_reserve_db: scenario.hover_link_reserve_db(),
        inserted_slots: records.iter().filter(|r| r.inserted).count(),
        link_lost_slots: records.iter().filter(|r| r.link_lost).count(),
        closed_in_slots: records.iter().filter(|r| r.closed_in > 0.0).count(),
    }
}

/// `slots.csv`: one row per slot, planned and realized. Deterministic (no wall-clock columns).
pub fn slots_csv(records: &[SlotRecord]) -> String {
    let mut out = String::from(
        "n,mode,stage,planned_uav_x,planned_uav_y,realized_uav_x,realized_uav_y,planned_usv_x,planned_usv_y,realized_usv_x,realized_usv_y,commanded_uav_x,commanded_uav_y,commanded_usv_x,commanded_usv_y,uav_speed,usv_speed,planned_uav_propulsion_j,realized_uav_propulsion_j,planned_uav_radio_j,realized_uav_radio_j,planned_usv_j,realized_usv_j,planned_cumulative_kj,realized_cumulative_kj,comm_power_w,sensing_power_w,rate,rate_ok,power_ok,speed_ok,clearance_m,contact,saturated,sensing_sinr,replan,fading_gain_db,design_gain_db,margin_db,design_outage,power_bound,sensing_kept,plan_slot,inserted,link_lost,closed_in_m,delivered_bits_per_hz,backlog_bits_per_hz,drain,no_fix,blockage_db,thrust_fraction,guarded\n",
    );
    let (mut cp, mut cr) = (0.0, 0.0);
    for r in records {
        cp += r.planned.total() / 1e3;
        cr += r.realized.total() / 1e3;
        let sensing: Vec<String> = r
            .sensing
            .iter()
            .map(|(k, g)| format!("{k}:{g:.6}"))
            .collect();
        let mode = match r.mode {
            Mode::Flying => "flying",
            Mode::Hovering => "hovering",
        };
        out.push_str(&format!(
            "{},{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{},{},{},{:.6},{},{},{},\"{}\",{:.6},{:.6},{:.6},{:.6e},{},{:.6},{},{},{},{:.6},{:.6},{:.6},{},{},{:.6},{:.6},{}\n",
            r.n,
            mode,
            r.stage,
            r.planned_uav.x,
            r.planned_uav.y,
            r.realized_uav.x,
            r.realized_uav.y,
            r.planned_usv.x,
            r.planned_usv.y,
            r.realized_usv.x,
            r.realized_usv.y,
            r.commanded_uav.x,
            r.commanded_uav.y,
            r.commanded_usv.x,
            r.commanded_usv.y,
            r.uav_speed,
            r.usv_speed,
            r.planned.uav_propulsion,
            r.realized.uav_propulsion,
            r.planned.uav_radio,
            r.realized.uav_radio,
            r.planned.usv,
            r.realized.usv,
            cp,
            cr,
            r.comm_power,
            r.sensing_power,
            r.rate,
            r.rate_ok,
            r.power_ok,
            r.speed_ok,
            if r.clearance.is_finite() { r.clearance } else { -1.0 },
            r.contact,
            r.saturated,
            sensing.join(";"),
            r.replan.replace('"', "'"),
            10.0 * r.fading_gain.log10(),
            10.0 * r.design_gain.log10(),
            r.margin_db,
            r.design_outage,
            r.power_bound,
            r.sensing_kept,
            r.plan_slot,
            r.inserted,
            r.link_lost,
            r.closed_in,
            r.delivered,
            r.backlog,
            r.drain,
            r.no_fix,
            r.blockage_db,
            r.thrust_fraction,
            r.guarded,
        ));
    }
    out
}
