//! A study's definition: what run `i` of a study draws, and the scenario and simulator options
//! it plans and flies with.

use crate::run::RunOptions;
use crate::world::WorldOptions;
use models::fading::{ChannelState, resolve_correlation};
use models::faults::{Battery, Blockage, Dropout, ThrustLoss};
use models::rng::mix;
use models::{Faults, Scenario, Truth, Vehicle};
use planner::plan::{Mode, Plan};
use scenarios::Definition;
use scenarios::monte_carlo::{DEFAULT_BATTERY_RESERVE, DEFAULT_BLOCKAGE_SLOTS};

/// The values drawn for one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    /// Seed of the run.
    pub seed: u64,
    /// Seed of the target layout (0 when the layout is fixed).
    pub layout_seed: u64,
    /// Amplitude factor of the true current.
    pub current_scale: f64,
    /// Pattern shift (m).
    pub current_shift: [f64; 2],
    /// Gust amplitude (m/s).
    pub gust_amplitude: f64,
    /// Gust period (s).
    pub gust_period: f64,
    /// Gust direction (degrees).
    pub gust_direction_deg: f64,
    /// Random flow (m/s).
    pub current_noise: f64,
    /// Position measurement noise (m).
    pub position_noise: f64,
    /// Rician K-factor (dB), NaN without fading.
    pub rician_k_db: f64,
    /// USV thrust limit fraction.
    pub thrust_fraction: f64,
    /// Per-slot correlation of the fading's scattered part, NaN without fading.
    pub fading_correlation: f64,
    /// What the replanner knows of the link; `None` without fading.
    pub channel_state: Option<ChannelState>,
    /// NMSE of the pilot estimate (dB).
    pub csi_nmse_db: f64,
    /// Design outage probability per slot.
    pub outage_probability: f64,
}

/// The `k`-th uniform number in `[0, 1)` of the run with seed `seed`.
fn uniform(seed: u64, k: u64) -> f64 {
    models::rng::unit(mix(seed ^ mix(k.wrapping_mul(0x2545_F491_4F6C_DD1D))))
}

/// The seed of run `i`: `mix(study_seed ^ mix(i))`.
pub fn run_seed(study_seed: u64, i: usize) -> u64 {
    mix(study_seed ^ mix(i as u64))
}

/// Draws run `i`'s perturbations from the scenario's `[monte_carlo]` ranges.
pub fn draw(def: &Definition, study_seed: u64, i: usize) -> Draw {
    let mc = &def.monte_carlo;
    let seed = run_seed(study_seed, i);
    let u = |k| uniform(seed, k);
    let sym = |k, a: f64| a * (2.0 * u(k) - 1.0);
    Draw {
        seed,
        layout_seed: if mc.redraw_layout && def.layout.is_random() {
            mix(seed ^ 1)
        } else {
            0
        },
        current_scale: 1.0 + sym(2, mc.current_scale_error),
        current_shift: [sym(3, mc.current_shift), sym(4, mc.current_shift)],
        gust_amplitude: mc.gust_amplitude * u(5),
        gust_period: 20.0 + 40.0 * u(6),
        gust_direction_deg: 360.0 * u(7),
        current_noise: mc.current_noise,
        position_noise: mc.position_noise,
        rician_k_db: if mc.fading { mc.rician_k_db } else { f64::NAN },
        thrust_fraction: mc.thrust_fraction_min + (1.0 - mc.thrust_fraction_min) * u(8),
        fading_correlation: if mc.fading {
            resolve_correlation(
                mc.fading_correlation,
                mc.coherence_time,
                def.scenario.params.slot,
            )
        } else {
            f64::NAN
        },
        channel_state: mc.fading.then_some(mc.channel_state),
        csi_nmse_db: mc.csi_nmse_db,
        outage_probability: mc.outage_probability,
    }
}

