//! The sensing schedule `r_k[n]` of a hover and the per-slot split of each target's cumulative
//! requirement (p0-9), the combinatorial half of (P6).
//!
//! With the paper's array the steering vector depends only on the distance from the UAV
//! (`docs/model.md` §3, §19), so two targets at (nearly) the same distance cannot both reach a
//! sensing SINR above 1 in one slot: they must be sensed in different slots. Targets whose steering
//! vectors correlate above [`MAX_TARGET_CORRELATION`] conflict; a greedy colouring of the
//! conflict graph gives groups that may share a slot, and each group gets a share of the hover's
//! slots (at least one), preferring the slots where the USV's steering vector is least correlated
//! with the group's (sensing beams must keep away from the USV's elevation, `docs/model.md` §20).
//! A target alone in its group is alone in its slots, where P6's least power is affine in the
//! SINR requirement ([`super::beams::single_target_power`]): its requirement is split so that
//! every slot that senses it radiates the same power, the least common level that delivers it.
//! That split minimizes the largest slot power, so it meets `p_max` whenever any split does,
//! and it leaves each slot the same headroom for the in-loop replanner. (Filling the cheapest
//! slots up to `p_max` instead radiates least, but by a few joules per hover, and left the
//! in-loop replanner no room in the full slot: in a 200-run Monte Carlo study 6 runs fell
//! short on a target, none with the common level.) Targets that share slots go to their
//! cheapest slots first, by the zero-forcing estimate of the power a unit of SINR costs, within
//! a share of each slot's budget (a greedy split; P6 then solves each slot exactly).
//!
//! A hover with more conflict groups than slots cannot be scheduled: the caller lengthens it.

use super::beams::{ScheduledTarget, single_target_power};
use models::Params;
use models::array::{CVector, inner, steering};
use models::channel::{at_altitude, on_water};
use nalgebra::Vector2;

/// Steering correlation `|a_iᴴ a_j|² / M²` above which two targets may not share a slot.
pub const MAX_TARGET_CORRELATION: f64 = 0.5;

/// Fraction of a slot's leftover power (after communication) the split plans to spend on
/// sensing; the rest absorbs the coupling between beams that the estimate ignores.
pub const BUDGET_SHARE: f64 = 0.7;

/// Smallest share of a target's requirement worth scheduling in a slot.
pub const MIN_SHARE: f64 = 0.02;

/// The hover is too short for its targets.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{groups} groups of mutually inseparable targets need at least {groups} hover slots, {slots} given"
)]
pub struct NeedMoreSlots {
    /// Conflict groups (slots needed).
    pub groups: usize,
    /// Slots available.
    pub slots: usize,
}

/// The power level `L` at which slots of affine power `slope · γ + intercept` deliver `need` in
/// total: `Σ max(0, (L − intercept) / slope) = need` (slots below `L` sense, the others do not).
fn common_level(affine: &[(f64, f64)], need: f64) -> f64 {
    let mut by_intercept: Vec<(f64, f64)> = affine.to_vec();
    by_intercept.sort_by(|a, b| a.1.total_cmp(&b.1));
    // With the j cheapest intercepts sensing: L = (need + Σ c/s) / Σ 1/s, valid below the next.
    let (mut inv, mut weighted) = (0.0, 0.0);
    let mut level = f64::INFINITY;
    for (j, &(slope, intercept)) in by_intercept.iter().enumerate() {
        inv += 1.0 / slope;
        weighted += intercept / slope;
        level = (need + weighted) / inv;
        if by_intercept.get(j + 1).is_none_or(|next| level <= next.1) {
            break;
        }
    }
    level
}

fn correlation(a: &CVector, b: &CVector) -> f64 {
    inner(a, b).norm_sqr() / (a.norm_squared() * b.norm_squared())
}

