//! Hover-point refinement and time allocation, problem (P3) of the paper (Section III-B-3).
//!
//! Given the clusters in visiting order, P3 chooses the refined hover positions `q_e`, the USV's
//! stage end points `b^f_e` (where it is when the UAV starts hovering) and `b^h_e` (when the UAV
//! leaves), the flying durations `t^f_e` and hovering durations `t^h_e`, minimizing the energy
//! `χ_Δ` of eq. (chi_Delta) with average speeds per stage. Constraints: the sensing reach
//! (sensingconstraint) and hover time (timeconstraint) of every served target, the
//! communication distance `D_c(Γ_c, p_c)` at both stage ends (comconstraint), the speed limits,
//! and the USV's stage end points outside every obstacle (p0-3).
//!
//! ## Formulation
//!
//! The paper writes P3 in average speeds `v̄` and linearizes the bilinear kinematics
//! `‖q_e − q_{e−1}‖ = v̄ t` ((xin5), (xin6)) and objective terms such as `v̄² t`. We use the
//! *path length* `L_e = v̄_uav,e t^f_e` and the USV displacement `Δb` as variables instead, the
//! same problem after a change of variables in which those constraints and terms become exactly
//! convex (`‖q_e − q_{e−1}‖ ≤ L_e ≤ v_max t`, `L²/t`, `L³/t²`, `‖Δb − t v̄_w‖²/t`), so no
//! linearization is needed for them. The one essential non-convexity is the induced-power term,
//! handled with the paper's ξ trick (xi2)–(hov7) in perspective form: with `ζ = t ξ`,
//! `1/ξ² ≤ ξ² + v̄²/v0²` becomes `t⁴/ζ² ≤ ζ² + L²/v0²`, whose right-hand side is replaced by its
//! first-order lower bound `g` at the previous iterate (an inner approximation, as in (hov7)).
//! The current along each USV leg is sampled on segments of `d_wat` at the previous iterate.
//! Obstacle keep-out of the stage end points is linearized (a supporting half-plane, inner).
//!
//! Each SCA step is accepted through a backtracking line search on the *true* χ_Δ (evaluated
//! with the models, the current resampled), so the objective never increases. The loop stops when
//! the relative change falls below ε or at an iteration cap, and reports which.
//!
//! Energy includes, besides χ_Δ's propulsion and USV terms, the radiated power of assumptions
//! A.I and A.II (`p_c` while flying, `p_c + p_s` while hovering), so that the estimate is
//! comparable with the final plan's accounting.

use super::cluster::Cluster;
use super::order::{OrderOptions, usv_cruise_speed};
use crate::conic::{Affine, Problem, SolveError, Var, c, v};
use models::signal::mrt_sensing_snr;
use models::thresholds::{
    comm_distance, comm_power_for_distance, horizontal_reach, sensing_distance_for,
};
use models::uav_power::{induced_factor, parasite_coefficient, uav_propulsion_power};
use models::{CurrentField, Obstacle, Params};
use nalgebra::Vector2;
use serde::Serialize;

pub use crate::sca::StopReason;

/// The continuous solution of P3.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Refined {
    /// Refined hover positions `q_e` (m), in visiting order.
    pub hover: Vec<Vector2<f64>>,
    /// USV position when hovering starts, `b^f_e` (m).
    pub usv_arrive: Vec<Vector2<f64>>,
    /// USV position when hovering ends, `b^h_e` (m).
    pub usv_leave: Vec<Vector2<f64>>,
    /// Flying durations `t^f_e` (s), one per leg (E + 1 legs; the last ends at the end point).
    pub flying_time: Vec<f64>,
    /// Hovering durations `t^h_e` (s).
    pub hover_time: Vec<f64>,
    /// UAV path lengths `L_e = v̄_uav,e t^f_e` (m), at least the straight distance.
    pub path_length: Vec<f64>,
}

/// Report of the SCA loop.
pub type RefineReport = crate::sca::ScaReport;

/// A P3 failure: the stage and the solver status.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RefineError {
    /// The convex subproblem failed.
    #[error("hover refinement (P3), SCA iteration {iteration}: {source}")]
    Solve {
        /// SCA iteration.
        iteration: usize,
        /// Solver error with status.
        #[source]
        source: SolveError,
    },
    /// No feasible starting point exists.
    #[error("hover refinement (P3): {0}")]
    Infeasible(String),
}

