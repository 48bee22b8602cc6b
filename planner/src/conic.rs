//! A thin builder over Clarabel so that each subproblem reads like its equation.
//!
//! Clarabel solves `min ½xᵀPx + qᵀx  s.t.  Ax + s = b, s ∈ K`. Here a problem is built from
//! variable blocks (named at the call site, so that a subproblem reads like its equation) and
//! constraints on *affine expressions*: `soc([t, x1, x2])` means `t ≥ ‖(x1, x2)‖`,
//! `nonneg(e)` means `e ≥ 0`, `zero(e)` means `e = 0`. A cone constraint on `e(x) = cᵀx + d` becomes the row `−cᵀ` with
//! `b = d`, so that `s = b − Ax = e(x)`.
//!
//! A solve that does not reach `Solved` (or `AlmostSolved`, reduced accuracy) is an error value
//! carrying Clarabel's status, never a panic and never a silent fallback.

use crate::memo::{Key, Shared};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use std::ops::{Add, Mul, Neg, Sub};

/// Index of a scalar variable.
pub type Var = usize;

/// An affine expression `Σ c_i x_i + d`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Affine {
    /// `(variable, coefficient)` terms; a variable may repeat (coefficients add).
    pub terms: Vec<(Var, f64)>,
    /// The constant `d`.
    pub constant: f64,
}

impl Affine {
    /// The constant expression `d`.
    pub fn constant(d: f64) -> Self {
        Affine {
            terms: Vec::new(),
            constant: d,
        }
    }
    /// The expression `c x`.
    pub fn term(x: Var, c: f64) -> Self {
        Affine {
            terms: vec![(x, c)],
            constant: 0.0,
        }
    }
    /// Value at a point.
    pub fn eval(&self, x: &[f64]) -> f64 {
        self.constant + self.terms.iter().map(|&(i, c)| c * x[i]).sum::<f64>()
    }
}

/// The expression `x` of a variable.
pub fn v(x: Var) -> Affine {
    Affine::term(x, 1.0)
}

/// The constant expression `d`.
pub fn c(d: f64) -> Affine {
    Affine::constant(d)
}

impl Add for Affine {
    type Output = Affine;
    fn add(mut self, rhs: Affine) -> Affine {
        self.terms.extend(rhs.terms);
        self.constant += rhs.constant;
        self
    }
}
impl Sub for Affine {
    type Output = Affine;
    fn sub(self, rhs: Affine) -> Affine {
        self + (-rhs)
    }
}
impl Neg for Affine {
    type Output = Affine;
    fn neg(self) -> Affine {
        self * -1.0
    }
}
impl Mul<f64> for Affine {
    type Output = Affine;
    fn mul(mut self, k: f64) -> Affine {
        for t in &mut self.terms {
            t.1 *= k;
        }
        self.constant *= k;
        self
    }
}
impl Add<f64> for Affine {
    type Output = Affine;
    fn add(mut self, k: f64) -> Affine {
        self.constant += k;
        self
    }
}
impl Sub<f64> for Affine {
    type Output = Affine;
    fn sub(mut self, k: f64) -> Affine {
        self.constant -= k;
        self
    }
}

/// Why a conic solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// Clarabel rejected the problem data (a bug in the model that built it).
    #[error("solver setup failed: {0}")]
    Setup(String),
    /// Clarabel finished without a solution.
    #[error("solver status {status:?} after {iterations} iterations")]
    Status {
        /// Clarabel's final status.
        status: SolverStatus,
        /// Interior-point iterations taken.
        iterations: u32,
    },
}

enum Cone {
    Zero,
    Nonneg,
    Soc(usize),
}

/// Solves already made, while a caller holds the memo on ([`crate::share_solves`]).
pub(crate) static SOLVES: Shared<Result<Solution, SolveError>> = Shared::new();

