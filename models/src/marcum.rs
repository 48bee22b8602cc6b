//! The first-order Marcum Q-function `Q₁(a, b)` and its inverse in `b`, in pure Rust: the
//! distribution of the envelope of a complex Gaussian with a non-zero mean (Rice), which is the
//! distribution of the link's gain given what the replanner knows of the channel
//! ([`crate::fading`]).
//!
//! If `ι ~ CN(m, σ²)` then `|ι|` is Rice distributed with `ν = |m|` and `s² = σ²/2` per real
//! dimension, and `2|ι|²/σ²` is non-central chi-square with two degrees of freedom and
//! non-centrality `2|m|²/σ²`. In normalized units `a = ν/s`, `u = r/s` the envelope's density is
//! `f(u) = u exp(−(u² + a²)/2) I₀(a u)` and
//!
//! `P(|ι| ≤ r) = 1 − Q₁(a, r/s) = ∫₀^{r/s} f(u) du`.
//!
//! Both tails are integrated directly (composite Gauss-Legendre on the smaller side of the
//! mean), never as `1 − (1 − tail)`, so a lower-tail probability of 1e-12 keeps its relative
//! accuracy. The density is evaluated as `u exp(−(u − a)²/2) · e^{−au} I₀(au)` with the
//! exponentially scaled Bessel function, so nothing overflows however large `a u` is (a channel
//! estimate with an NMSE of −200 dB gives `a ≈ 10¹⁰`).

/// `e^{−x} I₀(x)` for `x ≥ 0`: the power series below 20 (positive terms, no cancellation),
/// the asymptotic expansion `(2πx)^{−1/2} Σ_k ((2k−1)!!)² / (k! (8x)^k)` above, whose terms keep
/// shrinking well past double precision there.
pub fn bessel_i0_scaled(x: f64) -> f64 {
    let x = x.abs();
    if x < 20.0 {
        let q = 0.25 * x * x;
        let (mut term, mut sum) = (1.0, 1.0);
        let mut k = 1.0;
        while term > 1e-17 * sum {
            term *= q / (k * k);
            sum += term;
            k += 1.0;
        }
        sum * (-x).exp()
    } else {
        let (mut term, mut sum) = (1.0, 1.0);
        for k in 1..40 {
            let odd = (2 * k - 1) as f64;
            let next = term * odd * odd / (k as f64 * 8.0 * x);
            if next < 1e-17 * sum || next > term {
                break;
            }
            term = next;
            sum += term;
        }
        sum / (2.0 * std::f64::consts::PI * x).sqrt()
    }
}

/// The Rice density in normalized units, `u exp(−(u² + a²)/2) I₀(a u)`.
fn rice_density(a: f64, u: f64) -> f64 {
    if u <= 0.0 {
        return 0.0;
    }
    u * (-0.5 * (u - a) * (u - a)).exp() * bessel_i0_scaled(a * u)
}