/// Inputs of P3 that stay fixed over the iterations.
pub struct RefineInput<'a> {
    /// Parameters.
    pub params: &'a Params,
    /// Current model.
    pub current: &'a dyn CurrentField,
    /// Obstacles.
    pub obstacles: &'a [Obstacle],
    /// Target positions.
    pub targets: &'a [Vector2<f64>],
    /// Start of both vehicles.
    pub start: Vector2<f64>,
    /// End of both vehicles.
    pub end: Vector2<f64>,
    /// Clusters in visiting order.
    pub clusters: Vec<&'a Cluster>,
    /// Water resolution of the current sampling.
    pub order_options: OrderOptions,
    /// Stand-off radius per hover point (m, see [`super::standoff`]): the USV's stage end points
    /// keep within [`STANDOFF_BAND`] of it.
    pub standoff: Vec<f64>,
    /// Power factor (≥ 1) of the hovers' link fading reserve
    /// ([`models::Scenario::hover_link_reserve_db`]): the hovers' link power is planned that
    /// much above the nominal channel's, within [`super::standoff::reserve_budget`].
    pub link_reserve: f64,
    /// Per hover point, the least horizontal distance kept from each of its targets, or `None`.
    /// Set when the USV waits under the UAV (stand-off 0): then the targets must sit at another
    /// elevation than the USV (`docs/model.md` §20); see [`SEPARATION`].
    pub separation: Vec<Option<f64>>,
    /// Starting hover positions (the centroids, or points that satisfy the separation).
    pub start_hover: Vec<Vector2<f64>>,
    /// Keep the hover positions at `start_hover` (baselines whose UAV path is given): P3 then
    /// only allocates time and places the USV's stage end points.
    pub fixed_hover: bool,
    /// Keep each hover position within this distance (m) of its start, or `None`.
    pub hover_radius: Option<f64>,
    /// Start the SCA here instead of at [`initial_point`] (a feasible point of this input).
    pub warm_start: Option<Refined>,
    /// Least hover time (s) per hover point beyond the sensing need, or empty (one slot).
    pub min_hover_time: Vec<f64>,
}

/// Range of the least horizontal target distance (m) of a hover point whose USV waits under the
/// UAV. At 55 m a target's `cos φ` is 0.88 while the USV's stays above 0.97 within the link's
/// reach at `p_c`, so a zero-forced sensing beam costs a few times MRT instead of hundreds; the
/// cost per unit of SINR, `1 / (G(d) (1 − ρ))`, is least near 90 m.
pub const SEPARATION: (f64, f64) = (55.0, 90.0);

/// Separations a cluster of sensing reach `reach` may try, largest first (5 m steps within
/// [`SEPARATION`], with a 5 m margin to the reach).
pub fn separations_for(reach: f64) -> Vec<f64> {
    let top = (reach - 5.0).min(SEPARATION.1);
    let mut out = Vec::new();
    let mut sep = top;
    while sep >= SEPARATION.0 {
        out.push(sep);
        sep -= 5.0;
    }
    out
}

/// Half-width (m) of the band around the stand-off radius where P3 keeps the USV's stage end
/// points.
pub const STANDOFF_BAND: f64 = 5.0;

/// Largest number of SCA iterations.
pub const MAX_ITERATIONS: usize = 40;

impl RefineInput<'_> {
    fn e(&self) -> usize {
        self.clusters.len()
    }

    /// USV legs in time order: (from, to, duration) for flying leg 0, hover 0, flying leg 1, ...
    fn usv_legs(&self, x: &Refined) -> Vec<(Vector2<f64>, Vector2<f64>, f64)> {
        let mut legs = Vec::with_capacity(2 * self.e() + 1);
        for e in 0..=self.e() {
            let from = if e == 0 {
                self.start
            } else {
                x.usv_leave[e - 1]
            };
            let to = if e < self.e() {
                x.usv_arrive[e]
            } else {
                self.end
            };
            legs.push((from, to, x.flying_time[e]));
            if e < self.e() {
                legs.push((x.usv_arrive[e], x.usv_leave[e], x.hover_time[e]));
            }
        }
        legs
    }

    /// Mean current `v̄_w` and mean squared speed along a straight leg, sampled on `d_wat`
    /// segments at their start points (eq. (cost)).
    fn current_stats(&self, from: &Vector2<f64>, to: &Vector2<f64>) -> (Vector2<f64>, f64) {
        let d = (to - from).norm();
        let n = (d / self.order_options.water_resolution).ceil().max(1.0) as usize;
        self.current.segment_means(from, to, n, 0.0)
    }

    /// USV energy of one leg with the current sampled along it:
    /// `Σ_k (t/N) α ‖Δ/t − v_w(b_k)‖²`.
    fn usv_leg_energy(&self, from: &Vector2<f64>, to: &Vector2<f64>, t: f64) -> f64 {
        let (mean, m2) = self.current_stats(from, to);
        let delta = to - from;
        let a = self.params.alpha;
        a * ((delta - mean * t).norm_squared() / t + t * (m2 - mean.norm_squared()))
    }

    /// Radiated power while hovering over hover point `e`: the sensing power `p_s` (A.II) and
    /// the least communication power at the stand-off distance.
    fn hover_radio(&self, e: usize) -> f64 {
        let p = self.params;
        let d = (self.standoff[e].powi(2) + p.altitude.powi(2)).sqrt();
        (self.link_reserve * comm_power_for_distance(p, d)).max(p.p_comm) + p.p_sense
    }

    /// Allowed band `[lo, hi]` of the horizontal UAV-USV distance at hover `e`'s stage ends.
    pub fn usv_band(&self, e: usize) -> (f64, f64) {
        let p = self.params;
        let r = self.standoff[e];
        let budget = super::standoff::reserve_budget(p, self.link_reserve);
        let cap = horizontal_reach(p, comm_distance(p, p.gamma_c, budget)).unwrap_or(0.0);
        let hi = (r + STANDOFF_BAND).min(cap).max(self.comm_reach());
        let lo = (r - STANDOFF_BAND).max(0.0);
        (lo, hi.max(lo))
    }

    /// The true energy χ_Δ (J) of a point, evaluated with the models.
    pub fn energy(&self, x: &Refined) -> f64 {
        let p = self.params;
        let mut total = 0.0;
        for e in 0..=self.e() {
            let t = x.flying_time[e];
            total += t * (uav_propulsion_power(p, x.path_length[e] / t) + p.p_comm);
        }
        for (e, &t) in x.hover_time.iter().enumerate() {
            total += t * (p.hover_power() + self.hover_radio(e));
        }
        for (from, to, t) in self.usv_legs(x) {
            total += self.usv_leg_energy(&from, &to, t);
        }
        total
    }

    /// `C_e` such that the MRT sensing SNR of a target of cluster `e` at distance `d` is
    /// `C_e / d⁴` (power `p_s / n_e`, A.II).
    fn sensing_constant(&self, e: usize) -> f64 {
        let n = self.clusters[e].targets.len();
        mrt_sensing_snr(self.params, self.params.p_sense / n as f64, 1.0)
    }

    /// Horizontal sensing reach of cluster `e`.
    fn reach(&self, e: usize) -> f64 {
        let n = self.clusters[e].targets.len();
        horizontal_reach(self.params, sensing_distance_for(self.params, n)).unwrap_or(0.0)
    }

    /// Horizontal communication reach `sqrt(D_c(Γ_c, p_c)² − H²)`.
    fn comm_reach(&self) -> f64 {
        let p = self.params;
        horizontal_reach(p, comm_distance(p, p.gamma_c, p.p_comm)).unwrap_or(0.0)
    }

    /// Hover time (s) the targets of cluster `e` need from position `q` (timeconstraint).
    pub fn required_hover_time(&self, e: usize, q: &Vector2<f64>) -> f64 {
        let ce = self.sensing_constant(e);
        let h2 = self.params.altitude.powi(2);
        self.clusters[e]
            .targets
            .iter()
            .map(|&k| {
                let d2 = (q - self.targets[k]).norm_squared() + h2;
                self.params.gamma_s_total() * d2 * d2 / ce
            })
            .fold(self.least_hover(e), f64::max)
    }

    /// The least hover time (s) of hover point `e`: one slot, or [`RefineInput::min_hover_time`].
    fn least_hover(&self, e: usize) -> f64 {
        self.min_hover_time
            .get(e)
            .copied()
            .unwrap_or(0.0)
            .max(self.params.slot)
    }
}

