//! The in-loop replanner: at every slot the simulator measures both vehicles and asks for the
//! next slot's set-points and beams. The rest of the current stage is re-solved from the
//! measured state to the stage's fixed end, warm-started from the previous solution: P4 while
//! flying (over at most the options' `horizon` slots, to the offline plan's positions there);
//! P7 (one trust-region step over the rest of the hover, priced by P6's duals) and P6 (the
//! current slot) while hovering. Hover points, order and stage timing stay as planned,
//! except that a hover may be lengthened by whole slots (rule step 3 below).
//!
//! Sensing adapts to what was achieved: a target's per-slot SINR targets are its planned shares
//! rescaled so that the remaining slots deliver the remaining cumulative requirement. The beams
//! are designed for the predicted positions with a link margin, since the realized positions
//! differ by the tracking error.
//!
//! A failed re-solve does not stop the simulation: the slot follows the offline plan and the
//! command says so (a designed recovery, reported in `slots.csv` and `summary.json`).
//!
//! **Outage-bounded link.** The simulator hands every step a belief about the slot's
//! small-scale fading ([`LinkBelief`], from the scenario's channel state). The communication
//! beam and power are designed for the ε-quantile `x_ε` of the link's gain under that belief
//! (ε = the scenario's `truth.outage_probability`), which bounds the probability of the rate
//! falling below Γ_c in the slot by ε exactly ([`models::fading`]): P6 and the flying MRT
//! power see the link's noise divided by `x_ε`.
//!
//! **Hover slots under fading** first *sense ahead* when the channel is good (step 0,
//! [`HoverRung::SenseAhead`], only when the scenario's `[truth]` has fading): a target with
//! later slots in the hover takes up to its whole remaining requirement now (`sense_ahead`: all
//! of it, then 3/4, 1/2, 1/4 of the way), within `p_max` with the link at ε and the position
//! margin; its later slots then have that much less to do, which leaves their power to the
//! link if it fades. (On `paper-default` the
//! whole remaining requirement seldom fits one slot; half of it usually does.)
//!
//! When `p_max` cannot cover the link at ε together with the slot's sensing, the rule is, in
//! order (each step tried only if the previous does not fit the budget; [`LinkDesign`] reports
//! what was traded, [`Command::rung`] which rung of the ladder served the slot). Each step is
//! one or more rungs of [`HoverRung::LADDER`] (the file `mpc/rungs.rs`), named here:
//!
//! 1. the position margin shrinks (0.5 dB to 0.05 dB, as without fading; [`HoverRung::Robust`],
//!    [`HoverRung::PositionMargin`]);
//! 2. if not even the link alone closes at `p_max` at the belief's median gain, the link is
//!    lost in this slot whatever is done: the slot senses all it can instead (every target up
//!    to its whole remaining requirement, the largest fraction that fits, to 1/64 with the
//!    options' `share_bisections`), reports the outage ([`LinkDesign::link_lost`]) and, if a
//!    target in its last slot is still short, lengthens the hover as in step 3
//!    ([`HoverRung::LinkLost`]); otherwise the sensing shares of targets that have later slots
//!    in the hover are scaled down, as little as fits (to 1/64, by bisection): the rescaling
//!    of the next slots makes them up, so nothing is lost yet ([`HoverRung::Defer`]). Under
//!    fading the loop learns, a target whose rest its later slots could not sense even each
//!    alone at `p_max` beside the link (at the plan's positions), where this slot at the
//!    link gain it meets could sense more than the mean of them, is not deferred: its share
//!    counts as a last share, so that a good geometry is flown again (step 3) rather than the
//!    sensing pushed to slots that cannot make it up ([`MpcOptions::keep_behind`]);
//! 3. in a hover's last slot, or, under fading the loop learns, in any slot of the hover
//!    that holds a target's last planned share, the hover is lengthened by a slot (at most
//!    `max_hover_extension` per hover, `max_hover_extension_blind` under channel state
//!    `none`): every share, the
//!    last ones too, is scaled down as little as fits beside the link at ε (if not even the
//!    link alone fits at ε and the loop learns the channel, beside the link at the least of
//!    `relaxed_outages` at which it fits alone), and the simulator flies the same plan slot
//!    again ([`LinkDesign::extends_hover`], [`Mpc::extend_hover`]), which makes them up. A slot of
//!    hover costs energy (about 0.19 kJ on `paper-default`) but loses nothing
//!    ([`HoverRung::Lengthen`]). With no more than `lost_link_repeats` slots of that
//!    lengthening left, a target in its last share that `p_max` cannot serve beside the link
//!    has the slot to itself: the link is given up and the slot senses all it can, as in step
//!    2's lost link (an outage slot, its data kept by the simulator's buffer, where the
//!    repeats left would otherwise end the target short; [`HoverRung::LastRepeatsSense`]);
//! 4. the link's design outage probability is relaxed (`relaxed_outages`: 1e-3, 1e-2, 0.1,
//!    0.3, ..., 0.99), keeping the shares of targets in their last slot: a share cut there is a
//!    target short for good, an inspection to repeat, while an outage loses one slot's data
//!    ([`HoverRung::RelaxOutage`]); if even 0.99 does not fit, the link takes the power those
//!    shares leave (its outage probability is then what that power gives, often near 1;
//!    [`HoverRung::LinkTakesRest`], a bisection of `link_gain_bisections` steps over
//!    `link_gain_span`);
//! 5. only if the last shares alone exceed what `p_max` leaves the link even at 0.99: the slot
//!    is given to sensing as in step 2's lost link, and the hover lengthened for the rest if it
//!    may be (the link is lost in this slot but for a chance under 1%, a target short is for
//!    good; [`HoverRung::SenseForLastShares`]); only if not even that fits, every share is
//!    scaled down (0.8, 0.5, 0; [`HoverRung::ScaleEveryShare`], [`HoverRung::SenseNothing`]);
//! 6. the link alone takes `p_max`, at whatever outage probability that gives
//!    ([`HoverRung::LinkAlone`]);
//! 7. as before, the least budget excess (reported as a power violation;
//!    [`HoverRung::LeastExcess`]).
//!
//! While flying there is no sensing: the position margin goes first, then the link takes
//! `p_max` at the outage probability it gives.
//!
//! **Closing in.** When a slot's link could not be designed at ε (lost, or its outage bound
//! relaxed by the rule) and the loop learns the channel (not under `none`, where every slot is
//! designed for the Rician law's ε-quantile), the UAV's set-point moves toward the USV's, as
//! far as the link alone at ε would need at most half of `p_max` there and at most what the
//! UAV flies in a slot at
//! `v_uav_max`, and the slot is designed again from there ([`LinkDesign::closed_in`]; off with
//! [`MpcOptions::close_in`]). The path loss goes with the fourth power of the distance, so on
//! `paper-default` 20 m from a 59 m stand-off buy about 1.4 dB, and the UAV flies cheaper than
//! it hovers; a hovering UAV heads back to its hover point in the next slot. The new design is
//! taken when it lowers the outage probability and keeps the slot's sensing but for
//! `close_in_sensing_cost` of it, or keeps the outage probability and senses more. All of a
//! lost slot's sensing may go (it was sensing ahead of its later slots) while the hover has
//! been lengthened by less than half of what it may be; in a hover's last chance (its
//! last slot, lengthened all it may be) closing in keeps all of its sensing. Measured
//! on the 200 Monte Carlo runs of `paper-default` (seed 1, hovers lengthened by at most 14): 21
//! runs with an outage without closing in (mean overrun +2.84%), 8 with it (+2.90%); with
//! seed 2, 11.
//!
//! **The offline plan's reserve.** The hovers' P5/P6 plan the link with its noise raised by the
//! scenario's [`models::Scenario::hover_link_reserve_db`] (with fading in `[truth]`, the
//! Rician law's fade depth at [`models::fading::LINK_RESERVE_QUANTILE`], 2.6 dB at
//! K = 15 dB), and P3's stand-offs keep the USV within the link's reach at that noise
//! ([`crate::hover::standoff::reserve_budget`]): every planned hover slot closes the link with
//! all of its sensing down to that fade. Without a reserve they keep
//! [`models::Scenario::hover_power_headroom`] of `p_max` free instead (0.1 by default), room
//! for the position margin. Both are reported by the simulator. Measured on `paper-default`
//! (a `sim run` plans without fading: 37.93 kJ): a reserve of 1, 2 and 3 dB plans 39.07,
//! 40.48 and 52.97 kJ (headroom 0.1); the mean over the 200 layouts of the Monte Carlo
//! study rises from 38.12 to 44.2 kJ at the default 2.6 dB (headroom 0), as the hovers grow
//! longer: the USV stands off near the link's reach so as not to be in the sensing beams, so a
//! reserve takes its power from the sensing. A headroom of 0.2, 0.25, 0.3 and 0.35 instead
//! plans 39.15, 38.95, 41.04 and 56.80 kJ and buys less in the loop; the Rician law's
//! 10⁻⁴-quantile (5.5 dB) does not plan at all. What each buys in the closed loop is in the
//! [docs/results.md](../../docs/results.md), Monte Carlo by channel state.
//!
//! # The options and their defaults
//!
//! The replanner's tuned numbers are the fields of [`ReplannerOptions`] (a scenario's
//! `[planner.replanner]` table; `docs/planner.md` says what each trades); [`MpcOptions`] holds
//! the simulator's switches. Why the defaults are what they are:
//!
//! * `iterations` (4): SCA iterations of an in-loop P4 re-solve, a few milliseconds a slot.
//! * `horizon` (10 slots): long enough to recover a tracking error of a few metres within the
//!   UAV's and USV's speed limits, short enough that a replan costs a few milliseconds however
//!   long the leg.
//! * `relaxed_outages` (1e-3, 1e-2, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99): up to designing for the
//!   99th percentile's complement, an outage nine times in ten.
//! * `max_hover_extension` (14): each slot one hover slot of energy more than planned (about
//!   0.19 kJ on `paper-default`). Measured on the 200 Monte Carlo runs of `paper-default`
//!   (seed 1): at most 3 and 6 slots (without closing in) left 33 and 23 runs with an outage or
//!   a target short, for a mean energy overrun of +2.65% and +2.76%; with closing in (before
//!   its sensing allowance) at most 8, 10 and 14 left 12, 11 and 10, for +2.83%, +2.87% and
//!   +2.88%: a long fade outlasts a few slots, and few hovers need many.
//! * `max_hover_extension_blind` (3): under channel state `none` the next slot's channel looks
//!   the same as this one's, so a slot more buys sensing time but no better link: measured on
//!   the 200 Monte Carlo runs of `paper-default` (seed 1), at most 14 slots there lengthened
//!   the hovers by 134.6 slots per run, for +67.5% energy overrun.
//! * `close_in_sensing_cost` (0.1): measured on the 200 Monte Carlo runs of `paper-default`
//!   (seed 1), 0 left 10 runs with an outage, 0.1 and 0.3 left 8, none with a target short.
//! * `sense_ahead` (1, 3/4, 1/2, 1/4), `position_margins_db` (1, 0.5, 0.2, 0.05 dB, each at
//!   most the link margin), `least_margin_db` (0.05 dB), `close_in_power_fraction` (half of
//!   `p_max`) and `last_resort_scales` (0.8, 0.5) are the rule's steps as described above;
//!   `share_bisections` (6: a share found to 1/64), `link_gain_bisections` (14) over
//!   `link_gain_span` (10⁴: the link's design gain found to 10^(4/2¹⁴), 0.0024 dB) and
//!   `lost_link_gain` (10⁶: a link that costs nothing beside the sensing) the precision and
//!   the device of its searches, as the ladder was built;
//!   `link_margin_db` (0.5 dB), `sensing_margin` (1.03), `usv_tolerance` (1.5 m), `hover_trust`
//!   (0.5 m) and `arrival_speed` (4 m/s) the margins the loop was built with.

