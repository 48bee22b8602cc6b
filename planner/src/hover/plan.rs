//! The hover plan: clusters (Algorithm 1) → order (Bi-TSPN) → refinement (P3), with the
//! durations rounded up to whole slots and every constraint re-checked with the models.

use super::cluster::{ClusterOptions, Clustering};
use super::order::{Order, OrderOptions, order};
use super::points::{HoverPlan, HoverPoint, HoverTiming};
use super::refine::{
    MAX_ITERATIONS, RefineError, RefineInput, Refined, STANDOFF_BAND, initial_point, refine_capped,
    separated_start, separations_for, timed_initial_point,
};
use super::standoff::{link_reserve, standoff_radius};
use models::channel::at_altitude;
use models::signal::{distance, mrt_comm_snr, mrt_sensing_snr, rate};
use models::thresholds::sensing_distance_for;
use models::{CurrentField, Scenario};
use nalgebra::Vector2;
use std::time::Instant;

/// Options of hover-point selection.
#[derive(Debug, Clone, Copy, Default)]
pub struct HoverOptions {
    /// Clustering options.
    pub cluster: ClusterOptions,
    /// Cost-matrix options.
    pub order: OrderOptions,
    /// The hover points stay where the clustering puts them (the baselines, whose UAV path is
    /// given: above the targets, or at the centroids); P3 then only allocates time and places
    /// the USV's stage end points.
    pub fixed_hover: bool,
}

/// Rounds a duration up to whole slots (at least one), forgiving the solver's last digits
/// (1e-3 of a slot); callers re-check the constraints at the rounded value.
pub(crate) fn slots(t: f64, slot: f64) -> usize {
    ((t / slot) - 1e-3).ceil().max(1.0) as usize
}

/// A clustering in visiting order with everything P3 needs, before P3 runs.
#[derive(Debug, Clone)]
pub struct Prepared {
    clustering: Clustering,
    ord: Order,
    separation: Vec<Option<f64>>,
    start_hover: Vec<Vector2<f64>>,
    standoff: Vec<f64>,
    /// Cluster indices in visiting order.
    visiting: Vec<usize>,
    /// Keep the hover points at their starts (P3 only allocates time and places the USV).
    hold: bool,
    /// Keep each hover point within this distance (m) of its start.
    radius: Option<f64>,
    /// Largest stand-off radius (m) the rule may choose ([`Prepared::standoff_capped`]).
    standoff_cap: Option<f64>,
    /// P3's warm start.
    warm: Option<Refined>,
    /// Least hover times (s), or empty.
    min_hover: Vec<f64>,
    /// Sensing time (s) per hover point at its start (timeconstraint).
    sensing: Vec<f64>,
    t0: Instant,
    t1: Instant,
    t2: Instant,
}

impl Prepared {
    /// The same candidate with the hover points held at their starts.
    pub fn held(mut self) -> Self {
        self.hold = true;
        self
    }

    /// The same candidate with the hover points free again (undoes [`Prepared::held`]).
    pub fn unheld(mut self) -> Self {
        self.hold = false;
        self
    }

    /// The same candidate with each hover point kept within `radius` (m) of its start.
    pub fn within(mut self, radius: f64) -> Self {
        self.radius = Some(radius);
        self
    }

    /// The same candidate with every stand-off radius at most `cap` (m), now and whenever the
    /// radii are recomputed (P3's start again).
    pub fn standoff_capped(mut self, cap: f64) -> Self {
        self.standoff_cap = Some(cap);
        for r in &mut self.standoff {
            *r = r.min(cap);
        }
        self.warm = None;
        self
    }

    /// The stand-off cap of [`Prepared::standoff_capped`], if any.
    pub fn standoff_cap(&self) -> Option<f64> {
        self.standoff_cap
    }

    /// A rough energy (J) of the plan, before P3's start: the order's cost (eq. (cost), flying
    /// between the starts) plus every hover's sensing time, at least a slot, at hover power.
    pub fn rough_energy(&self, p: &models::Params) -> f64 {
        let hover: f64 = self.sensing.iter().map(|t| t.max(p.slot)).sum();
        self.ord.cost_total + hover * p.hover_power()
    }

    /// The same candidate with P3 started at `x` (a solution of the held candidate: feasible
    /// for any radius).
    pub fn warm(mut self, x: Refined) -> Self {
        self.warm = Some(x);
        self
    }