/// A USV position at distance `r` from `q` in the direction of `toward` (rotated in 10° steps if
/// that is inside an obstacle), between `lo` and `hi` from `q` and outside every obstacle.
fn usv_point(
    obstacles: &[Obstacle],
    q: &Vector2<f64>,
    toward: &Vector2<f64>,
    r: f64,
    lo: f64,
    hi: f64,
) -> Option<Vector2<f64>> {
    let d = toward - q;
    let base = if d.norm() > 1e-9 { d.y.atan2(d.x) } else { 0.0 };
    let radii = [r, lo, hi, 0.5 * (lo + hi)];
    for k in 0..36 {
        let turn = (k / 2) as f64 * 10f64.to_radians() * if k % 2 == 0 { 1.0 } else { -1.0 };
        let a = base + turn;
        for &rr in &radii {
            let b = q + Vector2::new(a.cos(), a.sin()) * rr;
            if obstacles.iter().all(|o| o.clearance(&b) >= 0.0) {
                return Some(b);
            }
        }
    }
    None
}

/// A hover position near `centroid` at least `sep` and at most `reach` from every target,
/// with the least detour between `prev` and `next`; `None` if there is none.
pub fn separated_start(
    targets: &[Vector2<f64>],
    centroid: &Vector2<f64>,
    sep: f64,
    reach: f64,
    prev: &Vector2<f64>,
    next: &Vector2<f64>,
) -> Option<Vector2<f64>> {
    let mut best: Option<(f64, Vector2<f64>)> = None;
    for i in 0..72 {
        let a = i as f64 * 5f64.to_radians();
        let u = Vector2::new(a.cos(), a.sin());
        for j in 0..=60 {
            let q = centroid + u * (j as f64 * 2.5);
            let ok = targets.iter().all(|t| {
                let d = (q - t).norm();
                d >= sep + 1.0 && d <= reach - 1.0
            });
            if ok {
                let detour = (q - prev).norm() + (next - q).norm();
                if best.is_none_or(|(b, _)| detour < b) {
                    best = Some((detour, q));
                }
            }
        }
    }
    best.map(|(_, q)| q)
}

