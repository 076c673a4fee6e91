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

/// Binary digits kept of the braking probability: `p` is realised as `round(p · 2^64) / 2^64`,
/// which is `p` itself for every `p ≥ 2^-11` (an `f64` has 53 significant bits) and within
/// `2^-65` of it otherwise.
pub const P_RESOLUTION_BITS: u32 = 64;

/// A `p` with at most this many binary digits is drawn digit by digit from the last one up (one
/// word per digit); any other `p` by the early-stopping comparison (about 7.3 words).
const SHORT_P_DIGITS: u32 = 6;

/// Draws, for 64 vehicles at a time, independent Bernoulli(`p`) bits.
///
/// A lane's bit is `U < p` for a uniform `U = 0.u1 u2 …`, decided by comparing binary digits,
/// one random word per digit for 64 lanes at once:
///
/// * `p` with few digits (`p = 0.5`: one; `0.75`: two): all digits, from the last set digit of
///   `p` upwards, `m = u_i | m` where `p`'s digit is 1 and `m = u_i & m` where it is 0;
/// * any other `p`: from the first digit down, stopping when every lane has found a digit where
///   `U` and `p` differ; on average `log2(64) + 1.3 ≈ 7.3` words for 64 vehicles, whatever `p`.
///
/// Both are exact for the `p` realised ([`P_RESOLUTION_BITS`]).
#[derive(Clone, Debug)]
pub struct BrakeMasks {
    /// `p · 2^64`, rounded; meaningful when `draw` is `Short` or `Long`.
    fixed: u64,
    /// Binary digit `i + 1` of the realised `p` (after the point) as all ones or all zeros.
    digits: [u64; 64],
    /// `!digits[i]`: a lane's digit of `U` XOR this is 1 where it equals `p`'s digit.
    agree: [u64; 64],
    /// `digits[i] ^ digits[i + 1]` (with `digits[64]` = 0), for the long draw's brake bits.
    change: [u64; 64],
    draw: Draw,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Draw {
    Never,
    Always,
    /// Few digits: all of them, last first.
    Short,
    /// Many digits: first first, stopping early.
    Long,
}

impl BrakeMasks {
    /// The draw for braking probability `p` (kept to [`crate::P_RESOLUTION_BITS`] binary digits).
    pub fn new(p: f64) -> Self {
        let scaled = (p.clamp(0.0, 1.0) * 2f64.powi(64)).round();
        let (fixed, draw) = if scaled <= 0.0 {
            (0, Draw::Never)
        } else if scaled >= 2f64.powi(64) {
            (u64::MAX, Draw::Always)
        } else {
            let fixed = scaled as u64;
            let digits = 64 - fixed.trailing_zeros();
            (
                fixed,
                if digits <= SHORT_P_DIGITS {
                    Draw::Short
                } else {
                    Draw::Long
                },
            )
        };
        let digits: [u64; 64] = std::array::from_fn(|i| 0u64.wrapping_sub((fixed >> (63 - i)) & 1));
        BrakeMasks {
            fixed,
            digits,
            agree: digits.map(|d| !d),
            change: std::array::from_fn(|i| digits[i] ^ digits.get(i + 1).unwrap_or(&0)),
            draw,
        }
    }

    /// Whether masks come from the early-stopping draw (a `p` with many binary digits).
    pub(crate) fn is_long(&self) -> bool {
        self.draw == Draw::Long
    }

    /// The probability actually simulated.
    pub fn effective_p(&self) -> f64 {
        match self.draw {
            Draw::Never => 0.0,
            Draw::Always => 1.0,
            _ => self.fixed as f64 / 2f64.powi(64),
        }
    }

