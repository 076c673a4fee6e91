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
