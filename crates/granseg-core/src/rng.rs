//! Reproducible random-number streams.
//!
//! One master seed per run. Every independent piece of work (a time step and a
//! cell block, a replica, a particle block) gets its own stream derived from
//! `(seed, k1, k2, k3)` by SplitMix64 hashing, so that results never depend on
//! which thread ran which piece. Never use a thread-local RNG.

use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The generator used throughout granseg.
pub type Rng = Xoshiro256PlusPlus;

/// SplitMix64 finaliser (Steele, Lea and Flood 2014): a bijective 64-bit mixer.
#[inline]
pub fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A stream keyed by the master `seed` and three integers (for example
/// `(step, cell_block, purpose)`). Distinct keys give statistically
/// independent streams; the same key always gives the same stream.
pub fn stream(seed: u64, k1: u64, k2: u64, k3: u64) -> Rng {
    let mut h = splitmix64(seed ^ 0x6772_616E_7365_6721); // "granseg!"
    h = splitmix64(h ^ k1);
    h = splitmix64(h ^ k2.rotate_left(21));
    h = splitmix64(h ^ k3.rotate_left(42));
    Xoshiro256PlusPlus::seed_from_u64(h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng as _;

    #[test]
    fn same_key_same_stream_different_key_different_stream() {
        let a: u64 = stream(7, 1, 2, 3).next_u64();
        let b: u64 = stream(7, 1, 2, 3).next_u64();
        let c: u64 = stream(7, 1, 2, 4).next_u64();
        let d: u64 = stream(8, 1, 2, 3).next_u64();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(a, d);
    }
}
