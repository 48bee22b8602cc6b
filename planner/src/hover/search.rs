//! The proposed method's search over hover plans (Section III). A hover plan is a partition of
//! the targets into hover points (each within Z targets and within the sensing reach of its
//! point), their visiting order, each point's freedom in P3 (held at its start, within
//! `near_above` m of it, or free) and whether P3 plans the hover lengths that P6 needs
//! ([`super::plan::Prepared::probed`]). [`candidates`] runs five steps, one module each:
//!
//! 1. **Family** (`family`): every clustering of Algorithm 1 at every cluster count and
//!    capacity up to Z, and one hover point per target, each in a quick Bi-TSPN order.
//! 2. **Screen** (`screen`): a cheap estimate of each clustering's plan, P3's starting point
//!    plus the hover slots the P6 probe adds there, also under the tightest stand-off cap.
//! 3. **Refine** (`refine`): P3 for one hover point per target and the best-screened
//!    clusterings, each structure also under every stand-off cap that binds; every result
//!    probed.
//! 4. **Aside** (`aside`): where a held clustering comes near the least complete figure, the
//!    clusterings of every smaller Z too; where one competes, free structures with single
//!    targets sensed aside, from it and its redrawn neighbours.
//! 5. **Again** (`again`): P3 again with P6's hover lengths at its solution, for the best
//!    candidates whose probe adds slots.
//!
//! Each step's module says what it does and why. The structures and jobs of steps 3 and 4 are
//! in `structure`, what the steps produce and compare (candidates, their keys and figures) in
//! `candidate`, what they all read in `context`. The tuned numbers are the fields of
//! [`SearchOptions`] (a scenario's `[planner.search]` table; `docs/planner.md` says what each
//! trades).
//!
//! [`crate::mission::plan`] then ranks the refined candidates by their figures, plans their
//! stages and keeps the cheapest plan. Every choice is a function of the scenario and its
//! options alone (fixed seeds, fixed margins, results collected in order), so the plan does not
//! depend on the number of threads.

mod again;
mod aside;
mod candidate;
mod context;
mod family;
mod refine;
mod screen;
mod structure;

pub use candidate::Candidate;

use super::plan::HoverOptions;
use super::points::HoverPlan;
use super::refine::RefineError;
use crate::progress::{Progress, Silent};
use candidate::{CandidateKey, Refinement};
use context::Context;
use family::Family;
use models::{CurrentField, Scenario, SearchOptions};
use screen::Screen;
use std::time::Instant;

/// [`candidates`] of `scenario` with the default hover options, its own search options and no
/// progress: what the unit tests of the steps and of the mission search.
#[cfg(test)]
pub(crate) fn scenario_candidates(scenario: &Scenario) -> Vec<Candidate> {
    candidates(
        scenario,
        &scenario.current,
        &HoverOptions::default(),
        &scenario.planner.options.search,
        &Silent,
    )
    .unwrap()
}