mod link_design;
mod rungs;

pub use link_design::LinkDesign;
pub use rungs::HoverRung;

use crate::plan::{Mode, Plan};
use crate::stage::beams::{Budget, ScheduledTarget, SlotBeams, solve_slot};
use crate::stage::flying::{FlyingStage, FlyingTrajectory};
use crate::stage::hovering::EXCESS_PENALTY;
use crate::stage::schedule::MAX_TARGET_CORRELATION;
use crate::stage::usv::UsvStep;
use link_design::{designed, margined};
use models::array::{inner, steering};
use models::channel::{at_altitude, on_water};
use models::fading::LinkBelief;
use models::signal::{distance, mrt_beam, sensing_sinr_mrc};
use models::thresholds::comm_power_for_distance;
use models::{CVector, ReplannerOptions, Scenario};
use nalgebra::Vector2;
use rungs::{HoverSlot, Ladder, Shares};
use std::collections::BTreeMap;
use std::time::Instant;

/// The simulator's switches of the replanner (its tuned numbers are the scenario's
/// [`ReplannerOptions`], `[planner.replanner]`).
#[derive(Debug, Clone, Copy)]
pub struct MpcOptions {
    /// How much (m) the re-solves grow each obstacle's safety radius beyond the plan's, so that
    /// the USV's tracking error does not carry it into the circle (0 by default; the simulator
    /// sets it from its position measurements' noise, `sim::run::OBSTACLE_NOISE_SIGMAS`).
    pub obstacle_margin: f64,
    /// Whether the UAV closes in on the USV when the link cannot be designed at ε (the module
    /// documentation's last rule); on by default, off to measure what it buys.
    pub close_in: bool,
    /// Whether, under fading the loop learns, a target's share whose rest its later slots of
    /// the hover cannot sense even alone at `p_max`, in a slot better than their mean, is kept
    /// as a last share (rule step 2); on by default, off to measure what it buys.
    pub keep_behind: bool,
}