    /// One word whose bits are independently 1 with probability `p`.
    #[inline]
    pub fn mask(&self, rng: &mut impl RngCore) -> u64 {
        match self.draw {
            Draw::Never => 0,
            Draw::Always => u64::MAX,
            Draw::Short => {
                let mut words = [0u64; SHORT_P_DIGITS as usize];
                let n = (64 - self.fixed.trailing_zeros()) as usize;
                for w in &mut words[..n] {
                    *w = rng.next_u64();
                }
                short_mask(self.fixed, &words[..n])
            }
            Draw::Long => {
                let mut undecided = u64::MAX;
                let mut result = 0;
                for bit in (0..64).rev() {
                    let u = rng.next_u64();
                    if (self.fixed >> bit) & 1 == 1 {
                        // Digit of p is 1: a 0 digit of U decides U < p.
                        result |= undecided & !u;
                        undecided &= u;
                    } else {
                        // Digit of p is 0: a 1 digit of U decides U > p.
                        undecided &= !u;
                    }
                    if undecided == 0 {
                        break;
                    }
                }
                // Lanes still undecided after 64 digits have U ≥ p: no brake.
                result
            }
        }
    }

    /// Fills `out` with masks, one per 64 vehicles, in vehicle order.
    pub fn fill(&self, rng: &mut impl RngCore, out: &mut [u64]) {
        for w in out {
            *w = self.mask(rng);
        }
    }

    /// [`BrakeMasks::fill`] from the random words `words` already drawn: the same masks from the
    /// same words. Fills `out` from the start until `out` is full or `words` may run short;
    /// returns `(masks made, words used)`, so the caller can draw more words and go on.
    pub(crate) fn fill_from_words(&self, words: &[u64], out: &mut [u64]) -> (usize, usize) {
        match self.draw {
            Draw::Never => {
                out.fill(0);
                (out.len(), 0)
            }
            Draw::Always => {
                out.fill(u64::MAX);
                (out.len(), 0)
            }
            Draw::Short => {
                // A fixed number of words per mask: the whole batch at once (at p = 1/2 the
                // masks are the words themselves).
                let n = (64 - self.fixed.trailing_zeros()) as usize;
                let k = out.len().min(words.len() / n);
                if n == 1 {
                    out[..k].copy_from_slice(&words[..k]);
                } else {
                    for (m, w) in out[..k].iter_mut().zip(words.chunks_exact(n)) {
                        *m = short_mask(self.fixed, w);
                    }
                }
                (k, k * n)
            }
            Draw::Long => {
                let mut used = 0;
                for (done, m) in out.iter_mut().enumerate() {
                    match self.long_mask(&words[used..]) {
                        Some((mask, n)) => {
                            *m = mask;
                            used += n;
                        }
                        None => return (done, used),
                    }
                }
                (out.len(), used)
            }
        }
    }
}

/// The brake draw of the slow-to-start (VDR) model: every vehicle brakes with probability `p`,
/// a vehicle at rest (speed 0 at the start of the step) with `p0`.
///
/// The draw is NaSch's plus a correction for the vehicles that can start, so that `p0 = p`
/// draws exactly NaSch's words. Per step, from the unit's stream:
///
/// 1. NaSch's brake words at `p`, one per block of 64 vehicles in vehicle order (bit `j` of
///    word `k` for vehicle `64k + j`), exactly as [`BrakeMasks`] draws them;
/// 2. then, block by block, a correction for the block's vehicles that can start: speed 0 at
///    the start of the step and at least one empty site ahead (a vehicle at rest with gap 0
///    stays at rest whatever it draws). Its bits are 1 with probability
///    `q = (p0 − p) / (1 − p)` if `p0 > p` (such a vehicle also brakes where its bit is 1:
///    `p + (1 − p) q = p0`) or `r = 1 − p0 / p` if `p0 < p` (it does not brake there:
///    `p (1 − r) = p0`), decided for those vehicles only, digit by digit from the first
///    binary digit of `q` (or `r`) down, one word per digit, until each of them is decided
///    ([`BrakeMasks::mask_among`]): about `log2(k) + 1.3` words for `k` of them (in a jam,
///    its front vehicle), none for a block without, and none at all when `p0 = p`.
///
/// So each vehicle's brake is an independent Bernoulli(`p` or `p0`) bit. How many words a
/// step takes depends on the ring (on who can start), which the reference engine follows word
/// for word; `q` and `r` are realised to 64 binary digits, as `p` is.
#[derive(Clone, Debug)]
pub struct SlowStart {
    pub(crate) brake: BrakeMasks,
    pub(crate) correction: BrakeMasks,
    /// Whether the correction adds brakes (`p0 > p`) or removes them (`p0 < p`).
    pub(crate) adds: bool,
}

impl SlowStart {
    /// The draws for braking probability `p` when moving and `p0` at rest.
    pub fn new(p: f64, p0: f64) -> Self {
        let (p, p0) = (p.clamp(0.0, 1.0), p0.clamp(0.0, 1.0));
        let (q, adds) = if p0 > p {
            ((p0 - p) / (1.0 - p), true)
        } else if p0 < p {
            ((p - p0) / p, false)
        } else {
            (0.0, true)
        };
        SlowStart {
            brake: BrakeMasks::new(p),
            correction: BrakeMasks::new(q),
            adds,
        }
    }

