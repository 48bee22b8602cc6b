//! Lower bounds on the energy of a hover plan's stages, whatever P4 and P5 make of them: the
//! stages' cap ([`super::stages::plan_stages_capped`]) abandons a candidate as soon as what it
//! has spent plus the bound on the rest exceeds a cheaper plan's energy.

use crate::hover::HoverPlan;
use crate::hover::probe::hover_params;
use models::channel::at_altitude;
use models::signal::mrt_sensing_snr;
use models::thresholds::comm_power_for_distance;
use models::uav_power::uav_propulsion_power;
use models::usv_energy::least_usv_energy;
use models::{CurrentField, Scenario};

/// Lower bounds (J) on the energy of each stage of a hover plan, whatever P4 and P5 make of
/// them (the stages' end points and lengths are fixed by the plan). A flying leg of `N` slots
/// over `Δ` costs the UAV at least the larger of `N δ min_v P(v)` (it is airborne the whole
/// leg, and no speed costs less than the least-power one) and `Δ min_v P(v)/v` (the least
/// energy per metre), plus `N δ` times the least communication power (at distance `H`, the
/// closest the USV can be); a hover of `N` slots costs the UAV `N δ` at hover power, `N δ`
/// times the least link power at `H` (with the hovers' fading reserve, interference only adds)
/// and, per target, the least energy of an MRT beam that meets Γ_s^total alone (interference
/// only adds); and the USV, on a leg or a hover, at least [`least_usv_energy`] for its
/// displacement and duration.
pub(super) struct StageBounds<'a> {
    scenario: &'a Scenario,
    current: &'a dyn CurrentField,
    hover: &'a HoverPlan,
    hover_params: models::Params,
    least_power: f64,
    per_metre: f64,
    least_comm: f64,
    least_hover_comm: f64,
}

impl<'a> StageBounds<'a> {
    pub(super) fn new(
        scenario: &'a Scenario,
        current: &'a dyn CurrentField,
        hover: &'a HoverPlan,
    ) -> Self {
        let p = &scenario.params;
        // Minima on a grid of speeds, less 1e-4 of them: a grid can miss the true minimum, but
        // P is smooth and flat there (the miss is below 1e-5 at 0.05 m/s spacing).
        let speeds = (1..=400).map(|i| p.v_uav_max * i as f64 / 400.0);
        let per_metre = speeds
            .clone()
            .map(|v| uav_propulsion_power(p, v) / v)
            .fold(f64::INFINITY, f64::min)
            * (1.0 - 1e-4);
        let least_power = speeds
            .map(|v| uav_propulsion_power(p, v))
            .fold(uav_propulsion_power(p, 0.0), f64::min)
            * (1.0 - 1e-4);
        let hp = hover_params(scenario);
        let least_comm = comm_power_for_distance(p, p.altitude);
        // The hovers' link: noise σ_h² (with the reserve) where the flying legs' has σ_c².
        let least_hover_comm = least_comm * hp.noise_hover() / p.noise_comm();
        Self {
            scenario,
            current,
            hover,
            hover_params: hp,
            least_power,
            per_metre,
            least_comm,
            least_hover_comm,
        }
    }

    /// Flying leg `leg` (0 from the start, the last to the end point).
    pub(super) fn leg(&self, leg: usize) -> f64 {
        let (s, h) = (self.scenario, self.hover);
        let p = &s.params;
        let t = h.flying_slots[leg] as f64 * p.slot;
        let (q_from, b_from) = match leg {
            0 => (s.start, s.start),
            _ => (h.points[leg - 1].position, h.points[leg - 1].usv_leave),
        };
        let (q_to, b_to) = h
            .points
            .get(leg)
            .map_or((s.end, s.end), |x| (x.position, x.usv_arrive));
        let uav = (t * self.least_power).max((q_to - q_from).norm() * self.per_metre);
        uav + t * self.least_comm + least_usv_energy(p, self.current, &(b_to - b_from), t)
    }