    /// [`Prepared::probed`] when the scenario chooses it
    /// ([`models::PlannerChoices::probed_hover_lengths`]), else the same candidate.
    pub fn probed_if_chosen(
        self,
        scenario: &Scenario,
        current: &dyn CurrentField,
        options: &HoverOptions,
    ) -> Result<Self, RefineError> {
        if scenario.planner.probed_hover_lengths {
            self.probed(scenario, current, options)
        } else {
            Ok(self)
        }
    }

    /// The same candidate with P3's least hover times set to what the stages' P6 probe finds
    /// at P3's start (`probed_hover_times`), the stand-off radii recomputed for those times,
    /// and P3 started on the circles of those radii.
    ///
    /// Why: P3's hover model (timeconstraint, A.II) ignores the beams' interference, and P6
    /// often needs a longer hover than P3 plans (`docs/model.md` §21): on `paper-default` every
    /// hover took two slots where P3 planned one. Planned with the hover lengths the stages
    /// will fly, P3 times the legs and places the USV for them (measured: 0.9-2.5 kJ lower on
    /// each of 11 `paper-default` layouts, 3.2% in sum, and its estimate then within 1.5% of
    /// the plan).
    pub fn probed(
        mut self,
        scenario: &Scenario,
        current: &dyn CurrentField,
        options: &HoverOptions,
    ) -> Result<Self, RefineError> {
        let x0 = initial_point(&refine_input(scenario, current, options, &self))?;
        let least = probed_hover_times(scenario, current, &self, &x0);
        let standoff = standoff_radii(scenario, &self, &self.start_hover, &least);
        self.min_hover = least;
        if standoff != self.standoff {
            self.standoff = standoff;
            self.warm = Some(initial_point(&refine_input(
                scenario, current, options, &self,
            ))?);
        } else {
            let mut x0 = x0;
            for (t, m) in x0.hover_time.iter_mut().zip(&self.min_hover) {
                *t = t.max(*m);
            }
            self.warm = Some(x0);
        }
        Ok(self)
    }

    /// The same candidate with P3's least hover times `least` (s) and the stand-off radii
    /// `standoff`, started at `x` (a P3 solution at those radii) with its hover times raised to
    /// `least`.
    pub fn again_with(mut self, least: Vec<f64>, standoff: Vec<f64>, mut x: Refined) -> Self {
        for (t, m) in x.hover_time.iter_mut().zip(&least) {
            *t = t.max(*m);
        }
        self.min_hover = least;
        self.standoff = standoff;
        self.warm = Some(x);
        self
    }

    /// The stand-off radii (m) P3 keeps the USV near, per hover point in visiting order.
    pub fn standoff(&self) -> &[f64] {
        &self.standoff
    }

    /// Whether a stand-off cap of `cap` m ([`Prepared::standoff_capped`]) binds: one of the
    /// stand-off radii is wider.
    pub fn cap_binds(&self, cap: f64) -> bool {
        self.standoff.iter().any(|&r| r > cap)
    }

    /// The same candidate with other stand-off radii (and no warm start).
    pub fn with_standoff(mut self, standoff: Vec<f64>) -> Self {
        self.standoff = standoff;
        self.warm = None;
        self
    }

    /// The radius set by [`Prepared::within`].
    pub fn radius(&self) -> Option<f64> {
        self.radius
    }

    /// Whether the hover points are held at their starts.
    pub fn is_held(&self) -> bool {
        self.hold
    }

    /// Clusters (hover points).
    pub fn hover_points(&self) -> usize {
        self.visiting.len()
    }

    /// The visiting sequence of the order (node indices).
    pub fn sequence(&self) -> &[usize] {
        &self.ord.sequence
    }

    /// The clustering it was prepared from.
    pub fn into_clustering(self) -> Clustering {
        self.clustering
    }

    /// The target sets of the hover points in visiting order.
    pub fn visiting_targets(&self) -> Vec<Vec<usize>> {
        self.visiting
            .iter()
            .map(|&c| self.clustering.clusters[c].targets.clone())
            .collect()
    }

    /// Hover points where the USV waits under the UAV.
    pub fn separation_used(&self) -> usize {
        self.separation.iter().filter(|s| s.is_some()).count()
    }
}

