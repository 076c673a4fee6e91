//! The ChaCha8 stream of a [`ChaCha8Rng`], produced 16 blocks at a time with vector instructions.
//!
//! The brake words of one step are a long run of consecutive words of the unit's ChaCha8 stream;
//! `rand_chacha` makes them 4 blocks at a time at about 2 GB/s here, which at non-dyadic `p`
//! (7.3 words per 64 vehicles) cost more than the whole vectorised update. [`Keystream`] starts
//! at the generator's word position, computes 16 blocks per call in lanes (one block per lane),
//! and hands back the generator advanced by exactly the words taken, so the stream (and every
//! trajectory) is the one `ChaCha8Rng` itself would have given; tests compare them word by word.

use crate::{Isa, SlowStart};
use rand_chacha::ChaCha8Rng;

/// From this many brake words on, they come from a [`Keystream`]: starting one and moving the
/// generator on afterwards costs about as much as 64 words drawn one by one.
pub(crate) const BULK_MASKS: usize = 64;

/// Random words made per round of deciding masks from them: two batches of the keystream, so
/// the words are still in L1 when they are decided (all words of a step first, then all masks,
/// left them in L2 on long rings, and deciding a non-dyadic mask waits on its loads).
pub(crate) const WORDS_PER_ROUND: usize = 256;

/// Blocks computed per batch, one per vector lane.
const LANES: usize = 16;
/// 32-bit words per ChaCha block.
const BLOCK_WORDS: usize = 16;
/// ChaCha8: 4 double rounds.
const DOUBLE_ROUNDS: usize = 4;
/// "expand 32-byte k".
const SIGMA: [u32; 4] = [0x6170_7865, 0x3320_646e, 0x7962_2d32, 0x6b20_6574];

/// Words of the stream of a [`ChaCha8Rng`] from its position on, read as `u64`s like
/// `ChaCha8Rng::next_u64` (two consecutive 32-bit words, the first one low).
pub(crate) struct Keystream {
    key: [u32; 8],
    stream: u64,
    /// Word position of the generator when the keystream started.
    start: u128,
    /// Block counter of the first block in `words`.
    block: u64,
    /// 16 blocks in stream order: word `w` of block `block + l` at `l * BLOCK_WORDS + w`.
    words: [u32; LANES * BLOCK_WORDS],
    /// Next word to hand out, an index into `words`.
    next: usize,
    isa: Isa,
}

impl Keystream {
    /// The stream of `rng` from its current position on.
    pub fn at(rng: &ChaCha8Rng, isa: Isa) -> Keystream {
        let seed = rng.get_seed();
        let key =
            std::array::from_fn(|i| u32::from_le_bytes(seed[4 * i..4 * i + 4].try_into().unwrap()));
        let start = rng.get_word_pos();
        let mut ks = Keystream {
            key,
            stream: rng.get_stream(),
            start,
            block: (start / BLOCK_WORDS as u128) as u64,
            words: [0; LANES * BLOCK_WORDS],
            next: (start % BLOCK_WORDS as u128) as usize,
            isa,
        };
        ks.refill();
        ks
    }

    /// Appends the next `n` 64-bit words to `out`.
    pub fn extend(&mut self, out: &mut Vec<u64>, n: usize) {
        out.reserve(n);
        let mut left = n;
        while left > 0 {
            let pairs = ((self.words.len() - self.next) / 2).min(left);
            let run = &self.words[self.next..self.next + 2 * pairs];
            out.extend(
                run.chunks_exact(2)
                    .map(|w| w[0] as u64 | (w[1] as u64) << 32),
            );
            self.next += 2 * pairs;
            left -= pairs;
            if left > 0 {
                // Batch used up, or one word left whose partner starts the next batch.
                let lo = self.word() as u64;
                out.push(lo | (self.word() as u64) << 32);
                left -= 1;
            }
        }
    }

    /// Puts `rng` just after the first `used` 64-bit words of this keystream, as if it had
    /// drawn them itself.
    pub fn advance(&self, rng: &mut ChaCha8Rng, used: usize) {
        rng.set_word_pos(self.start.wrapping_add(2 * used as u128));
    }

    fn refill(&mut self) {
        blocks(
            self.isa,
            &self.key,
            self.stream,
            self.block,
            &mut self.words,
        );
    }

    #[inline]
    fn word(&mut self) -> u32 {
        if self.next == LANES * BLOCK_WORDS {
            self.block = self.block.wrapping_add(LANES as u64);
            self.next = 0;
            self.refill();
        }
        let i = self.next;
        self.next += 1;
        self.words[i]
    }
}