/// A conic program under construction.
#[derive(Default)]
pub struct Problem {
    n: usize,
    p: Vec<(usize, usize, f64)>,
    q: Vec<f64>,
    rows: Vec<Affine>,
    cones: Vec<Cone>,
    /// Relative gap and feasibility tolerances and the KKT's static regularization, when not
    /// the defaults ([`Problem::set_accuracy`]).
    tolerance: Option<(f64, f64, f64)>,
}

/// A solved problem: primal point and objective.
#[derive(Debug, Clone)]
pub struct Solution {
    /// Primal values, indexed by [`Var`].
    pub x: Vec<f64>,
    /// Objective `½xᵀPx + qᵀx` (without constants the caller kept aside).
    pub objective: f64,
    /// Dual variables of every constraint row, in insertion order.
    pub duals: Vec<f64>,
}

impl Solution {
    /// Value of one variable.
    pub fn get(&self, x: Var) -> f64 {
        self.x[x]
    }
    /// Value of an expression.
    pub fn eval(&self, e: &Affine) -> f64 {
        e.eval(&self.x)
    }
}

impl Problem {
    /// An empty problem.
    pub fn new() -> Self {
        Self::default()
    }

    /// Solves to relative gap `gap` and feasibility `feas` with static KKT regularization
    /// `reg`, instead of the defaults (1e-6, 1e-7, Clarabel's 1e-8). The residuals cannot fall
    /// much below `reg`, so a tolerance near it costs many idle iterations.
    pub fn set_accuracy(&mut self, gap: f64, feas: f64, reg: f64) {
        self.tolerance = Some((gap, feas, reg));
    }

    /// Adds a block of `len` scalar variables; returns their indices. `_name` says at the call
    /// site what the block is (the builder keeps no names).
    pub fn vars(&mut self, _name: &str, len: usize) -> Vec<Var> {
        let start = self.n;
        self.n += len;
        self.q.resize(self.n, 0.0);
        (start..start + len).collect()
    }

    /// Adds one scalar variable.
    pub fn var(&mut self, name: &str) -> Var {
        self.vars(name, 1)[0]
    }

    /// Adds `e` to the objective (its constant is dropped).
    pub fn minimize(&mut self, e: &Affine) {
        for &(i, c) in &e.terms {
            self.q[i] += c;
        }
    }

    /// Adds `w · e²` to the objective, `w ≥ 0` (a convex quadratic term; the constant of `e`
    /// contributes its cross terms).
    pub fn minimize_square(&mut self, w: f64, e: &Affine) {
        // w (aᵀx + d)² = w xᵀ a aᵀ x + 2 w d aᵀx + w d². Clarabel's ½xᵀPx needs P = 2 w a aᵀ,
        // stored as its upper triangle: every ordered pair of terms adds 2 w c_a c_b to P_ii on
        // the diagonal, and half of that to the one stored copy P_ij of an off-diagonal pair.
        for &(i, ci) in &e.terms {
            self.q[i] += 2.0 * w * e.constant * ci;
            for &(j, cj) in &e.terms {
                let val = 2.0 * w * ci * cj;
                if i == j {
                    self.p.push((i, i, val));
                } else {
                    self.p.push((i.min(j), i.max(j), 0.5 * val));
                }
            }
        }
    }

    fn push(&mut self, e: Affine, cone: Cone) {
        self.rows.push(e);
        self.cones.push(cone);
    }

    /// `e = 0`.
    pub fn zero(&mut self, e: Affine) {
        self.push(e, Cone::Zero);
    }

    /// `e ≥ 0`.
    pub fn nonneg(&mut self, e: Affine) {
        self.push(e, Cone::Nonneg);
    }

    /// `a ≤ b`.
    pub fn le(&mut self, a: Affine, b: Affine) {
        self.nonneg(b - a);
    }

    /// `e[0] ≥ ‖e[1..]‖`.
    pub fn soc(&mut self, e: Vec<Affine>) {
        let k = e.len();
        for (i, row) in e.into_iter().enumerate() {
            self.push(row, if i == 0 { Cone::Soc(k) } else { Cone::Soc(0) });
        }
    }