/// The starting point of the SCA: centroids (or separated starts) as hover points; the USV's
/// stage end points on their stand-off circles, chosen by `usv_end_points` (or, without a
/// stand-off band, at the stand-off radius towards the previous and the next hover point,
/// turned away from obstacles); hover times from (timeconstraint) at the hover points, flying
/// times at the team's cruise speed.
pub fn initial_point(input: &RefineInput<'_>) -> Result<Refined, RefineError> {
    let p = input.params;
    let e_count = input.e();
    let hover: Vec<Vector2<f64>> = input.start_hover.clone();
    let mut arrive = Vec::with_capacity(e_count);
    let mut leave = Vec::with_capacity(e_count);
    for (e, q) in hover.iter().enumerate() {
        let prev = if e == 0 { input.start } else { hover[e - 1] };
        let next = if e + 1 < e_count {
            hover[e + 1]
        } else {
            input.end
        };
        let (lo, hi) = input.usv_band(e);
        let r = input.standoff[e].clamp(lo, hi);
        for (toward, out) in [(prev, &mut arrive), (next, &mut leave)] {
            let b = usv_point(input.obstacles, q, &toward, r, lo, hi).ok_or_else(|| {
                RefineError::Infeasible(format!(
                    "hover point {e} at [{:.1}, {:.1}]: no USV position outside the obstacles \
                     between {lo:.1} and {hi:.1} m from it",
                    q.x, q.y
                ))
            })?;
            out.push(b);
        }
    }
    // On the stand-off circles, the end points of least chain energy rather than the ones facing
    // the neighbours (see [`usv_end_points`]).
    if let Some(ends) = usv_end_points(input, &hover) {
        arrive = ends.iter().map(|x| x.0).collect();
        leave = ends.iter().map(|x| x.1).collect();
    }
    let cruise = usv_cruise_speed(p);
    let mut flying_time = Vec::with_capacity(e_count + 1);
    let mut path_length = Vec::with_capacity(e_count + 1);
    for e in 0..=e_count {
        let from_q = if e == 0 { input.start } else { hover[e - 1] };
        let to_q = if e < e_count { hover[e] } else { input.end };
        let from_b = if e == 0 { input.start } else { leave[e - 1] };
        let to_b = if e < e_count { arrive[e] } else { input.end };
        let dq = (to_q - from_q).norm();
        let db = (to_b - from_b).norm();
        let t = start_leg_time(p, cruise, dq, db);
        flying_time.push(t);
        path_length.push(dq);
    }
    let hover_time = (0..e_count)
        .map(|e| input.required_hover_time(e, &hover[e]))
        .collect();
    Ok(Refined {
        hover,
        usv_arrive: arrive,
        usv_leave: leave,
        flying_time,
        hover_time,
        path_length,
    })
}

/// [`initial_point`] with every flying leg's duration set to the one of least energy for its
/// end points (the UAV's propulsion and communication power over the leg, and the USV's energy
/// against the current along it: a convex function of the duration, minimized by golden-section
/// search between the speed limits' least duration and ten times it), the UAV flying at least
/// its least-power speed (a leg slower than that loiters: hovering costs more than cruising). A
/// cheap estimate of the energy P3 reaches from this start, for screening hover plans before
/// P3 runs.
pub fn timed_initial_point(input: &RefineInput<'_>) -> Result<Refined, RefineError> {
    let p = input.params;
    let mut x = initial_point(input)?;
    let e_count = input.e();
    let loiter = models::uav_power::min_power_speed(p);
    for e in 0..=e_count {
        let from_b = if e == 0 {
            input.start
        } else {
            x.usv_leave[e - 1]
        };
        let to_b = if e < e_count {
            x.usv_arrive[e]
        } else {
            input.end
        };
        let straight = x.path_length[e];
        let least = (straight / p.v_uav_max)
            .max((to_b - from_b).norm() / p.v_usv_max)
            .max(p.slot);
        let length = |t: f64| straight.max(loiter * t);
        let energy = |t: f64| {
            t * (uav_propulsion_power(p, length(t) / t) + p.p_comm)
                + input.usv_leg_energy(&from_b, &to_b, t)
        };
        let (mut lo, mut hi) = (least, 10.0 * least + 10.0 * p.slot);
        let golden = 0.5 * (5f64.sqrt() - 1.0);
        let (mut a, mut b) = (hi - golden * (hi - lo), lo + golden * (hi - lo));
        let (mut fa, mut fb) = (energy(a), energy(b));
        for _ in 0..40 {
            if fa <= fb {
                hi = b;
                b = a;
                fb = fa;
                a = hi - golden * (hi - lo);
                fa = energy(a);
            } else {
                lo = a;
                a = b;
                fa = fb;
                b = lo + golden * (hi - lo);
                fb = energy(b);
            }
        }
        let t = 0.5 * (lo + hi);
        x.flying_time[e] = t;
        x.path_length[e] = length(t);
    }
    Ok(x)
}

/// A flying leg's duration (s) in the SCA's start: the longer of the UAV's distance `dq` and the
/// USV's `db` at the team's cruise speed, long enough that the USV needs at most 0.9 of its top
/// speed, and at least one slot.
fn start_leg_time(p: &Params, cruise: f64, dq: f64, db: f64) -> f64 {
    (dq.max(db) / cruise)
        .max(db / (0.9 * p.v_usv_max))
        .max(p.slot)
}

/// Angles tried per stand-off circle by [`usv_end_points`].
const END_POINT_ANGLES: usize = 36;

