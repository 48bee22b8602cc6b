//! Hovering-mode beamforming, problem (P6) of the paper (Section IV-B-1), for one slot.
//!
//! The UAV hovers at `q`; the USV is at `b`; the targets scheduled in this slot (`r_k[n] = 1`)
//! need per-slot sensing SINRs `γ_k[n]` (their share of the cumulative requirement (p0-9)).
//! Minimize the radiated power `‖w‖² + Σ_k ‖v_k‖²` subject to the hovering communication SINR
//! with sensing interference (the equation after (new111)) `≥ 2^Γ_c − 1`, each target's sensing
//! SINR (sen121) with inter-target interference `≥ γ_k[n]`, and the budget (p0-10).
//!
//! The paper states P6 as an SDR. With rank-one sensing channels `H_k = c_k a_k a_kᴴ` (whose
//! optimal receive combiner is MRC, giving the effective channel `sqrt(M) c_k a_k`) and a
//! single-antenna USV it is a min-power SINR-constrained downlink problem, for which the SOCP
//! reformulation is exact (Bengtsson-Ottersten, Wiesel-Eldar-Shamai; `docs/model.md` §22): since
//! every beam's phase is free, `gᵢᴴ bᵢ` may be taken real and non-negative, and
//! `|gᵢᴴ bᵢ|²/γᵢ ≥ Σ_{j∈Sᵢ} |gᵢᴴ b_j|² + 1` becomes
//! `Re(gᵢᴴ bᵢ) / sqrt(γᵢ) ≥ ‖(gᵢᴴ b_j)_{j ∈ Sᵢ}, 1‖`, `Im(gᵢᴴ bᵢ) = 0`, where `Sᵢ` is
//! the set of beams that interfere at receiver i (all sensing beams at the USV; the other sensing
//! beams at a target, whose echo of the communication beam is cancelled).
//!
//! Every channel is normalized by its noise (`docs/model.md` §18: raw gains are ~1e-12), so the
//! noise term is 1 and the numbers are O(1)–O(100).
//!
//! The budget may be *soft*: `Σ power ≤ p_max + e`, `e ≥ 0`, with `e` penalized. That is the
//! feasibility phase of the P5 alternation (minimize the budget excess first, `docs/model.md` §21).
//! The solution also returns the derivative of the optimal value with respect to the USV
//! position, from the duals of the communication constraint (envelope theorem), which the USV
//! step (P7) uses as the price of moving.

use crate::conic::{Affine, Problem, SolveError, Var, c, v};
use models::Params;
use models::array::{CVector, steering};
use models::channel::{comm_channel, on_water, sensing_amplitude};
use nalgebra::{Vector2, Vector3};
use num_complex::Complex64;

/// One target scheduled in the slot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScheduledTarget {
    /// Target index in the scenario.
    pub index: usize,
    /// Position on the water (m).
    pub position: Vector2<f64>,
    /// Required sensing SINR in this slot (linear).
    pub sinr: f64,
}

/// How the power budget (p0-10) enters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Budget {
    /// `Σ power ≤ p_max`; infeasible if it cannot be met.
    Hard,
    /// `Σ power ≤ p_max + e`, minimizing `power + penalty · e`.
    Soft {
        /// Penalty per watt of excess.
        penalty: f64,
    },
}

/// Optimal beams of one slot.
#[derive(Debug, Clone, PartialEq)]
pub struct SlotBeams {
    /// Communication beam `w_h[n]`.
    pub w: CVector,
    /// Sensing beams `v_k[n]`, in the order of the scheduled targets.
    pub v: Vec<(usize, CVector)>,
    /// Radiated power (W).
    pub power: f64,
    /// Budget excess `max(0, power − p_max)` (W).
    pub excess: f64,
    /// Optimal value (power + penalty · excess).
    pub value: f64,
    /// `∂value/∂b`, the sensitivity of the optimal value to the USV position (W/m).
    pub usv_gradient: Vector2<f64>,
}

