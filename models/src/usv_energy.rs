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

/// A lower bound (J) on the USV's energy (h111) over any path that moves it by `delta` (m) in
/// `duration` (s), whatever the current: `α T d(Δ/T)²`, with `d(u)` the distance from a
/// velocity `u` to the current's velocities (at least the larger of its distances to the disk
/// of [`CurrentField::max_speed`] and to [`CurrentField::velocity_box`]). Each slot costs
/// `α δ ‖u_n − w_n‖² ≥ α δ d(u_n)²`, `d²` is convex, and the slots' mean velocity is `Δ/T`.
/// 0 for a non-positive duration.
pub fn least_usv_energy(
    params: &Params,
    current: &dyn CurrentField,
    delta: &Vector2<f64>,
    duration: f64,
) -> f64 {
    if duration <= 0.0 {
        return 0.0;
    }
    let u = delta / duration;
    let to_disk = (u.norm() - current.max_speed()).max(0.0);
    let to_box = current.velocity_box().map_or(0.0, |(lo, hi)| {
        let below = (lo - u).sup(&Vector2::zeros());
        let above = (u - hi).sup(&Vector2::zeros());
        (below + above).norm()
    });
    let d = to_disk.max(to_box);
    params.alpha * duration * d * d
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

    #[test]
    fn no_path_costs_less_than_the_least_usv_energy() {
        let p = Params::default();
        for c in [
            Current::Wave { vw_max: 1.0 },
            Current::Wave { vw_max: -3.0 },
            Current::None,
        ] {
            for (i, delta) in [
                Vector2::new(120.0, 40.0),
                Vector2::new(-60.0, 10.0),
                Vector2::new(0.0, 0.0),
                Vector2::new(30.0, -200.0),
            ]
            .into_iter()
            .enumerate()
            {
                let slots = 10 + 7 * i;
                let bound = least_usv_energy(&p, &c, &delta, slots as f64 * p.slot);
                // Straight at constant speed, and zigzags around it.
                for wiggle in [0.0, 5.0, 20.0] {
                    let start = Vector2::new(17.0, 33.0);
                    let at = |n: usize| {
                        let s = n as f64 / slots as f64;
                        let side = if n % 2 == 1 && n < slots { wiggle } else { 0.0 };
                        let across = if delta.norm() > 0.0 {
                            Vector2::new(-delta.y, delta.x).normalize()
                        } else {
                            Vector2::new(1.0, 0.0)
                        };
                        start + delta * s + across * side
                    };
                    let spent: f64 = (1..=slots)
                        .map(|n| usv_slot_energy(&p, &c, &at(n - 1), &at(n), 0.0))
                        .sum();
                    assert!(
                        bound <= spent + 1e-9,
                        "{c:?} {delta:?} {wiggle}: {bound} > {spent}"
                    );
                }
            }
        }
        // Still water: exact for a constant velocity.
        let delta = Vector2::new(30.0, 40.0);
        let t = 10.0;
        let exact = p.alpha * t * (delta / t).norm_squared();
        assert!((least_usv_energy(&p, &Current::None, &delta, t) - exact).abs() < 1e-9);
        // The wave field never stops: holding still costs at least α (0.77 vw)² per second.
        let hold = least_usv_energy(&p, &Current::Wave { vw_max: 1.0 }, &Vector2::zeros(), t);
        assert!((hold - p.alpha * t * 0.77f64.powi(2)).abs() < 1e-9);
    }
}
