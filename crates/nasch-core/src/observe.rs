//! The observables of §2.3, accumulated over the samples of one run.

use crate::{Histogram, Isa, Ring};

/// Sums over the samples of one run. Everything is an integer, so accumulators of different
/// runs combine exactly.
#[derive(Clone, Debug, Default)]
pub(crate) struct Accumulator {
    pub gap: Histogram,
    pub jam: Histogram,
    pub speed: Histogram,
    pub samples: u64,
    /// Σ over samples of the sites moved by all vehicles in the step before the sample.
    pub displacement: u128,
    /// Σ over samples of the number of vehicles with speed 0.
    pub jammed: u128,
    /// Samples that make up the first half of the measurement.
    pub half: u64,
    /// `displacement` over the first `half` samples only: comparing the two halves shows whether
    /// the warm-up removed the initial state.
    pub displacement_first_half: u128,
    /// Scratch space of [`Accumulator::sample`], kept between samples.
    scratch: Scratch,
}

/// Per-sample counts before they go into the histograms.
#[derive(Clone, Debug, Default)]
struct Scratch {
    /// Sites of the speed-0 vehicles relative to vehicle 0 ([`JAMMED_SPARE`] spare slots), then
    /// the distances between them.
    jammed_at: Vec<u64>,
    /// `LANES` interleaved counts of one sample.
    counts: Vec<u32>,
}

/// Counts are split over this many interleaved arrays: vehicles `i` and `i + 1` often have the
/// same gap and speed, and incrementing one counter twice in a row waits on the first store.
const LANES: usize = 4;

/// Adds every value of `values` to `hist`: through `LANES` interleaved counters in `counts` when
/// there are more values than counters, else one by one. The histogram is the same either way.
#[inline(always)]
fn count_into<T: Copy + Into<u64> + Ord>(
    values: &[T],
    hist: &mut Histogram,
    counts: &mut Vec<u32>,
) {
    if values.is_empty() {
        return;
    }
    // A plain fold: the compiler vectorises it, `Iterator::max` it does not.
    let max = values.iter().fold(0u64, |m, &v| m.max(v.into()));
    let width = max as usize + 1;
    if width as u64 > super::histogram::DENSE_LIMIT || LANES * width > values.len() {
        for &v in values {
            hist.add(v.into());
        }
        return;
    }
    counts.clear();
    counts.resize(LANES * width, 0);
    let (c01, c23) = counts.split_at_mut(2 * width);
    let (c0, c1) = c01.split_at_mut(width);
    let (c2, c3) = c23.split_at_mut(width);
    let mut quads = values.chunks_exact(LANES);
    for q in &mut quads {
        c0[q[0].into() as usize] += 1;
        c1[q[1].into() as usize] += 1;
        c2[q[2].into() as usize] += 1;
        c3[q[3].into() as usize] += 1;
    }
    for &v in quads.remainder() {
        c0[v.into() as usize] += 1;
    }
    for x in 0..width {
        let n = c0[x] as u64 + c1[x] as u64 + c2[x] as u64 + c3[x] as u64;
        if n > 0 {
            hist.add_count(x as u64, n);
        }
    }
}

/// How many of `bytes` equal `v`, in 64-byte blocks of byte counters (emptied before they can
/// overflow).
#[inline(always)]
fn count_equal(bytes: &[u8], v: u8) -> u64 {
    let mut total = 0u64;
    for chunk in bytes.chunks(255 * 64) {
        let mut acc = [0u8; 64];
        let mut blocks = chunk.chunks_exact(64);
        for b in &mut blocks {
            for j in 0..64 {
                acc[j] += (b[j] == v) as u8;
            }
        }
        total += acc.iter().map(|&a| a as u64).sum::<u64>();
        total += blocks.remainder().iter().filter(|&&b| b == v).count() as u64;
    }
    total
}

/// Slots of [`jammed_sites`]' output beyond one per vehicle: the vector version stores eight
/// sites at a time.
const JAMMED_SPARE: usize = 8;

/// Writes the sites of the speed-0 vehicles, relative to vehicle 0, to the start of `out` (at
/// least `gaps.len() + 1` long) and returns how many there are. Every vehicle writes its site,
/// and only a speed-0 one advances the write index, so the loop has no branch.
#[inline(always)]
fn jammed_sites(gaps: &[u32], speeds: &[u8], out: &mut [u64]) -> usize {
    let (mut x, mut k) = (0u64, 0usize);
    for (&g, &v) in gaps.iter().zip(speeds) {
        out[k] = x;
        k += (v == 0) as usize;
        x += g as u64 + 1;
    }
    k
}

