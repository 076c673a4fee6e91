//! Named random streams and bit-sliced Bernoulli draws for the random-braking step.
//!
//! Every unit of work (one ring of one series × replica) draws from its own ChaCha8 stream
//! `(seed, stream)`; nothing else in the engine is random. Results therefore do not depend on
//! how units are spread over threads.

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The random stream of one unit of work: ChaCha8 keyed by `seed` (expanded by
/// `seed_from_u64`) on stream number `stream`. Distinct streams of one seed are independent
/// (ChaCha's 64-bit stream counter), so `stream = series × 2^32 + replica` gives every unit its own.
pub fn unit_rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

/// Binary digits kept of the braking probability: `p` is realised as `round(p · 2^32) / 2^32`,
/// so the `p` the engine simulates differs from the requested one by at most `2^-33`.
pub const P_RESOLUTION_BITS: u32 = 32;

/// Draws, for 64 vehicles at a time, independent Bernoulli(`p`) bits.
///
/// A bit of `U < p` for a uniform `U = 0.u1 u2 …` is decided by comparing binary digits from the
/// last set digit of `p` upwards, which works on 64 lanes at once with one random word per digit:
/// `p = 0.5` costs one `u64` for 64 vehicles, a general `p` at most [`P_RESOLUTION_BITS`].
#[derive(Clone, Debug)]
pub struct BrakeMasks {
    /// `p · 2^32`, rounded.
    fixed: u64,
}

impl BrakeMasks {
    pub fn new(p: f64) -> Self {
        let scale = (1u64 << P_RESOLUTION_BITS) as f64;
        let fixed = (p.clamp(0.0, 1.0) * scale).round() as u64;
        BrakeMasks { fixed }
    }

    /// The probability actually simulated.
    pub fn effective_p(&self) -> f64 {
        self.fixed as f64 / (1u64 << P_RESOLUTION_BITS) as f64
    }

    /// Random words consumed per mask (0 for `p = 0` or `p = 1`).
    pub fn words_per_mask(&self) -> u32 {
        if self.fixed == 0 || self.fixed >> P_RESOLUTION_BITS != 0 {
            0
        } else {
            P_RESOLUTION_BITS - self.fixed.trailing_zeros()
        }
    }

    /// One word whose bits are independently 1 with probability `p`.
    #[inline]
    pub fn mask(&self, rng: &mut impl RngCore) -> u64 {
        if self.fixed == 0 {
            return 0;
        }
        if self.fixed >> P_RESOLUTION_BITS != 0 {
            return u64::MAX;
        }
        // Digit i (1-based from the binary point) of p is bit (32 − i) of `fixed`.
        let low = self.fixed.trailing_zeros();
        let mut m = rng.next_u64();
        for bit in low + 1..P_RESOLUTION_BITS {
            let u = rng.next_u64();
            m = if (self.fixed >> bit) & 1 == 1 {
                u | m
            } else {
                u & m
            };
        }
        m
    }

    /// Fills `out` with masks, one per 64 vehicles, in vehicle order.
    pub fn fill(&self, rng: &mut impl RngCore, out: &mut [u64]) {
        for w in out {
            *w = self.mask(rng);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mask_bits_have_probability_p() {
        // 2^20 bits per p: the binomial standard error of the fraction is at most 2^-11 ≈ 5e-4.
        for &p in &[0.0, 0.1, 0.25, 0.5, 0.7, 0.9, 1.0] {
            let b = BrakeMasks::new(p);
            let mut rng = unit_rng(7, 3);
            let ones: u64 = (0..1 << 14)
                .map(|_| b.mask(&mut rng).count_ones() as u64)
                .sum();
            let frac = ones as f64 / (1u64 << 20) as f64;
            let se = (p * (1.0 - p) / (1u64 << 20) as f64).sqrt();
            assert!((frac - p).abs() <= 5.0 * se + 1e-12, "p={p} frac={frac}");
        }
    }

    #[test]
    fn half_costs_one_word_and_extremes_cost_none() {
        assert_eq!(BrakeMasks::new(0.5).words_per_mask(), 1);
        assert_eq!(BrakeMasks::new(0.25).words_per_mask(), 2);
        assert_eq!(BrakeMasks::new(0.75).words_per_mask(), 2);
        assert_eq!(BrakeMasks::new(0.0).words_per_mask(), 0);
        assert_eq!(BrakeMasks::new(1.0).words_per_mask(), 0);
        assert!((BrakeMasks::new(0.9).effective_p() - 0.9).abs() <= 2f64.powi(-33));
    }

    #[test]
    fn bits_of_one_mask_are_uncorrelated() {
        // Neighbouring bits both set with probability p^2 (p = 0.75: 0.5625).
        let b = BrakeMasks::new(0.75);
        let mut rng = unit_rng(1, 1);
        let n = 1 << 14;
        let pairs: u64 = (0..n)
            .map(|_| {
                let m = b.mask(&mut rng);
                (m & (m >> 1) & 0x5555_5555_5555_5555).count_ones() as u64
            })
            .sum();
        let frac = pairs as f64 / (n as f64 * 32.0);
        let se = (0.5625f64 * 0.4375 / (n as f64 * 32.0)).sqrt();
        assert!((frac - 0.5625).abs() < 5.0 * se, "{frac}");
    }
}
