//! Two kinds of vehicles (`RunParams::slow_vehicles`): a fraction of slow vehicles with their
//! own `vmax` and, optionally, their own braking probability, among the road's; which vehicles
//! are slow, the forward step's changes for them, and what is measured kind by kind.
//!
//! **The rules.** `N_s = round(slow_fraction · N)` of the `N` vehicles are slow, chosen
//! uniformly at random at the start; a vehicle keeps its kind. A slow vehicle accelerates to
//! at most its own `vmax_s ≤ vmax` (step 1 reads `min(v + 1, vmax_s)`) and brakes with its own
//! `p_s` (the road's `p` if not given); everything else of the step is the road's, and a slow
//! vehicle at rest that can start in the slow-to-start model brakes with the road's `p0`, as
//! every vehicle at rest does. On a road of several lanes a slow vehicle changes lane by the
//! rules of [`crate::lanes`] with `l = min(v + 1, vmax_s)`.
//!
//! **Random words.** The slow vehicles are chosen from the unit's stream at word `14 · 2^64`
//! (the lanes use segments `0..8`, the lane changes 15): a partial Fisher–Yates shuffle of the
//! vehicle indices (lane 0's vehicles in their order, then lane 1's, …), one
//! `random_range(i..N)` per slow vehicle, so placing them draws nothing from any lane's words. A
//! slow vehicle's brake bit is its lane's word bit corrected after the slow-to-start correction,
//! from the lane's own words, exactly as [`SlowStart`] corrects the bits of the vehicles that
//! can start (the correction from `p` to `p_s`, for the slow vehicles of each block). With
//! `slow_fraction = 0` (or `vmax_s = vmax` and `p_s = p`) a lane's words are those of the road
//! without slow vehicles, so its run is that road's, byte for byte.

use crate::keystream::correct;
use crate::{Histogram, Isa, Ring, SlowStart};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Segment of the unit's stream the choice of the slow vehicles draws from.
const KINDS_SEGMENT: u128 = 14;

/// A vehicle's kind: 0 the road's vehicles, 1 the slow ones.
pub const SLOW: u8 = 1;

/// The slow vehicles of a road: how many, and how they drive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlowVehicles {
    /// Fraction of the vehicles that are slow, `[0, 1]`.
    pub fraction: f64,
    /// Their largest speed, `1..=` the road's `vmax`.
    pub vmax: u32,
    /// Their braking probability, `[0, 1]`; `None`: the road's `p`.
    pub p: Option<f64>,
}

impl SlowVehicles {
    /// The number of slow vehicles among `vehicles`: `round(fraction · N)`.
    pub fn count(&self, vehicles: u64) -> u64 {
        ((self.fraction * vehicles as f64).round() as u64).min(vehicles)
    }
}

/// Each lane's vehicles' kinds at the start, lanes of `counts` vehicles in order.
pub(crate) fn choose(
    slow: &SlowVehicles,
    counts: &[usize],
    seed: u64,
    stream: u64,
) -> Vec<Vec<u8>> {
    let n: usize = counts.iter().sum();
    let mut rng = crate::unit_rng(seed, stream);
    rng.set_word_pos(KINDS_SEGMENT << 64);
    let mut order: Vec<u32> = (0..n as u32).collect();
    let mut kind = vec![0u8; n];
    for i in 0..slow.count(n as u64) as usize {
        let j = rng.random_range(i..n);
        order.swap(i, j);
        kind[order[i] as usize] = SLOW;
    }
    let mut lanes = Vec::with_capacity(counts.len());
    let mut rest = &kind[..];
    for &c in counts {
        let (here, after) = rest.split_at(c);
        lanes.push(here.to_vec());
        rest = after;
    }
    lanes
}

/// What the forward step changes for the slow vehicles on a road of largest speed `vmax` and
/// braking probability `p`.
#[derive(Clone, Debug)]
pub(crate) struct SlowRule {
    /// From the road's `p` to the slow vehicles' (`None`: the same).
    correction: Option<SlowStart>,
    /// Their `vmax` where it is below the road's.
    cap: Option<u8>,
}

impl SlowRule {
    pub fn new(slow: &SlowVehicles, vmax: u32, p: f64) -> SlowRule {
        let correction = slow
            .p
            .map(|ps| SlowStart::new(p, ps))
            .filter(|c| !c.is_nasch());
        SlowRule {
            correction,
            cap: (slow.vmax < vmax).then_some(slow.vmax as u8),
        }
    }

    /// Whether the slow vehicles drive as the others do.
    pub fn changes_nothing(&self) -> bool {
        self.correction.is_none() && self.cap.is_none()
    }

