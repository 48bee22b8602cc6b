//! The workspace's one seeded generator: SplitMix64 (Steele, Lea and Flood, "Fast splittable
//! pseudorandom number generators", OOPSLA 2014), as a stateless mixer of a key and as a
//! sequence from a seed.
//!
//! Everything random in the workspace that must not depend on threads or on the order work
//! finishes draws from here: the simulator's random flow ([`crate::current`]), the planner's
//! k-means++ seeding and order-search kicks, the replanner's measurement noise and every draw of
//! a Monte Carlo run. [`mix`] keys a draw by what it is for (a cell, a slot, a run index), so a
//! value never depends on how many values were drawn before it; [`SplitMix64`] is the sequential
//! form where a stream of values is wanted. Neither is cryptographic.

/// The golden-ratio increment of SplitMix64's state, `⌊2^64 / φ⌋`.
pub const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's output of the state `z` (its finalizer, without the increment).
fn finalize(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// SplitMix64 of one key: the first output of a [`SplitMix64`] started at `z`. Distinct keys
/// give unrelated outputs; keys are combined as `mix(a ^ mix(b))`.
pub fn mix(z: u64) -> u64 {
    finalize(z.wrapping_add(GAMMA))
}

/// The top 53 bits of `z` as a number in `[0, 1)`.
pub fn unit(z: u64) -> f64 {
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// A standard normal draw keyed by `(seed, a, b)` (two [`mix`]es and Box-Muller): the
/// simulator's measurement noise and the link's fading, so that runs do not depend on thread
/// scheduling.
pub fn normal(seed: u64, a: u64, b: u64) -> f64 {
    let u1 = (mix(seed ^ mix(a ^ mix(b))) >> 11) as f64 + 0.5;
    let u2 = (mix(seed ^ mix(a ^ mix(b ^ 0x5555))) >> 11) as f64;
    let scale = (1u64 << 53) as f64;
    (-2.0 * (u1 / scale).ln()).sqrt() * (2.0 * std::f64::consts::PI * u2 / scale).cos()
}

/// SplitMix64 as a sequence: `SplitMix64(seed)` yields `mix(seed)`, `mix(seed + GAMMA)`, ...
/// The field is the state.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(GAMMA);
        finalize(self.0)
    }

    /// The next number in `[0, 1)` (53 bits).
    pub fn next_f64(&mut self) -> f64 {
        unit(self.next_u64())
    }

    /// The next index in `0..n` (by remainder: its bias, below `n / 2^64`, does not matter
    /// for the kicks and seeds it picks). `n` must be positive.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_reference_outputs() {
        // The first outputs of SplitMix64 seeded with 1234567 (the reference implementation's
        // test vector, as in Vigna's splitmix64.c).
        let mut g = SplitMix64(1_234_567);
        let want = [
            6_457_827_717_110_365_317_u64,
            3_203_168_211_198_807_973,
            9_817_491_932_198_370_423,
            4_593_380_528_125_082_431,
            16_408_922_859_458_223_821,
        ];
        for w in want {
            assert_eq!(g.next_u64(), w);
        }
    }

    #[test]
    fn mix_is_the_first_output_and_the_sequence_is_mix_of_its_states() {
        for seed in [0, 1, 42, u64::MAX] {
            let mut g = SplitMix64(seed);
            assert_eq!(g.next_u64(), mix(seed));
            assert_eq!(g.next_u64(), mix(seed.wrapping_add(GAMMA)));
        }
    }

    #[test]
    fn unit_and_below_stay_in_range() {
        assert_eq!(unit(0), 0.0);
        assert!(unit(u64::MAX) < 1.0);
        let mut g = SplitMix64(7);
        let mut seen = [false; 5];
        for _ in 0..200 {
            let x = g.next_f64();
            assert!((0.0..1.0).contains(&x));
            seen[g.below(5)] = true;
        }
        assert!(seen.iter().all(|&s| s), "every index of 0..5 drawn");
    }
}
