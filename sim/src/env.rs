//! The co-simulator one slot at a time, for learning: the core of the Python package's Gymnasium
//! environment (`isac_uav_usv/Inspection-v0`).
//!
//! A policy sets both vehicles' velocities and whether the slot senses; the world steps one slot
//! through the true current ([`crate::world`]), and the slot's beams are then designed optimally
//! for the positions reached, in closed form (P6 with the communication beam and one sensing
//! beam, `planner::stage::beams`): the link meets Γ_c at the ε-quantile of what the channel state
//! tells of the fading (as the in-loop replanner designs it), and the rest of `p_max` senses the
//! target still short that is cheapest to sense from here, up to what it still needs. Sensing
//! energy per unit of SINR is the same in every slot at a position, so a target sensed in one
//! slot costs what the same SINR spread over a hover would. Every quantity is evaluated as
//! [`crate::run::simulate`] evaluates it (realized positions, true fading, true current), so a
//! policy learns trajectories and hover decisions while the radio stays exact.
//!
//! The in-loop replanner of `planner::mpc` flying the paper's plan is the reference policy
//! ([`Env::reference_action`]): a learned policy can be scored against the paper's optimizer on
//! the same episode. A step whose action is exactly the reference action flies the replanner's
//! whole command, its beams (the plan's sensing shares, redesigned as the loop does) included,
//! so that the reference episode is the closed loop of [`crate::run::simulate`] slot for slot;
//! any other action gets the closed-form design above. The observation, action and reward are
//! laid out in [`Env::observation`] and [`Env::step`], and in the README's Python section.
//!
//! ```
//! use sim::env::{Env, EnvOptions};
//! let def = scenarios::builtin("paper-default")?;
//! let mut env = Env::new(&def.scenario, EnvOptions::default())?;
//! let mut obs = env.reset(Some(7));
//! assert_eq!(obs.len(), env.observation_len());
//! let mut total = 0.0;
//! loop {
//!     let action = env.reference_action();
//!     let step = env.step(&action)?;
//!     total += step.reward;
//!     obs = step.observation;
//!     if step.terminated || step.truncated {
//!         assert!(step.terminated, "the reference policy finishes the mission");
//!         break;
//!     }
//! }
//! assert!(total < 0.0);
//! # let _ = obs;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::link::{LinkProcess, LinkSlot};
use crate::run::{account_slot, beams_for_prediction};
use crate::world::{State, World, WorldOptions};
use models::array::power;
use models::channel::{at_altitude, comm_channel};
use models::fading::noise_scaled_params;
use models::signal::{flying_snr, hovering_comm_sinr, mrt_beam, rate, sensing_sinr_mrc};
use models::uav_power::uav_propulsion_power;
use models::{CVector, CurrentField, Scenario, TrueCurrent};
use nalgebra::Vector2;
use num_complex::Complex64;
use planner::mpc::{Mpc, MpcOptions};
use planner::plan::{EnergySplit, Mode, Plan};
use planner::stage::beams::{Budget, ScheduledTarget, single_target_power, solve_slot};
use serde::{Deserialize, Serialize};

/// Observation entries before the per-target block.
pub const HEADER_LEN: usize = 13;
/// Observation entries per target.
pub const PER_TARGET: usize = 4;
/// Every observation entry is clipped to ±this (a vehicle 10 scenario sizes away, say).
pub const OBSERVATION_BOUND: f64 = 10.0;
/// Action entries: UAV velocity (2), USV velocity (2), sense (1).
pub const ACTION_LEN: usize = 5;