impl Default for MpcOptions {
    fn default() -> Self {
        Self {
            obstacle_margin: 0.0,
            close_in: true,
            keep_behind: true,
        }
    }
}

/// What the replanner did for a slot.
#[derive(Debug, Clone, PartialEq)]
pub enum MpcStatus {
    /// Re-solved.
    Replanned,
    /// The re-solve failed; the slot follows the offline plan.
    Fallback(String),
    /// Open loop: the offline plan, unchanged.
    OpenLoop,
}

/// Set-points and beams for one slot.
#[derive(Debug, Clone, PartialEq)]
pub struct Command {
    /// UAV horizontal velocity set-point (m/s).
    pub uav_velocity: Vector2<f64>,
    /// USV velocity set-point (m/s).
    pub usv_velocity: Vector2<f64>,
    /// Where the UAV should be at the end of the slot.
    pub uav_target: Vector2<f64>,
    /// Where the USV should be at the end of the slot.
    pub usv_target: Vector2<f64>,
    /// Communication beam.
    pub w: CVector,
    /// Sensing beams by target.
    pub v: BTreeMap<usize, CVector>,
    /// How the link was designed against its fading.
    pub link: LinkDesign,
    /// The rung of the hover slot's ladder that designed the beams ([`HoverRung`]); `None`
    /// while flying and for the offline plan's command.
    pub rung: Option<HoverRung>,
    /// Wall-clock time of the re-solve (ms).
    pub solve_ms: f64,
    /// What happened.
    pub status: MpcStatus,
}

/// A stage's slot range in the plan (1-based, inclusive).
#[derive(Debug, Clone, Copy)]
struct Span {
    mode: Mode,
    first: usize,
    last: usize,
}

/// The replanner's state over one simulation.
pub struct Mpc<'a> {
    scenario: &'a Scenario,
    plan: &'a Plan,
    options: MpcOptions,
    /// The scenario's tuned numbers of the replanner.
    tuning: ReplannerOptions,
    spans: Vec<Span>,
    /// Planned per-slot sensing SINR of each target (from the offline beams).
    planned_share: Vec<BTreeMap<usize, f64>>,
    /// For each planned target of a hover slot, alone there at the plan's positions: the
    /// power per unit of its sensing SINR and the link's power at Γ_c with the link margin
    /// (what `p_max` leaves for sensing, at a link gain g, is `p_max − comm/g`).
    capacity: Vec<BTreeMap<usize, (f64, f64)>>,
    /// Warm start: the first slot of the stage and the remaining trajectory of the previous
    /// re-solve.
    previous: Option<(usize, FlyingTrajectory)>,
    /// P6 prices (∂power/∂b) of the remaining hover slots.
    prices: BTreeMap<usize, Vector2<f64>>,
    /// Slots the hovers were lengthened by so far: the mission runs that many slots behind
    /// the plan.
    inserted: usize,
    /// The first slot of the last lengthened hover and how many slots it was lengthened by.
    lengthened: (usize, usize),
    /// The scenario's obstacles with their safety radius grown by the options'
    /// `obstacle_margin`: what the re-solves keep the USV out of.
    obstacles: Vec<models::Obstacle>,
}

