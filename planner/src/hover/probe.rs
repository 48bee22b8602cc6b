//! The P6 probe of a hover plan (`docs/model.md` §21): P3's hover model (timeconstraint, A.III)
//! ignores the sensing beams' interference with the link, so P6 often needs a hover longer
//! than P3 planned. For each hover, the probe finds the fewest slots to add so that P6 alone,
//! on the USV's starting path, meets the budget. Hover selection scores its candidates with it
//! and P3 may plan with its lengths ([`super::plan::Prepared::probed`]); the stages start each
//! hover at its probed length ([`crate::mission`]).

use super::points::{HoverPlan, HoverPoint};
use crate::stage::hovering::HoverStage;
use models::{CurrentField, Scenario};
use nalgebra::Vector2;
use rayon::prelude::*;

/// Hover slots beyond the planned ones that the P6 probe tries one by one.
pub const PROBE_SLOTS: usize = 3;

/// Most hover slots beyond the planned ones that the P6 probe looks for (doubling from
/// [`PROBE_SLOTS`]): a hover that needs more costs several kJ of hovering and hardly ever
/// belongs to the cheapest plan, and P5 still decides it if that candidate is planned.
pub const PROBE_MAX_EXTRA: usize = 32;

/// The hover stage of point `e` of `hover`, `slots` long, with the USV from `usv_from` and the
/// stage's first slot at `start_time` (s); `params` has the hover's power headroom.
pub(crate) fn hover_stage<'a>(
    scenario: &'a Scenario,
    current: &'a dyn CurrentField,
    params: &'a models::Params,
    point: &HoverPoint,
    usv_from: Vector2<f64>,
    slots: usize,
    start_time: f64,
) -> HoverStage<'a> {
    HoverStage {
        params,
        current,
        obstacles: &scenario.obstacles,
        uav: point.position,
        usv_from,
        usv_to: point.usv_leave,
        slots,
        targets: point
            .targets
            .iter()
            .map(|&k| (k, scenario.targets[k], scenario.params.gamma_s_total()))
            .collect(),
        start_time,
    }
}

/// The offline hovers' parameters: `p_max` less the scenario's
/// [`Scenario::hover_power_headroom`], which leaves the in-loop replanner room for its link
/// margin and tracking errors, and the link's noise σ_h² raised by its fading reserve
/// [`Scenario::hover_link_reserve_db`], so that every hover slot closes the link with its
/// sensing while the link fades by that much (the plan is verified against the full `p_max`
/// and the nominal noise).
pub(crate) fn hover_params(scenario: &Scenario) -> models::Params {
    let p = &scenario.params;
    models::Params {
        p_max: p.p_max * (1.0 - scenario.hover_power_headroom()),
        noise_hover_dbm: p.noise_hover_dbm + scenario.hover_link_reserve_db(),
        ..p.clone()
    }
}

/// A hover plan's probed figure (J): P3's estimate plus the slots `extra` (a probe's, `None`
/// counting none) at hover power. The search and the mission rank candidates by it.
pub fn probed_figure(params: &models::Params, hover: &HoverPlan, extra: &[Option<usize>]) -> f64 {
    let found: usize = extra.iter().flatten().sum();
    hover.estimated_energy_j + found as f64 * params.slot * params.hover_power()
}

/// For each hover of `hover`, the fewest slots to add so that P6 alone, on the starting USV
/// path and without P7, meets the budget: 0 to [`PROBE_SLOTS`] one by one, then doubling up to
/// [`PROBE_MAX_EXTRA`] and bisecting between the last failure and the first success; `None`
/// when no length up to that passes (P5 then decides). The stages start each hover at that
/// length, or one slot shorter where P5 was seen to meet the budget there
/// (`shortened_by_p5`), and never shorten it, so these are lower bounds on the slots they
/// add; and P5, whose alternation only accepts steps that lower P6's excess, then meets the
/// budget at once.
///
/// The probe stops early, with fewer entries than hovers, once P3's estimate plus the slots
/// found so far at hover power reaches `stop_j` (J), and at the first `None` if
/// `stop_at_hopeless`: the candidate cannot come first then.
pub fn probe_extra_slots(
    scenario: &Scenario,
    current: &dyn CurrentField,
    hover: &HoverPlan,
    stop_j: f64,
    stop_at_hopeless: bool,
) -> Vec<Option<usize>> {
    resume_probe(scenario, current, hover, &[], stop_j, stop_at_hopeless)
}