/// The USV's stage end points on the stand-off circles, `(arrive, leave)` per hover point (the
/// same point: the USV waits through the hover), chosen by dynamic programming over
/// [`END_POINT_ANGLES`] angles per circle for the least energy of the chain start → wait₀ →
/// wait₁ → ... → end: each flying leg at the duration [`initial_point`] gives it (the team's
/// cruise speed, the USV's speed limit), with the UAV's propulsion over that time and the USV's
/// energy against the current sampled along the leg; each hover at its required time, with the
/// hovering UAV's power and the USV holding against the current. `None` when no hover has a
/// stand-off band (the USV may wait under the UAV) or some circle has no point outside the
/// obstacles.
///
/// Why: the stand-off band `‖b − q‖ ≥ lo` is linearized at the previous iterate, which lets a
/// USV end point turn only by `acos(lo / hi)` around its hover point per SCA iteration. From
/// end points pointing at the neighbours P3 spends most of its iterations turning them (its
/// objective falling by about a third per iteration).
fn usv_end_points(
    input: &RefineInput<'_>,
    hover: &[Vector2<f64>],
) -> Option<Vec<(Vector2<f64>, Vector2<f64>)>> {
    let e_count = input.e();
    if e_count == 0 || (0..e_count).all(|e| input.usv_band(e).0 <= 0.0) {
        return None;
    }
    let chain = EndPointChain::new(input, hover);
    let circles: Vec<Vec<Option<Vector2<f64>>>> = (0..e_count)
        .map(|e| {
            (0..END_POINT_ANGLES)
                .map(|k| chain.on_circle(e, k))
                .collect()
        })
        .collect();
    // One layer of the chain: the least cost of reaching each point of `to` from `prev`, by
    // flying leg `e`. A leg costs at least its UAV part (the USV's part is never negative, and
    // rounding is monotone), so the points of `prev` are tried in increasing order of their
    // cost and the rest skipped once that bound alone reaches the best found: the same minimum
    // and, ties going to the first point as in a plain scan, the same argument.
    let layer = |prev: &[(f64, Option<Vector2<f64>>)],
                 to: &[Option<Vector2<f64>>],
                 e: usize|
     -> (Vec<f64>, Vec<usize>) {
        let mut by_cost: Vec<(usize, f64, Vector2<f64>)> = prev
            .iter()
            .enumerate()
            .filter_map(|(j, (c0, a))| a.map(|a| (j, *c0, a)))
            .filter(|x| x.1.is_finite())
            .collect();
        by_cost.sort_by(|x, y| x.1.total_cmp(&y.1).then(x.0.cmp(&y.0)));
        let mut cost = vec![f64::INFINITY; to.len()];
        let mut parent = vec![0; to.len()];
        for (k, b) in to.iter().enumerate() {
            let Some(b) = b else { continue };
            for &(j, c0, a) in &by_cost {
                if c0 > cost[k] {
                    break;
                }
                let (t, uav) = chain.fly_uav(e, &a, b);
                if c0 + uav > cost[k] {
                    continue;
                }
                let c = c0 + (uav + input.usv_leg_energy(&a, b, t));
                if c < cost[k] || (c == cost[k] && j < parent[k]) {
                    cost[k] = c;
                    parent[k] = j;
                }
            }
        }
        (cost, parent)
    };
    let mut prev: Vec<(f64, Option<Vector2<f64>>)> = vec![(0.0, Some(input.start))];
    let mut parents: Vec<Vec<usize>> = Vec::with_capacity(e_count);
    for e in 0..e_count {
        let (cost, parent) = layer(&prev, &circles[e], e);
        parents.push(parent);
        // The USV waits at one point through the hover (sailing during it would keep the UAV
        // hovering at 170 W; a chain that allowed it chose to wait on every layout measured).
        prev = cost
            .into_iter()
            .zip(circles[e].iter().copied())
            .map(|(c0, b)| (b.map_or(f64::INFINITY, |b| c0 + chain.hold(e, &b, &b)), b))
            .collect();
    }
    let (cost, parent) = layer(&prev, &[Some(input.end)], e_count);
    if !cost[0].is_finite() {
        return None;
    }
    let mut k = parent[0];
    let mut out = vec![(Vector2::zeros(), Vector2::zeros()); e_count];
    for e in (0..e_count).rev() {
        let wait = circles[e][k]?;
        out[e] = (wait, wait);
        k = parents[e][k];
    }
    Some(out)
}

/// The energy model of [`usv_end_points`]' chain.
struct EndPointChain<'a, 'b> {
    input: &'a RefineInput<'b>,
    hover: &'a [Vector2<f64>],
    cruise: f64,
}

impl<'a, 'b> EndPointChain<'a, 'b> {
    fn new(input: &'a RefineInput<'b>, hover: &'a [Vector2<f64>]) -> Self {
        let cruise = usv_cruise_speed(input.params);
        Self {
            input,
            hover,
            cruise,
        }
    }

    /// Point `k` of [`END_POINT_ANGLES`] on hover `e`'s stand-off circle, if outside every
    /// obstacle.
    fn on_circle(&self, e: usize, k: usize) -> Option<Vector2<f64>> {
        let (lo, hi) = self.input.usv_band(e);
        let r = self.input.standoff[e].clamp(lo, hi);
        let a = k as f64 * std::f64::consts::TAU / END_POINT_ANGLES as f64;
        let b = self.hover[e] + Vector2::new(a.cos(), a.sin()) * r;
        self.input
            .obstacles
            .iter()
            .all(|o| o.clearance(&b) >= crate::stage::OBSTACLE_BUFFER)
            .then_some(b)
    }

    /// Flying leg `e` (into hover `e`, or to the end point): the UAV's propulsion and the USV
    /// from `from` to `to`, at the duration [`initial_point`] gives the leg.
    #[cfg(test)]
    fn fly(&self, e: usize, from: &Vector2<f64>, to: &Vector2<f64>) -> f64 {
        let (t, uav) = self.fly_uav(e, from, to);
        uav + self.input.usv_leg_energy(from, to, t)
    }