impl<'a> Mpc<'a> {
    /// A replanner for `plan` (of `scenario`), tuned by the scenario's
    /// `[planner.replanner]` ([`models::PlannerChoices::options`]).
    pub fn new(scenario: &'a Scenario, plan: &'a Plan, options: MpcOptions) -> Self {
        let mut spans: Vec<Span> = Vec::new();
        for s in &plan.slots {
            match spans.last_mut() {
                Some(sp) if sp.mode == s.mode && sp.last + 1 == s.n => sp.last = s.n,
                _ => spans.push(Span {
                    mode: s.mode,
                    first: s.n,
                    last: s.n,
                }),
            }
        }
        let p = &scenario.params;
        let planned_share = plan
            .slots
            .iter()
            .map(|s| {
                s.v.iter()
                    .map(|(&k, v)| {
                        let others: Vec<&CVector> =
                            s.v.iter()
                                .filter(|(j, _)| **j != k)
                                .map(|(_, b)| &b.0)
                                .collect();
                        (
                            k,
                            sensing_sinr_mrc(p, &s.uav, &scenario.targets[k], &v.0, &others),
                        )
                    })
                    .collect()
            })
            .collect();
        // What `behind_schedule` sums: only under fading, where it is used.
        let pm = margined(p, scenario.planner.options.replanner.link_margin_db);
        let capacity = plan
            .slots
            .iter()
            .filter(|_| scenario.truth.fading)
            .map(|s| {
                let q3 = models::channel::at_altitude(p, &Vector2::new(s.uav.x, s.uav.y));
                s.v.keys()
                    .map(|&k| {
                        let (unit, comm) = crate::stage::beams::single_target_power(
                            &pm,
                            &q3,
                            &s.usv,
                            &scenario.targets[k],
                        );
                        (k, (unit, comm))
                    })
                    .collect()
            })
            .collect();
        Mpc {
            scenario,
            planned_share,
            capacity,
            plan,
            options,
            tuning: scenario.planner.options.replanner.clone(),
            spans,
            previous: None,
            prices: BTreeMap::new(),
            inserted: 0,
            lengthened: (0, 0),
            obstacles: scenario
                .obstacles
                .iter()
                .map(|o| models::Obstacle {
                    radius: o.radius + options.obstacle_margin,
                    ..*o
                })
                .collect(),
        }
    }

    /// Keeps the USV's set-points `margin` m beyond the obstacles' safety circles from now on
    /// (the options' `obstacle_margin` at [`Mpc::new`]): the simulator widens it while a
    /// vehicle is dead-reckoned.
    pub fn set_obstacle_margin(&mut self, margin: f64) {
        if margin == self.options.obstacle_margin {
            return;
        }
        self.options.obstacle_margin = margin;
        self.obstacles = self
            .scenario
            .obstacles
            .iter()
            .map(|o| models::Obstacle {
                radius: o.radius + margin,
                ..*o
            })
            .collect();
    }

    /// Records that the simulator flies plan slot `n`, a hover slot whose command
    /// [extends the hover](LinkDesign::extends_hover), once more: the mission's clock (for the
    /// current's predictions) runs a slot further behind the plan's.
    pub fn extend_hover(&mut self, n: usize) {
        let first = self.span_of(n).first;
        self.lengthened = match self.lengthened {
            (f, k) if f == first => (f, k + 1),
            _ => (first, 1),
        };
        self.inserted += 1;
    }

    /// `b` moved radially out of every grown obstacle circle it lies in (onto its boundary):
    /// the USV's set-point keeps the options' `obstacle_margin` beyond the safety radius also
    /// where no re-solve placed it (the last hover slot heads for the plan's position) or where
    /// a re-solve's linearized keep-out let it in.
    fn keep_clear(&self, mut b: Vector2<f64>) -> Vector2<f64> {
        for o in &self.obstacles {
            let d = b - o.center;
            if d.norm() < o.radius {
                b = o.center + d.try_normalize(1e-9).unwrap_or(Vector2::new(1.0, 0.0)) * o.radius;
            }
        }
        b
    }

    /// Whether the hover of slot `n` may be lengthened by one more slot (at most
    /// [`Mpc::max_extension`], in its last slot). Also under channel state `none`, where the
    /// next slot looks the same as this one: measured on the 200 Monte Carlo runs (at most 3
    /// slots), forbidding it there left 14.9 targets short per run (the hovers' sensing piles
    /// up in their last slot), allowing it 0.10, for 14.9 inserted slots per run and +12.8%
    /// energy overrun.
    fn may_extend(&self, n: usize) -> bool {
        n == self.span_of(n).last && self.lengthened_by(n) < self.max_extension()
    }

    /// Whether slot `n`, holding a target's last planned share, may be flown again rather than
    /// relax the link (rule step 3): in the hover's last slot as [`Mpc::may_extend`]; in an
    /// earlier slot only under fading that the loop learns, so that the repeat meets the fade
    /// as the next slot's estimate shows it (the hover's lengthenings count against the same
    /// [`Mpc::max_extension`]). Without fading a repeat would meet the same link.
    fn may_repeat(&self, n: usize) -> bool {
        self.may_extend(n)
            || (self.scenario.truth.fading
                && self.learns_channel()
                && self.lengthened_by(n) < self.max_extension())
    }

    /// The slots the hover of slot `n` may still be lengthened by.
    fn repeats_left(&self, n: usize) -> usize {
        self.max_extension().saturating_sub(self.lengthened_by(n))
    }