    /// `‖x‖² ≤ y z` with `y, z ≥ 0` (rotated second-order cone), as
    /// `y + z ≥ ‖(2x, y − z)‖`.
    pub fn rotated_soc(&mut self, y: Affine, z: Affine, x: Vec<Affine>) {
        let mut rows = vec![y.clone() + z.clone()];
        rows.extend(x.into_iter().map(|e| e * 2.0));
        rows.push(y - z);
        self.soc(rows);
    }

    /// `l³ ≤ w t²` with `l, w, t ≥ 0`, as two rotated second-order cones through an auxiliary
    /// `a`: `a² ≤ w l` and `l² ≤ a t` (then `l⁴ ≤ a² t² ≤ w l t²`; conversely `a = l²/t`).
    /// Exact, and it keeps the problem on Clarabel's symmetric-cone path, which converges in
    /// far fewer iterations than the power cone `w^(1/3) t^(2/3) ≥ l`.
    pub fn cube_le(&mut self, l: Affine, w: Affine, t: Affine) {
        let a = self.var("cube_aux");
        self.rotated_soc(w, l.clone(), vec![v(a)]);
        self.rotated_soc(v(a), t, vec![l]);
    }

    /// Number of constraint rows.
    pub fn rows(&self) -> usize {
        self.rows.len()
    }

    /// The problem's whole data as words, the memo's key ([`crate::memo`]): the sizes, the
    /// tolerances, `P`'s triplets, `q`, every row's terms and constant, and the cones, each
    /// float by its bits (so `-0.0` and `0.0` are different problems, never the same one).
    fn key(&self) -> Vec<u64> {
        let terms: usize = self.rows.iter().map(|e| e.terms.len()).sum();
        let tolerance = if self.tolerance.is_some() { 4 } else { 1 };
        let words =
            2 + tolerance + 2 + 3 * self.p.len() + self.q.len() + 2 * terms + 3 * self.rows.len();
        let mut k = Vec::with_capacity(words);
        k.extend([self.n as u64, self.rows.len() as u64]);
        match self.tolerance {
            Some((gap, feas, reg)) => k.extend([1, gap.to_bits(), feas.to_bits(), reg.to_bits()]),
            None => k.push(0),
        }
        k.push(self.p.len() as u64);
        for &(i, j, val) in &self.p {
            k.extend([i as u64, j as u64, val.to_bits()]);
        }
        k.push(self.q.len() as u64);
        k.extend(self.q.iter().map(|x| x.to_bits()));
        for (e, cone) in self.rows.iter().zip(&self.cones) {
            k.push(match cone {
                Cone::Zero => 0,
                Cone::Nonneg => 1,
                Cone::Soc(len) => 2 + *len as u64,
            });
            k.push(e.terms.len() as u64);
            for &(j, c) in &e.terms {
                k.extend([j as u64, c.to_bits()]);
            }
            k.push(e.constant.to_bits());
        }
        debug_assert_eq!(k.len(), words, "the key's words counted exactly");
        k
    }

    /// Solves with Clarabel, or answers from the memo of solves when one is on
    /// ([`crate::share_solves`]): the same data solves to the same bits.
    pub fn solve(&self) -> Result<Solution, SolveError> {
        if !SOLVES.is_on() {
            return self.solve_now();
        }
        let key = Key::new(self.key());
        if let Some(known) = SOLVES.get(&key) {
            return known;
        }
        let r = self.solve_now();
        let bytes = match &r {
            Ok(s) => 8 * (s.x.len() + s.duals.len()) + 64,
            Err(_) => 64,
        };
        SOLVES.put(key, r.clone(), bytes);
        r
    }