/// Options of an episode: its size, its rewards and its physics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnvOptions {
    /// Targets the observation has room for (the rest of the block is zero-padded); a scenario
    /// with more targets is refused. 1 to 200.
    pub max_targets: usize,
    /// Slots after which an episode is truncated; `None`: twice the paper's plan's slots.
    pub max_slots: Option<usize>,
    /// Distance (m) to the end point within which a vehicle has arrived. 0.1 to 50.
    pub arrive_radius: f64,
    /// Speed (m/s) the UAV flies at most in a sensing slot: the paper senses from hover points;
    /// the replanner moves a hovering UAV a few metres at most. 0 to `v_uav_max`.
    pub sensing_speed_max: f64,
    /// Energy (J) that costs a reward of 1; `None`: the UAV's hover power over one slot.
    pub energy_scale_j: Option<f64>,
    /// Reward lost in a slot whose rate falls below Γ_c. At least 0.
    pub rate_penalty: f64,
    /// Reward lost in a slot with a hull contact or the USV inside a safety circle. At least 0.
    pub collision_penalty: f64,
    /// Reward lost at the end of an episode per target, times the fraction of its cumulative
    /// sensing requirement still missing. At least 0.
    pub unsensed_penalty: f64,
    /// Reward lost at truncation per metre either vehicle is from the end point, over the
    /// scenario's size (the largest distance of the start or a target from the end). At least 0.
    pub distance_penalty: f64,
    /// Physics substeps per slot. 1 to 100.
    pub substeps: usize,
}

impl Default for EnvOptions {
    fn default() -> Self {
        EnvOptions {
            max_targets: 32,
            max_slots: None,
            arrive_radius: 2.0,
            sensing_speed_max: 2.0,
            energy_scale_j: None,
            rate_penalty: 1.0,
            collision_penalty: 10.0,
            unsensed_penalty: 50.0,
            distance_penalty: 10.0,
            substeps: WorldOptions::default().substeps,
        }
    }
}

impl EnvOptions {
    /// Checks every option against its range; the error names the option.
    pub fn validate(&self, scenario: &Scenario) -> Result<(), String> {
        let range = |name: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(format!(
                    "{name} = {v} is out of range: allowed {lo} to {hi}"
                ))
            }
        };
        range("max_targets", self.max_targets as f64, 1.0, 200.0)?;
        if scenario.targets.len() > self.max_targets {
            return Err(format!(
                "max_targets = {} is below the scenario's {} targets: allowed {} to 200",
                self.max_targets,
                scenario.targets.len(),
                scenario.targets.len()
            ));
        }
        if let Some(n) = self.max_slots {
            range("max_slots", n as f64, 1.0, 1e6)?;
        }
        range("arrive_radius", self.arrive_radius, 0.1, 50.0)?;
        range(
            "sensing_speed_max",
            self.sensing_speed_max,
            0.0,
            scenario.params.v_uav_max,
        )?;
        if let Some(e) = self.energy_scale_j {
            range("energy_scale_j", e, 1e-6, 1e12)?;
        }
        range("rate_penalty", self.rate_penalty, 0.0, 1e9)?;
        range("collision_penalty", self.collision_penalty, 0.0, 1e9)?;
        range("unsensed_penalty", self.unsensed_penalty, 0.0, 1e9)?;
        range("distance_penalty", self.distance_penalty, 0.0, 1e9)?;
        range("substeps", self.substeps as f64, 1.0, 100.0)?;
        Ok(())
    }
}

/// What one step did: the Gymnasium step's five values (the info as [`StepInfo`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// The observation after the slot.
    pub observation: Vec<f32>,
    /// The slot's reward.
    pub reward: f64,
    /// Both vehicles have arrived with every target sensed.
    pub terminated: bool,
    /// The slot limit was reached first.
    pub truncated: bool,
    /// The slot's constraint flags and accounting.
    pub info: StepInfo,
}

/// The slot's constraint flags and accounting (Gymnasium's `info`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StepInfo {
    /// Slot index (1-based).
    pub slot: usize,
    /// The slot sensed (the UAV hovered).
    pub sensing: bool,
    /// The targets the slot sensed.
    pub sensed_targets: Vec<usize>,
    /// The slot flew the reference policy's whole command (its action was exactly
    /// [`Env::reference_action`]'s), beams included.
    pub reference: bool,
    /// Realized energy of the slot (J).
    pub energy_j: EnergySplit,
    /// Realized rate (bit/s/Hz).
    pub rate: f64,
    /// Rate at least Γ_c.
    pub rate_ok: bool,
    /// Radiated power within `p_max`.
    pub power_ok: bool,
    /// Both speeds within their limits.
    pub speed_ok: bool,
    /// Least obstacle clearance of the USV (m; negative inside a safety circle).
    pub clearance: f64,
    /// Hull contact during the slot.
    pub contact: bool,
    /// Targets still short of Γ_s^total.
    pub targets_short: usize,
    /// Distances (m) of the UAV and the USV to the end point.
    pub end_distance: [f64; 2],
    /// The end-of-episode penalties taken in this step (0 before the end).
    pub end_penalty: f64,
}