    /// Hover `e`, `extra` slots longer than planned.
    pub(super) fn hover(&self, e: usize, extra: usize) -> f64 {
        let (s, point) = (self.scenario, &self.hover.points[e]);
        let p = &s.params;
        let n = (point.hover_slots + extra) as f64;
        let q = at_altitude(p, &point.position);
        let sensing: f64 = point
            .targets
            .iter()
            .map(|&k| {
                let d = models::signal::distance(&q, &s.targets[k]);
                p.gamma_s_total() / mrt_sensing_snr(&self.hover_params, 1.0, d)
            })
            .sum();
        let usv = least_usv_energy(
            p,
            self.current,
            &(point.usv_leave - point.usv_arrive),
            n * p.slot,
        );
        p.slot * (n * (p.hover_power() + self.least_hover_comm) + sensing) + usv
    }

    /// Everything after flying stage `e`: hovers `e..` (with their `probed` extra slots) and
    /// flying legs `e + 1..`.
    pub(super) fn after(&self, e: usize, probed: &[usize]) -> f64 {
        let hovers: f64 = (e..self.hover.points.len())
            .map(|h| self.hover(h, probed[h]))
            .sum();
        let legs: f64 = (e + 1..self.hover.flying_slots.len())
            .map(|leg| self.leg(leg))
            .sum();
        hovers + legs
    }

    /// The whole plan.
    pub(super) fn total(&self, probed: &[usize]) -> f64 {
        self.leg(0) + self.after(0, probed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mission::plan;
    use crate::plan::Mode;

    #[test]
    fn the_stage_bounds_are_below_what_each_stage_spends() {
        let mut faded = scenarios::builtin("paper-default").unwrap().scenario;
        faded.truth.fading = true;
        assert!(faded.hover_link_reserve_db() > 0.0);
        let mut cases: Vec<(String, Scenario)> = ["paper-default", "wave3", "wave-3", "k32"]
            .iter()
            .map(|n| (n.to_string(), scenarios::builtin(n).unwrap().scenario))
            .collect();
        cases.push(("paper-default with the fading reserve".into(), faded));
        for (name, s) in &cases {
            let m = plan(s).unwrap();
            // The kept plan's hovers already hold the slots the stages added.
            let none = vec![0; m.hover.points.len()];
            let bounds = StageBounds::new(s, &s.current, &m.hover);
            let spent = |mode: Mode, stage: usize| -> f64 {
                m.plan
                    .slots
                    .iter()
                    .filter(|x| x.mode == mode && x.stage == stage)
                    .map(|x| x.energy_j.total())
                    .sum()
            };
            for leg in 0..m.hover.flying_slots.len() {
                let (bound, real) = (bounds.leg(leg), spent(Mode::Flying, leg));
                assert!(bound <= real, "{name}, leg {leg}: {bound} J > {real} J");
            }
            for e in 0..m.hover.points.len() {
                let (bound, real) = (bounds.hover(e, 0), spent(Mode::Hovering, e));
                assert!(bound <= real, "{name}, hover {e}: {bound} J > {real} J");
            }
            for e in 0..m.hover.flying_slots.len() {
                let after: f64 = m
                    .plan
                    .slots
                    .iter()
                    .filter(|x| x.stage > e || (x.stage == e && x.mode == Mode::Hovering))
                    .map(|x| x.energy_j.total())
                    .sum();
                let bound = bounds.after(e, &none);
                assert!(
                    bound <= after,
                    "{name}, after stage {e}: {bound} J > {after} J"
                );
                // And not trivially so: the UAV is airborne the whole time.
                assert!(
                    bound >= 0.5 * after,
                    "{name}, after stage {e}: {bound} J of {after} J"
                );
            }
            let total = bounds.total(&none);
            assert!(total <= m.plan.energy_kj.total * 1e3, "{name}: {total} J");
            assert!(
                total >= 0.6 * m.plan.energy_kj.total * 1e3,
                "{name}: {total} J"
            );
        }
    }
}