    fn solve_now(&self) -> Result<Solution, SolveError> {
        let n = self.n;
        let m = self.rows.len();
        let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
        for &(i, j, val) in &self.p {
            pi.push(i);
            pj.push(j);
            pv.push(val);
        }
        let p = CscMatrix::new_from_triplets(n, n, pi, pj, pv);
        let (mut ai, mut aj, mut av) = (Vec::new(), Vec::new(), Vec::new());
        let mut b = Vec::with_capacity(m);
        for (r, e) in self.rows.iter().enumerate() {
            for &(j, c) in &e.terms {
                ai.push(r);
                aj.push(j);
                av.push(-c);
            }
            b.push(e.constant);
        }
        let a = CscMatrix::new_from_triplets(m, n, ai, aj, av);
        let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
        let mut r = 0;
        while r < m {
            match self.cones[r] {
                Cone::Zero | Cone::Nonneg => {
                    let zero = matches!(self.cones[r], Cone::Zero);
                    let mut k = 0;
                    while r + k < m
                        && match self.cones[r + k] {
                            Cone::Zero => zero,
                            Cone::Nonneg => !zero,
                            _ => false,
                        }
                    {
                        k += 1;
                    }
                    cones.push(if zero {
                        SupportedConeT::ZeroConeT(k)
                    } else {
                        SupportedConeT::NonnegativeConeT(k)
                    });
                    r += k;
                }
                Cone::Soc(k) => {
                    cones.push(SupportedConeT::SecondOrderConeT(k));
                    r += k;
                }
            }
        }
        match self.attempt(&p, &a, &b, &cones, false) {
            // A numerical stall (not infeasibility) is retried once with more conservative
            // interior-point settings; a second failure is the error.
            Err(SolveError::Status {
                status:
                    SolverStatus::InsufficientProgress
                    | SolverStatus::NumericalError
                    | SolverStatus::MaxIterations,
                ..
            }) => self.attempt(&p, &a, &b, &cones, true),
            other => other,
        }
    }