/// P3's input for a prepared clustering.
fn refine_input<'a>(
    scenario: &'a Scenario,
    current: &'a dyn CurrentField,
    options: &HoverOptions,
    prepared: &'a Prepared,
) -> RefineInput<'a> {
    let visiting: Vec<_> = prepared
        .visiting
        .iter()
        .map(|&c| &prepared.clustering.clusters[c])
        .collect();
    RefineInput {
        params: &scenario.params,
        current,
        obstacles: &scenario.obstacles,
        targets: &scenario.targets,
        start: scenario.start,
        end: scenario.end,
        clusters: visiting,
        order_options: options.order,
        standoff: prepared.standoff.clone(),
        link_reserve: link_reserve(scenario),
        separation: prepared.separation.clone(),
        start_hover: prepared.start_hover.clone(),
        fixed_hover: options.fixed_hover || prepared.hold,
        hover_radius: prepared.radius,
        warm_start: prepared.warm.clone(),
        min_hover_time: prepared.min_hover.clone(),
    }
}

/// The direction from hover point `e` of `points` back towards the previous one (or the start):
/// where the USV waits by default.
fn usv_direction(scenario: &Scenario, points: &[Vector2<f64>], e: usize) -> Vector2<f64> {
    let prev = if e == 0 {
        scenario.start
    } else {
        points[e - 1]
    };
    let d = prev - points[e];
    if d.norm() > 1e-9 {
        d / d.norm()
    } else {
        Vector2::new(-1.0, 0.0)
    }
}

/// The targets of the `e`-th hover point in visiting order.
fn visited_targets(scenario: &Scenario, prepared: &Prepared, e: usize) -> Vec<Vector2<f64>> {
    prepared.clustering.clusters[prepared.visiting[e]]
        .targets
        .iter()
        .map(|&k| scenario.targets[k])
        .collect()
}

/// Stand-off radii (m) of the hover points `points` with hover times `times`; zero where the
/// USV waits under the UAV (a separation is set).
fn standoff_radii(
    scenario: &Scenario,
    prepared: &Prepared,
    points: &[Vector2<f64>],
    times: &[f64],
) -> Vec<f64> {
    (0..prepared.visiting.len())
        .map(|e| {
            if prepared.separation[e].is_some() {
                return 0.0;
            }
            let targets = visited_targets(scenario, prepared, e);
            let dir = usv_direction(scenario, points, e);
            let reserve = link_reserve(scenario);
            let r = standoff_radius(
                &scenario.params,
                &points[e],
                &targets,
                times[e],
                &dir,
                reserve,
            );
            prepared.standoff_cap.map_or(r, |cap| r.min(cap))
        })
        .collect()
}

/// Orders a clustering (Bi-TSPN with `options.order`) and sets up P3's start
/// ([`prepare_ordered`]).
pub fn prepare(
    scenario: &Scenario,
    current: &dyn CurrentField,
    options: &HoverOptions,
    clustering: Clustering,
    separate: bool,
    t0: Instant,
) -> Prepared {
    let t1 = Instant::now();
    let ord = order_of(scenario, current, options, &clustering);
    prepare_ordered(
        scenario, current, options, clustering, ord, separate, t0, t1,
    )
}

/// The Bi-TSPN order (with `options.order`) of a clustering's centroids between the
/// scenario's start and end.
pub fn order_of(
    scenario: &Scenario,
    current: &dyn CurrentField,
    options: &HoverOptions,
    clustering: &Clustering,
) -> Order {
    let centroids: Vec<Vector2<f64>> = clustering.clusters.iter().map(|c| c.centroid).collect();
    order(
        &scenario.params,
        current,
        &scenario.start,
        &centroids,
        &scenario.end,
        &options.order,
    )
}