/// Noise-normalized effective channel towards the USV: `sqrt(ρ/σ_h²) h_c`.
fn usv_channel(params: &Params, uav: &Vector3<f64>, usv: &Vector2<f64>) -> CVector {
    let h = comm_channel(params, uav, usv, Complex64::new(1.0, 0.0));
    h * Complex64::from((params.duty() / params.noise_hover()).sqrt())
}

/// Noise-normalized effective sensing channel of a target with the MRC combiner:
/// `sqrt(ρ M / σ_s²) c_k a_k`, so that the SINR of (sen121) is `|gᴴ v_k|² / (Σ_j |gᴴ v_j|² + 1)`.
pub fn target_channel(params: &Params, uav: &Vector3<f64>, target: &Vector2<f64>) -> CVector {
    let t = on_water(target);
    let d = (uav - t).norm();
    let a = steering(params.array, params.antennas, uav, &t);
    let scale = (params.duty() * params.antennas as f64 / params.noise_sense()).sqrt()
        * sensing_amplitude(params, d);
    a * Complex64::from(scale)
}

/// Real and imaginary parts of `gᴴ b` as affine expressions of the beam's variables
/// (`re[m]`, `im[m]`).
fn inner_expr(g: &CVector, re: &[Var], im: &[Var]) -> (Affine, Affine) {
    let mut real = c(0.0);
    let mut imag = c(0.0);
    for m in 0..g.len() {
        let (gr, gi) = (g[m].re, g[m].im);
        real = real + v(re[m]) * gr + v(im[m]) * gi;
        imag = imag + v(im[m]) * gr - v(re[m]) * gi;
    }
    (real, imag)
}

/// Rows of one SINR constraint: the zero row `Im(gᴴ b_own)` and the SOC rows.
fn sinr_rows(
    g: &CVector,
    own: &(Vec<Var>, Vec<Var>),
    interferers: &[&(Vec<Var>, Vec<Var>)],
    sinr: f64,
) -> (Affine, Vec<Affine>) {
    let (re, im) = inner_expr(g, &own.0, &own.1);
    // Re(gᴴ b_own) / sqrt(γ) ≥ ‖(gᴴ b_j)_{j ∈ S}, 1‖: the same set as the form with the own
    // beam on both sides, but well conditioned at high SINR (Γ_c = 13 bit/s/Hz is 39 dB).
    let mut soc = vec![re * (1.0 / sinr.sqrt())];
    for b in interferers {
        let (r, i) = inner_expr(g, &b.0, &b.1);
        soc.push(r);
        soc.push(i);
    }
    soc.push(c(1.0));
    (im, soc)
}

/// Solves P6 for one slot.
pub fn solve_slot(
    params: &Params,
    uav: &Vector3<f64>,
    usv: &Vector2<f64>,
    targets: &[ScheduledTarget],
    budget: Budget,
) -> Result<SlotBeams, SolveError> {
    solve_slot_robust(params, uav, usv, &[], targets, budget)
}

/// P6 with the communication constraint also imposed at `also` (positions near the predicted
/// USV position `usv`), so that the beams tolerate the USV's tracking error: the in-loop
/// replanner designs beams for a predicted position that the realized one misses by a metre or
/// two, and the 39 dB SINR of Γ_c = 13 bit/s/Hz leaves no room for sensing leakage.
pub fn solve_slot_robust(
    params: &Params,
    uav: &Vector3<f64>,
    usv: &Vector2<f64>,
    also: &[Vector2<f64>],
    targets: &[ScheduledTarget],
    budget: Budget,
) -> Result<SlotBeams, SolveError> {
    if also.is_empty() && targets.len() <= 1 {
        return closed_form(params, uav, usv, targets.first(), budget);
    }
    solve_socp(params, uav, usv, also, targets, budget)
}