    fn attempt(
        &self,
        p: &CscMatrix<f64>,
        a: &CscMatrix<f64>,
        b: &[f64],
        cones: &[SupportedConeT<f64>],
        conservative: bool,
    ) -> Result<Solution, SolveError> {
        let mut builder = DefaultSettingsBuilder::default();
        // SCA iterates and P6 slots need 1e-6 relative accuracy at most (the verifier accepts
        // 1e-5); Clarabel's 1e-8 defaults cost about as many iterations again in the tail, and
        // its 1e-13 refinement tolerance many refinement solves per iteration (measured: the
        // KKT refinement at 1e-7 costs no accuracy here and saves a tenth of the time).
        builder
            .verbose(false)
            .max_iter(200)
            .tol_gap_abs(1e-6)
            .tol_gap_rel(1e-6)
            .tol_feas(1e-7)
            .iterative_refinement_reltol(1e-7)
            .iterative_refinement_abstol(1e-8);
        if let Some((gap, feas, reg)) = self.tolerance {
            builder
                .tol_gap_abs(gap)
                .tol_gap_rel(gap)
                .tol_feas(feas)
                .static_regularization_constant(reg);
        }
        if conservative {
            builder
                .max_iter(500)
                .max_step_fraction(0.9)
                .static_regularization_constant(1e-7)
                .iterative_refinement_reltol(1e-14);
        }
        let settings = builder
            .build()
            .map_err(|e| SolveError::Setup(e.to_string()))?;
        let mut solver = DefaultSolver::new(p, &self.q, a, b, cones, settings)
            .map_err(|e| SolveError::Setup(format!("{e:?}")))?;
        solver.solve();
        let sol = &solver.solution;
        match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(Solution {
                x: sol.x.clone(),
                objective: sol.obj_val,
                duals: sol.z.clone(),
            }),
            status => Err(SolveError::Status {
                status,
                iterations: sol.iterations,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_with_a_linear_constraint() {
        // min x² + y² s.t. x + y ≥ 1  →  0.5 at (0.5, 0.5).
        let mut p = Problem::new();
        let x = p.var("x");
        let y = p.var("y");
        p.minimize_square(1.0, &v(x));
        p.minimize_square(1.0, &v(y));
        p.nonneg(v(x) + v(y) - 1.0);
        let s = p.solve().unwrap();
        assert!((s.objective - 0.5).abs() < 1e-6);
        assert!((s.get(x) - 0.5).abs() < 1e-6);
    }

    #[test]
    fn square_of_an_affine_expression_with_cross_terms() {
        // min (x + 2y − 3)² + (x − y)²  has its minimum 0 at x = y = 1.
        let mut p = Problem::new();
        let x = p.var("x");
        let y = p.var("y");
        p.minimize_square(1.0, &(v(x) + v(y) * 2.0 - 3.0));
        p.minimize_square(1.0, &(v(x) - v(y)));
        let s = p.solve().unwrap();
        assert!((s.get(x) - 1.0).abs() < 1e-6 && (s.get(y) - 1.0).abs() < 1e-6);
        // Objective without the dropped constant 9: 0 − 9.
        assert!((s.objective + 9.0).abs() < 1e-5, "{}", s.objective);
    }

    #[test]
    fn second_order_cone() {
        // max 3x + 4y s.t. ‖(x, y)‖ ≤ 1  →  5 at (0.6, 0.8).
        let mut p = Problem::new();
        let x = p.var("x");
        let y = p.var("y");
        p.minimize(&(v(x) * -3.0 - v(y) * 4.0));
        p.soc(vec![c(1.0), v(x), v(y)]);
        let s = p.solve().unwrap();
        assert!((s.objective + 5.0).abs() < 1e-6);
        assert!((s.get(y) - 0.8).abs() < 1e-5);
    }

    #[test]
    fn rotated_cone_is_quad_over_lin() {
        // min t s.t. x² ≤ t·2, x = 3  →  t = 4.5.
        let mut p = Problem::new();
        let x = p.var("x");
        let t = p.var("t");
        p.minimize(&v(t));
        p.zero(v(x) - 3.0);
        p.rotated_soc(v(t), c(2.0), vec![v(x)]);
        let s = p.solve().unwrap();
        assert!((s.get(t) - 4.5).abs() < 1e-5, "{}", s.get(t));
    }

    #[test]
    fn cube_cone_is_exact() {
        // max l s.t. l³ ≤ w t², w = 2, t = 3  →  l = 18^(1/3); and min w s.t. l = 2, t = 1 → 8.
        let mut p = Problem::new();
        let l = p.var("l");
        p.minimize(&-v(l));
        p.cube_le(v(l), c(2.0), c(3.0));
        let s = p.solve().unwrap();
        assert!(
            (s.get(l) - 18f64.powf(1.0 / 3.0)).abs() < 1e-5,
            "{}",
            s.get(l)
        );
        let mut p = Problem::new();
        let w = p.var("w");
        p.minimize(&v(w));
        p.cube_le(c(2.0), v(w), c(1.0));
        let s = p.solve().unwrap();
        assert!((s.get(w) - 8.0).abs() < 1e-5, "{}", s.get(w));
        // 1 ≤ ξ² g (the ξ trick): min g at ξ = 2 is 1/4.
        let mut p = Problem::new();
        let g = p.var("g");
        p.minimize(&v(g));
        p.cube_le(c(1.0), v(g), c(2.0));
        let s = p.solve().unwrap();
        assert!((s.get(g) - 0.25).abs() < 1e-5, "{}", s.get(g));
    }

    #[test]
    fn infeasible_is_an_error_with_its_status() {
        let mut p = Problem::new();
        let x = p.var("x");
        p.minimize(&v(x));
        p.nonneg(v(x) - 2.0);
        p.nonneg(c(1.0) - v(x));
        match p.solve() {
            Err(SolveError::Status { status, .. }) => {
                assert_eq!(status, SolverStatus::PrimalInfeasible)
            }
            other => panic!("expected infeasible, got {other:?}"),
        }
    }
}