/// What the episode owns and the replanner borrows.
struct Owner {
    scenario: Scenario,
    plan: Plan,
}

type Replanner<'a> = Mpc<'a>;

self_cell::self_cell!(
    struct Reference {
        owner: Owner,
        #[covariant]
        dependent: Replanner,
    }
);

/// One episode of the co-simulator, stepped slot by slot.
pub struct Env {
    options: EnvOptions,
    reference: Reference,
    max_slots: usize,
    energy_scale: f64,
    size: f64,
    // Episode state.
    seed: u64,
    truth: TrueCurrent,
    world: World,
    link: LinkProcess,
    fade: LinkSlot,
    sensed: Vec<f64>,
    t: usize,
    /// Index into the plan's slots of the replanner's next slot.
    plan_index: usize,
    /// The replanner's command of the current slot, once asked for.
    pending: Option<(planner::mpc::Command, [f64; ACTION_LEN])>,
    done: bool,
}

impl std::fmt::Debug for Env {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Env")
            .field("scenario", &self.scenario().name)
            .field("slot", &self.t)
            .field("seed", &self.seed)
            .finish()
    }
}

impl Env {
    /// An environment of `scenario`, which it plans with the paper's method (the reference
    /// policy's plan, and the default slot limit). Call [`Env::reset`] before stepping.
    pub fn new(scenario: &Scenario, options: EnvOptions) -> Result<Env, String> {
        options.validate(scenario)?;
        let plan = planner::plan(scenario).map_err(|e| e.to_string())?.plan;
        Env::with_plan(scenario, plan, options)
    }

    /// An environment whose reference policy flies `plan` (of `scenario`).
    pub fn with_plan(scenario: &Scenario, plan: Plan, options: EnvOptions) -> Result<Env, String> {
        options.validate(scenario)?;
        let p = &scenario.params;
        let max_slots = options.max_slots.unwrap_or(2 * plan.slots.len().max(1));
        let energy_scale = options
            .energy_scale_j
            .unwrap_or(p.slot * uav_propulsion_power(p, 0.0));
        let size = std::iter::once(scenario.start)
            .chain(scenario.targets.iter().copied())
            .map(|q| (q - scenario.end).norm())
            .fold(1.0, f64::max);
        let world = World::new(scenario, world_options(&options));
        let link = LinkProcess::new(scenario);
        let owner = Owner {
            scenario: scenario.clone(),
            plan,
        };
        let reference = Reference::new(owner, |o| {
            Mpc::new(&o.scenario, &o.plan, MpcOptions::default())
        });
        let mut env = Env {
            options,
            reference,
            max_slots,
            energy_scale,
            size,
            seed: scenario.truth.seed,
            truth: scenario.true_current(),
            world,
            link,
            fade: LinkSlot {
                iota: Complex64::new(1.0, 0.0),
                belief: models::fading::LinkBelief::unit(),
            },
            sensed: vec![0.0; scenario.targets.len()],
            t: 0,
            plan_index: 0,
            pending: None,
            done: true,
        };
        env.reset(None);
        Ok(env)
    }