/// Least total power and its beams for the communication SINR and at most one target's
/// sensing SINR, in closed form. For a fixed sensing beam `v` the best `w` is MRT towards `g`
/// with `‖w‖² = c (|gᴴ v|² + 1)`, `c = γ_c / ‖g‖²`; what is left is
/// `min vᴴ Q v s.t. |aᴴ v|² ≥ γ_s` with `Q = I + c g gᴴ`, whose optimum (Cauchy-Schwarz) is
/// `v ∝ Q⁻¹ a` with value `γ_s / (aᴴ Q⁻¹ a)`; Sherman-Morrison gives
/// `Q⁻¹ a = a − c (gᴴ a) g / (1 + c ‖g‖²)`. The total is `γ_s / (aᴴ Q⁻¹ a) + c`.
///
/// The soft budget's objective `P + penalty · max(0, P − p_max)` increases with the power `P`
/// and its constraints on the beams are the SINRs alone, so the same beams are optimal for it;
/// under the hard budget a least power above `p_max` is infeasibility. The USV gradient is the
/// central difference of the closed-form value.
fn closed_form(
    params: &Params,
    uav: &Vector3<f64>,
    usv: &Vector2<f64>,
    target: Option<&ScheduledTarget>,
    budget: Budget,
) -> Result<SlotBeams, SolveError> {
    let gamma_c = params.comm_snr_threshold();
    let a = target.map(|t| (target_channel(params, uav, &t.position), t.sinr.max(1e-9)));
    // Beams and total power with the USV at `b`.
    let beams = |b: &Vector2<f64>| -> (CVector, Option<CVector>, f64) {
        let g = usv_channel(params, uav, b);
        let gg = models::array::power(&g);
        let c = gamma_c / gg;
        let (v, leak) = match &a {
            None => (None, 0.0),
            Some((a, gamma_s)) => {
                let (u, s) = whitened(&g, gg, c, a);
                let v = u * Complex64::from(gamma_s.sqrt() / s);
                let leak = models::array::inner(&g, &v).norm_sqr();
                (Some(v), leak)
            }
        };
        let w = &g * Complex64::from((c * (leak + 1.0)).sqrt() / gg.sqrt());
        let power = models::array::power(&w) + v.as_ref().map_or(0.0, models::array::power);
        (w, v, power)
    };
    let value = |power: f64| match budget {
        Budget::Hard => power,
        Budget::Soft { penalty } => power + penalty * (power - params.p_max).max(0.0),
    };
    let (w, v, power) = beams(usv);
    if matches!(budget, Budget::Hard) && power > params.p_max {
        return Err(SolveError::Status {
            status: clarabel::solver::SolverStatus::PrimalInfeasible,
            iterations: 0,
        });
    }
    let h = 1e-3;
    let mut grad = Vector2::zeros();
    for axis in 0..2 {
        let (mut plus, mut minus) = (*usv, *usv);
        plus[axis] += h;
        minus[axis] -= h;
        grad[axis] = (value(beams(&plus).2) - value(beams(&minus).2)) / (2.0 * h);
    }
    Ok(SlotBeams {
        w,
        v: target.iter().map(|t| t.index).zip(v).collect(),
        power,
        excess: (power - params.p_max).max(0.0),
        value: value(power),
        usv_gradient: grad,
    })
}

/// The least total power of a slot with one target, which the closed form of P6 shows is affine in
/// the target's SINR requirement `γ_s`: `P(γ_s) = γ_s / (aᴴ Q⁻¹ a) + γ_c / ‖g‖²`. Returns the
/// slope (W per unit of SINR) and the intercept (W, the communication beam alone).
pub fn single_target_power(
    params: &Params,
    uav: &Vector3<f64>,
    usv: &Vector2<f64>,
    target: &Vector2<f64>,
) -> (f64, f64) {
    let g = usv_channel(params, uav, usv);
    let a = target_channel(params, uav, target);
    let gg = models::array::power(&g);
    let c = params.comm_snr_threshold() / gg;
    let (_, s) = whitened(&g, gg, c, &a);
    (1.0 / s, c)
}