    /// The most slots a hover may be lengthened by: the options' `max_hover_extension` when
    /// the loop learns the channel, `max_hover_extension_blind` under channel state `none`.
    fn max_extension(&self) -> usize {
        if self.learns_channel() {
            self.tuning.max_hover_extension
        } else {
            self.tuning.max_hover_extension_blind
        }
    }

    /// Whether the loop learns each slot's channel (channel state `delayed` or `estimated`).
    /// Under `none` a link that cannot be designed at ε is no sign of a fade (the Rician law's
    /// ε-quantile is what every slot is designed for), so the loop neither closes in nor
    /// relaxes the link of a lengthened hover for it.
    fn learns_channel(&self) -> bool {
        self.scenario.truth.channel_state != models::ChannelState::None
    }

    /// How many slots the hover of slot `n` was lengthened by so far.
    fn lengthened_by(&self, n: usize) -> usize {
        match self.lengthened {
            (f, k) if f == self.span_of(n).first => k,
            _ => 0,
        }
    }

    fn span_of(&self, n: usize) -> Span {
        *self
            .spans
            .iter()
            .find(|s| s.first <= n && n <= s.last)
            .expect("slot in plan")
    }

    fn pos(&self, n: usize) -> (Vector2<f64>, Vector2<f64>) {
        if n == 0 {
            return (self.scenario.start, self.scenario.start);
        }
        let s = &self.plan.slots[n - 1];
        (Vector2::new(s.uav.x, s.uav.y), s.usv)
    }

    /// The offline plan's command for slot `n` from the measured state (used open loop and as
    /// the fallback): head for the planned positions.
    pub fn offline(&self, n: usize, uav: Vector2<f64>, usv: Vector2<f64>, closed: bool) -> Command {
        let dt = self.scenario.params.slot;
        let (q1, b1) = self.pos(n);
        let (q0, b0) = if closed { (uav, usv) } else { self.pos(n - 1) };
        let s = &self.plan.slots[n - 1];
        Command {
            uav_velocity: (q1 - q0) / dt,
            usv_velocity: (b1 - b0) / dt,
            uav_target: q1,
            usv_target: b1,
            w: s.w.0.clone(),
            v: s.v.iter().map(|(k, b)| (*k, b.0.clone())).collect(),
            link: LinkDesign::offline(&LinkBelief::unit()),
            rung: None,
            solve_ms: 0.0,
            status: MpcStatus::OpenLoop,
        }
    }

    /// The design outage probability ε of the scenario.
    fn outage(&self) -> f64 {
        self.scenario.truth.outage_probability
    }

    /// The least position margin (dB) the rule shrinks the link's margin to (step 1 of the
    /// module documentation's rule): the options' `least_margin_db` (0.05 dB), or their link
    /// margin if that is smaller.
    fn least_margin_db(&self) -> f64 {
        self.tuning.least_margin_db.min(self.tuning.link_margin_db)
    }

    /// Parameters with a link margin (dB) on Γ_c and the link's noise divided by the design
    /// gain `x` (the beams then meet Γ_c at `|ι|² = x`).
    fn designed(&self, margin_db: f64, x: f64) -> models::Params {
        designed(&self.scenario.params, margin_db, x)
    }

    /// The flying beam toward the USV at `b1` from `q3`: MRT with the least power that meets
    /// Γ_c at the belief's ε-quantile and the position margin, within `p_max` (first the
    /// margin gives way, then the outage bound).
    fn flying_beam(
        &self,
        q3: &nalgebra::Vector3<f64>,
        b1: &Vector2<f64>,
        link: &LinkBelief,
    ) -> (CVector, LinkDesign) {
        let p = &self.scenario.params;
        let a = steering(p.array, p.antennas, q3, &on_water(b1));
        let base = comm_power_for_distance(p, distance(q3, b1));
        let margin = 10f64.powf(self.tuning.link_margin_db / 10.0);
        let x = link.gain_quantile(self.outage());
        let eps = self.outage();
        let (power, design) = if base * margin / x <= p.p_max {
            (base * margin / x, LinkDesign::bounded(link, x, eps))
        } else if base / x <= p.p_max {
            (p.p_max, LinkDesign::bounded(link, x, eps))
        } else {
            let fit = base / p.p_max;
            let mut d = LinkDesign::at(link, fit);
            d.power_bound = true;
            (p.p_max, d)
        };
        (mrt_beam(&a, power), design)
    }

    /// Parameters with a link margin (dB) applied to Γ_c.
    fn margined(&self, margin_db: f64) -> models::Params {
        margined(&self.scenario.params, margin_db)
    }

    /// Re-solves for slot `n` from the measured positions; `sensed` is each target's cumulative
    /// realized sensing SNR so far, `link` what is known of the slot's fading.
    pub fn step(
        &mut self,
        n: usize,
        uav: Vector2<f64>,
        usv: Vector2<f64>,
        sensed: &[f64],
        link: &LinkBelief,
    ) -> Command {
        let t0 = Instant::now();
        let span = self.span_of(n);
        let result = match span.mode {
            Mode::Flying => self.flying(n, span, uav, usv, link),
            Mode::Hovering => self.hovering(n, span, uav, usv, sensed, link),
        };
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        match result {
            Ok(mut c) => {
                self.close_in(n, span, &mut c, uav, sensed, link);
                c.solve_ms = t0.elapsed().as_secs_f64() * 1e3;
                c
            }
            Err(reason) => {
                self.previous = None;
                let mut c = self.offline(n, uav, usv, true);
                c.link = LinkDesign::offline(link);
                c.status = MpcStatus::Fallback(reason);
                c.solve_ms = ms;
                c
            }
        }
    }