    /// The scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.reference.borrow_owner().scenario
    }

    /// The paper's plan the reference policy flies.
    pub fn plan(&self) -> &Plan {
        &self.reference.borrow_owner().plan
    }

    /// The options.
    pub fn options(&self) -> &EnvOptions {
        &self.options
    }

    /// Slots after which an episode is truncated.
    pub fn max_slots(&self) -> usize {
        self.max_slots
    }

    /// Length of the observation: [`HEADER_LEN`] + [`PER_TARGET`] × `max_targets`.
    pub fn observation_len(&self) -> usize {
        HEADER_LEN + PER_TARGET * self.options.max_targets
    }

    /// Starts an episode. `seed` replaces the scenario's `[truth] seed` (the true current's
    /// noise and the link's fading draws); `None` keeps the last one. Returns the observation.
    pub fn reset(&mut self, seed: Option<u64>) -> Vec<f32> {
        if let Some(s) = seed {
            self.seed = s;
        }
        let mut s = self.scenario().clone();
        s.truth.seed = self.seed;
        self.truth = s.true_current();
        self.world = World::new(&s, world_options(&self.options));
        self.link = LinkProcess::new(&s);
        self.sensed = vec![0.0; s.targets.len()];
        self.t = 0;
        self.plan_index = 0;
        self.pending = None;
        self.done = false;
        self.reference.with_dependent_mut(|o, mpc| {
            *mpc = Mpc::new(&o.scenario, &o.plan, MpcOptions::default());
        });
        self.fade = self.link.slot(1, None);
        self.observation()
    }

    /// Slots stepped in this episode.
    pub fn slot(&self) -> usize {
        self.t
    }

    /// Each target's cumulative realized sensing SNR so far (linear).
    pub fn sensed(&self) -> &[f64] {
        &self.sensed
    }

    /// Both vehicles' state.
    pub fn state(&self) -> State {
        self.world.state()
    }

    /// The observation (float32, [`Env::observation_len`] entries), each entry scaled to
    /// about [-1, 1] and clipped to ±[`OBSERVATION_BOUND`]; `L` is the scenario's size (the largest distance of the start or a
    /// target from the end point):
    ///
    /// | entries | what |
    /// |---|---|
    /// | 0-1 | UAV position minus the end point, over `L` |
    /// | 2-3 | USV position minus the end point, over `L` |
    /// | 4-5 | UAV velocity over `v_uav_max` |
    /// | 6-7 | USV velocity over `v_usv_max` |
    /// | 8-9 | the current (the planner's model) at the USV over `v_usv_max` |
    /// | 10 | link headroom: `p_max` over the power the link alone needs for Γ_c at the next slot's design gain, in units of 10 dB |
    /// | 11 | time left: 1 − slot / slot limit |
    /// | 12 | fraction of the targets still short |
    /// | 13 + 4k .. | target k: its position minus the UAV's over `L` (2), the fraction of its requirement still missing, 1 (0 in the padding) |
    pub fn observation(&self) -> Vec<f32> {
        let s = self.scenario();
        let p = &s.params;
        let st = self.world.state();
        let l = self.size;
        let current = s.current.velocity_at(&st.usv, self.world.time());
        let needed = self.link_power(&st.uav, &st.usv);
        let headroom = if needed > 0.0 {
            (10.0 * (p.p_max / needed).log10() / 10.0).clamp(-10.0, 10.0)
        } else {
            10.0
        };
        let required = p.gamma_s_total();
        let missing: Vec<f64> = self
            .sensed
            .iter()
            .map(|&g| (1.0 - g / required).clamp(0.0, 1.0))
            .collect();
        let short = missing.iter().filter(|&&m| m > 1e-6).count();
        let mut o = Vec::with_capacity(self.observation_len());
        o.extend([
            (st.uav.x - s.end.x) / l,
            (st.uav.y - s.end.y) / l,
            (st.usv.x - s.end.x) / l,
            (st.usv.y - s.end.y) / l,
            st.uav_velocity.x / p.v_uav_max,
            st.uav_velocity.y / p.v_uav_max,
            st.usv_velocity.x / p.v_usv_max,
            st.usv_velocity.y / p.v_usv_max,
            current.x / p.v_usv_max,
            current.y / p.v_usv_max,
            headroom,
            1.0 - self.t as f64 / self.max_slots as f64,
            short as f64 / s.targets.len().max(1) as f64,
        ]);
        for k in 0..self.options.max_targets {
            match s.targets.get(k) {
                Some(q) => o.extend([(q.x - st.uav.x) / l, (q.y - st.uav.y) / l, missing[k], 1.0]),
                None => o.extend([0.0; PER_TARGET]),
            }
        }
        o.into_iter()
            .map(|x| x.clamp(-OBSERVATION_BOUND, OBSERVATION_BOUND) as f32)
            .collect()
    }

    /// The power (W) the link alone needs for Γ_c with the vehicles at `uav` and `usv`, at
    /// the ε-quantile of the slot's fading belief (MRT).
    fn link_power(&self, uav: &Vector2<f64>, usv: &Vector2<f64>) -> f64 {
        let s = self.scenario();
        let p = &s.params;
        let q3 = at_altitude(p, uav);
        let h = comm_channel(p, &q3, usv, Complex64::new(1.0, 0.0));
        let gain = self.design_gain();
        let per_watt = flying_snr(p, &h, &mrt_beam(&h, 1.0)) * gain;
        p.comm_snr_threshold() / per_watt
    }

    /// The fading gain the slot's beams are designed for: the ε-quantile of the belief.
    fn design_gain(&self) -> f64 {
        let eps = self.scenario().truth.outage_probability;
        self.fade.belief.gain_quantile(eps).max(1e-12)
    }

    /// The reference policy's action for the coming slot: the in-loop replanner of
    /// `planner::mpc` flying the paper's plan from the measured state (once the plan's slots
    /// are flown, both vehicles head for the end point). Asking twice in a slot gives the
    /// same action; the replanner follows the episode whatever action is taken.
    pub fn reference_action(&mut self) -> [f64; ACTION_LEN] {
        let st = self.world.state();
        let (p, end) = {
            let s = self.scenario();
            (s.params.clone(), s.end)
        };
        if self.pending.is_none()
            && let Some(slot) = self.plan().slots.get(self.plan_index)
        {
            let n = slot.n;
            let sense = if slot.mode == Mode::Hovering {
                1.0
            } else {
                -1.0
            };
            let (sensed, belief) = (self.sensed.clone(), self.fade.belief);
            let c = self
                .reference
                .with_dependent_mut(|_, mpc| mpc.step(n, st.uav, st.usv, &sensed, &belief));
            let u = c.uav_velocity / p.v_uav_max;
            let b = c.usv_velocity / p.v_usv_max;
            self.pending = Some((c, [u.x, u.y, b.x, b.y, sense]));
        }
        match &self.pending {
            Some((_, action)) => *action,
            None => {
                let toward = |q: Vector2<f64>, max: f64| {
                    let v = (end - q) / p.slot;
                    let v = if v.norm() > max {
                        v * (max / v.norm())
                    } else {
                        v
                    };
                    v / max
                };
                let u = toward(st.uav, p.v_uav_max);
                let b = toward(st.usv, p.v_usv_max);
                [u.x, u.y, b.x, b.y, -1.0]
            }
        }
    }

    /// Steps one slot. `action` (5 entries, each clipped to [-1, 1]): the UAV's velocity
    /// set-point over `v_uav_max` (2), the USV's over `v_usv_max` (2; a set-point over the
    /// ground, which the USV's drive holds against the current), and sense (> 0: the UAV
    /// hovers, at most `sensing_speed_max`, and the slot senses; otherwise the slot only
    /// communicates). A set-point longer than its limit is scaled to it.
    ///
    /// Reward: minus the slot's energy over `energy_scale_j`, minus `rate_penalty` if the
    /// rate fell below Γ_c, minus `collision_penalty` for a hull contact or the USV inside a
    /// safety circle; at the episode's end, minus `unsensed_penalty` per target times the
    /// fraction of its requirement missing, and at truncation minus `distance_penalty` times
    /// both vehicles' distance to the end over the scenario's size.
    pub fn step(&mut self, action: &[f64]) -> Result<Step, String> {
        if action.len() != ACTION_LEN {
            return Err(format!(
                "action has {} entries: allowed exactly {ACTION_LEN}",
                action.len()
            ));
        }
        if let Some(i) = action.iter().position(|a| !a.is_finite()) {
            return Err(format!(
                "action[{i}] = {} is not a number: allowed -1 to 1",
                action[i]
            ));
        }
        if self.done {
            return Err("the episode has ended: call reset() first".into());
        }
        let a: Vec<f64> = action.iter().map(|x| x.clamp(-1.0, 1.0)).collect();
        let s = self.reference.borrow_owner().scenario.clone();
        let p = &s.params;
        self.t += 1;
        let t = self.t;
        let sensing = a[4] > 0.0;
        let cap = |v: Vector2<f64>, max: f64| {
            if v.norm() > max {
                v * (max / v.norm())
            } else {
                v
            }
        };
        let uav_max = if sensing {
            self.options.sensing_speed_max
        } else {
            p.v_uav_max
        };
        let uav_v = cap(Vector2::new(a[0], a[1]) * p.v_uav_max, uav_max);
        let usv_v = cap(Vector2::new(a[2], a[3]) * p.v_usv_max, p.v_usv_max);

        // The replanner's bookkeeping: a hover its command lengthened flies its slot again. A
        // step with exactly the reference action flies the replanner's whole command.
        let reference = match self.pending.take() {
            Some((c, ra)) => {
                let n = self.plan().slots[self.plan_index].n;
                let mode = self.plan().slots[self.plan_index].mode;
                if c.link.extends_hover {
                    self.reference
                        .with_dependent_mut(|_, mpc| mpc.extend_hover(n));
                } else {
                    self.plan_index += 1;
                }
                let same = ra.iter().zip(action).all(|(x, y)| *x as f32 == *y as f32);
                same.then_some((c, n, mode))
            }
            None => {
                self.plan_index += 1;
                None
            }
        };
        let reference = reference.map(|(mut c, n, mode)| {
            // As the loop does: beams for where the vehicles will be, by the model current.
            let (world, sensed, belief) = (&self.world, &self.sensed, &self.fade.belief);
            self.reference.with_dependent_mut(|o, mpc| {
                beams_for_prediction(world, &o.scenario, mpc, n, &mut c, sensed, belief)
            });
            (c, mode)
        });
        let sensing = match &reference {
            Some((_, mode)) => *mode == Mode::Hovering,
            None => sensing,
        };
        let (uav_v, usv_v) = match &reference {
            Some((c, _)) => (c.uav_velocity, c.usv_velocity),
            None => (uav_v, usv_v),
        };

        let prev = self.world.state();
        let physics = self.world.step_slot(&self.truth, uav_v, usv_v);
        let now = self.world.state();
        let q3 = at_altitude(p, &now.uav);
        let design = noise_scaled_params(p, self.design_gain());
        let required = p.gamma_s_total();

        // Beams for the positions reached.
        let (w, v): (CVector, Vec<(usize, CVector)>) = if let Some((c, _)) = &reference {
            (
                c.w.clone(),
                c.v.iter().map(|(k, b)| (*k, b.clone())).collect(),
            )
        } else if sensing {
            let best = (0..s.targets.len())
                .filter(|&k| self.sensed[k] < required * (1.0 - 1e-6))
                .map(|k| {
                    let (slope, intercept) =
                        single_target_power(&design, &q3, &now.usv, &s.targets[k]);
                    (k, slope, intercept)
                })
                .filter(|(_, slope, _)| slope.is_finite() && *slope > 0.0)
                .min_by(|a, b| a.1.total_cmp(&b.1));
            let target = best.and_then(|(k, slope, intercept)| {
                let fits = (p.p_max - intercept) / slope;
                let gamma = (required - self.sensed[k]).min(fits);
                (gamma > 0.0).then_some(ScheduledTarget {
                    index: k,
                    position: s.targets[k],
                    sinr: gamma,
                })
            });
            let targets: Vec<ScheduledTarget> = target.into_iter().collect();
            match solve_slot(
                &design,
                &q3,
                &now.usv,
                &targets,
                Budget::Soft { penalty: 1e3 },
            ) {
                Ok(b) if b.power <= p.p_max * (1.0 + 1e-9) => (b.w, b.v),
                // The link alone does not close within p_max: it takes all of it.
                _ => (self.link_beam(&now, p.p_max), Vec::new()),
            }
        } else {
            let need = self.link_power(&now.uav, &now.usv).min(p.p_max);
            (self.link_beam(&now, need), Vec::new())
        };

        // The slot, evaluated with the true fading.
        let h = comm_channel(p, &q3, &now.usv, self.fade.iota);
        let sensing_beams: Vec<&CVector> = v.iter().map(|(_, b)| b).collect();
        let snr = if sensing {
            hovering_comm_sinr(p, &h, &w, &sensing_beams)
        } else {
            flying_snr(p, &h, &w)
        };
        let r = rate(snr);
        for (k, beam) in &v {
            let others: Vec<&CVector> = v.iter().filter(|(j, _)| j != k).map(|(_, b)| b).collect();
            self.sensed[*k] += sensing_sinr_mrc(p, &q3, &s.targets[*k], beam, &others);
        }
        let radiated = power(&w) + v.iter().map(|(_, b)| power(b)).sum::<f64>();
        let account = account_slot(&s, &self.truth, &prev, &now, t, radiated, r);
        let (energy, clearance, rate_ok) = (account.realized, account.clearance, account.rate_ok);
        let short = self
            .sensed
            .iter()
            .filter(|&&g| g < required * (1.0 - 1e-6))
            .count();
        let end_distance = [(now.uav - s.end).norm(), (now.usv - s.end).norm()];
        let terminated = short == 0
            && end_distance
                .iter()
                .all(|&d| d <= self.options.arrive_radius);
        let truncated = !terminated && t >= self.max_slots;
        let mut reward = -energy.total() / self.energy_scale;
        if !rate_ok {
            reward -= self.options.rate_penalty;
        }
        if physics.contact || clearance < -1e-6 {
            reward -= self.options.collision_penalty;
        }
        let mut end_penalty = 0.0;
        if terminated || truncated {
            let missing: f64 = self
                .sensed
                .iter()
                .map(|&g| (1.0 - g / required).clamp(0.0, 1.0))
                .sum();
            end_penalty += self.options.unsensed_penalty * missing;
            if truncated {
                end_penalty +=
                    self.options.distance_penalty * (end_distance[0] + end_distance[1]) / self.size;
            }
            reward -= end_penalty;
            self.done = true;
        }
        self.fade = self.link.slot(t + 1, None);
        let info = StepInfo {
            slot: t,
            sensing,
            sensed_targets: v.iter().map(|(k, _)| *k).collect(),
            reference: reference.is_some(),
            energy_j: energy,
            rate: r,
            rate_ok,
            power_ok: account.power_ok,
            speed_ok: account.speed_ok,
            clearance,
            contact: physics.contact,
            targets_short: short,
            end_distance,
            end_penalty,
        };
        Ok(Step {
            observation: self.observation(),
            reward,
            terminated,
            truncated,
            info,
        })
    }

    /// The communication beam alone at `power` W: MRT towards the USV.
    fn link_beam(&self, st: &State, power: f64) -> CVector {
        let p = &self.scenario().params;
        let q3 = at_altitude(p, &st.uav);
        let h = comm_channel(p, &q3, &st.usv, Complex64::new(1.0, 0.0));
        mrt_beam(&h, power)
    }
}