/// Sets up P3's start for a clustering in the order `ord` (of its centroids, from
/// [`order_of`]): where `separate` and the reach allow it, each hover point of a single target
/// starts at least [`super::refine::SEPARATION`] from its target with the USV under the UAV
/// (a cluster's points stay at their centroids: measured on horizontal `paper-default`, a
/// 3-target cluster separated too parks the USV under the UAV and plans 45.8 kJ where its
/// centroid start plans 36.7); otherwise the USV keeps a stand-off radius (see `standoff`). `t0` and `t1` are when the clustering and the
/// order started (for the timings).
pub fn prepare_ordered(
    scenario: &Scenario,
    current: &dyn CurrentField,
    options: &HoverOptions,
    clustering: Clustering,
    ord: Order,
    separate: bool,
    t0: Instant,
    t1: Instant,
) -> Prepared {
    let p = &scenario.params;
    let centroids: Vec<Vector2<f64>> = clustering.clusters.iter().map(|c| c.centroid).collect();
    let t2 = Instant::now();
    let visiting: Vec<usize> = ord.sequence[1..ord.sequence.len() - 1]
        .iter()
        .map(|&node| node - 1)
        .collect();
    let centroids_in_order: Vec<Vector2<f64>> = visiting.iter().map(|&c| centroids[c]).collect();
    let mut separation = Vec::with_capacity(visiting.len());
    let mut start_hover = Vec::with_capacity(visiting.len());
    for (e, &ci) in visiting.iter().enumerate() {
        let c = &clustering.clusters[ci];
        let targets: Vec<Vector2<f64>> = c.targets.iter().map(|&k| scenario.targets[k]).collect();
        let prev = if e == 0 {
            scenario.start
        } else {
            centroids_in_order[e - 1]
        };
        let next = centroids_in_order
            .get(e + 1)
            .copied()
            .unwrap_or(scenario.end);
        let reach = super::cluster::reach(p, c.targets.len()).unwrap_or(0.0);
        let candidates = if separate && c.targets.len() == 1 {
            separations_for(reach)
        } else {
            Vec::new()
        };
        let start = candidates.into_iter().find_map(|sep| {
            separated_start(&targets, &c.centroid, sep, reach, &prev, &next).map(|q| (sep, q))
        });
        match start {
            Some((sep, q)) => {
                separation.push(Some(sep));
                start_hover.push(q);
            }
            None => {
                separation.push(None);
                start_hover.push(c.centroid);
            }
        }
    }
    let mut prepared = Prepared {
        clustering,
        ord,
        separation,
        start_hover,
        standoff: Vec::new(),
        visiting,
        hold: false,
        radius: None,
        standoff_cap: None,
        warm: None,
        min_hover: Vec::new(),
        sensing: Vec::new(),
        t0,
        t1,
        t2,
    };
    prepared.standoff = vec![0.0; prepared.visiting.len()];
    let times: Vec<f64> = {
        let input = refine_input(scenario, current, options, &prepared);
        (0..prepared.visiting.len())
            .map(|e| input.required_hover_time(e, &prepared.start_hover[e]))
            .collect()
    };
    prepared.standoff = standoff_radii(scenario, &prepared, &prepared.start_hover, &times);
    prepared.sensing = times;
    prepared
}

/// The hover time (s) each hover point of `x` needs by the P6 probe of the stages
/// ([`super::probe::probe_hover`]): its sensing time rounded up to slots plus the slots P6
/// alone needs beyond that on the USV's path from `x`'s arrival to departure point; the
/// rounded sensing time alone where no length up to the probe's limit passes.
fn probed_hover_times(
    scenario: &Scenario,
    current: &dyn CurrentField,
    prepared: &Prepared,
    x: &Refined,
) -> Vec<f64> {
    use rayon::prelude::*;
    let p = &scenario.params;
    let mut t = 0.0;
    let mut starts = Vec::with_capacity(x.hover.len());
    for e in 0..x.hover.len() {
        t += slots(x.flying_time[e], p.slot) as f64 * p.slot;
        starts.push(t);
        t += slots(x.hover_time[e], p.slot) as f64 * p.slot;
    }
    (0..x.hover.len())
        .into_par_iter()
        .map(|e| {
            let c = &prepared.clustering.clusters[prepared.visiting[e]];
            let point = HoverPoint {
                position: x.hover[e],
                centroid: c.centroid,
                targets: c.targets.clone(),
                hover_slots: slots(x.hover_time[e], p.slot),
                usv_arrive: x.usv_arrive[e],
                usv_leave: x.usv_leave[e],
            };
            let extra = super::probe::probe_hover(scenario, current, &point, starts[e]);
            (point.hover_slots + extra.unwrap_or(0)) as f64 * p.slot
        })
        .collect()
}

/// Runs P3 on a prepared clustering and rounds the durations to whole slots.
pub fn finish(
    scenario: &Scenario,
    current: &dyn CurrentField,
    options: &HoverOptions,
    prepared: Prepared,
) -> Result<HoverPlan, RefineError> {
    finish_capped(scenario, current, options, prepared, MAX_ITERATIONS)
}