impl Accumulator {
    /// An empty accumulator whose first `half` samples form the first half of the measurement.
    pub fn new(half: u64) -> Accumulator {
        Accumulator {
            half,
            ..Accumulator::default()
        }
    }

    /// Records one sample of `ring`. `displacement` is the number of sites all vehicles moved in
    /// the last time step; `None` means "the sum of the speeds", which is the NaSch case.
    ///
    /// Gives exactly the histograms of adding every gap, speed and distance between jams one by
    /// one (`baseline::sample` does that; tests compare the two), in short branch-free loops.
    pub fn sample(&mut self, isa: Isa, ring: &Ring, displacement: Option<u64>) {
        #[cfg(target_arch = "x86_64")]
        {
            // SAFETY: each variant runs only where the CPU has its features.
            if isa == Isa::Avx512 && isa.supported() {
                return unsafe { self.sample_avx512(ring, displacement) };
            }
            if isa != Isa::Portable && Isa::Avx2.supported() {
                return unsafe { self.sample_avx2(ring, displacement) };
            }
        }
        self.sample_generic(ring, displacement, Isa::Portable)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512bw,avx2")]
    unsafe fn sample_avx512(&mut self, ring: &Ring, displacement: Option<u64>) {
        self.sample_generic(ring, displacement, Isa::Avx512)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn sample_avx2(&mut self, ring: &Ring, displacement: Option<u64>) {
        self.sample_generic(ring, displacement, Isa::Avx2)
    }

    /// The body of [`Accumulator::sample`], compiled once per instruction set; `isa` is the one
    /// it is compiled for.
    #[inline(always)]
    fn sample_generic(&mut self, ring: &Ring, displacement: Option<u64>, isa: Isa) {
        self.samples += 1;
        let n = ring.gaps.len();
        let scratch = &mut self.scratch;
        count_into(&ring.gaps, &mut self.gap, &mut scratch.counts);
        let top = ring.speeds.iter().copied().max().unwrap_or(0);
        let speed_sum = if top < 16 && n >= 1024 {
            // Few speeds: one vectorised counting pass per speed beats counting vehicle by
            // vehicle, and the counts give the sum of the speeds.
            let mut sum = 0;
            for v in 0..=top {
                let c = count_equal(&ring.speeds, v);
                if c > 0 {
                    self.speed.add_count(v as u64, c);
                    sum += v as u64 * c;
                }
            }
            sum
        } else {
            count_into(&ring.speeds, &mut self.speed, &mut scratch.counts);
            ring.speeds.iter().map(|&v| v as u64).sum()
        };
        // Distance between jams: sites between a speed-0 vehicle and the next speed-0 vehicle
        // ahead, from the sites of the speed-0 vehicles relative to vehicle 0.
        scratch.jammed_at.resize(n + JAMMED_SPARE, 0);
        let jammed_at = &mut scratch.jammed_at[..];
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `isa` is Avx512 only in the instance compiled for it, run where the CPU has it.
        let k = if isa == Isa::Avx512 {
            unsafe { x86::jammed_sites_avx512(&ring.gaps, &ring.speeds, jammed_at) }
        } else {
            jammed_sites(&ring.gaps, &ring.speeds, jammed_at)
        };
        #[cfg(not(target_arch = "x86_64"))]
        let k = {
            let _ = isa;
            jammed_sites(&ring.gaps, &ring.speeds, jammed_at)
        };
        if k > 0 {
            // Around the ring back to the first jammed vehicle (L − 1 for a lone one).
            let wrap = jammed_at[0] + ring.length - jammed_at[k - 1] - 1;
            for j in 0..k - 1 {
                jammed_at[j] = jammed_at[j + 1] - jammed_at[j] - 1;
            }
            jammed_at[k - 1] = wrap;
            count_into(&jammed_at[..k], &mut self.jam, &mut scratch.counts);
        }
        self.jammed += k as u128;
        self.add_displacement(displacement.unwrap_or(speed_sum));
    }

    pub(crate) fn add_displacement(&mut self, moved: u64) {
        self.displacement += moved as u128;
        if self.samples <= self.half {
            self.displacement_first_half += moved as u128;
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use std::arch::x86_64::*;

    /// [`super::jammed_sites`] eight vehicles at a time: the sites by a prefix sum of `gap + 1`
    /// across the lanes, the speed-0 ones packed to the front (`compress`) and stored as a
    /// whole vector; `out` needs [`super::JAMMED_SPARE`] slots beyond one per vehicle.
    #[target_feature(enable = "avx512f,avx2")]
    pub(super) unsafe fn jammed_sites_avx512(
        gaps: &[u32],
        speeds: &[u8],
        out: &mut [u64],
    ) -> usize {
        let n = gaps.len().min(speeds.len());
        assert!(out.len() >= n + super::JAMMED_SPARE);
        let zero = _mm512_setzero_si512();
        let one = _mm512_set1_epi64(1);
        let last = _mm512_set1_epi64(7);
        // Site of the first vehicle of the next group of eight, in every lane.
        let mut base = zero;
        let mut k = 0usize;
        let groups = n / 8;
        for c in 0..groups {
            let g = _mm512_cvtepu32_epi64(_mm256_loadu_si256(gaps.as_ptr().add(8 * c) as *const _));
            let step = _mm512_add_epi64(g, one);
            // Lane j: Σ over lanes i < j of gap_i + 1.
            let mut s = _mm512_alignr_epi64::<7>(step, zero);
            s = _mm512_add_epi64(s, _mm512_alignr_epi64::<7>(s, zero));
            s = _mm512_add_epi64(s, _mm512_alignr_epi64::<6>(s, zero));
            s = _mm512_add_epi64(s, _mm512_alignr_epi64::<4>(s, zero));
            let v = _mm512_cvtepu8_epi64(_mm_loadl_epi64(speeds.as_ptr().add(8 * c) as *const _));
            let stopped = _mm512_testn_epi64_mask(v, v);
            let x = _mm512_add_epi64(s, base);
            _mm512_storeu_si512(
                out.as_mut_ptr().add(k) as *mut _,
                _mm512_maskz_compress_epi64(stopped, x),
            );
            k += stopped.count_ones() as usize;
            base = _mm512_add_epi64(
                base,
                _mm512_permutexvar_epi64(last, _mm512_add_epi64(s, step)),
            );
        }
        let mut x = _mm_cvtsi128_si64(_mm512_castsi512_si128(base)) as u64;
        for i in 8 * groups..n {
            out[k] = x;
            k += (speeds[i] == 0) as usize;
            x += gaps[i] as u64 + 1;
        }
        k
    }
}

/// Absolute positions without stored positions: the engine keeps gaps only, so each step the
/// positions relative to vehicle 0 are rebuilt before and after the step, and vehicle 0's own
/// displacement follows from the total one, `d_0 = (D − Σ Δr_n) / N`. The frame puts vehicle 0
/// at site 0 when tracking starts; the initial state is translation invariant, so this is a
/// uniformly random placement of whatever is fixed in the frame (detectors, a window).
#[derive(Clone, Debug, Default)]
pub(crate) struct Frame {
    /// Site of vehicle 0.
    pub x0: u64,
    /// Positions relative to vehicle 0 before the step.
    before: Vec<u64>,
}

impl Frame {
    pub fn before_step(&mut self, ring: &Ring) {
        self.before.clear();
        let mut x = 0u64;
        for &g in &ring.gaps {
            self.before.push(x);
            x += g as u64 + 1;
        }
    }

    /// After a step in which all vehicles together moved `moved` sites: calls `crossed(a, d)`
    /// for every vehicle that moved `d > 0` sites from site `a`, and moves vehicle 0.
    pub fn advance_with(
        &mut self,
        ring: &Ring,
        moved: u64,
        length: u64,
        mut crossed: impl FnMut(u64, u64),
    ) {
        let n = ring.gaps.len() as i128;
        let mut after = 0u64;
        let mut rel_sum: i128 = 0;
        for (k, &g) in ring.gaps.iter().enumerate() {
            rel_sum += after as i128 - self.before[k] as i128;
            after += g as u64 + 1;
        }
        let d0 = (moved as i128 - rel_sum) / n;
        let mut r_after = 0u64;
        for (k, &g) in ring.gaps.iter().enumerate() {
            let d = (r_after as i128 - self.before[k] as i128 + d0) as u64;
            if d > 0 {
                crossed((self.x0 + self.before[k]) % length, d);
            }
            r_after += g as u64 + 1;
        }
        self.x0 = (self.x0 + d0 as u64) % length;
    }

    pub fn advance(&mut self, ring: &Ring, moved: u64, length: u64) {
        self.advance_with(ring, moved, length, |_, _| {});
    }
}

/// Time-headway detectors on equally spaced bonds, in a [`Frame`]. A vehicle moving from site
/// `a` by `d` crosses the bonds `a, …, a + d − 1` (bond `b` joins sites `b` and `b + 1`).
#[derive(Clone, Debug)]
pub(crate) struct Detectors {
    length: u64,
    spacing: u64,
    /// Step of the last crossing at each detector (`u64::MAX`: none yet).
    last: Vec<u64>,
    frame: Frame,
    pub headways: Histogram,
}

impl Detectors {
    /// `detectors` detectors, with vehicle 0 at site `x0` when tracking starts.
    pub fn new(length: u64, detectors: u64, x0: u64) -> Detectors {
        Detectors {
            length,
            spacing: length / detectors,
            last: vec![u64::MAX; detectors as usize],
            frame: Frame {
                x0,
                ..Frame::default()
            },
            headways: Histogram::new(),
        }
    }

    pub fn before_step(&mut self, ring: &Ring) {
        self.frame.before_step(ring);
    }

    /// After step `t`, in which all vehicles together moved `moved` sites.
    pub fn after_step(&mut self, ring: &Ring, moved: u64, t: u64) {
        let (length, spacing) = (self.length, self.spacing);
        let (last, headways) = (&mut self.last, &mut self.headways);
        self.frame.advance_with(ring, moved, length, |start, d| {
            cross((length, spacing), last, headways, (start, d), t);
        });
    }

    /// After step `t` of a lane of a road of several lanes (or with slow vehicles), whose
    /// vehicles stand at the road's own sites (from `Ring::origin`) and moved by their speeds
    /// in the step, each from its site less its speed (a lane change is sideways, before the
    /// move): the detectors stand at the road's sites `k L / n`.
    /// With `kinds` (the lane's vehicles' kinds), each headway is also added to `by_kind[c]`
    /// for the kind `c` of the vehicle whose crossing ends it.
    pub fn after_lane_step(
        &mut self,
        lane: &Ring,
        kinds: Option<&[u8]>,
        by_kind: &mut [Histogram],
        t: u64,
    ) {
        let (length, spacing) = (self.length, self.spacing);
        let (last, headways) = (&mut self.last, &mut self.headways);
        let mut x = lane.origin;
        for (i, (&g, &v)) in lane.gaps.iter().zip(&lane.speeds).enumerate() {
            if v > 0 {
                let start = (x + length - v as u64) % length;
                let mine = kinds.and_then(|k| by_kind.get_mut(k[i] as usize));
                match mine {
                    Some(h) => {
                        let both = |d: u64| {
                            headways.add(d);
                            h.add(d);
                        };
                        cross_with((length, spacing), last, (start, v as u64), t, both);
                    }
                    None => cross((length, spacing), last, headways, (start, v as u64), t),
                }
            }
            x = (x + g as u64 + 1) % length;
        }
    }
}

/// A vehicle's move of `d` sites from site `start` at step `t` past the detector bonds in
/// `start .. start + d` (one every `spacing` sites of a ring of `length`): each records the time
/// since its last crossing.
fn cross(
    (length, spacing): (u64, u64),
    last: &mut [u64],
    headways: &mut Histogram,
    (start, d): (u64, u64),
    t: u64,
) {
    cross_with((length, spacing), last, (start, d), t, |h| headways.add(h));
}

/// [`cross`], each time headway given to `record`.
fn cross_with(
    (length, spacing): (u64, u64),
    last: &mut [u64],
    (start, d): (u64, u64),
    t: u64,
    mut record: impl FnMut(u64),
) {
    let mut b = start.div_ceil(spacing) * spacing;
    while b < start + d {
        let i = ((b % length) / spacing) as usize;
        let prev = std::mem::replace(&mut last[i], t);
        if prev != u64::MAX {
            record(t - prev);
        }
        b += spacing;
    }
}
