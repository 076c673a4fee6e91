//! The vectorised NaSch step, once per instruction set, chosen at run time.
//!
//! The binary stays portable (no `target-cpu=native`): each kernel exists for AVX-512 (F + BW),
//! for AVX2 and in portable Rust, and [`Isa::detect`] picks the best one this CPU has. All three
//! compute the same integers, so the choice never changes a trajectory (tests run every kernel
//! the CPU supports in lockstep with the reference engine).
//!
//! One pass over the ring, 64 vehicles (one brake word) at a time: steps 1–3 for block `k`, then
//! step 4 for block `k − 1`, whose gaps need the new speed of block `k`'s first vehicle. The ring
//! is read and written once per step instead of twice.

/// An instruction set the engine has a kernel for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Isa {
    /// Plain Rust, vectorised by the compiler for the target's baseline (SSE2 on x86-64).
    Portable,
    /// x86-64 AVX2: 32 vehicles per instruction.
    Avx2,
    /// x86-64 AVX-512 F + BW: 64 vehicles per instruction, brake bits straight from a mask register.
    Avx512,
}

impl Isa {
    /// The best instruction set this CPU supports.
    pub fn detect() -> Isa {
        // No list built: `Ring::step_nasch` asks every step.
        [Isa::Avx512, Isa::Avx2]
            .into_iter()
            .find(|isa| isa.supported())
            .unwrap_or(Isa::Portable)
    }

    /// Every instruction set this CPU supports, `Portable` first and the best last.
    pub fn available() -> Vec<Isa> {
        [Isa::Portable, Isa::Avx2, Isa::Avx512]
            .into_iter()
            .filter(|isa| isa.supported())
            .collect()
    }

