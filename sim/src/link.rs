//! The UAV-USV link's small-scale fading in a simulation: the draws of the Rician process of
//! [`models::fading`] (the Gauss-Markov scattered part and the pilot noise), slot by slot, and
//! what the replanner is told of them.
//!
//! Every draw is a deterministic function of `(seed, slot)` ([`normal`]), so a run does not
//! depend on thread scheduling, and with a per-slot correlation of 0 the coefficients are the
//! i.i.d. Rician draws the simulator made before the process had memory (the same seed mixing,
//! `truth.seed ^ 0xF00D`).

use models::fading::{ChannelState, LinkBelief, LinkModel};
use models::rng::normal;
use models::{Scenario, Truth};
use num_complex::Complex64;

/// Mixed into the run's seed for the fading draws.
pub const FADING_SEED: u64 = 0xF00D;
/// Mixed into the fading seed for the pilot noise.
pub const PILOT_SEED: u64 = 0x91_107;

/// One slot of the link: the true coefficient and what the replanner knows of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkSlot {
    /// The true coefficient ι of the slot.
    pub iota: Complex64,
    /// The replanner's belief about it.
    pub belief: LinkBelief,
}

/// The link's fading over one simulation (call [`LinkProcess::slot`] for slots 1, 2, ... in
/// order).
#[derive(Debug, Clone)]
pub struct LinkProcess {
    model: Option<LinkModel>,
    seed: u64,
    scattered: Option<Complex64>,
    last_estimate: Option<LinkBelief>,
}

/// A standard complex normal `(N₁ + j N₂)/√2` from `(seed, n)`.
fn complex_normal(seed: u64, n: usize) -> Complex64 {
    Complex64::new(normal(seed, n as u64, 0), normal(seed, n as u64, 1)) / 2f64.sqrt()
}

impl LinkProcess {
    /// The process of a scenario's `[truth]` (no fading: ι = 1 and known).
    pub fn new(scenario: &Scenario) -> LinkProcess {
        LinkProcess::of(&scenario.truth, scenario.params.slot)
    }

    /// The process of a `[truth]` table with slots of `slot` seconds.
    pub fn of(truth: &Truth, slot: f64) -> LinkProcess {
        LinkProcess {
            model: truth.link(slot),
            seed: truth.seed ^ FADING_SEED,
            scattered: None,
            last_estimate: None,
        }
    }

    /// Slot `n`: draws the coefficient (or takes `forced`, for tests that need a given fade),
    /// observes this slot's pilot, and returns what the channel state lets the replanner know.
    pub fn slot(&mut self, n: usize, forced: Option<Complex64>) -> LinkSlot {
        self.slot_blocked(n, forced, 0.0)
    }