    /// Before steps 1–4 (after the slow-to-start correction): corrects `masks` for the slow
    /// vehicles, `members` one word per block, except the `starters` (which brake with `p0`),
    /// from `rng` (many blocks from the keystream of `isa`, the same words); then caps their
    /// speeds at one below their `vmax`, so that step 1 accelerates them to at most it.
    pub fn before_step(
        &self,
        ring: &mut Ring,
        isa: Isa,
        (masks, words): (&mut [u64], &mut Vec<u64>),
        (members, starters): (&[u64], Option<&[u64]>),
        rng: &mut ChaCha8Rng,
    ) {
        if let Some(c) = &self.correction {
            match starters {
                Some(s) => {
                    let lanes: Vec<u64> = members.iter().zip(s).map(|(m, s)| m & !s).collect();
                    correct(c, &lanes, isa, masks, rng, words);
                }
                None => correct(c, members, isa, masks, rng, words),
            }
        }
        if let Some(cap) = self.cap {
            for (k, &m) in members.iter().enumerate() {
                let mut bits = m;
                while bits != 0 {
                    let i = 64 * k + bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    let v = &mut ring.speeds[i];
                    *v = (*v).min(cap - 1);
                }
            }
        }
    }
}

/// A lane's slow vehicles as one word per block of 64 (bit `j` of word `k`: vehicle `64k + j`).
pub(crate) fn members(kinds: &[u8], out: &mut Vec<u64>) {
    out.clear();
    out.resize(kinds.len().div_ceil(64), 0);
    for (i, &k) in kinds.iter().enumerate() {
        out[i / 64] |= ((k == SLOW) as u64) << (i % 64);
    }
}

/// Adds one sample of lane `k`'s vehicles (`lane`, `kinds` their kinds) to each kind's
/// measures (`measures[kind]`), in one pass: the histograms and sums, the lane usage, and each
/// stopped vehicle's distance to the next stopped vehicle ahead, of either kind.
pub(crate) fn sample(measures: &mut [KindMeasure], k: usize, lane: &Ring, kinds: &[u8]) {
    let mut counts = [0u128; 2];
    let mut x = 0u64;
    // The first stopped vehicle's site, and the last one's with its kind (the one behind the
    // next stopped vehicle met).
    let (mut first, mut behind): (Option<u64>, Option<(u64, usize)>) = (None, None);
    for ((&g, &v), &c) in lane.gaps.iter().zip(&lane.speeds).zip(kinds) {
        let (c, m) = (c as usize, &mut measures[c as usize]);
        m.gap.add(g as u64);
        m.speed.add(v as u64);
        m.displacement += v as u128;
        m.jammed += (v == 0) as u128;
        counts[c] += 1;
        if v == 0 {
            if let Some((at, kind)) = behind {
                measures[kind].jam.add(x - at - 1);
            }
            first.get_or_insert(x);
            behind = Some((x, c));
        }
        x += g as u64 + 1;
    }
    // The last stopped vehicle's is around the ring to the first (`L − 1` if it is alone).
    if let (Some(f), Some((at, kind))) = (first, behind) {
        measures[kind].jam.add(f + lane.length - at - 1);
    }
    for (m, n) in measures.iter_mut().zip(counts) {
        if m.lane_vehicles.len() <= k {
            m.lane_vehicles.resize(k + 1, 0);
        }
        m.lane_vehicles[k] += n;
        m.vehicles += n;
    }
}

/// What the vehicles of one kind measured, over the samples.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct KindMeasure {
    /// Their gaps (to the vehicle ahead in the lane, of either kind).
    pub gap: Histogram,
    /// Distances between jams from those at speed 0: the empty sites to the next vehicle at
    /// speed 0 ahead in the lane, of either kind (`L − 1` for the lane's only one).
    pub jam: Histogram,
    /// Their speeds.
    pub speed: Histogram,
    /// Time headways ending with one of them crossing a detector: the steps since the
    /// vehicle before it, of either kind, crossed there (every measured step).
    pub time_headway: Histogram,
    /// Σ over samples of the sites they moved.
    pub displacement: u128,
    /// Σ over samples of those at speed 0.
    pub jammed: u128,
    /// Σ over samples of their number.
    pub vehicles: u128,
    /// Per lane, Σ over samples of their number in it (lane usage).
    pub lane_vehicles: Vec<u128>,
    /// Σ over measured steps of their number (before the lane changes).
    pub vehicle_steps: u128,
    /// Their lane changes during the measured steps.
    pub changes: u64,
}

impl KindMeasure {
    /// Their lane changes per vehicle per step.
    pub fn change_rate(&self) -> f64 {
        self.changes as f64 / self.vehicle_steps as f64
    }

    /// Their share in lane `k` (of their number, over the samples).
    pub fn lane_share(&self, k: usize) -> f64 {
        let n = self.lane_vehicles.get(k).copied().unwrap_or(0);
        n as f64 / (self.vehicles as f64).max(1.0)
    }

    /// Their mean speed.
    pub fn mean_speed(&self) -> f64 {
        self.displacement as f64 / self.vehicles as f64
    }

    /// Their share of the flux of a road of `sites` sites in all over `samples` samples:
    /// `Σ v / (K L)` counted over them only.
    pub fn flux(&self, sites: u64, samples: u64) -> f64 {
        self.displacement as f64 / (sites as f64 * samples as f64)
    }
}