    /// Whether vehicles at rest brake as the others do (`p0 = p`, or a difference below the
    /// correction's resolution): the run is then NaSch's, word for word.
    pub fn is_nasch(&self) -> bool {
        self.correction.draw == Draw::Never
    }

    /// The braking probability of a moving vehicle actually simulated.
    pub fn effective_p(&self) -> f64 {
        self.brake.effective_p()
    }

    /// The braking probability of a vehicle at rest actually simulated.
    pub fn effective_p0(&self) -> f64 {
        let (p, x) = (self.brake.effective_p(), self.correction.effective_p());
        if self.adds {
            p + (1.0 - p) * x
        } else {
            p * (1.0 - x)
        }
    }

    /// Corrects one block's brake word `mask` by its correction bits `x` (vehicles that can
    /// start only): added brakes or removed ones.
    #[inline]
    pub(crate) fn apply(&self, mask: &mut u64, x: u64) {
        *mask = if self.adds { *mask | x } else { *mask & !x };
    }

    /// Step 2 of the draw from the random words `words` already drawn: corrects `masks`
    /// (step 1's words, one per block) from block `*done` on for the vehicles that can start,
    /// `can_start(k)` those of block `k`, until all are done or `words` may run short. Returns
    /// the words used; `*done` is the blocks corrected so far.
    #[inline]
    pub(crate) fn correct_from_words(
        &self,
        masks: &mut [u64],
        done: &mut usize,
        mut can_start: impl FnMut(usize) -> u64,
        words: &[u64],
    ) -> usize {
        let mut used = 0;
        while *done < masks.len() {
            let Some((x, n)) = self.correction.among(can_start(*done), &words[used..]) else {
                break;
            };
            self.apply(&mut masks[*done], x);
            used += n;
            *done += 1;
        }
        used
    }
}

impl BrakeMasks {
    /// Bernoulli(`p`) bits for the lanes `lanes` only (the others 0), drawn from `rng` one word
    /// per binary digit of `p`, first digit first, until every lane of `lanes` is decided or
    /// `p` has no 1 digit left: no word for no lane. The digit loop of
    /// the long draw of [`BrakeMasks::mask`] (telescoped, no branch on the digits of `p`), started from
    /// `lanes` instead of all lanes.
    pub fn mask_among(&self, lanes: u64, rng: &mut impl RngCore) -> u64 {
        let mut words = [0u64; 64];
        let mut n = 0;
        loop {
            if let Some((mask, _)) = self.among(lanes, &words[..n]) {
                return mask;
            }
            words[n] = rng.next_u64();
            n += 1;
        }
    }