    /// [`LinkProcess::slot`] with `loss_db` more path loss (a blockage, [`models::Faults`]):
    /// the coefficient is scaled by `10^(−loss_db/20)` before the pilot observes it, so the
    /// replanner learns the loss as it learns a fade (without fading, the pilot sees it
    /// exactly).
    pub fn slot_blocked(&mut self, n: usize, forced: Option<Complex64>, loss_db: f64) -> LinkSlot {
        let scale = if loss_db > 0.0 {
            10f64.powf(-loss_db / 20.0)
        } else {
            1.0
        };
        let Some(m) = self.model else {
            let iota = forced.unwrap_or(Complex64::new(1.0, 0.0)) * scale;
            let belief = if loss_db > 0.0 {
                LinkBelief::known(iota)
            } else {
                LinkBelief::unit()
            };
            return LinkSlot { iota, belief };
        };
        let f = m.fading;
        let s = f.step(self.scattered, complex_normal(self.seed, n));
        self.scattered = Some(s);
        let iota = forced.unwrap_or_else(|| f.coefficient(s)) * scale;
        let pilot = iota + complex_normal(self.seed ^ PILOT_SEED, n) * m.pilot_nmse.sqrt();
        let estimate = f.estimate(pilot, m.pilot_nmse);
        let belief = match m.state {
            ChannelState::None => f.prior(),
            ChannelState::Estimated => estimate,
            ChannelState::Delayed => self
                .last_estimate
                .map_or_else(|| f.prior(), |e| f.propagate(&e)),
        };
        self.last_estimate = Some(estimate);
        LinkSlot { iota, belief }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn truth(k_db: f64, correlation: f64, state: ChannelState, nmse_db: f64) -> Truth {
        Truth {
            fading: true,
            rician_k_db: k_db,
            fading_correlation: Some(correlation),
            channel_state: state,
            csi_nmse_db: nmse_db,
            seed: 42,
            ..Truth::default()
        }
    }

    fn draws(t: &Truth, n: usize) -> Vec<LinkSlot> {
        let mut p = LinkProcess::of(t, 1.0);
        (1..=n).map(|i| p.slot(i, None)).collect()
    }

    const N: usize = 200_000;

    #[test]
    fn the_process_has_unit_power_the_stated_k_factor_and_correlation() {
        for (k_db, rho) in [(15.0, 0.9), (15.0, 0.0), (3.0, 0.5)] {
            let t = truth(k_db, rho, ChannelState::Estimated, -30.0);
            let x = draws(&t, N);
            let n = N as f64;
            let power = x.iter().map(|s| s.iota.norm_sqr()).sum::<f64>() / n;
            // An AR(1) sequence of lag-1 correlation ρ has the effective sample size
            // n (1 − ρ)/(1 + ρ) for its mean; 5 standard errors of the power.
            let ess = n * (1.0 - rho) / (1.0 + rho);
            let k = 10f64.powf(k_db / 10.0);
            let var_power = (1.0 + 2.0 * k) / (k + 1.0).powi(2);
            assert!(
                (power - 1.0).abs() < 5.0 * (var_power / ess).sqrt(),
                "K {k_db} dB, rho {rho}: power {power}"
            );
            let mean = x.iter().map(|s| s.iota).sum::<Complex64>() / n;
            let scattered: Vec<Complex64> = x.iter().map(|s| s.iota - mean).collect();
            let var = scattered.iter().map(|s| s.norm_sqr()).sum::<f64>() / n;
            let k_hat = mean.norm_sqr() / var;
            assert!(
                (10.0 * k_hat.log10() - k_db).abs() < 0.1,
                "K {k_db} dB, rho {rho}: estimated {} dB",
                10.0 * k_hat.log10()
            );
            assert!(
                mean.im.abs() < 5.0 * (var / ess).sqrt(),
                "the LoS part is real"
            );
            for lag in [1usize, 2, 5] {
                let c = scattered
                    .iter()
                    .zip(&scattered[lag..])
                    .map(|(a, b)| (b * a.conj()).re)
                    .sum::<f64>()
                    / ((N - lag) as f64 * var);
                let want = rho.powi(lag as i32);
                assert!(
                    (c - want).abs() < 0.02,
                    "K {k_db} dB, rho {rho}, lag {lag}: correlation {c} vs {want}"
                );
            }
        }
    }

    #[test]
    fn zero_correlation_is_the_iid_draw_of_before() {
        // The draw before the process had memory: ι = μ + sqrt(1/(2(K+1))) (N₀ + j N₁).
        let t = truth(15.0, 0.0, ChannelState::None, -30.0);
        let seed = t.seed ^ FADING_SEED;
        let k = 10f64.powf(1.5);
        for (i, s) in draws(&t, 50).iter().enumerate() {
            let n = (i + 1) as u64;
            let nlos = (1.0 / (2.0 * (k + 1.0))).sqrt();
            let old = Complex64::new(
                (k / (k + 1.0)).sqrt() + nlos * normal(seed, n, 0),
                nlos * normal(seed, n, 1),
            );
            assert!((s.iota - old).norm() < 1e-14, "slot {n}");
        }
    }

    #[test]
    fn the_beliefs_are_calibrated_their_quantiles_are_exceeded_as_often_as_stated() {
        // For each channel state, the fraction of slots whose true gain falls below the
        // belief's ε-quantile is ε (binomial: 5% of 20 000 is 1000 ± 31).
        let (eps, n) = (0.05, 20_000);
        for state in [
            ChannelState::None,
            ChannelState::Delayed,
            ChannelState::Estimated,
        ] {
            let t = truth(15.0, 0.9, state, -20.0);
            let x = draws(&t, n);
            let below = x
                .iter()
                .filter(|s| s.iota.norm_sqr() < s.belief.gain_quantile(eps))
                .count() as f64;
            let want = eps * n as f64;
            // Delayed beliefs are correlated slot to slot: a wider band.
            assert!(
                (below - want).abs() < 6.0 * want.sqrt(),
                "{state:?}: {below} below the 1% quantile, want {want}"
            );
        }
    }

    #[test]
    fn the_estimate_has_the_stated_error() {
        let t = truth(15.0, 0.9, ChannelState::Estimated, -20.0);
        let m = t.link(1.0).unwrap();
        let x = draws(&t, N);
        let mse = x
            .iter()
            .map(|s| (s.iota - s.belief.mean).norm_sqr())
            .sum::<f64>()
            / N as f64;
        let vs = m.fading.scattered_power();
        let want = vs * 0.01 / (vs + 0.01);
        assert!((mse / want - 1.0).abs() < 0.02, "{mse} vs {want}");
        assert!(x.iter().all(|s| (s.belief.variance - want).abs() < 1e-15));
    }

    #[test]
    fn without_fading_the_link_is_the_planner_model() {
        let mut p = LinkProcess::of(&Truth::default(), 1.0);
        let s = p.slot(1, None);
        assert_eq!(s.iota, Complex64::new(1.0, 0.0));
        assert_eq!(s.belief, LinkBelief::unit());
    }
}