/// `Q⁻¹ a` and `aᴴ Q⁻¹ a` for `Q = I + c g gᴴ` (`gg = ‖g‖²`), by Sherman-Morrison:
/// `Q⁻¹ a = a − c (gᴴ a) g / (1 + c ‖g‖²)`.
fn whitened(g: &CVector, gg: f64, c: f64, a: &CVector) -> (CVector, f64) {
    let u = a - g * (models::array::inner(g, a) * (c / (1.0 + c * gg)));
    let s = models::array::inner(a, &u).re;
    (u, s)
}

/// P6 as the SOCP of the module documentation.
fn solve_socp(
    params: &Params,
    uav: &Vector3<f64>,
    usv: &Vector2<f64>,
    also: &[Vector2<f64>],
    targets: &[ScheduledTarget],
    budget: Budget,
) -> Result<SlotBeams, SolveError> {
    let m = params.antennas;
    let gamma_c = params.comm_snr_threshold();
    let mut p = Problem::new();
    let w = (p.vars("w_re", m), p.vars("w_im", m));
    let vs: Vec<(Vec<Var>, Vec<Var>)> = targets
        .iter()
        .map(|_| (p.vars("v_re", m), p.vars("v_im", m)))
        .collect();
    let all: Vec<Var> =
        w.0.iter()
            .chain(&w.1)
            .chain(vs.iter().flat_map(|(r, i)| r.iter().chain(i)))
            .copied()
            .collect();
    for &x in &all {
        p.minimize_square(1.0, &v(x));
    }
    let budget_rhs = match budget {
        Budget::Hard => c(params.p_max),
        Budget::Soft { penalty } => {
            let e = p.var("excess");
            p.nonneg(v(e));
            p.minimize(&(v(e) * penalty));
            v(e) + params.p_max
        }
    };
    p.rotated_soc(budget_rhs, c(1.0), all.iter().map(|&x| v(x)).collect());

    // Sensing SINR of every scheduled target (sen121), interference from the other targets.
    for (k, t) in targets.iter().enumerate() {
        let g = target_channel(params, uav, &t.position);
        let others: Vec<&(Vec<Var>, Vec<Var>)> = vs
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != k)
            .map(|(_, b)| b)
            .collect();
        let (zero, soc) = sinr_rows(&g, &vs[k], &others, t.sinr.max(1e-9));
        p.zero(zero);
        p.soc(soc);
    }
    // Communication SINR at the USV with sensing interference; its rows come last so that
    // their duals can be found for the sensitivity.
    let comm_rows = |g: &CVector| {
        let interf: Vec<&(Vec<Var>, Vec<Var>)> = vs.iter().collect();
        sinr_rows(g, &w, &interf, gamma_c)
    };
    for b in also {
        let (_, soc) = comm_rows(&usv_channel(params, uav, b));
        // The phase of w is fixed by the nominal position; elsewhere gᴴw is complex, so the
        // constraint uses |gᴴ w| ≥ Re(e^{-jθ} gᴴ w): the SOC on Re alone is a safe inner bound.
        p.soc(soc);
    }
    let first_comm_row = p.rows();
    let g_usv = usv_channel(params, uav, usv);
    let (zero, soc) = comm_rows(&g_usv);
    p.zero(zero);
    p.soc(soc);

    let sol = p.solve()?;
    let beam = |(re, im): &(Vec<Var>, Vec<Var>)| {
        CVector::from_fn(m, |i, _| Complex64::new(sol.get(re[i]), sol.get(im[i])))
    };
    let w_beam = beam(&w);
    let v_beams: Vec<(usize, CVector)> = targets
        .iter()
        .zip(&vs)
        .map(|(t, b)| (t.index, beam(b)))
        .collect();
    let power = models::array::power(&w_beam)
        + v_beams
            .iter()
            .map(|(_, b)| models::array::power(b))
            .sum::<f64>();

    // Envelope theorem: d value / dθ = −Σ_r z_r ∂e_r(x*; θ)/∂θ over the rows that depend on the
    // USV position (the communication constraint), by central differences of the channel.
    let duals = &sol.duals[first_comm_row..];
    let row_values = |b: &Vector2<f64>| -> Vec<f64> {
        let (zero, soc) = comm_rows(&usv_channel(params, uav, b));
        std::iter::once(zero)
            .chain(soc)
            .map(|e| sol.eval(&e))
            .collect()
    };
    let h = 1e-3;
    let mut grad = Vector2::zeros();
    for axis in 0..2 {
        let mut plus = *usv;
        let mut minus = *usv;
        plus[axis] += h;
        minus[axis] -= h;
        let (rp, rm) = (row_values(&plus), row_values(&minus));
        grad[axis] = -duals
            .iter()
            .zip(rp.iter().zip(&rm))
            .map(|(z, (a, b))| z * (a - b) / (2.0 * h))
            .sum::<f64>();
    }
    Ok(SlotBeams {
        w: w_beam,
        v: v_beams,
        power,
        excess: (power - params.p_max).max(0.0),
        value: sol.objective,
        usv_gradient: grad,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use models::channel::at_altitude;
    use models::signal::{hovering_comm_sinr, mrt_sensing_snr, sensing_sinr_mrc};
    use models::thresholds::comm_power_for_distance;

    fn spec_params() -> Params {
        Params::default() // beta 14.8 dBm, as in the measurements of docs/model.md §20
    }

    #[test]
    fn the_closed_form_matches_the_socp() {
        let p = spec_params();
        let q = Vector2::new(150.0, 150.0);
        let uav = at_altitude(&p, &q);
        let cases = [
            (
                Vector2::new(-10.0, 0.0),
                Some((Vector2::new(60.0, 0.0), 2.0)),
            ),
            (
                Vector2::new(30.0, -40.0),
                Some((Vector2::new(-20.0, 70.0), 5.0)),
            ),
            (Vector2::new(50.0, 0.0), Some((Vector2::new(0.0, 0.0), 2.0))),
            // Next to the target: hundreds of watts (docs/model.md §20).
            (
                Vector2::new(-10.0, 0.0),
                Some((Vector2::new(0.0, 0.0), 2.0)),
            ),
            (Vector2::new(80.0, 60.0), None),
        ];
        for (usv_off, target) in cases {
            let usv = q + usv_off;
            let targets: Vec<ScheduledTarget> = target
                .iter()
                .map(|&(off, sinr)| ScheduledTarget {
                    index: 7,
                    position: q + off,
                    sinr,
                })
                .collect();
            for budget in [Budget::Hard, Budget::Soft { penalty: 1e3 }] {
                let closed = closed_form(&p, &uav, &usv, targets.first(), budget);
                let socp = solve_socp(&p, &uav, &usv, &[], &targets, budget);
                let (closed, socp) = match (closed, socp) {
                    (Ok(a), Ok(b)) => (a, b),
                    (Err(_), Err(_)) => continue,
                    (a, b) => panic!("{usv_off:?} {budget:?}: closed {a:?}, SOCP {b:?}"),
                };
                let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol * b.abs().max(1.0);
                assert!(
                    close(closed.power, socp.power, 1e-5),
                    "{closed:?} vs {socp:?}"
                );
                assert!(
                    close(closed.value, socp.value, 1e-5),
                    "{closed:?} vs {socp:?}"
                );
                assert!(close(closed.excess, socp.excess, 1e-5));
                for axis in 0..2 {
                    let (a, b) = (closed.usv_gradient[axis], socp.usv_gradient[axis]);
                    assert!((a - b).abs() <= 1e-3 * b.abs() + 1e-4, "{a} vs {b}");
                }
                assert_eq!(closed.v.len(), targets.len());
                // The beams meet the SINRs with the models.
                let h = comm_channel(&p, &uav, &usv, Complex64::new(1.0, 0.0));
                let vs: Vec<&CVector> = closed.v.iter().map(|(_, b)| b).collect();
                let r = models::signal::rate(hovering_comm_sinr(&p, &h, &closed.w, &vs));
                assert!(r >= p.gamma_c - 1e-9, "rate {r}");
                for (t, b) in targets.iter().zip(&vs) {
                    let sinr = sensing_sinr_mrc(&p, &uav, &t.position, b, &[]);
                    assert!((sinr / t.sinr - 1.0).abs() < 1e-9, "{sinr}");
                }
            }
        }
    }

    #[test]
    fn comm_only_is_mrt_with_the_least_power() {
        let p = spec_params();
        let uav = at_altitude(&p, &Vector2::new(150.0, 150.0));
        let usv = Vector2::new(170.0, 140.0);
        let s = solve_slot(&p, &uav, &usv, &[], Budget::Hard).unwrap();
        let d = models::signal::distance(&uav, &usv);
        let want = comm_power_for_distance(&p, d);
        assert!((s.power / want - 1.0).abs() < 1e-4, "{} vs {want}", s.power);
        let a = steering(p.array, p.antennas, &uav, &on_water(&usv));
        let corr = models::array::inner(&a, &s.w).norm() / (s.w.norm() * a.norm());
        assert!(corr > 1.0 - 1e-6, "the beam is MRT");
    }

    #[test]
    fn one_target_no_interference_is_mrt_with_the_least_power() {
        // Target straight below (cos φ = 1), USV where cos φ = 0.5: for M = 4 the two steering
        // vectors are orthogonal, so MRT beams do not interfere and the optimum is known in
        // closed form: each beam MRT with the least power for its own SINR.
        let p = Params {
            p_max: 100.0,
            ..spec_params()
        };
        let uav = at_altitude(&p, &Vector2::new(0.0, 0.0));
        let target = Vector2::new(0.0, 0.0);
        let usv = Vector2::new((200.0f64.powi(2) - 100.0f64.powi(2)).sqrt(), 0.0);
        let sinr = 10.0;
        let t = ScheduledTarget {
            index: 0,
            position: target,
            sinr,
        };
        let s = solve_slot(&p, &uav, &usv, &[t], Budget::Hard).unwrap();
        let (_, v) = &s.v[0];
        let sensing = sinr / mrt_sensing_snr(&p, 1.0, 100.0);
        let comm = comm_power_for_distance(&p, 200.0);
        let got = models::array::power(v);
        assert!((got / sensing - 1.0).abs() < 1e-4, "{got} vs {sensing}");
        assert!((s.power / (sensing + comm) - 1.0).abs() < 1e-4);
        let a = steering(p.array, p.antennas, &uav, &on_water(&target));
        assert!(models::array::inner(&a, v).norm() / (v.norm() * a.norm()) > 1.0 - 1e-6);
        let achieved = sensing_sinr_mrc(&p, &uav, &target, v, &[]);
        assert!((achieved / sinr - 1.0).abs() < 1e-4, "{achieved}");
    }

    #[test]
    fn constraints_hold_when_evaluated_with_the_models() {
        let p = spec_params();
        let uav = at_altitude(&p, &Vector2::new(150.0, 150.0));
        let usv = Vector2::new(150.0, 200.0);
        let targets = [
            ScheduledTarget {
                index: 3,
                position: Vector2::new(180.0, 150.0),
                sinr: 2.0,
            },
            ScheduledTarget {
                index: 5,
                position: Vector2::new(150.0, 60.0),
                sinr: 4.0,
            },
        ];
        let s = solve_slot(&p, &uav, &usv, &targets, Budget::Soft { penalty: 1e3 }).unwrap();
        let h = comm_channel(&p, &uav, &usv, Complex64::new(1.0, 0.0));
        let vs: Vec<&CVector> = s.v.iter().map(|(_, b)| b).collect();
        let rate = models::signal::rate(hovering_comm_sinr(&p, &h, &s.w, &vs));
        assert!(rate >= p.gamma_c - 1e-5, "rate {rate}");
        for (k, t) in targets.iter().enumerate() {
            let others: Vec<&CVector> = vs
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != k)
                .map(|(_, b)| *b)
                .collect();
            let sinr = sensing_sinr_mrc(&p, &uav, &t.position, vs[k], &others);
            assert!(sinr >= t.sinr * (1.0 - 1e-5), "target {k}: {sinr}");
        }
        assert!((s.excess - (s.power - p.p_max).max(0.0)).abs() < 1e-9);
    }

    #[test]
    fn spec_table_of_sensing_power_next_to_the_usv() {
        // docs/model.md §20: UAV at (150, 150, 100), target and USV on opposite sides,
        // per-slot sensing SINR 2; total radiated power (W).
        let p = spec_params();
        let q = Vector2::new(150.0, 150.0);
        let uav = at_altitude(&p, &q);
        for (usv_off, target_off, want) in [
            (10.0, 60.0, 5.78),
            (10.0, 100.0, 5.38),
            (50.0, 0.0, 8.07),
            (50.0, 30.0, 10.4),
            (100.0, 60.0, 19.0),
        ] {
            let usv = q + Vector2::new(-usv_off, 0.0);
            let t = ScheduledTarget {
                index: 0,
                position: q + Vector2::new(target_off, 0.0),
                sinr: 2.0,
            };
            let s = solve_slot(&p, &uav, &usv, &[t], Budget::Soft { penalty: 1e3 }).unwrap();
            assert!(
                (s.power - want).abs() < 0.02 * want + 0.05,
                "USV {usv_off} m, target {target_off} m: {} W vs {want} W (docs/model.md §20)",
                s.power
            );
        }
    }

    #[test]
    fn a_hopeless_slot_is_infeasible_under_a_hard_budget_and_reports_its_excess_when_soft() {
        let p = spec_params();
        let q = Vector2::new(150.0, 150.0);
        let uav = at_altitude(&p, &q);
        let usv = q + Vector2::new(-10.0, 0.0);
        let t = ScheduledTarget {
            index: 0,
            position: q,
            sinr: 2.0,
        };
        assert!(solve_slot(&p, &uav, &usv, &[t], Budget::Hard).is_err());
        let s = solve_slot(&p, &uav, &usv, &[t], Budget::Soft { penalty: 1e3 }).unwrap();
        // docs/model.md §20: 328 W.
        assert!((s.power - 328.0).abs() < 0.03 * 328.0, "{}", s.power);
        assert!(s.excess > 300.0);
    }

    #[test]
    fn the_usv_gradient_matches_finite_differences_of_the_optimal_value() {
        let p = spec_params();
        let uav = at_altitude(&p, &Vector2::new(150.0, 150.0));
        let usv = Vector2::new(120.0, 170.0);
        let targets = [ScheduledTarget {
            index: 0,
            position: Vector2::new(200.0, 150.0),
            sinr: 3.0,
        }];
        let s = solve_slot(&p, &uav, &usv, &targets, Budget::Hard).unwrap();
        for axis in 0..2 {
            let h = 0.05;
            let mut a = usv;
            let mut b = usv;
            a[axis] += h;
            b[axis] -= h;
            let va = solve_slot(&p, &uav, &a, &targets, Budget::Hard)
                .unwrap()
                .value;
            let vb = solve_slot(&p, &uav, &b, &targets, Budget::Hard)
                .unwrap()
                .value;
            let fd = (va - vb) / (2.0 * h);
            assert!(
                (s.usv_gradient[axis] - fd).abs() < 0.02 * fd.abs() + 1e-4,
                "axis {axis}: dual {} vs finite difference {fd}",
                s.usv_gradient[axis]
            );
        }
    }
}
