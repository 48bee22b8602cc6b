//! USV energy, eq. (h111): the hull works against the water at the velocity relative to the
//! current, `P = α ‖v_usv − v_w(b)‖²` (α in kg/s, so the term is a power in W; `docs/model.md` §9).

use crate::current::CurrentField;
use crate::params::Params;
use nalgebra::Vector2;

/// USV power (W) at ground velocity `velocity` in a current `water` (both m/s).
pub fn usv_power(params: &Params, velocity: &Vector2<f64>, water: &Vector2<f64>) -> f64 {
    params.alpha * (velocity - water).norm_squared()
}

/// Energy (J) of one slot that moves the USV from `from` to `to`: the slot's velocity is
/// `(to − from)/δ` and the current is taken at the slot's position `to`, as in (h111), at the
/// slot's start time `time`.
pub fn usv_slot_energy(
    params: &Params,
    current: &dyn CurrentField,
    from: &Vector2<f64>,
    to: &Vector2<f64>,
    time: f64,
) -> f64 {
    let velocity = (to - from) / params.slot;
    params.slot * usv_power(params, &velocity, &current.velocity_at(to, time))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::current::Current;

    #[test]
    fn drifting_with_the_current_is_free_and_fighting_it_costs() {
        let p = Params::default();
        let c = Current::Wave { vw_max: 1.0 };
        let b = Vector2::new(0.0, 0.0);
        let w = c.velocity_at(&b, 0.0);
        assert_eq!(usv_power(&p, &w, &w), 0.0);
        assert!((usv_power(&p, &Vector2::zeros(), &w) - 20.0 * (0.64 + 1.0)).abs() < 1e-12);
        // Upstream costs more than downstream at the same ground speed.
        let down = usv_power(&p, &(w.normalize() * 3.0), &w);
        let up = usv_power(&p, &(-w.normalize() * 3.0), &w);
        assert!(up > down);
    }
}