    /// Whether this CPU has the instructions (a cached flag test, cheap enough for every step).
    pub fn supported(self) -> bool {
        match self {
            Isa::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => {
                is_x86_feature_detected!("avx512f") && is_x86_feature_detected!("avx512bw")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The instruction set's name, as the bench prints it.
    pub fn name(self) -> &'static str {
        match self {
            Isa::Portable => "portable",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512",
        }
    }
}

/// Steps 1–4 for every vehicle: `gaps` and `speeds` of one ring (`N ≥ 1` each), `masks` one
/// brake word per 64 vehicles (bit `j` of word `k` for vehicle `64k + j`). An `isa` the CPU
/// lacks falls back to the portable kernel.
pub(crate) fn step(isa: Isa, gaps: &mut [u32], speeds: &mut [u8], masks: &[u64], vmax: u8) {
    step_with(isa, gaps, speeds, masks, vmax, &mut || {}, None);
}

/// [`step`], calling `beside()` once per whole block inside the kernel's loop: scalar work that
/// does not touch the ring (deciding the next step's brake masks) runs there beside the vector
/// update instead of after it. With `starters` (one word per block), it also writes the
/// vehicles that can start after the step, as [`can_start`] would find them, each block's while
/// it is still in L1 (the slow-to-start correction of the next step needs them).
pub(crate) fn step_with<F: FnMut()>(
    isa: Isa,
    gaps: &mut [u32],
    speeds: &mut [u8],
    masks: &[u64],
    vmax: u8,
    beside: &mut F,
    mut starters: Option<&mut [u64]>,
) {
    assert!(gaps.len() == speeds.len() && masks.len() == gaps.len().div_ceil(64));
    assert!(starters.as_ref().is_none_or(|s| s.len() == masks.len()));
    let n = gaps.len();
    let full = n / 64;
    // Two instances of the kernels, so that NaSch's has no trace of the starters.
    match starters.as_deref_mut() {
        None => blocks::<false, F>(isa, gaps, speeds, masks, vmax, full, beside, None),
        st => blocks::<true, F>(isa, gaps, speeds, masks, vmax, full, beside, st),
    }
    // A partial last block goes through the same kernel, padded to 64 with vehicles at gap 0
    // (they stay at speed 0; their results are dropped).
    let lo = 64 * full;
    let tail = n - lo;
    let mut tail_gaps = [0u32; 64];
    let mut tail_speeds = [0u8; 65];
    if tail > 0 {
        tail_gaps[..tail].copy_from_slice(&gaps[lo..]);
        tail_speeds[..tail].copy_from_slice(&speeds[lo..]);
        blocks::<false, _>(
            isa,
            &mut tail_gaps,
            &mut tail_speeds[..64],
            &masks[full..],
            vmax,
            1,
            &mut || {},
            None,
        );
        speeds[lo..].copy_from_slice(&tail_speeds[..tail]);
    }
    // Step 4 for the blocks still waiting for the new speed ahead of them: the last whole
    // block, then the partial one, whose last vehicle follows vehicle 0.
    if full > 0 {
        let mut ahead = [0u8; 65];
        ahead[..64].copy_from_slice(&speeds[lo - 64..lo]);
        ahead[64] = if tail > 0 { speeds[lo] } else { speeds[0] };
        let g: &mut [u32; 64] = (&mut gaps[lo - 64..lo]).try_into().unwrap();
        gaps_block(isa, g, &ahead);
    }
    if tail > 0 {
        tail_speeds[tail] = speeds[0];
        gaps_block(isa, &mut tail_gaps, &tail_speeds);
        gaps[lo..].copy_from_slice(&tail_gaps[..tail]);
    }
    if let Some(st) = starters {
        // The blocks the kernel's loop did not finish: the last whole one and the partial one.
        let first = full.saturating_sub(1);
        for (k, w) in st.iter_mut().enumerate().skip(first) {
            *w = starters_of(gaps, speeds, k);
        }
    }
}

/// [`can_start`] of block `k` alone, lane by lane.
fn starters_of(gaps: &[u32], speeds: &[u8], k: usize) -> u64 {
    let (lo, hi) = (64 * k, (64 * k + 64).min(gaps.len()));
    (lo..hi).fold(0, |m, i| {
        m | ((speeds[i] == 0 && gaps[i] > 0) as u64) << (i - lo)
    })
}

/// Steps 1–3 for blocks `0..full` of 64 vehicles and step 4 for blocks `0..full − 1` (and
/// their `starters` when `S`).
#[allow(clippy::too_many_arguments)]
fn blocks<const S: bool, F: FnMut()>(
    isa: Isa,
    gaps: &mut [u32],
    speeds: &mut [u8],
    masks: &[u64],
    vmax: u8,
    full: usize,
    beside: &mut F,
    starters: Option<&mut [u64]>,
) {
    assert!(gaps.len() >= 64 * full && speeds.len() >= 64 * full && masks.len() >= full);
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: the CPU has the kernel's features, and the kernels touch blocks 0..full
        // only, all inside the slices (asserted above).
        unsafe {
            match isa {
                Isa::Avx512 if isa.supported() => {
                    return x86::blocks_avx512::<S, F>(
                        gaps, speeds, masks, vmax, full, beside, starters,
                    )
                }
                Isa::Avx2 if isa.supported() => {
                    return x86::blocks_avx2::<S, F>(
                        gaps, speeds, masks, vmax, full, beside, starters,
                    )
                }
                _ => {}
            }
        }
    }
    let _ = isa;
    portable_blocks::<S, F>(gaps, speeds, masks, vmax, full, beside, starters);
}

/// Step 4 for one block: `speeds[j]` is the new speed of vehicle `j`, `speeds[64]` that of the
/// vehicle ahead of the block.
fn gaps_block(isa: Isa, gaps: &mut [u32; 64], speeds: &[u8; 65]) {
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: as in `blocks`; one block of 64 gaps and 65 speeds.
        unsafe {
            match isa {
                Isa::Avx512 if isa.supported() => {
                    return x86::gaps_block_avx512(gaps.as_mut_ptr(), speeds.as_ptr(), 0)
                }
                Isa::Avx2 if isa.supported() => {
                    return x86::gaps_block_avx2(gaps.as_mut_ptr(), speeds.as_ptr(), 0)
                }
                _ => {}
            }
        }
    }
    let _ = isa;
    for j in 0..64 {
        // Wrapping, as the vector kernels do: in a padded block the lanes past the last
        // vehicle may wrap, and are dropped; a real vehicle's gap never does.
        gaps[j] = gaps[j]
            .wrapping_add(speeds[j + 1] as u32)
            .wrapping_sub(speeds[j] as u32);
    }
}

