//! The independent constraint verifier: re-evaluates every constraint of (P1) from a plan's
//! positions and beams using `models` only, and recomputes the energy (`docs/model.md` §10).
//! It never looks at the solvers' own numbers.

use crate::plan::{EnergyKj, EnergySplit, Mode, Plan};
use models::channel::comm_channel;
use models::signal::{flying_snr, hovering_comm_sinr, rate, sensing_sinr_mrc};
use models::uav_power::uav_propulsion_power;
use models::usv_energy::usv_slot_energy;
use models::{CVector, CurrentField, Scenario};
use nalgebra::Vector2;
use num_complex::Complex64;
use serde::Serialize;

/// Relative tolerance below which a negative margin still counts as met (solver accuracy).
pub const TOLERANCE: f64 = 1e-5;

/// The worst margin of one constraint family and where it fails.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Margin {
    /// Constraint name.
    pub name: &'static str,
    /// Paper equation.
    pub equation: &'static str,
    /// Worst (smallest) margin; negative means violated.
    pub worst: f64,
    /// Unit of the margin.
    pub unit: &'static str,
    /// Slot (or target) where the margin is worst.
    pub at: usize,
    /// Slots (or targets, for `sensing`) where the constraint fails.
    pub failing: Vec<usize>,
    /// Scale used for the tolerance.
    #[serde(skip)]
    scale: f64,
}

impl Margin {
    fn new(name: &'static str, equation: &'static str, unit: &'static str, scale: f64) -> Self {
        Margin {
            name,
            equation,
            worst: f64::INFINITY,
            unit,
            at: 0,
            failing: Vec::new(),
            scale,
        }
    }
    fn check(&mut self, value: f64, at: usize) {
        if value < self.worst {
            self.worst = value;
            self.at = at;
        }
        if value < -TOLERANCE * self.scale {
            self.failing.push(at);
        }
    }
    /// Whether the constraint holds everywhere.
    pub fn ok(&self) -> bool {
        self.failing.is_empty()
    }
}

/// Result of [`verify`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VerifyReport {
    /// One entry per constraint family.
    pub margins: Vec<Margin>,
    /// Cumulative sensing SNR of every target (linear).
    pub target_snr: Vec<f64>,
    /// Recomputed energy (J).
    pub energy_j: EnergySplit,
    /// Recomputed energy (kJ).
    pub energy_kj: EnergyKj,
    /// Mission slots.
    pub slots: usize,
}

impl VerifyReport {
    /// Whether every constraint holds.
    pub fn ok(&self) -> bool {
        self.margins.iter().all(Margin::ok)
    }
    /// The margin of a named constraint.
    pub fn margin(&self, name: &str) -> Option<&Margin> {
        self.margins.iter().find(|m| m.name == name)
    }
}

/// Re-evaluates every constraint of (P1) on `plan` with the models of `scenario`.
pub fn verify(scenario: &Scenario, plan: &Plan) -> VerifyReport {
    verify_with(scenario, &scenario.current, plan)
}