/// Run `i`'s draw, its scenario (the redrawn layout and the `[truth]` of the draw) and the
/// simulator's options: what [`super::run_one`] plans and flies, for a user who wants to fly
/// one run of a study again.
pub fn run_setup(def: &Definition, study_seed: u64, i: usize) -> (Draw, Scenario, RunOptions) {
    let d = draw(def, study_seed, i);
    let mut s = def.scenario.clone();
    if d.layout_seed != 0 {
        s.targets = def.layout.with_seed(d.layout_seed).generate();
    }
    s.truth = Truth {
        scale: d.current_scale,
        shift: d.current_shift,
        gust_amplitude: d.gust_amplitude,
        gust_period: d.gust_period,
        gust_direction_deg: d.gust_direction_deg,
        noise: d.current_noise,
        seed: d.seed,
        fading: d.channel_state.is_some(),
        rician_k_db: if d.rician_k_db.is_nan() {
            Truth::default().rician_k_db
        } else {
            d.rician_k_db
        },
        fading_correlation: d
            .fading_correlation
            .is_finite()
            .then_some(d.fading_correlation),
        coherence_time: None,
        channel_state: d.channel_state.unwrap_or_default(),
        csi_nmse_db: d.csi_nmse_db,
        outage_probability: d.outage_probability,
    };
    let options = RunOptions {
        world: WorldOptions {
            usv_thrust_scale: d.thrust_fraction,
            ..WorldOptions::default()
        },
        measurement_noise: d.position_noise,
        noise_seed: d.seed ^ 0xA5A5,
        ..RunOptions::default()
    };
    (d, s, options)
}

/// Run `i`'s faults from the study's `[monte_carlo.faults]` (none by default) and the run's
/// `plan` (the planner never sees them, so it plans first): a thrust loss or a dropout from a
/// slot drawn uniformly in the middle 80% of the plan's slots (the dropout's vehicle at even
/// odds), a blockage from one of the plan's hover slots, a battery sized by the plan's UAV
/// energy. Each draw has its own number of the run's seed, so a fault changes no other draw.
pub fn faults_of(def: &Definition, d: &Draw, plan: &Plan) -> Faults {
    let f = &def.monte_carlo.faults;
    let u = |k| uniform(d.seed, k);
    let slots = plan.slots.len().max(1);
    let middle = |k| 1 + ((0.1 + 0.8 * u(k)) * slots as f64) as usize;
    let hovers: Vec<usize> = plan
        .slots
        .iter()
        .filter(|s| s.mode == Mode::Hovering)
        .map(|s| s.n)
        .collect();
    let uav_j: f64 = plan
        .slots
        .iter()
        .map(|s| s.energy_j.uav_propulsion + s.energy_j.uav_radio)
        .sum();
    Faults {
        thrust: f.thrust_fraction.map(|fraction| ThrustLoss {
            from_slot: middle(20),
            fraction,
        }),
        dropout: f.dropout_slots.map(|slots| Dropout {
            vehicle: if u(21) < 0.5 {
                Vehicle::Uav
            } else {
                Vehicle::Usv
            },
            from_slot: middle(22),
            slots,
        }),
        blockage: f.blockage_db.map(|loss_db| Blockage {
            from_slot: if hovers.is_empty() {
                middle(23)
            } else {
                hovers[((u(23) * hovers.len() as f64) as usize).min(hovers.len() - 1)]
            },
            slots: f.blockage_slots.unwrap_or(DEFAULT_BLOCKAGE_SLOTS),
            loss_db,
        }),
        battery: f.battery_margin.map(|margin| Battery {
            capacity_kj: uav_j * (1.0 + margin) / 1e3,
            reserve_kj: uav_j * f.battery_reserve.unwrap_or(DEFAULT_BATTERY_RESERVE) / 1e3,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_draws_from_its_own_seed_within_the_ranges() {
        let def = scenarios::builtin("paper-default").unwrap();
        let mc = &def.monte_carlo;
        let a = draw(&def, 1, 3);
        assert_eq!(a, draw(&def, 1, 3), "a draw is a function of (seed, run)");
        assert_ne!(a.seed, draw(&def, 1, 4).seed);
        assert_ne!(a.seed, draw(&def, 2, 3).seed);
        for i in 0..50 {
            let d = draw(&def, 9, i);
            assert!((d.current_scale - 1.0).abs() <= mc.current_scale_error);
            assert!(d.current_shift.iter().all(|s| s.abs() <= mc.current_shift));
            assert!((0.0..=mc.gust_amplitude).contains(&d.gust_amplitude));
            assert!((20.0..60.0).contains(&d.gust_period));
            assert!((mc.thrust_fraction_min..=1.0).contains(&d.thrust_fraction));
            assert_ne!(d.layout_seed, 0, "paper-default's layout is redrawn");
        }
        let (d, s, options) = run_setup(&def, 9, 0);
        assert_eq!(s.truth.seed, d.seed);
        assert_ne!(s.targets, def.scenario.targets);
        assert_eq!(options.world.usv_thrust_scale, d.thrust_fraction);
    }
}