/// One ChaCha double round (columns, then diagonals) on the 16 state words `x`, with `add` for
/// word addition and `xr(a, b, r)` for `(a ^ b) <<< r`; words may be scalars or vectors.
macro_rules! double_round {
    ($x:ident, $add:expr, $xr:expr) => {{
        macro_rules! quarter {
            ($a:literal, $b:literal, $c:literal, $d:literal) => {
                $x[$a] = $add($x[$a], $x[$b]);
                $x[$d] = $xr($x[$d], $x[$a], 16);
                $x[$c] = $add($x[$c], $x[$d]);
                $x[$b] = $xr($x[$b], $x[$c], 12);
                $x[$a] = $add($x[$a], $x[$b]);
                $x[$d] = $xr($x[$d], $x[$a], 8);
                $x[$c] = $add($x[$c], $x[$d]);
                $x[$b] = $xr($x[$b], $x[$c], 7);
            };
        }
        quarter!(0, 4, 8, 12);
        quarter!(1, 5, 9, 13);
        quarter!(2, 6, 10, 14);
        quarter!(3, 7, 11, 15);
        quarter!(0, 5, 10, 15);
        quarter!(1, 6, 11, 12);
        quarter!(2, 7, 8, 13);
        quarter!(3, 4, 9, 14);
    }};
}