    /// Flying leg `e`'s duration and the UAV's part of its energy (propulsion and `p_c`).
    fn fly_uav(&self, e: usize, from: &Vector2<f64>, to: &Vector2<f64>) -> (f64, f64) {
        let (p, input) = (self.input.params, self.input);
        let q_from = if e == 0 {
            input.start
        } else {
            self.hover[e - 1]
        };
        let q_to = self.hover.get(e).copied().unwrap_or(input.end);
        let dq = (q_to - q_from).norm();
        let t = start_leg_time(p, self.cruise, dq, (to - from).norm());
        (t, t * (uav_propulsion_power(p, dq / t) + p.p_comm))
    }

    /// Hover `e`: the UAV waits its required time, or longer for the USV to sail from `from`
    /// to `to`.
    fn hold(&self, e: usize, from: &Vector2<f64>, to: &Vector2<f64>) -> f64 {
        let (p, input) = (self.input.params, self.input);
        let t_req = input.required_hover_time(e, &self.hover[e]);
        let t = t_req.max((to - from).norm() / (0.9 * p.v_usv_max));
        t * (p.hover_power() + input.hover_radio(e)) + input.usv_leg_energy(from, to, t)
    }

    /// The whole chain's energy for the end points `ends` (arrive, leave) per hover.
    #[cfg(test)]
    fn cost(&self, ends: &[(Vector2<f64>, Vector2<f64>)]) -> f64 {
        let mut at = self.input.start;
        let mut total = 0.0;
        for (e, (arrive, leave)) in ends.iter().enumerate() {
            total += self.fly(e, &at, arrive) + self.hold(e, arrive, leave);
            at = *leave;
        }
        total + self.fly(ends.len(), &at, &self.input.end)
    }
}

/// Variable indices of one SCA subproblem.
struct Vars {
    q: Vec<[Var; 2]>,
    bf: Vec<[Var; 2]>,
    bh: Vec<[Var; 2]>,
    tf: Vec<Var>,
    th: Vec<Var>,
    l: Vec<Var>,
}

fn xy(v2: &[Var; 2]) -> [Affine; 2] {
    [v(v2[0]), v(v2[1])]
}

fn point_or(vars: Option<&[Var; 2]>, fixed: &Vector2<f64>) -> [Affine; 2] {
    match vars {
        Some(v2) => xy(v2),
        None => [c(fixed.x), c(fixed.y)],
    }
}

fn minus(a: &[Affine; 2], b: &[Affine; 2]) -> [Affine; 2] {
    [a[0].clone() - b[0].clone(), a[1].clone() - b[1].clone()]
}