    /// [`BrakeMasks::mask_among`] on words already drawn: `(mask, words used)`, or `None` if
    /// `words` may not be enough.
    #[inline]
    pub(crate) fn among(&self, lanes: u64, words: &[u64]) -> Option<(u64, usize)> {
        match self.draw {
            Draw::Never => return Some((0, 0)),
            Draw::Always => return Some((lanes, 0)),
            _ if lanes == 0 => return Some((0, 0)),
            _ => {}
        }
        // After the last 1 digit of p no lane can brake.
        let digits = 64 - self.fixed.trailing_zeros() as usize;
        let (mut undecided, mut mask) = (lanes, lanes & self.digits[0]);
        for i in 0..digits {
            undecided &= words.get(i)? ^ self.agree[i];
            mask ^= undecided & self.change[i];
            if undecided == 0 {
                return Some((mask, i + 1));
            }
        }
        Some((mask, digits))
    }
}

/// The short draw of [`BrakeMasks::mask`]: `words` holds one word per binary digit of `p`, the
/// last digit's first.
#[inline]
fn short_mask(fixed: u64, words: &[u64]) -> u64 {
    // Digit i (1-based from the binary point) of p is bit (64 − i) of `fixed`.
    let low = fixed.trailing_zeros();
    let mut m = words[0];
    for (bit, &u) in (low + 1..64).zip(&words[1..]) {
        m = if (fixed >> bit) & 1 == 1 {
            u | m
        } else {
            u & m
        };
    }
    m
}

/// The first zero of a falling sequence of 8 words whose last one is zero (0 ..= 7), by
/// halving with masks instead of branches: `p[3]`, then `p[1]` or `p[5]`, then one more.
#[inline(always)]
fn first_zero(p: &[u64; 8]) -> usize {
    let pick = |m: u64, a: u64, b: u64| (a & m) | (b & !m);
    let upper = 0u64.wrapping_sub((p[3] != 0) as u64);
    let middle = pick(upper, p[5], p[1]);
    let quarter = 0u64.wrapping_sub((middle != 0) as u64);
    let last = pick(quarter, pick(upper, p[6], p[2]), pick(upper, p[4], p[0]));
    ((upper & 4) + (quarter & 2)) as usize + (last != 0) as usize
}

impl BrakeMasks {
    /// The long draw of [`BrakeMasks::mask`] on words already drawn: `(mask, words used)`, or
    /// `None` if `words` may not be enough. Eight digits at a time, each a few operations:
    /// `undecided` after digit `i` falls (`u_i = undecided & !(U_i ^ d_i)`); a lane brakes if it
    /// is decided at a digit where `p` has a 1, so the mask is `Σ_i (u_{i−1} ^ u_i) d_i`, which
    /// telescopes to `d_1 ^ Σ_i u_i (d_i ^ d_{i+1})` (`change`): no masking by the digit that
    /// decided the last lane is needed, since `u_i` is zero from there on. The words used are
    /// counted up to that digit, exactly as the one-by-one draw stops there.
    #[inline(always)]
    pub(crate) fn long_mask(&self, words: &[u64]) -> Option<(u64, usize)> {
        let mut undecided = u64::MAX;
        let mut mask = self.digits[0];
        for first in (0..64).step_by(8) {
            let u: &[u64; 8] = words.get(first..first + 8)?.try_into().unwrap();
            let mut after = [0u64; 8];
            for j in 0..8 {
                undecided &= u[j] ^ self.agree[first + j];
                mask ^= undecided & self.change[first + j];
                after[j] = undecided;
            }
            if undecided == 0 {
                return Some((mask, first + first_zero(&after) + 1));
            }
        }
        // Lanes still undecided after 64 digits have U ≥ p: no brake (`change[63]` is d_64 ^ 0).
        Some((mask, 64))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Isa;

    #[test]
    fn mask_bits_have_probability_p() {
        // 2^20 bits per p: the binomial standard error of the fraction is at most 2^-11 ≈ 5e-4.
        for &p in &[0.0, 0.1, 0.25, 0.5, 0.7, 0.9, 1.0, 1e-3, 0.999] {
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

    /// Counts the words drawn.
    struct Counting<R>(R, u64);
    impl<R: RngCore> RngCore for Counting<R> {
        fn next_u32(&mut self) -> u32 {
            self.1 += 1;
            self.0.next_u32()
        }
        fn next_u64(&mut self) -> u64 {
            self.1 += 1;
            self.0.next_u64()
        }
        fn fill_bytes(&mut self, d: &mut [u8]) {
            self.0.fill_bytes(d)
        }
    }

    fn words_per_mask(p: f64) -> f64 {
        let b = BrakeMasks::new(p);
        let mut rng = Counting(unit_rng(2, 2), 0);
        for _ in 0..1000 {
            b.mask(&mut rng);
        }
        rng.1 as f64 / 1000.0
    }

    /// Replays fixed words as a generator.
    struct Replay<'a>(&'a [u64], usize);
    impl RngCore for Replay<'_> {
        fn next_u32(&mut self) -> u32 {
            self.next_u64() as u32
        }
        fn next_u64(&mut self) -> u64 {
            self.1 += 1;
            self.0[self.1 - 1]
        }
        fn fill_bytes(&mut self, _: &mut [u8]) {
            unimplemented!()
        }
    }

    #[test]
    fn masks_from_words_equal_masks_drawn_one_by_one() {
        let mut rng = unit_rng(5, 5);
        // Random words, and words that keep lanes undecided for long (all equal to p's digits).
        let mut words: Vec<u64> = (0..20_000).map(|_| rng.next_u64()).collect();
        for p in [
            0.0,
            1.0,
            0.5,
            0.25,
            0.75,
            0.1,
            0.3,
            0.9,
            0.123456789,
            1e-3,
            0.999,
        ] {
            let b = BrakeMasks::new(p);
            let digits = b.digits.to_vec();
            words.splice(100..100, digits.iter().copied());
            words.splice(3000..3000, digits[..40].iter().copied());
            let mut replay = Replay(&words, 0);
            let mut expected = vec![0u64; 1500];
            b.fill(&mut replay, &mut expected);
            // In pieces, as the engine does when its words run short.
            let mut got = vec![0u64; 1500];
            let (mut done, mut used) = (0, 0);
            for end in [10usize, 50, 51, 900, words.len()] {
                let (d, u) = b.fill_from_words(&words[used..end.max(used)], &mut got[done..]);
                done += d;
                used += u;
            }
            assert_eq!(done, 1500, "p = {p}");
            assert_eq!(got, expected, "p = {p}");
            assert_eq!(used, replay.1, "p = {p}");
        }
    }

    #[test]
    fn the_engine_draw_equals_masks_drawn_one_by_one() {
        for p in [0.5, 0.75, 0.3, 0.9] {
            let b = BrakeMasks::new(p);
            for m in [3, 64, 1000] {
                let mut one = unit_rng(9, m as u64);
                let mut expected = vec![0u64; m];
                b.fill(&mut one, &mut expected);
                for isa in Isa::available() {
                    let (mut rng, mut masks) = (unit_rng(9, m as u64), vec![7; 5]);
                    b.draw_step(&mut rng, isa, &mut masks, m);
                    assert_eq!(masks, expected, "p = {p}, m = {m}, {isa:?}");
                    // The generator is left where the one-by-one draw leaves it.
                    assert_eq!(rng.next_u64(), one.clone().next_u64(), "p = {p}, m = {m}");
                }
            }
        }
    }

    #[test]
    fn cost_in_random_words() {
        assert_eq!(words_per_mask(0.5), 1.0);
        assert_eq!(words_per_mask(0.25), 2.0);
        assert_eq!(words_per_mask(0.75), 2.0);
        assert_eq!(words_per_mask(0.0), 0.0);
        assert_eq!(words_per_mask(1.0), 0.0);
        for p in [0.1, 0.3, 0.9, 0.123456789] {
            let w = words_per_mask(p);
            assert!((6.0..9.0).contains(&w), "p = {p}: {w} words");
        }
        assert_eq!(BrakeMasks::new(0.9).effective_p(), 0.9);
        assert_eq!(BrakeMasks::new(0.123456789).effective_p(), 0.123456789);
    }

    #[test]
    fn bits_of_one_mask_are_uncorrelated() {
        // Neighbouring bits both set with probability p^2, for both drawing methods.
        for p in [0.75f64, 0.3] {
            let b = BrakeMasks::new(p);
            let mut rng = unit_rng(1, 1);
            let n = 1 << 14;
            let pairs: u64 = (0..n)
                .map(|_| {
                    let m = b.mask(&mut rng);
                    (m & (m >> 1) & 0x5555_5555_5555_5555).count_ones() as u64
                })
                .sum();
            let frac = pairs as f64 / (n as f64 * 32.0);
            let pp = p * p;
            let se = (pp * (1.0 - pp) / (n as f64 * 32.0)).sqrt();
            assert!((frac - pp).abs() < 5.0 * se, "p = {p}: {frac}");
        }
    }
}