/// [`finish`] with at most `max_iterations` SCA iterations per P3 run; below
/// [`MAX_ITERATIONS`] (a quick look), without the second run at the updated stand-off radii.
pub fn finish_capped(
    scenario: &Scenario,
    current: &dyn CurrentField,
    options: &HoverOptions,
    mut prepared: Prepared,
    max_iterations: usize,
) -> Result<HoverPlan, RefineError> {
    let refine = |input: &RefineInput<'_>| refine_capped(input, max_iterations);
    let (mut refined, mut report) = refine(&refine_input(scenario, current, options, &prepared))?;
    let again = standoff_radii(scenario, &prepared, &refined.hover, &refined.hover_time);
    // A capped run is a quick look (the screen): it keeps its first stand-off radii.
    if max_iterations >= MAX_ITERATIONS
        && again
            .iter()
            .zip(&prepared.standoff)
            .any(|(a, b)| (a - b).abs() > STANDOFF_BAND)
    {
        prepared.standoff = again;
        // The warm start was feasible for the old stand-off band only.
        prepared.warm = None;
        (refined, report) = refine(&refine_input(scenario, current, options, &prepared))?;
    }
    Ok(assemble(
        scenario, current, options, prepared, refined, report,
    ))
}

/// The hover plan of a P3 point `refined` of `prepared`: durations rounded up to whole slots
/// (hover slots at least the sensing need at the hover points), and χ_Δ at the rounded point.
fn assemble(
    scenario: &Scenario,
    current: &dyn CurrentField,
    options: &HoverOptions,
    prepared: Prepared,
    refined: Refined,
    report: crate::sca::ScaReport,
) -> HoverPlan {
    let p = &scenario.params;
    let t3 = Instant::now();
    let flying_slots: Vec<usize> = refined
        .flying_time
        .iter()
        .map(|&t| slots(t, p.slot))
        .collect();
    let points: Vec<HoverPoint> = prepared
        .visiting
        .iter()
        .enumerate()
        .map(|(e, &ci)| {
            let c = &prepared.clustering.clusters[ci];
            HoverPoint {
                position: refined.hover[e],
                centroid: c.centroid,
                targets: c.targets.clone(),
                hover_slots: {
                    let q = at_altitude(p, &refined.hover[e]);
                    let n_targets = c.targets.len() as f64;
                    let least = c
                        .targets
                        .iter()
                        .map(|&k| {
                            let d = distance(&q, &scenario.targets[k]);
                            p.gamma_s_total() / mrt_sensing_snr(p, p.p_sense / n_targets, d)
                        })
                        .fold(1.0, f64::max);
                    let mut n = slots(refined.hover_time[e], p.slot);
                    while (n as f64) < least * (1.0 - 1e-9) {
                        n += 1;
                    }
                    n
                },
                usv_arrive: refined.usv_arrive[e],
                usv_leave: refined.usv_leave[e],
            }
        })
        .collect();
    let rounded = Refined {
        flying_time: flying_slots.iter().map(|&n| n as f64 * p.slot).collect(),
        hover_time: points
            .iter()
            .map(|h| h.hover_slots as f64 * p.slot)
            .collect(),
        ..refined.clone()
    };
    let estimated_energy_j = refine_input(scenario, current, options, &prepared).energy(&rounded);
    let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
    HoverPlan {
        points,
        flying_slots,
        path_length: refined.path_length.clone(),
        estimated_energy_j,
        timing_ms: HoverTiming {
            cluster: ms(prepared.t0, prepared.t1),
            order: ms(prepared.t1, prepared.t2),
            refine: ms(prepared.t2, t3),
        },
        clustering: prepared.clustering,
        order: prepared.ord,
        refined,
        refine: report,
        standoff: prepared.standoff,
    }
}

/// The hover plan of `clustering` with its hover points held at their starts (`fixed_hover`:
/// the baselines, whose UAV path is given), P3 given P6's hover lengths when the scenario
/// chooses it ([`Prepared::probed_if_chosen`]).
pub fn fixed_hover_plan(
    scenario: &Scenario,
    current: &dyn CurrentField,
    options: &HoverOptions,
    clustering: Clustering,
) -> Result<HoverPlan, RefineError> {
    let options = HoverOptions {
        fixed_hover: true,
        ..*options
    };
    let prepared = prepare(
        scenario,
        current,
        &options,
        clustering,
        false,
        Instant::now(),
    )
    .probed_if_chosen(scenario, current, &options)?;
    finish(scenario, current, &options, prepared)
}