/// Step 4 for the 64 vehicles from `lo`: needs the new speeds of `lo ..= lo + 64`.
#[inline(always)]
fn gaps_block_scalar(gaps: &mut [u32], speeds: &[u8], lo: usize) {
    let g: &mut [u32; 64] = (&mut gaps[lo..lo + 64]).try_into().unwrap();
    let s: &[u8; 65] = speeds[lo..lo + 65].try_into().unwrap();
    for j in 0..64 {
        g[j] = g[j] + s[j + 1] as u32 - s[j] as u32;
    }
}

/// The vehicles at rest that can start (speed 0, gap at least 1), one word per block of 64 in
/// vehicle order appended to `out` (bit `j` of word `k` for vehicle `64k + j`; the lanes past
/// the last vehicle clear): the lanes the slow-to-start correction is drawn for. A block's gaps
/// are read only when some of its speeds is 0.
pub(crate) fn can_start(isa: Isa, gaps: &[u32], speeds: &[u8], out: &mut Vec<u64>) {
    assert!(gaps.len() == speeds.len());
    let full = gaps.len() / 64;
    out.reserve(full + 1);
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: the CPU has the instructions (SSE2 is part of x86-64); the kernels read
        // blocks 0..full only, all inside the slices.
        unsafe {
            if isa == Isa::Avx512 && isa.supported() {
                x86::can_start_avx512(gaps, speeds, full, out);
            } else {
                x86::can_start_sse2(gaps, speeds, full, out);
            }
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = isa;
        for k in 0..full {
            out.push(starters_of(gaps, speeds, k));
        }
    }
    if 64 * full < gaps.len() {
        out.push(starters_of(gaps, speeds, full));
    }
}

/// `EXPAND[b]` holds bit j of `b` in byte j: turns 8 brake bits into 8 byte-lanes at once.
pub(crate) const EXPAND: [u64; 256] = {
    let mut t = [0u64; 256];
    let mut b = 0;
    while b < 256 {
        let mut j = 0;
        while j < 8 {
            t[b] |= (((b >> j) & 1) as u64) << (8 * j);
            j += 1;
        }
        b += 1;
    }
    t
};