/// [`probe_extra_slots`] with the first hovers' results `known` from an earlier, stopped
/// probe: the same result, without solving those hovers again.
pub(crate) fn resume_probe(
    scenario: &Scenario,
    current: &dyn CurrentField,
    hover: &HoverPlan,
    known: &[Option<usize>],
    stop_j: f64,
    stop_at_hopeless: bool,
) -> Vec<Option<usize>> {
    let p = &scenario.params;
    let starts = hover_start_times(scenario, hover);
    let least = |e: usize| probe_hover(scenario, current, &hover.points[e], starts[e]);
    // The hovers are independent: as many at a time as there are threads, the stop checks
    // then applied in order (a hover probed past the stop is the price of the parallelism).
    let threads = rayon::current_num_threads().max(1);
    let mut out: Vec<Option<usize>> = Vec::with_capacity(hover.points.len());
    let mut ahead: Vec<Option<usize>> = Vec::new();
    for e in 0..hover.points.len() {
        let k = match known.get(e) {
            Some(&k) => k,
            None => {
                if ahead.is_empty() {
                    let to = hover.points.len().min(e + threads);
                    ahead = (e..to).into_par_iter().map(least).collect();
                    ahead.reverse();
                }
                ahead.pop().expect("a window covers this hover")
            }
        };
        out.push(k);
        if k.is_none() && stop_at_hopeless {
            break;
        }
        if probed_figure(p, hover, &out) >= stop_j {
            break;
        }
    }
    out
}

/// Mission time (s) of each hover's first slot when every hover keeps its planned length (the
/// probe's assumption).
pub(crate) fn hover_start_times(scenario: &Scenario, hover: &HoverPlan) -> Vec<f64> {
    hover
        .hover_slot_ranges()
        .iter()
        .map(|&(first, _)| (first - 1) as f64 * scenario.params.slot)
        .collect()
}

/// The probe of one hover whose first slot is at `start_time` (s): the fewest slots to add so
/// that P6 alone meets the budget on a starting USV path ([`least_passing`]).
pub(crate) fn probe_hover(
    scenario: &Scenario,
    current: &dyn CurrentField,
    point: &HoverPoint,
    start_time: f64,
) -> Option<usize> {
    let params = hover_params(scenario);
    least_passing(|extra| {
        hover_stage(
            scenario,
            current,
            &params,
            point,
            point.usv_arrive,
            point.hover_slots + extra,
            start_time,
        )
        .probe_feasible()
        .unwrap_or(false)
    })
}

/// The least `k` in `0..=PROBE_MAX_EXTRA` with `pass(k)`, searched one by one up to
/// [`PROBE_SLOTS`], then by doubling and bisection (assuming `pass` is monotone there); `None`
/// when none passes.
pub(crate) fn least_passing(pass: impl Fn(usize) -> bool) -> Option<usize> {
    if let Some(k) = (0..=PROBE_SLOTS).find(|&k| pass(k)) {
        return Some(k);
    }
    let (mut fail, mut ok) = (PROBE_SLOTS, None);
    let mut k = PROBE_SLOTS + 1;
    while k <= PROBE_MAX_EXTRA {
        if pass(k) {
            ok = Some(k);
            break;
        }
        fail = k;
        k *= 2;
    }
    let mut ok = ok?;
    while ok - fail > 1 {
        let mid = (fail + ok) / 2;
        if pass(mid) {
            ok = mid;
        } else {
            fail = mid;
        }
    }
    Some(ok)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn least_passing_finds_the_threshold_of_a_monotone_test() {
        for t in 0..=PROBE_MAX_EXTRA {
            let calls = std::cell::Cell::new(0);
            let k = least_passing(|k| {
                calls.set(calls.get() + 1);
                k >= t
            });
            assert_eq!(k, Some(t));
            assert!(
                calls.get() <= PROBE_SLOTS + 1 + 2 * 8,
                "{t}: {} calls",
                calls.get()
            );
        }
        assert_eq!(least_passing(|_| false), None);
    }
}
