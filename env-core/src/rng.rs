//! A small deterministic random number generator of our own: xoshiro256** (Blackman & Vigna),
//! seeded through SplitMix64. No dependency, no global state, no platform or thread-count
//! dependence: a robot's stream depends only on `(seed, index)`.
//!
//! Each robot of a batch owns one [`Rng`], made by [`Rng::for_robot`]`(seed, index)`, and draws
//! everything of its episodes (track lengths, randomised parameters, reset perturbations) from it
//! in a fixed order. So robot `i` of a batch reset with `seed` behaves bit for bit like a single
//! robot given `Rng::for_robot(seed, i)`, whatever the number of threads.
//!
//! ```
//! use env_core::rng::Rng;
//!
//! let mut a = Rng::for_robot(42, 3);
//! let mut b = Rng::for_robot(42, 3);
//! assert_eq!(a.next_u64(), b.next_u64());
//! let u = a.uniform(-1.0, 1.0);
//! assert!((-1.0..1.0).contains(&u));
//! ```

use crate::math::Real;

/// One step of SplitMix64: advances `state` and returns the next output.
#[inline]
pub fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    mix64(*state)
}

/// SplitMix64's output function: a bijective 64-bit mixer (a good hash of one word).
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// xoshiro256**: 256 bits of state, period 2²⁵⁶ − 1, passes BigCrush.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rng {
    s: [u64; 4],
}

impl Rng {
    /// The generator whose state is filled by SplitMix64 started at `seed` (the seeding its
    /// authors recommend; never the all-zero state).
    pub fn new(seed: u64) -> Self {
        let mut sm = seed;
        Self { s: std::array::from_fn(|_| splitmix64(&mut sm)) }
    }

    /// The stream of robot `index` of a batch seeded with `seed`: seeded from a hash of both, so
    /// that nearby seeds and indices give unrelated streams.
    pub fn for_robot(seed: u64, index: u64) -> Self {
        Self::new(mix64(seed ^ mix64(index.wrapping_add(0x6A09_E667_F3BC_C909))))
    }

    /// A generator from its raw state (tests against reference vectors); the state must not be
    /// all zero.
    pub fn from_state(s: [u64; 4]) -> Self {
        assert!(s != [0; 4], "xoshiro256** state must not be all zero");
        Self { s }
    }

    /// Next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in [0, 1) with 53 random bits.
    #[inline]
    pub fn unit(&mut self) -> Real {
        (self.next_u64() >> 11) as Real * (1.0 / (1u64 << 53) as Real)
    }

    /// Uniform in [`low`, `high`) (exactly `low` when `high == low`).
    #[inline]
    pub fn uniform(&mut self, low: Real, high: Real) -> Real {
        low + (high - low) * self.unit()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xoshiro256starstar_matches_the_reference_vector() {
        // The reference implementation from state {1, 2, 3, 4}.
        let mut r = Rng::from_state([1, 2, 3, 4]);
        let got: Vec<u64> = (0..4).map(|_| r.next_u64()).collect();
        assert_eq!(got, [11520, 0, 1509978240, 1215971899390074240]);
    }

    #[test]
    fn splitmix64_matches_the_reference_vector() {
        let mut s = 0;
        assert_eq!(splitmix64(&mut s), 0xE220_A839_7B1D_CDAF);
    }

    #[test]
    fn robot_streams_differ_and_repeat() {
        let first = |seed, i| Rng::for_robot(seed, i).next_u64();
        assert_eq!(first(7, 0), first(7, 0));
        let mut seen = std::collections::HashSet::new();
        for seed in 0..8 {
            for i in 0..64 {
                assert!(seen.insert(first(seed, i)), "stream ({seed}, {i}) collides");
            }
        }
    }

    #[test]
    fn unit_draws_are_in_range_with_the_right_mean() {
        let mut r = Rng::new(1);
        let n = 100_000;
        let mut sum = 0.0;
        for _ in 0..n {
            let u = r.unit();
            assert!((0.0..1.0).contains(&u));
            sum += u;
        }
        assert!((sum / n as Real - 0.5).abs() < 0.005);
        assert_eq!(r.uniform(2.0, 2.0), 2.0);
    }
}
