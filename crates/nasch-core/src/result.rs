//! What one run measured: exact integer sums, and the averages read off them.

use crate::{Histogram, LanesMeasure, SiteMeasure};

/// What one run measured. All sums are exact integers; the methods turn them into averages.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    /// Sites of the ring (of the road).
    pub length: u64,
    /// Vehicles on the ring (0 on an open road).
    pub vehicles: u64,
    /// Samples taken (`steps / sample_every`).
    pub samples: u64,
    /// Gap histogram: one count per vehicle per sample.
    pub gap: Histogram,
    /// Distance-between-jams histogram: one count per speed-0 vehicle per sample.
    pub jam: Histogram,
    /// Speed histogram: one count per vehicle per sample, the speed of its last move (for the
    /// ASEP: 1 if it could hop, 0 if blocked).
    pub speed: Histogram,
    /// Time-headway histogram: steps between successive crossings of a detector, every step
    /// of the measurement, pooled over the detectors (empty without [`RunParams::detectors`]).
    pub time_headway: Histogram,
    /// Σ over samples of the sites moved by all vehicles in the sampled step.
    pub displacement: u128,
    /// Σ over samples of the number of speed-0 vehicles.
    pub jammed: u128,
    /// Like `displacement`, over the first `samples / 2` samples only.
    pub displacement_first_half: u128,
    /// The braking probability actually simulated (see [`crate::P_RESOLUTION_BITS`]); 0 for the ASEP.
    pub effective_p: f64,
    /// An open road's current, profile and window counts (`None` on a ring). On an open road
    /// the histograms, `displacement` and `jammed` are of the vehicles in its window, and
    /// `vehicles` is 0.
    pub open: Option<Box<OpenMeasure>>,
    /// A road's windows, detector sites and (on a ring) site profile ([`crate::RunParams::observe`];
    /// `None` when it observes nothing site by site).
    pub sites: Option<Box<SiteMeasure>>,
    /// A road of several lanes: each lane's observables and the lane changes
    /// ([`crate::RunParams::lanes`]; `None` on one lane). The fields above are then the whole
    /// road's: `length` is `K · L`, so that the flux and the density read per lane.
    pub lanes: Option<Box<LanesMeasure>>,
}

impl RunResult {
    /// A road's result before its lanes' counts are added in: the sizes, no counts.
    pub(crate) fn empty(length: u64, vehicles: u64, samples: u64, effective_p: f64) -> RunResult {
        RunResult {
            length,
            vehicles,
            samples,
            gap: Histogram::new(),
            jam: Histogram::new(),
            speed: Histogram::new(),
            time_headway: Histogram::new(),
            displacement: 0,
            jammed: 0,
            displacement_first_half: 0,
            effective_p,
            open: None,
            sites: None,
            lanes: None,
        }
    }

    /// Flux `J = Σ v / L`, averaged over samples; on an open road the current through the
    /// exit (per lane on several), every measured step.
    pub fn flux(&self) -> f64 {
        if let Some(o) = &self.open {
            return o.current() / self.lane_count();
        }
        self.displacement as f64 / (self.length as f64 * self.samples as f64)
    }

    /// The road's lanes (1 without [`RunResult::lanes`]): an open road's current reads per
    /// lane.
    fn lane_count(&self) -> f64 {
        self.lanes.as_ref().map_or(1, |m| m.lanes.len().max(1)) as f64
    }

    /// Vehicles observed over all samples: `N` per sample on a ring, those in the window on
    /// an open road.
    fn vehicle_samples(&self) -> f64 {
        match &self.open {
            Some(o) => o.window_vehicles as f64,
            None => self.vehicles as f64 * self.samples as f64,
        }
    }

    /// Mean speed `Σ v / N`, averaged over samples.
    pub fn mean_speed(&self) -> f64 {
        self.displacement as f64 / self.vehicle_samples()
    }

    /// Flux over the first and over the second half of the samples (on an open road the
    /// current over the two halves of the steps). A difference larger than the error bars
    /// means the warm-up was too short.
    pub fn flux_halves(&self) -> (f64, f64) {
        if let Some(o) = &self.open {
            let (a, b) = o.current_halves();
            return (a / self.lane_count(), b / self.lane_count());
        }
        let half = self.samples / 2;
        let l = self.length as f64;
        let first = self.displacement_first_half as f64 / (l * half.max(1) as f64);
        let second = (self.displacement - self.displacement_first_half) as f64
            / (l * (self.samples - half).max(1) as f64);
        (first, second)
    }

    /// Fraction of vehicles with speed 0, averaged over samples.
    pub fn jammed_fraction(&self) -> f64 {
        self.jammed as f64 / self.vehicle_samples()
    }
}

/// What an open road measured beyond a ring's observables, in exact integers.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct OpenMeasure {
    /// Measured steps (every one counts an exit or not).
    pub steps: u64,
    /// Vehicles that left the road during the measured steps, and during their first half.
    pub exits: u64,
    /// Exits over the first half of the measured steps (the drift check of the current).
    pub exits_first_half: u64,
    /// Σ over samples of the vehicles in the window.
    pub window_vehicles: u128,
    /// Per site `1..=L`, the samples at which it was occupied.
    pub occupied: Vec<u64>,
    /// Per site `1..=L`, Σ over samples of the speed of the vehicle standing there.
    pub speed_sum: Vec<u64>,
    /// Vehicle updates done, warm-up included.
    pub car_updates: u128,
}

impl OpenMeasure {
    /// Vehicles per step through the exit (in the stationary state, through every bond).
    pub fn current(&self) -> f64 {
        self.exits as f64 / self.steps as f64
    }

    /// The current over the first and over the second half of the measured steps.
    pub fn current_halves(&self) -> (f64, f64) {
        let half = self.steps / 2;
        (
            self.exits_first_half as f64 / half.max(1) as f64,
            (self.exits - self.exits_first_half) as f64 / (self.steps - half).max(1) as f64,
        )
    }
}