/// The block loop in plain Rust: blocks `0..full`, leaving the last block's gaps to the caller.
fn portable_blocks<const S: bool, F: FnMut()>(
    gaps: &mut [u32],
    speeds: &mut [u8],
    masks: &[u64],
    vmax: u8,
    full: usize,
    beside: &mut F,
    mut starters: Option<&mut [u64]>,
) {
    for k in 0..full {
        beside();
        let lo = 64 * k;
        let mut bits = [0u8; 64];
        for (i, b) in bits.chunks_exact_mut(8).enumerate() {
            b.copy_from_slice(&EXPAND[((masks[k] >> (8 * i)) & 0xff) as usize].to_le_bytes());
        }
        let g: &[u32; 64] = gaps[lo..lo + 64].try_into().unwrap();
        let s: &mut [u8; 64] = (&mut speeds[lo..lo + 64]).try_into().unwrap();
        for j in 0..64 {
            // 1 accelerate, 2 brake to the gap (gaps above 255 never limit a u8 speed).
            let w = s[j].saturating_add(1).min(vmax).min(g[j].min(255) as u8);
            // 3 random brake, only when moving.
            s[j] = w - (bits[j] & (w != 0) as u8);
        }
        if k > 0 {
            gaps_block_scalar(gaps, speeds, lo - 64);
            if let Some(st) = starters.as_deref_mut().filter(|_| S) {
                st[k - 1] = starters_of(gaps, speeds, k - 1);
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use std::arch::x86_64::*;

    /// [`super::portable_blocks`] with AVX-512: one register holds a block's 64 speeds.
    #[target_feature(enable = "avx512f,avx512bw")]
    pub(super) unsafe fn blocks_avx512<const S: bool, F: FnMut()>(
        gaps: &mut [u32],
        speeds: &mut [u8],
        masks: &[u64],
        vmax: u8,
        full: usize,
        beside: &mut F,
        mut starters: Option<&mut [u64]>,
    ) {
        let g = gaps.as_mut_ptr();
        let s = speeds.as_mut_ptr();
        let one = _mm512_set1_epi8(1);
        let vmax = _mm512_set1_epi8(vmax as i8);
        for (k, &mask) in masks.iter().enumerate().take(full) {
            beside();
            let lo = 64 * k;
            // Gaps saturated to u8, 16 at a time, into one register of 64 bytes.
            let q = |i: usize| _mm512_cvtusepi32_epi8(_mm512_loadu_si512(g.add(lo + 16 * i) as _));
            let low = _mm256_set_m128i(q(1), q(0));
            let high = _mm256_set_m128i(q(3), q(2));
            let gap8 = _mm512_inserti64x4(_mm512_castsi256_si512(low), high, 1);
            let v = _mm512_loadu_si512(s.add(lo) as _);
            let w = _mm512_min_epu8(_mm512_min_epu8(_mm512_adds_epu8(v, one), vmax), gap8);
            let brake = _mm512_test_epi8_mask(w, w) & mask;
            _mm512_storeu_si512(s.add(lo) as _, _mm512_mask_sub_epi8(w, brake, w, one));
            if k > 0 {
                gaps_block_avx512(g, s, lo - 64);
                if let Some(st) = starters.as_deref_mut().filter(|_| S) {
                    st[k - 1] = starters_avx512(g, s, lo - 64);
                }
            }
        }
    }

    /// [`super::can_start`] with AVX-512.
    #[target_feature(enable = "avx512f,avx512bw")]
    pub(super) unsafe fn can_start_avx512(
        gaps: &[u32],
        speeds: &[u8],
        full: usize,
        out: &mut Vec<u64>,
    ) {
        for k in 0..full {
            out.push(starters_avx512(gaps.as_ptr(), speeds.as_ptr(), 64 * k));
        }
    }

    /// The vehicles `lo .. lo + 64` that can start: one compare of 64 speeds, and of the 64
    /// gaps (16 at a time) only when some speed is 0.
    #[target_feature(enable = "avx512f,avx512bw")]
    #[inline]
    pub(super) unsafe fn starters_avx512(g: *const u32, s: *const u8, lo: usize) -> u64 {
        let v = _mm512_loadu_si512(s.add(lo) as _);
        let stopped = _mm512_testn_epi8_mask(v, v);
        if stopped == 0 {
            return 0;
        }
        let free = |i: usize| {
            let x = _mm512_loadu_si512(g.add(lo + 16 * i) as _);
            (_mm512_test_epi32_mask(x, x) as u64) << (16 * i)
        };
        stopped & (free(0) | free(1) | free(2) | free(3))
    }

    /// [`super::can_start`] with SSE2 only.
    pub(super) unsafe fn can_start_sse2(
        gaps: &[u32],
        speeds: &[u8],
        full: usize,
        out: &mut Vec<u64>,
    ) {
        for k in 0..full {
            out.push(starters_sse2(gaps.as_ptr(), speeds.as_ptr(), 64 * k));
        }
    }

    /// [`starters_avx512`] with SSE2: signed saturation keeps every non-zero gap non-zero when
    /// the gaps are packed into bytes.
    #[inline]
    pub(super) unsafe fn starters_sse2(g: *const u32, s: *const u8, lo: usize) -> u64 {
        let zero = _mm_setzero_si128();
        let stopped = |i: usize| {
            let v = _mm_loadu_si128(s.add(lo + 16 * i) as *const __m128i);
            _mm_movemask_epi8(_mm_cmpeq_epi8(v, zero)) as u16 as u64
        };
        let stopped = stopped(0) | stopped(1) << 16 | stopped(2) << 32 | stopped(3) << 48;
        if stopped == 0 {
            return 0;
        }
        let g4 = |i: usize| _mm_loadu_si128(g.add(lo + 4 * i) as *const __m128i);
        let blocked = |i: usize| {
            let g16 = |j: usize| _mm_packs_epi32(g4(4 * i + 2 * j), g4(4 * i + 2 * j + 1));
            let g8 = _mm_packs_epi16(g16(0), g16(1));
            _mm_movemask_epi8(_mm_cmpeq_epi8(g8, zero)) as u16 as u64
        };
        stopped & !(blocked(0) | blocked(1) << 16 | blocked(2) << 32 | blocked(3) << 48)
    }

    #[target_feature(enable = "avx512f,avx512bw")]
    pub(super) unsafe fn gaps_block_avx512(g: *mut u32, s: *const u8, lo: usize) {
        for i in 0..4 {
            let at = lo + 16 * i;
            let own = _mm512_cvtepu8_epi32(_mm_loadu_si128(s.add(at) as _));
            let ahead = _mm512_cvtepu8_epi32(_mm_loadu_si128(s.add(at + 1) as _));
            let old = _mm512_loadu_si512(g.add(at) as _);
            let new = _mm512_sub_epi32(_mm512_add_epi32(old, ahead), own);
            _mm512_storeu_si512(g.add(at) as _, new);
        }
    }

    /// [`super::portable_blocks`] with AVX2: two registers of 32 speeds per block.
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    pub(super) unsafe fn blocks_avx2<const S: bool, F: FnMut()>(
        gaps: &mut [u32],
        speeds: &mut [u8],
        masks: &[u64],
        vmax: u8,
        full: usize,
        beside: &mut F,
        mut starters: Option<&mut [u64]>,
    ) {
        let g = gaps.as_mut_ptr();
        let s = speeds.as_mut_ptr();
        let one = _mm256_set1_epi8(1);
        let zero = _mm256_setzero_si256();
        let vmax = _mm256_set1_epi8(vmax as i8);
        let cap = _mm256_set1_epi32(255);
        // Byte j of the result takes byte j / 8 of the 32 brake bits, then tests bit j % 8.
        let spread = _mm256_setr_epi8(
            0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1, 2, 2, 2, 2, 2, 2, 2, 2, 3, 3, 3, 3, 3,
            3, 3, 3,
        );
        let bit = _mm256_set1_epi64x(0x8040_2010_0804_0201u64 as i64);
        for (k, &mask) in masks.iter().enumerate().take(full) {
            beside();
            let lo = 64 * k;
            for half in 0..2 {
                let at = lo + 32 * half;
                let q =
                    |i: usize| _mm256_min_epu32(_mm256_loadu_si256(g.add(at + 8 * i) as _), cap);
                // packus works within 128-bit lanes: the permute puts the 8-byte groups back in order.
                let words = _mm256_packus_epi16(
                    _mm256_packus_epi32(q(0), q(1)),
                    _mm256_packus_epi32(q(2), q(3)),
                );
                let gap8 =
                    _mm256_permutevar8x32_epi32(words, _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7));
                let v = _mm256_loadu_si256(s.add(at) as _);
                let w = _mm256_min_epu8(_mm256_min_epu8(_mm256_adds_epu8(v, one), vmax), gap8);
                let m = (mask >> (32 * half)) as u32;
                let bytes = _mm256_shuffle_epi8(_mm256_set1_epi32(m as i32), spread);
                let braking = _mm256_cmpeq_epi8(_mm256_and_si256(bytes, bit), bit);
                let moving = _mm256_andnot_si256(_mm256_cmpeq_epi8(w, zero), braking);
                // `moving` is −1 in the lanes that brake.
                _mm256_storeu_si256(s.add(at) as _, _mm256_add_epi8(w, moving));
            }
            if k > 0 {
                gaps_block_avx2(g, s, lo - 64);
                if let Some(st) = starters.as_deref_mut().filter(|_| S) {
                    st[k - 1] = starters_sse2(g, s, lo - 64);
                }
            }
        }
    }

    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn gaps_block_avx2(g: *mut u32, s: *const u8, lo: usize) {
        for i in 0..8 {
            let at = lo + 8 * i;
            let own = _mm256_cvtepu8_epi32(_mm_loadl_epi64(s.add(at) as _));
            let ahead = _mm256_cvtepu8_epi32(_mm_loadl_epi64(s.add(at + 1) as _));
            let old = _mm256_loadu_si256(g.add(at) as _);
            let new = _mm256_sub_epi32(_mm256_add_epi32(old, ahead), own);
            _mm256_storeu_si256(g.add(at) as _, new);
        }
    }
}