/// The candidates of the proposed method (the five steps of the module documentation), P3
/// refined, in increasing order of P3's estimate; duplicates removed. Each step is reported to
/// `progress` as a phase.
pub fn candidates(
    scenario: &Scenario,
    current: &(dyn CurrentField + Sync),
    options: &HoverOptions,
    search: &SearchOptions,
    progress: &dyn Progress,
) -> Result<Vec<Candidate>, RefineError> {
    let z_max = scenario.params.z_max;
    let started = Instant::now();
    let family = Family::new(scenario, current, options, progress);
    let ordered = Instant::now();
    let cx = Context {
        scenario,
        current,
        options,
        search,
        progress,
        started,
        clustered: family.clustered,
    };
    let screen = Screen::new(&cx, &family);
    let chosen = refine::chosen(search, &family.clusterings, &screen, z_max);
    let tighter = aside::tighter(search, &family.clusterings, &screen, z_max);
    let mut pool = family.clusterings;
    let orders = refine::full_orders(&cx, &pool, &chosen);
    let mut jobs = refine::jobs(&cx, &pool, &chosen, true);
    let mut refined = refine::refine_probed(
        &cx,
        &pool,
        &jobs,
        &orders,
        "P3 refinement of the candidates",
        "P6 probes of the held and near candidates",
    );
    aside::refine_tighter(&cx, &pool, &chosen, &tighter, &mut jobs, &mut refined);
    aside::refine_aside(&cx, &mut pool, &jobs, &tighter, &mut refined);
    let again = again::refine_again(&cx, &refined);
    let refined: Vec<Refinement> = refined.into_iter().flatten().chain(again).collect();
    let refined_at = Instant::now();
    let mut seen: Vec<CandidateKey> = Vec::new();
    let mut out = Vec::new();
    let mut first_error = None;
    for Refinement { key, result, .. } in refined {
        if seen.contains(&key) {
            continue;
        }
        seen.push(key);
        match result {
            Ok(mut c) => {
                let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
                c.hover.timing_ms.cluster = ms(started, cx.clustered);
                c.hover.timing_ms.order = ms(cx.clustered, ordered);
                c.hover.timing_ms.refine = ms(ordered, refined_at);
                out.push(c);
            }
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    out.sort_by(|a, b| {
        a.hover
            .estimated_energy_j
            .total_cmp(&b.hover.estimated_energy_j)
    });
    match (out.is_empty(), first_error) {
        (true, Some(e)) => Err(e),
        (true, None) => Err(RefineError::Infeasible("no candidate hover plan".into())),
        _ => Ok(out),
    }
}

/// Hover-point selection of the proposed method (Section III) on a scenario: `select` with
/// the scenario's current.
pub fn plan_hover(scenario: &Scenario, options: &HoverOptions) -> Result<HoverPlan, RefineError> {
    select(scenario, &scenario.current, options)
}

/// The candidate of least P3 estimate χ_Δ (hover selection alone; the full planner compares
/// the candidates' complete plans instead, see [`crate::mission::plan`]).
pub fn select(
    scenario: &Scenario,
    current: &(dyn CurrentField + Sync),
    options: &HoverOptions,
) -> Result<HoverPlan, RefineError> {
    let list = candidates(
        scenario,
        current,
        options,
        &scenario.planner.options.search,
        &Silent,
    )?;
    Ok(list
        .into_iter()
        .min_by(|a, b| {
            a.hover
                .estimated_energy_j
                .total_cmp(&b.hover.estimated_energy_j)
        })
        .map(|c| {
            let mut hover = c.hover;
            hover.order = hover.order.with_bound();
            hover
        })
        .expect("candidates returns at least one"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hover::plan::{check_hover_plan, slots};
    use models::channel::at_altitude;
    use models::signal::{distance, mrt_sensing_snr};
    use nalgebra::Vector2;

    fn plan(name: &str) -> (Scenario, HoverPlan) {
        let s = scenarios::builtin(name).unwrap().scenario;
        let h = plan_hover(&s, &HoverOptions::default()).unwrap();
        (s, h)
    }

    #[test]
    fn builtin_hover_plans_satisfy_their_constraints() {
        for name in ["paper-default", "wave3", "wave-3", "gs5", "pmax15", "k32"] {
            let (s, h) = plan(name);
            let bad = check_hover_plan(&s, &h);
            assert!(bad.is_empty(), "{name}: {bad:?}");
            assert!(h.points.len() >= s.targets.len().div_ceil(s.params.z_max));
            eprintln!(
                "{name}: E={} slots={} energy={:.1} kJ iters={} {:?} ms={:?}",
                h.points.len(),
                h.total_slots(),
                h.estimated_energy_j / 1e3,
                h.refine.iterations,
                h.refine.stop,
                h.timing_ms
            );
        }
    }

    #[test]
    fn the_objective_never_increases_across_sca_iterations() {
        for name in ["paper-default", "wave-3", "k56"] {
            let (_, h) = plan(name);
            let hist = &h.refine.objective_history;
            assert!(hist.len() >= 2, "{name}: at least one step");
            for w in hist.windows(2) {
                assert!(w[1] <= w[0] + 1e-9 * w[0], "{name}: {hist:?}");
            }
            assert!(
                hist.last().unwrap() < &hist[0],
                "{name}: refinement improves on the start"
            );
        }
    }

    #[test]
    fn a_single_target_hovers_ceil_of_total_over_per_slot_snr() {
        for (target, beta) in [
            ([150.0, 150.0], 11.79),
            ([40.0, 260.0], 11.79),
            ([90.0, 200.0], 14.8),
        ] {
            let mut s = scenarios::builtin("paper-default").unwrap().scenario;
            s.targets = vec![Vector2::new(target[0], target[1])];
            s.params.beta_dbm = beta;
            let h = plan_hover(&s, &HoverOptions::default()).unwrap();
            assert!(check_hover_plan(&s, &h).is_empty());
            assert_eq!(h.points.len(), 1);
            let hp = &h.points[0];
            let d = distance(&at_altitude(&s.params, &hp.position), &s.targets[0]);
            let gamma = mrt_sensing_snr(&s.params, s.params.p_sense, d);
            let want = (s.params.gamma_s_total() / gamma).ceil().max(1.0) as usize;
            // P3 may hover longer than sensing needs (to let the USV sail during the hover);
            // then its time, rounded up to whole slots, decides.
            let p3 = slots(h.refined.hover_time[0], s.params.slot);
            assert_eq!(
                hp.hover_slots,
                want.max(p3),
                "target {target:?}, beta {beta}: γ = {gamma}, P3 {} s",
                h.refined.hover_time[0]
            );
        }
    }
}