/// Builds the convex subproblem of P3 around `x`.
fn subproblem(input: &RefineInput<'_>, x: &Refined) -> (Problem, Vars) {
    let p = input.params;
    let e_count = input.e();
    let mut pr = Problem::new();
    let q: Vec<[Var; 2]> = (0..e_count)
        .map(|_| pr.vars("q", 2).try_into().unwrap())
        .collect();
    let bf: Vec<[Var; 2]> = (0..e_count)
        .map(|_| pr.vars("b_f", 2).try_into().unwrap())
        .collect();
    let bh: Vec<[Var; 2]> = (0..e_count)
        .map(|_| pr.vars("b_h", 2).try_into().unwrap())
        .collect();
    let tf = pr.vars("t_f", e_count + 1);
    let th = pr.vars("t_h", e_count);
    let l = pr.vars("L", e_count + 1);
    let scale = 1e-3; // objective in kJ
    let u_quad = 3.0 * p.u0 / (p.u_tip * p.u_tip);
    let c3 = parasite_coefficient(p);
    let h = p.altitude;

    // Flying legs: UAV energy t (U0 + p_c) + 3 U0/U² L²/t + c3 L³/t² + U1 ζ.
    for e in 0..=e_count {
        let from = point_or(if e == 0 { None } else { Some(&q[e - 1]) }, &input.start);
        let to = point_or(if e < e_count { Some(&q[e]) } else { None }, &input.end);
        let d = minus(&to, &from);
        pr.soc(vec![v(l[e]), d[0].clone(), d[1].clone()]); // L ≥ ‖q_e − q_{e−1}‖
        pr.le(v(l[e]), v(tf[e]) * p.v_uav_max); // speed limit
        pr.nonneg(v(tf[e]) - p.slot); // at least one slot
        let wq = pr.var("w_quad");
        pr.rotated_soc(v(wq), v(tf[e]), vec![v(l[e])]); // L² ≤ w t
        let wc = pr.var("w_cubic");
        pr.cube_le(v(l[e]), v(wc), v(tf[e])); // L³ ≤ w t²
        // ξ trick (xi2)-(hov7) in perspective form: t² ≤ ζ s, s² ≤ g(ζ, L).
        let zeta = pr.var("zeta");
        let s = pr.var("s_xi");
        let t0 = x.flying_time[e];
        let l0 = x.path_length[e];
        let z0 = t0 * induced_factor(p, l0 / t0);
        let g = v(zeta) * (2.0 * z0) - z0 * z0
            + (v(l[e]) * (2.0 * l0) - l0 * l0) * (1.0 / (p.v0 * p.v0));
        pr.rotated_soc(v(zeta), v(s), vec![v(tf[e])]);
        pr.rotated_soc(g, c(1.0), vec![v(s)]);
        let energy = v(tf[e]) * (p.u0 + p.p_comm) + v(wq) * u_quad + v(wc) * c3 + v(zeta) * p.u1;
        pr.minimize(&(energy * scale));
    }

    // Hover points: time, reach, sensing time, communication at both ends, obstacles.
    for e in 0..e_count {
        pr.nonneg(v(th[e]) - input.least_hover(e));
        if input.fixed_hover {
            pr.zero(v(q[e][0]) - input.start_hover[e].x);
            pr.zero(v(q[e][1]) - input.start_hover[e].y);
        } else if let Some(radius) = input.hover_radius {
            let s0 = input.start_hover[e];
            pr.soc(vec![c(radius), v(q[e][0]) - s0.x, v(q[e][1]) - s0.y]);
        }
        pr.minimize(&(v(th[e]) * ((p.hover_power() + input.hover_radio(e)) * scale)));
        let ce = input.sensing_constant(e);
        let r = pr.var("sqrt_t_h");
        pr.rotated_soc(v(th[e]), c(1.0), vec![v(r)]); // r² ≤ t_h
        let k_lin = (ce / p.gamma_s_total()).sqrt();
        let reach = input.reach(e);
        for &k in &input.clusters[e].targets {
            let t = input.targets[k];
            let d = [v(q[e][0]) - t.x, v(q[e][1]) - t.y];
            pr.soc(vec![c(reach), d[0].clone(), d[1].clone()]); // (sensingconstraint)
            if let Some(sep) = input.separation[e] {
                // ‖q − t‖ ≥ sep, linearized: n̂ · (q − t) ≥ sep (an inner bound).
                let off = x.hover[e] - t;
                let n = if off.norm() > 1e-9 {
                    off / off.norm()
                } else {
                    Vector2::new(1.0, 0.0)
                };
                pr.nonneg(d[0].clone() * n.x + d[1].clone() * n.y - sep);
            }
            // (timeconstraint): Γ d⁴ / C ≤ t_h  ⇔  ‖q − t‖² + H² ≤ sqrt(C/Γ) sqrt(t_h).
            pr.rotated_soc(v(r) * k_lin - h * h, c(1.0), d.to_vec());
        }
        let (lo, hi) = input.usv_band(e);
        for (b, b0) in [(&bf[e], &x.usv_arrive[e]), (&bh[e], &x.usv_leave[e])] {
            let d = minus(&xy(b), &xy(&q[e]));
            // (comconstraint), and the stand-off band: lo ≤ ‖b − q‖ ≤ hi. The lower bound is
            // linearized, n̂ · (b − q) ≥ lo with n̂ the previous direction (an inner bound).
            pr.soc(vec![c(hi), d[0].clone(), d[1].clone()]);
            if lo > 0.0 {
                let off = b0 - x.hover[e];
                let n = if off.norm() > 1e-9 {
                    off / off.norm()
                } else {
                    Vector2::new(1.0, 0.0)
                };
                pr.nonneg(d[0].clone() * n.x + d[1].clone() * n.y - lo);
            }
        }
        for (b, b0) in [(&bf[e], &x.usv_arrive[e]), (&bh[e], &x.usv_leave[e])] {
            for o in input.obstacles {
                let n = b0 - o.center;
                let n = if n.norm() > 1e-9 {
                    n / n.norm()
                } else {
                    Vector2::new(1.0, 0.0)
                };
                // n̂ · (b − o) ≥ r: a supporting half-plane of the keep-out circle.
                pr.nonneg(
                    v(b[0]) * n.x + v(b[1]) * n.y
                        - (n.x * o.center.x + n.y * o.center.y)
                        - (o.radius + crate::stage::OBSTACLE_BUFFER),
                );
            }
        }
    }

    // USV legs: energy α (‖Δ − t v̄_w‖²/t + t (m2 − ‖v̄_w‖²)), speed limit.
    let legs = input.usv_legs(x);
    let mut leg = 0;
    for e in 0..=e_count {
        let from = point_or(if e == 0 { None } else { Some(&bh[e - 1]) }, &input.start);
        let to = point_or(if e < e_count { Some(&bf[e]) } else { None }, &input.end);
        let mut spans = vec![(from, to, tf[e])];
        if e < e_count {
            spans.push((xy(&bf[e]), xy(&bh[e]), th[e]));
        }
        for (from, to, t) in spans {
            let (mean, m2) = input.current_stats(&legs[leg].0, &legs[leg].1);
            leg += 1;
            let d = minus(&to, &from);
            pr.soc(vec![v(t) * p.v_usv_max, d[0].clone(), d[1].clone()]);
            let w = pr.var("w_usv");
            let rel = vec![d[0].clone() - v(t) * mean.x, d[1].clone() - v(t) * mean.y];
            pr.rotated_soc(v(w), v(t), rel);
            let energy = v(w) * p.alpha + v(t) * (p.alpha * (m2 - mean.norm_squared()));
            pr.minimize(&(energy * scale));
        }
    }
    (
        pr,
        Vars {
            q,
            bf,
            bh,
            tf,
            th,
            l,
        },
    )
}

fn read(sol: &crate::conic::Solution, vars: &Vars) -> Refined {
    let pt = |v2: &[Var; 2]| Vector2::new(sol.get(v2[0]), sol.get(v2[1]));
    Refined {
        hover: vars.q.iter().map(pt).collect(),
        usv_arrive: vars.bf.iter().map(pt).collect(),
        usv_leave: vars.bh.iter().map(pt).collect(),
        flying_time: vars.tf.iter().map(|&t| sol.get(t)).collect(),
        hover_time: vars.th.iter().map(|&t| sol.get(t)).collect(),
        path_length: vars.l.iter().map(|&t| sol.get(t).max(0.0)).collect(),
    }
}