/// The hover plan at P3's starting point with every flying leg timed for least energy
/// ([`super::refine::timed_initial_point`]), without running P3: the search's screen.
pub fn start_plan(
    scenario: &Scenario,
    current: &dyn CurrentField,
    options: &HoverOptions,
    prepared: Prepared,
) -> Result<HoverPlan, RefineError> {
    let x = timed_initial_point(&refine_input(scenario, current, options, &prepared))?;
    let report = crate::sca::ScaReport {
        iterations: 0,
        stop: crate::sca::StopReason::IterationCap,
        objective_history: Vec::new(),
    };
    Ok(assemble(scenario, current, options, prepared, x, report))
}

/// Re-checks a hover plan against the constraints P3 was given, with the models only (not the
/// solver's numbers). Returns one line per violation; empty when the plan is feasible.
pub fn check_hover_plan(scenario: &Scenario, plan: &HoverPlan) -> Vec<String> {
    let p = &scenario.params;
    let tol = 1e-6;
    let mut bad = Vec::new();
    let mut served = vec![0usize; scenario.targets.len()];
    for (e, hp) in plan.points.iter().enumerate() {
        let q = at_altitude(p, &hp.position);
        let n = hp.targets.len();
        if n > p.z_max {
            bad.push(format!("hover {e}: {n} targets > Z = {}", p.z_max));
        }
        let ds = sensing_distance_for(p, n);
        for &k in &hp.targets {
            served[k] += 1;
            let d = distance(&q, &scenario.targets[k]);
            if d > ds * (1.0 + tol) {
                bad.push(format!(
                    "hover {e}: target {k} at {d:.2} m beyond D_s = {ds:.2} m"
                ));
            }
            let snr = mrt_sensing_snr(p, p.p_sense / n as f64, d);
            let total = snr * hp.hover_slots as f64;
            if total < p.gamma_s_total() * (1.0 - tol) {
                bad.push(format!(
                    "hover {e}: target {k} accumulates SNR {total:.3} < Γ_s^total {:.3}",
                    p.gamma_s_total()
                ));
            }
        }
        for (label, b) in [("arrive", &hp.usv_arrive), ("leave", &hp.usv_leave)] {
            // The link must close with the power left after sensing's p_s.
            let budget = (p.p_max - p.p_sense).max(p.p_comm);
            let r = rate(mrt_comm_snr(p, budget, distance(&q, b), 1.0));
            if r < p.gamma_c * (1.0 - tol) {
                bad.push(format!(
                    "hover {e}: rate {r:.3} at USV {label} below Γ_c = {}",
                    p.gamma_c
                ));
            }
            for (i, o) in scenario.obstacles.iter().enumerate() {
                if o.clearance(b) < -tol {
                    bad.push(format!("hover {e}: USV {label} inside obstacle {i}"));
                }
            }
        }
    }
    for (k, &s) in served.iter().enumerate() {
        if s != 1 {
            bad.push(format!("target {k} served {s} times"));
        }
    }
    // Speeds over each leg at the rounded durations.
    let e_count = plan.points.len();
    let mut usv_prev = scenario.start;
    let mut uav_prev = scenario.start;
    for e in 0..=e_count {
        let t = plan.flying_slots[e] as f64 * p.slot;
        let (uav_to, usv_to) = if e < e_count {
            (plan.points[e].position, plan.points[e].usv_arrive)
        } else {
            (scenario.end, scenario.end)
        };
        let v_uav = plan.path_length[e].max((uav_to - uav_prev).norm()) / t;
        if v_uav > p.v_uav_max * (1.0 + tol) {
            bad.push(format!(
                "leg {e}: UAV speed {v_uav:.2} m/s above {}",
                p.v_uav_max
            ));
        }
        let v_usv = (usv_to - usv_prev).norm() / t;
        if v_usv > p.v_usv_max * (1.0 + tol) {
            bad.push(format!(
                "leg {e}: USV speed {v_usv:.2} m/s above {}",
                p.v_usv_max
            ));
        }
        if e < e_count {
            let hp = &plan.points[e];
            let th = hp.hover_slots as f64 * p.slot;
            let v_h = (hp.usv_leave - hp.usv_arrive).norm() / th;
            if v_h > p.v_usv_max * (1.0 + tol) {
                bad.push(format!(
                    "hover {e}: USV speed {v_h:.2} m/s above {}",
                    p.v_usv_max
                ));
            }
            usv_prev = hp.usv_leave;
            uav_prev = hp.position;
        }
    }
    bad
}