/// 8-point Gauss-Legendre nodes and weights on [−1, 1].
const GL_NODES: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
const GL_WEIGHTS: [f64; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// Bracket width (normalized units) above the mean for the quantile search.
const TAIL_WIDTH: f64 = 12.0;

/// How far past `b` a tail is integrated when `b` lies `c ≥ 0` from the mean `a`, on the
/// tail's side: the density there falls like `exp(−cΔ − Δ²/2)` with the distance Δ, below
/// `e^{−34}` (1e-15) of the tail's mass at the returned Δ.
fn tail_width(c: f64) -> f64 {
    let c = c.max(0.0);
    (c * c + 68.0).sqrt() - c + 0.5
}

/// `∫_lo^hi f(u) du` by 8-point Gauss-Legendre on panels of width at most 1/2 (the density
/// varies on the scale 1).
fn integrate(a: f64, lo: f64, hi: f64) -> f64 {
    if hi <= lo {
        return 0.0;
    }
    let panels = ((hi - lo) / 0.5).ceil().max(1.0) as usize;
    let h = (hi - lo) / panels as f64;
    let mut sum = 0.0;
    for i in 0..panels {
        let mid = lo + (i as f64 + 0.5) * h;
        let half = 0.5 * h;
        for (x, w) in GL_NODES.iter().zip(GL_WEIGHTS) {
            sum += w * (rice_density(a, mid - half * x) + rice_density(a, mid + half * x));
        }
    }
    sum * 0.5 * h
}

/// The lower tail `1 − Q₁(a, b) = P(U ≤ b)` (normalized units), accurate however small.
pub fn marcum_q1_complement(a: f64, b: f64) -> f64 {
    let (a, b) = (a.abs(), b.max(0.0));
    if b == 0.0 {
        return 0.0;
    }
    if a == 0.0 {
        // Rayleigh: 1 − exp(−b²/2).
        return -(-0.5 * b * b).exp_m1();
    }
    if b <= a {
        integrate(a, (b - tail_width(a - b)).max(0.0), b).min(1.0)
    } else {
        (1.0 - integrate(a, b, b + tail_width(b - a))).max(0.0)
    }
}

/// The first-order Marcum Q-function `Q₁(a, b) = ∫_b^∞ u exp(−(u² + a²)/2) I₀(a u) du`.
pub fn marcum_q1(a: f64, b: f64) -> f64 {
    let (a, b) = (a.abs(), b.max(0.0));
    if b == 0.0 {
        return 1.0;
    }
    if a == 0.0 {
        return (-0.5 * b * b).exp();
    }
    if b <= a {
        (1.0 - integrate(a, (b - tail_width(a - b)).max(0.0), b)).max(0.0)
    } else {
        integrate(a, b, b + tail_width(b - a)).min(1.0)
    }
}

/// The `b` with `1 − Q₁(a, b) = p` (the `p`-quantile of the normalized Rice envelope), for
/// `p` in (0, 1): Newton's method on `ln P(U ≤ b)`, whose derivative is the density over the
/// probability, kept inside a bisection bracket. `None` for `p` outside (0, 1).
pub fn marcum_q1_complement_inverse(a: f64, p: f64) -> Option<f64> {
    if !(p > 0.0 && p < 1.0 && a.is_finite()) {
        return None;
    }
    let a = a.abs();
    if a == 0.0 {
        return Some((-2.0 * (-p).ln_1p()).sqrt());
    }
    let target = p.ln();
    let (mut lo, mut hi) = (0.0f64, a + TAIL_WIDTH + (-2.0 * (1.0 - p).ln()).sqrt());
    // Start from the Gaussian approximation U ≈ N(a, 1) with a rough normal quantile.
    let z = if p < 0.5 {
        -(-2.0 * p.ln()).sqrt() * 0.87
    } else {
        (-2.0 * (1.0 - p).ln()).sqrt() * 0.87
    };
    let mut b = (a + z).clamp(0.5 * a.min(hi), hi);
    for _ in 0..100 {
        let cdf = marcum_q1_complement(a, b);
        if cdf <= 0.0 {
            lo = b;
            b = 0.5 * (b + hi);
            continue;
        }
        let g = cdf.ln() - target;
        if g.abs() < 1e-12 {
            return Some(b);
        }
        if g > 0.0 {
            hi = b;
        } else {
            lo = b;
        }
        let slope = rice_density(a, b) / cdf;
        let mut next = if slope > 0.0 { b - g / slope } else { f64::NAN };
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - b).abs() <= 1e-15 * (1.0 + b) || hi - lo <= 1e-15 * (1.0 + b) {
            return Some(next);
        }
        b = next;
    }
    Some(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `I₀(x)` from its power series with plenty of terms (reference for moderate `x`).
    fn i0_reference(x: f64) -> f64 {
        let mut term = 1.0;
        let mut sum = 1.0;
        for k in 1..400 {
            term *= (0.5 * x) * (0.5 * x) / (k as f64 * k as f64);
            sum += term;
        }
        sum
    }

    #[test]
    fn the_scaled_bessel_function_matches_its_series_on_both_branches() {
        for x in [
            0.0f64, 0.3, 1.0, 5.0, 12.0, 19.9, 20.0, 25.0, 40.0, 80.0, 150.0,
        ] {
            let want = i0_reference(x) * (-x).exp();
            let got = bessel_i0_scaled(x);
            assert!((got / want - 1.0).abs() < 1e-12, "x = {x}: {got} vs {want}");
        }
        // Large arguments: e^{-x} I₀(x) → 1/sqrt(2πx).
        let x = 1e12;
        assert!(
            (bessel_i0_scaled(x) * (2.0 * std::f64::consts::PI * x).sqrt() - 1.0).abs() < 1e-12
        );
    }

    #[test]
    fn rayleigh_is_the_closed_form_and_the_tails_add_to_one() {
        for b in [0.1f64, 1.0, 2.5, 4.0] {
            let want = (-0.5 * b * b).exp();
            assert!((marcum_q1(0.0, b) - want).abs() < 1e-15);
            // A tiny a goes through the integration branch and must agree.
            assert!((marcum_q1(1e-9, b) - want).abs() < 1e-9, "b = {b}");
        }
        for (a, b) in [
            (0.5, 0.2),
            (3.0, 1.0),
            (3.0, 5.0),
            (20.0, 16.0),
            (200.0, 204.0),
        ] {
            let s = marcum_q1(a, b) + marcum_q1_complement(a, b);
            assert!((s - 1.0).abs() < 1e-12, "({a}, {b}): {s}");
        }
    }

    #[test]
    fn the_symmetry_identity_holds() {
        // Q₁(a, b) + Q₁(b, a) = 1 + e^{−(a²+b²)/2} I₀(ab), across both tails and branches.
        for (a, b) in [
            (0.5, 1.5),
            (1.0, 2.0),
            (3.0, 2.0),
            (6.0, 4.5),
            (10.0, 13.0),
            (30.0, 27.0),
        ] {
            let lhs = marcum_q1(a, b) + marcum_q1(b, a);
            let rhs = 1.0 + (-0.5 * (a - b) * (a - b)).exp() * bessel_i0_scaled(a * b);
            assert!((lhs - rhs).abs() < 1e-10, "({a}, {b}): {lhs} vs {rhs}");
        }
    }

    #[test]
    fn a_sharp_envelope_is_gaussian_around_its_mean() {
        // For large a, U ≈ N(a, 1) (plus an O(1/a) shift): the lower tail at a − 3.719 is
        // about Φ(−3.719) = 1e-4.
        let a = 1e6;
        let p = marcum_q1_complement(a, a - 3.719_016_5);
        assert!((p / 1e-4 - 1.0).abs() < 1e-3, "{p}");
    }

    #[test]
    fn the_inverse_inverts() {
        for a in [0.0, 0.7, 2.0, 8.0, 45.0, 1e4] {
            for p in [1e-12, 1e-6, 1e-4, 0.01, 0.3, 0.5, 0.9, 0.999] {
                let b = marcum_q1_complement_inverse(a, p).unwrap();
                let back = marcum_q1_complement(a, b);
                assert!(
                    (back / p - 1.0).abs() < 1e-8,
                    "a = {a}, p = {p}: b = {b}, P = {back}"
                );
            }
        }
        assert!(marcum_q1_complement_inverse(1.0, 0.0).is_none());
        assert!(marcum_q1_complement_inverse(1.0, 1.0).is_none());
        assert!(marcum_q1_complement_inverse(1.0, f64::NAN).is_none());
    }
}