/// Schedules `targets` (index, position, remaining requirement) over the hover slots whose USV
/// positions are `usv` (one per slot). Returns, per slot, the targets sensed and their per-slot
/// SINR targets.
pub fn schedule(
    params: &Params,
    hover: &Vector2<f64>,
    usv: &[Vector2<f64>],
    targets: &[(usize, Vector2<f64>, f64)],
) -> Result<Vec<Vec<ScheduledTarget>>, NeedMoreSlots> {
    let slots = usv.len();
    let mut out = vec![Vec::new(); slots];
    let active: Vec<&(usize, Vector2<f64>, f64)> = targets.iter().filter(|t| t.2 > 0.0).collect();
    if active.is_empty() {
        return Ok(out);
    }
    let uav = at_altitude(params, hover);
    let steer = |p: &Vector2<f64>| steering(params.array, params.antennas, &uav, &on_water(p));
    let a: Vec<CVector> = active.iter().map(|t| steer(&t.1)).collect();
    let au: Vec<CVector> = usv.iter().map(steer).collect();
    // Greedy colouring, most-conflicted first.
    let k = active.len();
    let conflict =
        |i: usize, j: usize| i != j && correlation(&a[i], &a[j]) > MAX_TARGET_CORRELATION;
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by_key(|&i| std::cmp::Reverse((0..k).filter(|&j| conflict(i, j)).count()));
    let mut color = vec![usize::MAX; k];
    let mut groups = 0;
    for &i in &order {
        let c = (0..)
            .find(|c| !(0..k).any(|j| color[j] == *c && conflict(i, j)))
            .unwrap_or(0);
        color[i] = c;
        groups = groups.max(c + 1);
    }
    if groups > slots {
        return Err(NeedMoreSlots { groups, slots });
    }
    // Cost of a group in a slot: its worst correlation with the USV there.
    let cost = |g: usize, n: usize| {
        (0..k)
            .filter(|&i| color[i] == g)
            .map(|i| correlation(&a[i], &au[n]))
            .fold(0.0, f64::max)
    };
    // Demand of a group: the zero-forcing energy (W·slots) its targets need at their best slot.
    let uav3 = at_altitude(params, hover);
    let gain: Vec<f64> = active
        .iter()
        .map(|t| {
            models::signal::mrt_sensing_snr(params, 1.0, models::signal::distance(&uav3, &t.1))
        })
        .collect();
    let unit_cost =
        |i: usize, n: usize| 1.0 / (gain[i] * (1.0 - correlation(&a[i], &au[n])).max(1e-9));
    let demand: Vec<f64> = (0..groups)
        .map(|g| {
            (0..k)
                .filter(|&i| color[i] == g)
                .map(|i| {
                    active[i].2
                        * (0..slots)
                            .map(|n| unit_cost(i, n))
                            .fold(f64::INFINITY, f64::min)
                })
                .sum()
        })
        .collect();
    let mut owner = vec![usize::MAX; slots];
    let mut count = vec![0usize; groups];
    // Every group first takes its best free slot; then each remaining slot goes to the group
    // with the most demand per slot it would then have (highest averages), as its cheapest
    // free slot.
    for _ in 0..slots {
        let g = match (0..groups).find(|&g| count[g] == 0) {
            Some(g) => g,
            None => (0..groups)
                .max_by(|&x, &y| {
                    (demand[x] / (count[x] + 1) as f64)
                        .total_cmp(&(demand[y] / (count[y] + 1) as f64))
                })
                .unwrap_or(0),
        };
        let n = (0..slots)
            .filter(|&n| owner[n] == usize::MAX)
            .min_by(|&x, &y| cost(g, x).total_cmp(&cost(g, y)))
            .expect("a free slot remains");
        owner[n] = g;
        count[g] += 1;
    }
    // Split each target's requirement over its group's slots, cheapest first: the zero-forcing
    // cost of a unit of SINR in slot n is 1 / (G_k (1 − ρ_kn)); each slot's budget is what p_max
    // leaves after the least communication power there (a margin kept for the beams' coupling).
    let mut budget: Vec<f64> = usv
        .iter()
        .map(|b| {
            let d = models::signal::distance(&uav3, b);
            (params.p_max - models::thresholds::comm_power_for_distance(params, d)) * BUDGET_SHARE
        })
        .collect();
    // Targets with the fewest cheap slots first.
    let mut by_need: Vec<usize> = (0..k).collect();
    by_need.sort_by(|&x, &y| {
        let cx = (0..slots)
            .filter(|&n| owner[n] == color[x])
            .map(|n| unit_cost(x, n))
            .fold(f64::INFINITY, f64::min);
        let cy = (0..slots)
            .filter(|&n| owner[n] == color[y])
            .map(|n| unit_cost(y, n))
            .fold(f64::INFINITY, f64::min);
        (active[y].2 * cy).total_cmp(&(active[x].2 * cx))
    });
    for &i in &by_need {
        let t = active[i];
        let mut mine: Vec<usize> = (0..slots).filter(|&n| owner[n] == color[i]).collect();
        let mut left = t.2;
        let mut share = vec![0.0; slots];
        if (0..k).filter(|&j| color[j] == color[i]).count() == 1 {
            // Alone in its slots: each slot's least power is affine in the target's share
            // (beams::single_target_power), so the split is exact: every slot that senses it
            // is brought to one common power level, the least that delivers the requirement.
            // That minimizes the largest slot power, so it meets the budget whenever any split
            // does (the probe's question), leaves every slot the same headroom for the in-loop
            // replanner, and otherwise minimizes the largest excess.
            let affine: Vec<(f64, f64)> = mine
                .iter()
                .map(|&n| single_target_power(params, &uav, &usv[n], &t.1))
                .collect();
            // (A relative 1e-9 more, so that rounding never leaves the requirement a hair
            // short in the verifier's margins.)
            let level = common_level(&affine, left * (1.0 + 1e-9));
            for (&n, &(slope, comm)) in mine.iter().zip(&affine) {
                share[n] = ((level - comm) / slope).max(0.0);
            }
            left = 0.0;
        } else {
            mine.sort_by(|&x, &y| unit_cost(i, x).total_cmp(&unit_cost(i, y)));
            for &n in &mine {
                if left <= 0.0 {
                    break;
                }
                let afford = (budget[n].max(0.0) / unit_cost(i, n)).min(left);
                if afford > MIN_SHARE * t.2 {
                    share[n] += afford;
                    budget[n] -= afford * unit_cost(i, n);
                    left -= afford;
                }
            }
        }
        if left > 0.0 {
            // Over every budget: spread the rest evenly (P6's feasibility phase takes it from
            // there, and the hover may be lengthened).
            for &n in &mine {
                share[n] += left / mine.len() as f64;
            }
        }
        for n in 0..slots {
            if share[n] > 0.0 {
                out[n].push(ScheduledTarget {
                    index: t.0,
                    position: t.1,
                    sinr: share[n],
                });
            }
        }
    }
    for slot in &mut out {
        slot.sort_by_key(|t| t.index);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The per-slot SINR targets of target `i`, summed over the hover.
    fn requirement_given(s: &[Vec<ScheduledTarget>], i: usize) -> f64 {
        s.iter()
            .flatten()
            .filter(|x| x.index == i)
            .map(|x| x.sinr)
            .sum()
    }

    #[test]
    fn equidistant_targets_are_time_shared() {
        // Four targets 80 m from the hover point: identical steering vectors (docs/model.md §19).
        let p = Params::default();
        let q = Vector2::new(150.0, 150.0);
        let t: Vec<(usize, Vector2<f64>, f64)> =
            [(80.0, 0.0), (-80.0, 0.0), (0.0, 80.0), (0.0, -80.0)]
                .iter()
                .enumerate()
                .map(|(i, (dx, dy))| (i, q + Vector2::new(*dx, *dy), 15.85))
                .collect();
        let usv = vec![q + Vector2::new(5.0, 0.0); 6];
        assert_eq!(
            schedule(&p, &q, &usv[..3], &t),
            Err(NeedMoreSlots {
                groups: 4,
                slots: 3
            })
        );
        let s = schedule(&p, &q, &usv, &t).unwrap();
        for slot in &s {
            assert!(slot.len() <= 1, "no two equidistant targets share a slot");
        }
        for i in 0..4 {
            let total = requirement_given(&s, i);
            assert!(
                (15.85..15.85 * (1.0 + 1e-8)).contains(&total),
                "target {i} gets its whole requirement"
            );
        }
    }

    #[test]
    fn a_lone_target_is_split_to_one_power_level_the_least_largest_slot_power() {
        // One target over three slots whose USV positions make sensing cheap, middling and
        // dear.
        let p = Params::default();
        let q = Vector2::new(150.0, 150.0);
        let uav = at_altitude(&p, &q);
        let target = q + Vector2::new(0.0, 40.0);
        let usv = vec![
            q + Vector2::new(-60.0, 0.0),
            q + Vector2::new(30.0, 20.0),
            q + Vector2::new(15.0, 0.0),
        ];
        let power = |n: usize, sinr: f64| {
            let t = ScheduledTarget {
                index: 0,
                position: target,
                sinr,
            };
            let soft = super::super::beams::Budget::Soft { penalty: 1e3 };
            super::super::beams::solve_slot(&p, &uav, &usv[n], &[t], soft)
                .unwrap()
                .power
        };
        for need in [3.0, 20.0, 60.0, 400.0] {
            let s = schedule(&p, &q, &usv, &[(0, target, need)]).unwrap();
            let given = requirement_given(&s, 0);
            assert!(
                given >= need && given < need * (1.0 + 1e-8),
                "{given} for {need}"
            );
            let share = |n: usize| s[n].first().map_or(0.0, |t| t.sinr);
            let powers: Vec<f64> = (0..3).map(|n| power(n, share(n))).collect();
            let top = powers.iter().copied().fold(0.0, f64::max);
            // Every slot that senses is at one common level; an idle one needs more for its
            // link alone.
            let level = (0..3)
                .filter(|&n| share(n) > 0.0)
                .map(|n| powers[n])
                .fold(0.0, f64::max);
            for n in 0..3 {
                if share(n) > 0.0 {
                    assert!(
                        (powers[n] - level).abs() < 1e-9 * level,
                        "{need}: {powers:?}"
                    );
                } else {
                    assert!(powers[n] >= level * (1.0 - 1e-9), "{need}: {powers:?}");
                }
            }
            // No other split has a smaller largest slot power.
            for a in 0..=20 {
                for b in 0..=(20 - a) {
                    let split = [a as f64, b as f64, (20 - a - b) as f64].map(|x| x / 20.0 * need);
                    let other = (0..3).map(|n| power(n, split[n])).fold(0.0, f64::max);
                    assert!(other >= top - 1e-9 * top, "need {need}: {split:?}");
                }
            }
        }
    }

    #[test]
    fn separable_targets_may_share_a_slot() {
        let p = Params::default();
        let q = Vector2::new(0.0, 0.0);
        let t = vec![
            (0, Vector2::new(0.0, 0.0), 8.0),
            (1, Vector2::new(110.0, 0.0), 8.0),
        ];
        let usv = vec![Vector2::new(50.0, 0.0); 4];
        let s = schedule(&p, &q, &usv, &t).unwrap();
        // One group: both may share a slot; each gets its whole requirement, cheapest slots first.
        assert!(s.iter().any(|slot| slot.len() == 2));
        for i in 0..2 {
            assert!((requirement_given(&s, i) - 8.0).abs() < 1e-9);
        }
    }
}