fn world_options(options: &EnvOptions) -> WorldOptions {
    WorldOptions {
        substeps: options.substeps,
        ..WorldOptions::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(name: &str) -> Env {
        let def = scenarios::builtin(name).unwrap();
        Env::new(&def.scenario, EnvOptions::default()).unwrap()
    }

    /// Rolls the reference policy to the end; returns (steps, energy kJ, every slot's flags ok).
    fn roll(env: &mut Env) -> (Vec<Step>, f64) {
        env.reset(Some(3));
        let mut steps = Vec::new();
        loop {
            let a = env.reference_action();
            let s = env.step(&a).unwrap();
            let end = s.terminated || s.truncated;
            steps.push(s);
            if end {
                break;
            }
        }
        let kj = steps.iter().map(|s| s.info.energy_j.total()).sum::<f64>() / 1e3;
        (steps, kj)
    }

    #[test]
    fn the_reference_policy_flies_the_mission_as_the_loop_does() {
        for name in ["paper-default", "wave3"] {
            let mut e = env(name);
            let (steps, kj) = roll(&mut e);
            let last = steps.last().unwrap();
            assert!(last.terminated, "{name}: {:?}", last.info);
            assert_eq!(last.info.targets_short, 0);
            assert!(steps.iter().all(|s| s.info.reference));
            assert!(steps.iter().all(|s| s.info.rate_ok && s.info.power_ok));
            assert!(steps.iter().all(|s| s.info.speed_ok && !s.info.contact));
            let mut s = e.scenario().clone();
            s.truth.seed = 3;
            let (records, summary) =
                crate::run::simulate(&s, e.plan(), &crate::run::RunOptions::default(), None);
            assert_eq!(steps.len(), records.len(), "{name}");
            let rel = (kj / summary.realized_total_kj - 1.0).abs();
            assert!(
                rel < 1e-9,
                "{name}: {kj} kJ against {}",
                summary.realized_total_kj
            );
        }
    }

    #[test]
    fn another_action_gets_the_closed_form_beams() {
        let mut e = env("paper-default");
        let mut a = e.reference_action();
        a[0] = (a[0] + 0.01).min(1.0);
        let s = e.step(&a).unwrap();
        assert!(!s.info.reference);
        // The replanner still follows the episode: its next action is for slot 2.
        let b = e.reference_action();
        assert!(e.step(&b).unwrap().info.reference);
    }

    #[test]
    fn the_same_seed_gives_the_same_episode() {
        let mut a = env("paper-default");
        let (x, _) = roll(&mut a);
        let (y, _) = roll(&mut a);
        assert_eq!(x, y);
    }

    #[test]
    fn a_hovering_slot_senses_and_a_flying_one_does_not() {
        let mut e = env("paper-default");
        let s = e.step(&[0.0, 0.0, 0.0, 0.0, 1.0]).unwrap();
        assert!(s.info.sensing);
        let flying = e.step(&[0.5, 0.5, 0.0, 0.0, -1.0]).unwrap();
        assert!(!flying.info.sensing && flying.info.sensed_targets.is_empty());
        assert!(flying.info.rate_ok, "the link closes at the start");
        // Far from every target a sensing slot senses little but still senses something.
        assert!(e.sensed().iter().any(|&g| g > 0.0));
    }

    #[test]
    fn bad_actions_and_options_name_what_is_wrong() {
        let mut e = env("paper-default");
        let err = e.step(&[0.0; 4]).unwrap_err();
        assert!(err.contains("exactly 5"), "{err}");
        let err = e.step(&[0.0, f64::NAN, 0.0, 0.0, 0.0]).unwrap_err();
        assert!(err.contains("action[1]"), "{err}");
        let s = scenarios::builtin("paper-default").unwrap().scenario;
        let o = EnvOptions {
            max_targets: 2,
            ..EnvOptions::default()
        };
        let err = o.validate(&s).unwrap_err();
        assert!(err.starts_with("max_targets"), "{err}");
        let o = EnvOptions {
            arrive_radius: -1.0,
            ..EnvOptions::default()
        };
        assert!(o.validate(&s).unwrap_err().starts_with("arrive_radius"));
    }

    #[test]
    fn an_idle_episode_is_truncated_with_its_penalties() {
        let def = scenarios::builtin("paper-default").unwrap();
        let mut e = Env::new(
            &def.scenario,
            EnvOptions {
                max_slots: Some(5),
                ..EnvOptions::default()
            },
        )
        .unwrap();
        let mut last = None;
        for _ in 0..5 {
            last = Some(e.step(&[0.0, 0.0, 0.0, 0.0, -1.0]).unwrap());
        }
        let last = last.unwrap();
        assert!(last.truncated && !last.terminated);
        let n = def.scenario.targets.len() as f64;
        assert!(
            last.info.end_penalty > 50.0 * n * 0.99,
            "{}",
            last.info.end_penalty
        );
        assert!(
            e.step(&[0.0; 5]).is_err(),
            "stepping past the end is an error"
        );
    }
}