/// Blocks `block .. block + 16` of the stream into `out` (stream order), on the `isa` code path.
fn blocks(isa: Isa, key: &[u32; 8], stream: u64, block: u64, out: &mut [u32; LANES * BLOCK_WORDS]) {
    let init = |l: usize| -> [u32; BLOCK_WORDS] {
        let counter = block.wrapping_add(l as u64);
        let mut s = [0u32; BLOCK_WORDS];
        s[..4].copy_from_slice(&SIGMA);
        s[4..12].copy_from_slice(key);
        s[12] = counter as u32;
        s[13] = (counter >> 32) as u32;
        s[14] = stream as u32;
        s[15] = (stream >> 32) as u32;
        s
    };
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: each path runs only where the CPU has its features; `out` is 16 × 16 words.
        if isa == Isa::Avx512 && Isa::Avx512.supported() {
            return unsafe { x86::blocks_avx512(&init(0), out) };
        }
        if isa != Isa::Portable && Isa::Avx2.supported() {
            return unsafe { x86::blocks_avx2(&init(0), &init(8), out) };
        }
    }
    let _ = isa;
    for l in 0..LANES {
        let s = init(l);
        let mut x = s;
        for _ in 0..DOUBLE_ROUNDS {
            double_round!(x, u32::wrapping_add, |a: u32, b: u32, r: u32| (a ^ b)
                .rotate_left(r));
        }
        for w in 0..BLOCK_WORDS {
            out[l * BLOCK_WORDS + w] = x[w].wrapping_add(s[w]);
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{BLOCK_WORDS, DOUBLE_ROUNDS, LANES};
    use std::arch::x86_64::*;

    /// 16 blocks in 16 registers, block `l` in lane `l`; `first` is block 0's initial state.
    // The transpose indexes rows and columns of one matrix of registers.
    #[allow(clippy::needless_range_loop)]
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn blocks_avx512(
        first: &[u32; BLOCK_WORDS],
        out: &mut [u32; LANES * BLOCK_WORDS],
    ) {
        let mut init = [_mm512_setzero_si512(); BLOCK_WORDS];
        for (v, &w) in init.iter_mut().zip(first) {
            *v = _mm512_set1_epi32(w as i32);
        }
        // Counter of lane l: first + l as a 64-bit number in words 12 (low) and 13 (high).
        let low = _mm512_add_epi32(
            init[12],
            _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15),
        );
        let carry = _mm512_cmplt_epu32_mask(low, init[12]);
        init[13] = _mm512_mask_add_epi32(init[13], carry, init[13], _mm512_set1_epi32(1));
        init[12] = low;
        let mut x = init;
        let xr = |a: __m512i, b: __m512i, r: u32| {
            let v = _mm512_xor_si512(a, b);
            match r {
                16 => _mm512_rol_epi32::<16>(v),
                12 => _mm512_rol_epi32::<12>(v),
                8 => _mm512_rol_epi32::<8>(v),
                _ => _mm512_rol_epi32::<7>(v),
            }
        };
        for _ in 0..DOUBLE_ROUNDS {
            double_round!(x, |a, b| _mm512_add_epi32(a, b), xr);
        }
        for w in 0..BLOCK_WORDS {
            x[w] = _mm512_add_epi32(x[w], init[w]);
        }
        // Rows are words, lanes are blocks: transpose 16 × 16 so that each block's words are
        // consecutive. First 4 × 4 within 128-bit lanes: `u[m][j]`, lane q, holds words
        // 4m..4m+4 of block 4q + j.
        let mut u = [[_mm512_setzero_si512(); 4]; 4];
        for (m, um) in u.iter_mut().enumerate() {
            let r = &x[4 * m..4 * m + 4];
            let t0 = _mm512_unpacklo_epi32(r[0], r[1]);
            let t1 = _mm512_unpackhi_epi32(r[0], r[1]);
            let t2 = _mm512_unpacklo_epi32(r[2], r[3]);
            let t3 = _mm512_unpackhi_epi32(r[2], r[3]);
            um[0] = _mm512_unpacklo_epi64(t0, t2);
            um[1] = _mm512_unpackhi_epi64(t0, t2);
            um[2] = _mm512_unpacklo_epi64(t1, t3);
            um[3] = _mm512_unpackhi_epi64(t1, t3);
        }
        // Then the 4 × 4 matrix of 128-bit lanes: block 4q + j is lane q of u[0..4][j].
        let o = out.as_mut_ptr();
        for j in 0..4 {
            let a = _mm512_shuffle_i32x4::<0x44>(u[0][j], u[1][j]);
            let b = _mm512_shuffle_i32x4::<0xEE>(u[0][j], u[1][j]);
            let c = _mm512_shuffle_i32x4::<0x44>(u[2][j], u[3][j]);
            let d = _mm512_shuffle_i32x4::<0xEE>(u[2][j], u[3][j]);
            let blocks = [
                _mm512_shuffle_i32x4::<0x88>(a, c),
                _mm512_shuffle_i32x4::<0xDD>(a, c),
                _mm512_shuffle_i32x4::<0x88>(b, d),
                _mm512_shuffle_i32x4::<0xDD>(b, d),
            ];
            for (q, v) in blocks.into_iter().enumerate() {
                _mm512_storeu_si512(o.add((4 * q + j) * BLOCK_WORDS) as _, v);
            }
        }
    }

    /// Two passes of 8 blocks in 16 registers; `first` and `ninth` are the initial states of
    /// blocks 0 and 8 (each pass counts up from its own, so carries need no care).
    #[allow(clippy::needless_range_loop)]
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn blocks_avx2(
        first: &[u32; BLOCK_WORDS],
        ninth: &[u32; BLOCK_WORDS],
        out: &mut [u32; LANES * BLOCK_WORDS],
    ) {
        let rot16 = _mm256_setr_epi8(
            2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13, 2, 3, 0, 1, 6, 7, 4, 5, 10, 11,
            8, 9, 14, 15, 12, 13,
        );
        let rot8 = _mm256_setr_epi8(
            3, 0, 1, 2, 7, 4, 5, 6, 11, 8, 9, 10, 15, 12, 13, 14, 3, 0, 1, 2, 7, 4, 5, 6, 11, 8, 9,
            10, 15, 12, 13, 14,
        );
        let xr = |a: __m256i, b: __m256i, r: u32| {
            let v = _mm256_xor_si256(a, b);
            match r {
                16 => _mm256_shuffle_epi8(v, rot16),
                8 => _mm256_shuffle_epi8(v, rot8),
                12 => _mm256_or_si256(_mm256_slli_epi32::<12>(v), _mm256_srli_epi32::<20>(v)),
                _ => _mm256_or_si256(_mm256_slli_epi32::<7>(v), _mm256_srli_epi32::<25>(v)),
            }
        };
        for (half, start) in [first, ninth].into_iter().enumerate() {
            let mut init = [_mm256_setzero_si256(); BLOCK_WORDS];
            for (v, &w) in init.iter_mut().zip(start) {
                *v = _mm256_set1_epi32(w as i32);
            }
            let low = _mm256_add_epi32(init[12], _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
            // Unsigned low < start: compare with the sign bits flipped.
            let flip = _mm256_set1_epi32(i32::MIN);
            let carry = _mm256_cmpgt_epi32(
                _mm256_xor_si256(init[12], flip),
                _mm256_xor_si256(low, flip),
            );
            init[13] = _mm256_sub_epi32(init[13], carry);
            init[12] = low;
            let mut x = init;
            for _ in 0..DOUBLE_ROUNDS {
                double_round!(x, |a, b| _mm256_add_epi32(a, b), xr);
            }
            for w in 0..BLOCK_WORDS {
                x[w] = _mm256_add_epi32(x[w], init[w]);
            }
            // Transpose as in the AVX-512 kernel: 4 × 4 within 128-bit lanes, then the halves.
            let mut u = [[_mm256_setzero_si256(); 4]; 4];
            for (m, um) in u.iter_mut().enumerate() {
                let r = &x[4 * m..4 * m + 4];
                let t0 = _mm256_unpacklo_epi32(r[0], r[1]);
                let t1 = _mm256_unpackhi_epi32(r[0], r[1]);
                let t2 = _mm256_unpacklo_epi32(r[2], r[3]);
                let t3 = _mm256_unpackhi_epi32(r[2], r[3]);
                um[0] = _mm256_unpacklo_epi64(t0, t2);
                um[1] = _mm256_unpackhi_epi64(t0, t2);
                um[2] = _mm256_unpacklo_epi64(t1, t3);
                um[3] = _mm256_unpackhi_epi64(t1, t3);
            }
            // Lane 0 of u[m][j] is words 4m.. of block j, lane 1 of block 4 + j.
            let o = out.as_mut_ptr();
            for j in 0..4 {
                for (words, (lo, hi)) in [(0, (0, 1)), (8, (2, 3))] {
                    let first = _mm256_permute2x128_si256::<0x20>(u[lo][j], u[hi][j]);
                    let second = _mm256_permute2x128_si256::<0x31>(u[lo][j], u[hi][j]);
                    let b = 8 * half + j;
                    _mm256_storeu_si256(o.add(b * BLOCK_WORDS + words) as _, first);
                    _mm256_storeu_si256(o.add((b + 4) * BLOCK_WORDS + words) as _, second);
                }
            }
        }
    }
}

/// Step 2 of the [`SlowStart`] draw: corrects `masks` for the vehicles that can start,
/// `lanes` one word per block (as [`crate::simd::can_start`] finds them at the start of the
/// step); on long rings the words come from a [`Keystream`] (into `words`, scratch space) and
/// `rng` is moved on past the words used.
pub(crate) fn correct(
    slow: &SlowStart,
    lanes: &[u64],
    isa: Isa,
    masks: &mut [u64],
    rng: &mut ChaCha8Rng,
    words: &mut Vec<u64>,
) {
    let m = masks.len();
    if m < BULK_MASKS {
        for (mask, &lanes) in masks.iter_mut().zip(lanes) {
            slow.apply(mask, slow.correction.mask_among(lanes, rng));
        }
        return;
    }
    let mut stream = Keystream::at(rng, isa);
    words.clear();
    let (mut done, mut used) = (0, 0);
    loop {
        used += slow.correct_from_words(masks, &mut done, |k| lanes[k], &words[used..]);
        if done == m {
            break;
        }
        stream.extend(words, WORDS_PER_ROUND);
    }
    stream.advance(rng, used);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::unit_rng;
    use rand::RngCore;

    /// Word for word the stream of `ChaCha8Rng`, from odd and even positions, across batch and
    /// 2^32-block boundaries, in pieces of several lengths, on every code path.
    #[test]
    fn same_words_as_chacha8rng() {
        for isa in Isa::available() {
            for (seed, stream, pos) in [
                (1u64, 0u64, 0u128),
                (7, 3, 5),
                (2024, 1 << 40 | 17, 255),
                (9, u64::MAX, 16 * ((1u128 << 32) - 3) + 11),
                (11, 2, 16 * (u64::MAX as u128 - 40)),
            ] {
                let mut rng = unit_rng(seed, stream);
                rng.set_word_pos(pos);
                let mut ks = Keystream::at(&rng, isa);
                let mut words = Vec::new();
                for n in [1, 0, 127, 128, 129, 1000, 3] {
                    ks.extend(&mut words, n);
                }
                for (i, &w) in words.iter().enumerate() {
                    assert_eq!(w, rng.next_u64(), "{isa:?} word {i}");
                }
                for used in [0, 1, 700] {
                    let mut moved = unit_rng(seed, stream);
                    ks.advance(&mut moved, used);
                    let mut again = unit_rng(seed, stream);
                    again.set_word_pos(pos);
                    for _ in 0..used {
                        again.next_u64();
                    }
                    assert_eq!(moved.next_u64(), again.next_u64());
                }
            }
        }
    }
}