fn blend(a: &Refined, b: &Refined, lambda: f64) -> Refined {
    let mix = |x: &f64, y: &f64| x + lambda * (y - x);
    let mixv = |x: &Vector2<f64>, y: &Vector2<f64>| x + (y - x) * lambda;
    Refined {
        hover: a
            .hover
            .iter()
            .zip(&b.hover)
            .map(|(x, y)| mixv(x, y))
            .collect(),
        usv_arrive: a
            .usv_arrive
            .iter()
            .zip(&b.usv_arrive)
            .map(|(x, y)| mixv(x, y))
            .collect(),
        usv_leave: a
            .usv_leave
            .iter()
            .zip(&b.usv_leave)
            .map(|(x, y)| mixv(x, y))
            .collect(),
        flying_time: a
            .flying_time
            .iter()
            .zip(&b.flying_time)
            .map(|(x, y)| mix(x, y))
            .collect(),
        hover_time: a
            .hover_time
            .iter()
            .zip(&b.hover_time)
            .map(|(x, y)| mix(x, y))
            .collect(),
        path_length: a
            .path_length
            .iter()
            .zip(&b.path_length)
            .map(|(x, y)| mix(x, y))
            .collect(),
    }
}

/// Runs the SCA of P3 from [`initial_point`].
pub fn refine(input: &RefineInput<'_>) -> Result<(Refined, RefineReport), RefineError> {
    refine_capped(input, MAX_ITERATIONS)
}

/// [`refine`] with at most `max_iterations` SCA iterations (a quick look at a candidate).
pub fn refine_capped(
    input: &RefineInput<'_>,
    max_iterations: usize,
) -> Result<(Refined, RefineReport), RefineError> {
    let x0 = match &input.warm_start {
        Some(x) => x.clone(),
        None => initial_point(input)?,
    };
    crate::sca::run(
        x0,
        input.params.epsilon,
        max_iterations,
        |x| input.energy(x),
        |x, _| {
            let (problem, vars) = subproblem(input, x);
            problem.solve().map(|sol| read(&sol, &vars))
        },
        blend,
    )
    .map_err(|(iteration, source)| RefineError::Solve { iteration, source })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hover::cluster::Cluster;
    use models::Current;

    #[test]
    fn the_end_point_chain_is_optimal_over_its_angles() {
        let params = Params {
            beta_dbm: 11.79,
            ..Params::default()
        };
        let current = Current::Wave { vw_max: 1.0 };
        let obstacles = [Obstacle {
            center: Vector2::new(130.0, 60.0),
            radius: 10.0,
        }];
        let targets = [Vector2::new(100.0, 80.0), Vector2::new(190.0, 150.0)];
        let clusters = [
            Cluster {
                centroid: targets[0],
                targets: vec![0],
            },
            Cluster {
                centroid: targets[1],
                targets: vec![1],
            },
        ];
        let input = RefineInput {
            params: &params,
            current: &current,
            obstacles: &obstacles,
            targets: &targets,
            start: Vector2::new(0.0, 0.0),
            end: Vector2::new(300.0, 300.0),
            clusters: clusters.iter().collect(),
            order_options: OrderOptions::default(),
            standoff: vec![40.0, 60.0],
            link_reserve: 1.0,
            separation: vec![None, None],
            start_hover: targets.to_vec(),
            fixed_hover: true,
            hover_radius: None,
            warm_start: None,
            min_hover_time: Vec::new(),
        };
        let ends = usv_end_points(&input, &targets).expect("a chain exists");
        let chain = EndPointChain::new(&input, &targets);
        let best = chain.cost(&ends);
        // Every end point on its circle and outside the obstacle.
        for (e, (a, l)) in ends.iter().enumerate() {
            let (lo, hi) = input.usv_band(e);
            let r = input.standoff[e].clamp(lo, hi);
            for b in [a, l] {
                assert!(((b - targets[e]).norm() - r).abs() < 1e-9);
                assert!(obstacles[0].clearance(b) >= crate::stage::OBSTACLE_BUFFER);
            }
        }
        // No other choice of one end point on the grid is cheaper.
        for e in 0..2 {
            for side in 0..2 {
                for k in 0..END_POINT_ANGLES {
                    let Some(b) = chain.on_circle(e, k) else {
                        continue;
                    };
                    let mut other = ends.clone();
                    if side == 0 {
                        other[e].0 = b;
                    } else {
                        other[e].1 = b;
                    }
                    assert!(
                        chain.cost(&other) >= best - 1e-9,
                        "hover {e}, side {side}, k {k}"
                    );
                }
            }
        }
        // And it beats end points facing the neighbours, the start it replaced.
        let facing = |e: usize, toward: Vector2<f64>| {
            targets[e] + (toward - targets[e]).normalize() * input.standoff[e]
        };
        let old = vec![
            (facing(0, input.start), facing(0, targets[1])),
            (facing(1, targets[0]), facing(1, input.end)),
        ];
        assert!(best < chain.cost(&old), "{best} vs {}", chain.cost(&old));
    }
}
