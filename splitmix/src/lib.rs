//! One seeded random generator, so that everything random in the project (the rescue world,
//! the compiler's test data) repeats exactly from one seed on every platform.
//!
//! It is SplitMix64 (Steele, Lea and Flood, 2014): one 64-bit state, an additive step and a
//! mixing function; fast, statistically sound for simulation, not cryptographic. It does not
//! reproduce Java's generators, so a run seeded like an RCRS run draws different values.

/// The step SplitMix64 adds to its state: 2^64 divided by the golden ratio, odd.
pub const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's finaliser: a bijection of 64-bit words that spreads every input bit over the
/// whole output, the same one hashers use to finish (`mix(state + GOLDEN_GAMMA)`).
pub fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// SplitMix64.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator whose whole output is fixed by `seed`.
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64 { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GOLDEN_GAMMA);
        mix(self.state)
    }

    /// A uniform integer in `0..bound` (`bound` > 0), without modulo bias (Lemire's method
    /// with rejection). Returns 0 when `bound` is 0.
    pub fn below(&mut self, bound: u64) -> u64 {
        if bound == 0 {
            return 0;
        }
        let threshold = bound.wrapping_neg() % bound;
        loop {
            let product = u128::from(self.next_u64()) * u128::from(bound);
            if (product as u64) >= threshold {
                return (product >> 64) as u64;
            }
        }
    }

    /// `next_u64() % bound` (`bound` 0 taken as 1): slightly biased towards small values
    /// whenever `bound` does not divide 2^64. Kept for the compiler's fixtures (generated rule
    /// bases, random inputs, the Rust back end's corpus), whose data must stay the same for a
    /// seed; anything new draws with [`SplitMix64::below`].
    pub fn below_by_modulo(&mut self, bound: u64) -> u64 {
        self.next_u64() % bound.max(1)
    }

    /// A uniform float in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// An index drawn with probability proportional to `weights`; `None` if they sum to 0.
    pub fn weighted(&mut self, weights: &[u32]) -> Option<usize> {
        let total: u64 = weights.iter().map(|&w| u64::from(w)).sum();
        if total == 0 {
            return None;
        }
        let mut pick = self.below(total);
        for (i, &w) in weights.iter().enumerate() {
            if pick < u64::from(w) {
                return Some(i);
            }
            pick -= u64::from(w);
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_sequence() {
        // Reference values of SplitMix64 seeded with 1234567.
        let mut r = SplitMix64::new(1234567);
        assert_eq!(r.next_u64(), 6457827717110365317);
        assert_eq!(r.next_u64(), 3203168211198807973);
    }

    #[test]
    fn modulo_draw_is_the_remainder_of_the_next_word() {
        let (mut a, mut b) = (SplitMix64::new(99), SplitMix64::new(99));
        for bound in [0, 1, 6, 20, 4001] {
            assert_eq!(a.below_by_modulo(bound), b.next_u64() % bound.max(1));
        }
    }

    #[test]
    fn bounded_and_weighted() {
        let mut r = SplitMix64::new(7);
        let mut counts = [0u32; 3];
        for _ in 0..40_000 {
            assert!(r.below(10) < 10);
            let u = r.unit();
            assert!((0.0..1.0).contains(&u));
            counts[r.weighted(&[2, 1, 1]).unwrap()] += 1;
        }
        assert!(counts[0] > 19_000 && counts[0] < 21_000, "{counts:?}");
        assert_eq!(r.weighted(&[0, 0]), None);
        assert_eq!(r.weighted(&[0, 5]), Some(1));
    }
}