    /// Closing in (the module documentation's *Closing in*): when the command's link could not
    /// be designed at ε, the UAV's set-point moves toward the USV's and the slot is designed
    /// again there; the new design replaces the command's when the rule says it is better.
    fn close_in(
        &self,
        n: usize,
        span: Span,
        c: &mut Command,
        uav: Vector2<f64>,
        sensed: &[f64],
        link: &LinkBelief,
    ) {
        let eps = self.outage();
        if !self.options.close_in
            || !self.learns_channel()
            || !(c.link.link_lost || c.link.outage > eps * (1.0 + 1e-9))
        {
            return;
        }
        let p = &self.scenario.params;
        let offset = c.usv_target - c.uav_target;
        let r = offset.norm();
        let pm = self.designed(self.least_margin_db(), link.gain_quantile(eps));
        let d_need = models::thresholds::comm_distance(
            &pm,
            pm.gamma_c,
            self.tuning.close_in_power_fraction * p.p_max,
        );
        let r_need = models::thresholds::horizontal_reach(p, d_need).unwrap_or(0.0);
        let reach = p.v_uav_max * p.slot;
        let mut delta = (r - r_need).min(reach);
        if delta <= 1e-3 || r <= 1e-9 {
            return;
        }
        let mut q1 = c.uav_target + offset / r * delta;
        if (q1 - uav).norm() > reach {
            // The farthest point toward the USV that the UAV reaches in the slot (by
            // bisection).
            let (mut lo, mut hi) = (0.0, delta);
            for _ in 0..30 {
                let mid = 0.5 * (lo + hi);
                if (c.uav_target + offset / r * mid - uav).norm() <= reach {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            delta = lo;
            q1 = c.uav_target + offset / r * delta;
            if delta <= 1e-3 {
                return;
            }
        }
        let q3 = at_altitude(p, &q1);
        let designed = match span.mode {
            Mode::Flying => {
                let (w, d) = self.flying_beam(&q3, &c.usv_target, link);
                Some(((w, BTreeMap::new()), d, None))
            }
            Mode::Hovering => {
                let shares = self.schedule_at(n, n, span, sensed, Some(link));
                self.hover_beams(n, &q3, &c.usv_target, &shares, link)
                    .ok()
                    .map(|(b, d, rung)| ((b.w, b.v.into_iter().collect()), d, Some(rung)))
            }
        };
        // Sensing given up here is made up by later slots of the hover, or by lengthening it;
        // in its last chance a slot keeps all of it. A lost slot's sensing (it was sensing
        // ahead) may all go while the hover has been lengthened by less than half of
        // what it may be: under a fade that lasts, the rest of the lengthening is for
        // sensing (under a 5 dB fade on every slot of `wave3`, closing in without that bound
        // left 13 targets short; with it none, for 54 outage slots against 121).
        let old = c.link;
        let deferrable = n < span.last || self.may_extend(n);
        let sacrifice = deferrable && self.lengthened_by(n) < self.max_extension() / 2;
        let slack = if deferrable {
            self.tuning.close_in_sensing_cost
        } else {
            0.0
        };
        let better = |d: &LinkDesign| {
            (d.outage < old.outage * (1.0 - 1e-9)
                && ((old.link_lost && sacrifice)
                    || d.sensing_kept >= old.sensing_kept * (1.0 - 1e-6) - slack))
                || (d.outage <= old.outage * (1.0 + 1e-9)
                    && d.sensing_kept > old.sensing_kept * (1.0 + 1e-6) + 1e-9)
        };
        if let Some(((w, v), mut d, rung)) = designed.filter(|(_, d, _)| better(d)) {
            d.closed_in = delta;
            c.w = w;
            c.v = v;
            c.link = d;
            c.rung = rung;
            c.uav_target = q1;
            c.uav_velocity = (q1 - uav) / p.slot;
        }
    }

    fn flying(
        &mut self,
        n: usize,
        span: Span,
        uav: Vector2<f64>,
        usv: Vector2<f64>,
        link: &LinkBelief,
    ) -> Result<Command, String> {
        let s = self.scenario;
        let p = &s.params;
        let dt = p.slot;
        // The re-solve covers slots n..=last: to the stage's end, or `horizon` slots on to the
        // offline plan's positions there.
        let last = span.last.min(n - 1 + self.tuning.horizon.max(1));
        let arriving = last == span.last;
        let remaining = last - n + 1;
        let (q_end, b_end) = self.pos(last);
        // Warm start: the previous solution without its first step (extended by the plan's
        // next positions when the horizon moved on), else the offline plan.
        let mut init = match self.previous.take() {
            Some((first, prev))
                if first == span.first
                    && prev.uav.len() >= 2
                    && prev.uav.len() <= remaining + 2 =>
            {
                let mut t = FlyingTrajectory {
                    uav: prev.uav[1..].to_vec(),
                    usv: prev.usv[1..].to_vec(),
                };
                while t.uav.len() < remaining + 1 {
                    let m = n - 1 + t.uav.len();
                    t.uav.push(self.pos(m).0);
                    t.usv.push(self.pos(m).1);
                }
                *t.uav.last_mut().expect("non-empty") = q_end;
                *t.usv.last_mut().expect("non-empty") = b_end;
                t
            }
            _ => FlyingTrajectory {
                uav: (n - 1..=last).map(|m| self.pos(m).0).collect(),
                usv: (n - 1..=last).map(|m| self.pos(m).1).collect(),
            },
        };
        init.uav[0] = uav;
        init.usv[0] = usv;
        let traj = if remaining == 1 {
            FlyingTrajectory {
                uav: vec![uav, q_end],
                usv: vec![usv, b_end],
            }
        } else {
            let mut stage = FlyingStage {
                params: p,
                current: &s.current,
                obstacles: &self.obstacles,
                uav_from: uav,
                uav_to: q_end,
                usv_from: usv,
                usv_to: b_end,
                slots: remaining,
                start_time: (n - 1 + self.inserted) as f64 * dt,
                max_iterations: self.tuning.iterations,
                terminal_speed: arriving.then_some(self.tuning.arrival_speed),
                fixed_uav: false,
            };
            // The arrival cap may not fit a vehicle that is behind; then solve without it.
            match stage.solve(Some(init.clone())) {
                Ok(sol) => sol.trajectory,
                Err(_) => {
                    stage.terminal_speed = None;
                    stage
                        .solve(Some(init))
                        .map_err(|(it, e)| format!("P4 iteration {it}: {e}"))?
                        .trajectory
                }
            }
        };
        let (q1, b1) = (traj.uav[1], self.keep_clear(traj.usv[1]));
        let q3 = at_altitude(p, &q1);
        let (w, design) = self.flying_beam(&q3, &b1, link);
        self.previous = Some((span.first, traj));
        Ok(Command {
            uav_velocity: (q1 - uav) / dt,
            usv_velocity: (b1 - usv) / dt,
            uav_target: q1,
            usv_target: b1,
            w,
            v: BTreeMap::new(),
            link: design,
            rung: None,
            solve_ms: 0.0,
            status: MpcStatus::Replanned,
        })
    }

    /// Per-slot sensing targets of slot `m` when `n` is the current slot: each target's planned
    /// shares over the rest of the hover, rescaled so that the slots `n..` deliver its remaining
    /// requirement. A target with need left but no planned slot left gets it all now. The
    /// second value says, per target, whether `m` is its last planned slot. `link`, the belief
    /// of slot `n` where `m` is flown now, lets a share be kept ([`Mpc::behind_schedule`]).
    fn schedule_at(
        &self,
        m: usize,
        n: usize,
        span: Span,
        sensed: &[f64],
        link: Option<&LinkBelief>,
    ) -> Shares {
        let s = self.scenario;
        let p = &s.params;
        let mut remaining_share: BTreeMap<usize, f64> = BTreeMap::new();
        let mut last_slot: BTreeMap<usize, usize> = BTreeMap::new();
        for j in n..=span.last {
            for (&k, &g) in &self.planned_share[j - 1] {
                *remaining_share.entry(k).or_default() += g;
                last_slot.insert(k, j);
            }
        }
        let need = |k: usize| (p.gamma_s_total() - sensed[k]).max(0.0) * self.tuning.sensing_margin;
        let mut out = Vec::new();
        let mut last = Vec::new();
        let mut rest = Vec::new();
        for (&k, &g) in &self.planned_share[m - 1] {
            let total = remaining_share[&k];
            if need(k) > 0.0 && total > 0.0 {
                out.push(ScheduledTarget {
                    index: k,
                    position: s.targets[k],
                    sinr: g * need(k) / total,
                });
                let behind = m == n
                    && link.is_some_and(|link| {
                        self.behind_schedule(k, m, span, need(k) - g * need(k) / total, link)
                    });
                last.push(last_slot[&k] == m || behind);
                rest.push(need(k));
            }
        }
        if m == n {
            // Targets of this hover whose planned slots are all behind them: the neediest one
            // that the array can separate from this slot's targets takes this slot (one at a
            // time, since such targets may be inseparable from each other).
            let stage = self.plan.slots[span.first - 1].stage;
            let uav = at_altitude(p, &self.pos(span.last).0);
            let steer = |k: usize| steering(p.array, p.antennas, &uav, &on_water(&s.targets[k]));
            let separable = |k: usize, out: &[ScheduledTarget]| {
                let a = steer(k);
                out.iter().all(|t| {
                    let b = steer(t.index);
                    inner(&a, &b).norm_sqr() / (a.norm_squared() * b.norm_squared())
                        <= MAX_TARGET_CORRELATION
                })
            };
            let mut orphans: Vec<usize> = self.plan.hover_points[stage]
                .targets
                .iter()
                .copied()
                .filter(|&k| need(k) > 1e-9 && !remaining_share.contains_key(&k))
                .collect();
            orphans.sort_by(|&a, &b| need(b).total_cmp(&need(a)));
            if let Some(k) = orphans.into_iter().find(|&k| separable(k, &out)) {
                out.push(ScheduledTarget {
                    index: k,
                    position: s.targets[k],
                    sinr: need(k),
                });
                last.push(true);
                rest.push(need(k));
            }
        }
        Shares {
            now: out,
            last,
            rest,
        }
    }

    /// Whether target `k`'s later planned slots of the hover after `m` cannot sense `rest`
    /// even each alone at `p_max` beside the link, while slot `m`, at the gain its link is
    /// designed for at the belief `link` (the ε-quantile), could sense more than the mean of
    /// them (under fading the loop learns): its share in `m` is then its last chance, kept as
    /// a last share (a good slot is flown again rather than deferring to slots that cannot
    /// make it up; a slot the fade leaves nothing to is not). The quantile is found only when
    /// the later slots fall short.
    fn behind_schedule(
        &self,
        k: usize,
        m: usize,
        span: Span,
        rest: f64,
        link: &LinkBelief,
    ) -> bool {
        if !(self.options.keep_behind && self.scenario.truth.fading && self.learns_channel()) {
            return false;
        }
        let p_max = self.scenario.params.p_max;
        let left = |&(unit, comm): &(f64, f64), g: f64| ((p_max - comm / g) / unit).max(0.0);
        let (count, later) = (m + 1..=span.last)
            .filter_map(|j| self.capacity.get(j - 1)?.get(&k))
            .fold((0usize, 0.0), |(n, sum), c| (n + 1, sum + left(c, 1.0)));
        if rest <= later {
            return false;
        }
        let gain = link.gain_quantile(self.outage()).max(1e-12);
        let now = self
            .capacity
            .get(m - 1)
            .and_then(|x| x.get(&k))
            .map_or(0.0, |c| left(c, gain));
        now * count as f64 > later
    }

    /// Hovering beams for slot `n` with the UAV at `q3` and the USV predicted at `b1`: robust to
    /// the USV's radial tracking error, the link at the belief's ε-quantile, the budget treated
    /// as hardware: when `p_max` does not cover everything, the rungs of the module
    /// documentation's rule ([`HoverRung::LADDER`]), and only then over the budget (reported as
    /// a violation by the simulator). Also says which rung served the slot.
    fn hover_beams(
        &self,
        n: usize,
        q3: &nalgebra::Vector3<f64>,
        b1: &Vector2<f64>,
        shares: &Shares,
        link: &LinkBelief,
    ) -> Result<(SlotBeams, LinkDesign, HoverRung), String> {
        let slot = HoverSlot {
            params: &self.scenario.params,
            tuning: &self.tuning,
            fading: self.scenario.truth.fading,
            learns_channel: self.learns_channel(),
            may_extend: self.may_extend(n),
            may_repeat: self.may_repeat(n),
            repeats_left: self.repeats_left(n),
            uav: *q3,
            usv: *b1,
            shares,
            link,
            eps: self.outage(),
        };
        Ladder::new(&slot)
            .design()
            .map_err(|e| format!("P6 slot {n}: {e}"))
    }

    /// Re-designs the beams of a command for where the vehicles are *predicted* to be at the
    /// end of the slot (the simulator's one-slot prediction with the model current), when that
    /// differs from where the command wanted them. Keeps the command's beams if it fails.
    pub fn redesign_beams(
        &self,
        n: usize,
        command: &mut Command,
        uav: Vector2<f64>,
        usv: Vector2<f64>,
        sensed: &[f64],
        link: &LinkBelief,
    ) {
        let p = &self.scenario.params;
        let span = self.span_of(n);
        let q3 = at_altitude(p, &uav);
        // Where the set-point closed in stays what the command did.
        let closed_in = command.link.closed_in;
        match span.mode {
            Mode::Flying => {
                let (w, design) = self.flying_beam(&q3, &usv, link);
                command.w = w;
                command.link = design;
            }
            Mode::Hovering => {
                let shares = self.schedule_at(n, n, span, sensed, Some(link));
                if let Ok((b, design, rung)) = self.hover_beams(n, &q3, &usv, &shares, link) {
                    command.w = b.w;
                    command.v = b.v.into_iter().collect();
                    command.link = design;
                    command.rung = Some(rung);
                }
            }
        }
        command.link.closed_in = closed_in;
    }

    fn hovering(
        &mut self,
        n: usize,
        span: Span,
        uav: Vector2<f64>,
        usv: Vector2<f64>,
        sensed: &[f64],
        link: &LinkBelief,
    ) -> Result<Command, String> {
        let s = self.scenario;
        let p = &s.params;
        let dt = p.slot;
        let q = self.pos(span.last).0;
        let q3 = at_altitude(p, &q);
        let pm = self.margined(self.tuning.link_margin_db);
        let schedule_at = |m: usize| self.schedule_at(m, n, span, sensed, None).now;
        // The remaining USV path: the offline plan's, starting at the measurement. The re-solve
        // may move it by at most `hover_trust` from the offline path, which the offline P5
        // optimized jointly with the beams of every slot.
        let offline: Vec<Vector2<f64>> = (n - 1..=span.last).map(|m| self.pos(m).1).collect();
        let mut path = offline.clone();
        path[0] = usv;
        if n == span.first || self.prices.is_empty() {
            let mut prices = BTreeMap::new();
            for m in n..=span.last {
                let b = solve_slot(
                    &pm,
                    &q3,
                    &offline[m - n + 1],
                    &schedule_at(m),
                    Budget::Soft {
                        penalty: EXCESS_PENALTY,
                    },
                )
                .map_err(|e| format!("P6 slot {m}: {e}"))?;
                prices.insert(m, b.usv_gradient);
            }
            self.prices = prices;
        }
        if path.len() > 2 {
            let price: Vec<Vector2<f64>> = (n..=span.last)
                .map(|m| self.prices.get(&m).copied().unwrap_or_default())
                .collect();
            let step = UsvStep {
                params: p,
                current: &s.current,
                obstacles: &self.obstacles,
                path: &path,
                price: &price,
                radius: self.tuning.hover_trust,
                start_time: (n - 1 + self.inserted) as f64 * dt,
            };
            path = step.solve().map_err(|e| format!("P7: {e}"))?;
        } else {
            path[1] = offline[1];
        }
        let b1 = self.keep_clear(path[1]);
        let shares = self.schedule_at(n, n, span, sensed, Some(link));
        let (beams, design, rung) = self.hover_beams(n, &q3, &b1, &shares, link)?;
        self.prices.insert(n, beams.usv_gradient);
        Ok(Command {
            uav_velocity: (q - uav) / dt,
            usv_velocity: (b1 - usv) / dt,
            uav_target: q,
            usv_target: b1,
            w: beams.w,
            v: beams.v.into_iter().collect(),
            link: design,
            rung: Some(rung),
            solve_ms: 0.0,
            status: MpcStatus::Replanned,
        })
    }
}
