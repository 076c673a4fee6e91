//! The observables of §2.3, accumulated over the samples of one run.

use crate::{Histogram, Ring};

/// Sums over the samples of one run. Everything is an integer, so accumulators of different
/// runs combine exactly.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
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
}

impl Accumulator {
    /// Records one sample of `ring`. `displacement` is the number of sites all vehicles moved in
    /// the last time step; `None` means "the sum of the speeds", which is the NaSch case.
    pub fn sample(&mut self, ring: &Ring, displacement: Option<u64>) {
        self.samples += 1;
        for &g in &ring.gaps {
            self.gap.add(g as u64);
        }
        // Distance between jams: sites between a speed-0 vehicle and the next speed-0 vehicle
        // ahead. `x` is the site of vehicle i relative to vehicle 0.
        let mut x = 0u64;
        let mut first = None;
        let mut last = 0u64;
        // Speeds are u8: count them in a small array; the jammed count and the sum of the
        // speeds follow from it.
        let mut speeds = [0u64; 256];
        for (&g, &v) in ring.gaps.iter().zip(&ring.speeds) {
            speeds[v as usize] += 1;
            if v == 0 {
                match first {
                    None => first = Some(x),
                    Some(_) => self.jam.add(x - last - 1),
                }
                last = x;
            }
            x += g as u64 + 1;
        }
        let jammed = speeds[0];
        let mut speed_sum = 0u64;
        for (v, &n) in speeds.iter().enumerate().filter(|(_, &n)| n > 0) {
            speed_sum += v as u64 * n;
            self.speed.add_count(v as u64, n);
        }
        if let Some(f) = first {
            // Around the ring back to the first jammed vehicle (L − 1 for a lone one).
            self.jam.add(f + ring.length - last - 1);
        }
        self.jammed += jammed as u128;
        let moved = displacement.unwrap_or(speed_sum) as u128;
        self.displacement += moved;
        if self.samples <= self.half {
            self.displacement_first_half += moved;
        }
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
    pub fn new(length: u64, detectors: u64) -> Detectors {
        Detectors {
            length,
            spacing: length / detectors,
            last: vec![u64::MAX; detectors as usize],
            frame: Frame::default(),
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
            // The detector bonds in start .. start + d.
            let mut b = start.div_ceil(spacing) * spacing;
            while b < start + d {
                let i = ((b % length) / spacing) as usize;
                let prev = std::mem::replace(&mut last[i], t);
                if prev != u64::MAX {
                    headways.add(t - prev);
                }
                b += spacing;
            }
        });
    }
}