/// As [`verify`], with the USV energy evaluated in `current` (e.g. the simulator's truth).
pub fn verify_with(scenario: &Scenario, current: &dyn CurrentField, plan: &Plan) -> VerifyReport {
    let p = &scenario.params;
    let h = p.altitude;
    let mut rate_m = Margin::new("rate", "(p0-1)", "bit/s/Hz", p.gamma_c);
    let mut sense_m = Margin::new("sensing", "(p0-9)", "dB", 1.0);
    let mut power_m = Margin::new("power", "(p0-8), (p0-10)", "W", p.p_max);
    let mut uav_v = Margin::new("uav_speed", "(p18h)", "m/s", p.v_uav_max);
    let mut usv_v = Margin::new("usv_speed", "(p18h)", "m/s", p.v_usv_max);
    let mut obst = Margin::new("obstacle", "(p0-3)", "m", 1.0);
    let mut ends = Margin::new("endpoints", "start/end, synchronous arrival", "m", 1.0);
    let mut alt = Margin::new("altitude", "q[n] = (x, y, H)", "m", 1.0);
    let mut still = Margin::new("hover_still", "v_uav = 0 in H", "m", 1.0);
    let mut simult = Margin::new("simultaneous", "(A.IV) at most Z per slot", "targets", 1.0);
    let mut order = Margin::new("slots", "n = 1..N, sensing only in H", "count", 1.0);
    let mut snr = vec![0.0; scenario.targets.len()];
    let mut energy = EnergySplit::default();
    let mut prev_q = Vector2::new(scenario.start.x, scenario.start.y);
    let mut prev_b = scenario.start;
    let one = Complex64::new(1.0, 0.0);
    for (i, s) in plan.slots.iter().enumerate() {
        let n = s.n;
        order.check(if n == i + 1 { 0.0 } else { -1.0 }, n);
        let q3 = s.uav;
        let q = Vector2::new(q3.x, q3.y);
        alt.check(-(q3.z - h).abs(), n);
        let h_c = comm_channel(p, &q3, &s.usv, one);
        let beams: Vec<&CVector> = s.v.values().map(|b| &b.0).collect();
        let r = match s.mode {
            Mode::Flying => rate(flying_snr(p, &h_c, &s.w.0)),
            Mode::Hovering => rate(hovering_comm_sinr(p, &h_c, &s.w.0, &beams)),
        };
        rate_m.check(r - p.gamma_c, n);
        let radio = s.radio_power();
        power_m.check(p.p_max - radio, n);
        let v_uav = (q - prev_q).norm() / p.slot;
        uav_v.check(p.v_uav_max - v_uav, n);
        let v_usv = (s.usv - prev_b).norm() / p.slot;
        usv_v.check(p.v_usv_max - v_usv, n);
        for o in &scenario.obstacles {
            obst.check(o.clearance(&s.usv), n);
        }
        simult.check(p.z_max as f64 - s.v.len() as f64, n);
        match s.mode {
            Mode::Hovering => still.check(-(q - prev_q).norm(), n),
            Mode::Flying => order.check(if s.v.is_empty() { 0.0 } else { -1.0 }, n),
        }
        for (&k, v) in &s.v {
            if k >= snr.len() {
                order.check(-1.0, n);
                continue;
            }
            let others: Vec<&CVector> =
                s.v.iter()
                    .filter(|(j, _)| **j != k)
                    .map(|(_, b)| &b.0)
                    .collect();
            snr[k] += sensing_sinr_mrc(p, &q3, &scenario.targets[k], &v.0, &others);
        }
        energy.uav_propulsion += p.slot * uav_propulsion_power(p, v_uav);
        energy.uav_radio += p.slot * radio;
        energy.usv += usv_slot_energy(p, current, &prev_b, &s.usv, (n - 1) as f64 * p.slot);
        prev_q = q;
        prev_b = s.usv;
    }
    let gamma_total = p.gamma_s_total();
    for (k, &x) in snr.iter().enumerate() {
        let db = if x > 0.0 {
            10.0 * (x / gamma_total).log10()
        } else {
            -300.0
        };
        sense_m.check(db, k);
    }
    if let Some(last) = plan.slots.last() {
        let q = Vector2::new(last.uav.x, last.uav.y);
        ends.check(-(q - scenario.end).norm(), last.n);
        ends.check(-(last.usv - scenario.end).norm(), last.n);
    } else {
        ends.check(-(scenario.end - scenario.start).norm(), 0);
    }
    ends.check(-(plan.start - scenario.start).norm(), 0);
    VerifyReport {
        margins: vec![
            rate_m, sense_m, power_m, uav_v, usv_v, obst, ends, alt, still, simult, order,
        ],
        target_snr: snr,
        energy_j: energy,
        energy_kj: energy.into(),
        slots: plan.slots.len(),
    }
}
