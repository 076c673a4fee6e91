//! Running one unit of work: initial state, warm-up, measurement.

use crate::observe::Accumulator;
use crate::{unit_rng, BrakeMasks, Histogram, Model, ParamError, Ring, RunParams};
use rand_chacha::ChaCha8Rng;

/// What one run measured. All sums are exact integers; the methods turn them into averages.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    pub length: u64,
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
    /// Σ over samples of the sites moved by all vehicles in the sampled step.
    pub displacement: u128,
    /// Σ over samples of the number of speed-0 vehicles.
    pub jammed: u128,
    /// Like `displacement`, over the first `samples / 2` samples only.
    pub displacement_first_half: u128,
    /// The braking probability actually simulated (see [`crate::P_RESOLUTION_BITS`]); 0 for the ASEP.
    pub effective_p: f64,
}

impl RunResult {
    /// Flux `J = Σ v / L`, averaged over samples.
    pub fn flux(&self) -> f64 {
        self.displacement as f64 / (self.length as f64 * self.samples as f64)
    }

    /// Mean speed `Σ v / N`, averaged over samples.
    pub fn mean_speed(&self) -> f64 {
        self.displacement as f64 / (self.vehicles as f64 * self.samples as f64)
    }

    /// Flux over the first and over the second half of the samples. A difference larger than
    /// the error bars means the warm-up was too short.
    pub fn flux_halves(&self) -> (f64, f64) {
        let half = self.samples / 2;
        let l = self.length as f64;
        let first = self.displacement_first_half as f64 / (l * half.max(1) as f64);
        let second = (self.displacement - self.displacement_first_half) as f64
            / (l * (self.samples - half).max(1) as f64);
        (first, second)
    }

    /// Fraction of vehicles with speed 0, averaged over samples.
    pub fn jammed_fraction(&self) -> f64 {
        self.jammed as f64 / (self.vehicles as f64 * self.samples as f64)
    }
}

/// Runs `params` to the end. See [`run_with_progress`].
pub fn run(params: &RunParams) -> Result<RunResult, ParamError> {
    run_with_progress(params, &mut |_| {})
}

/// Runs `params`: a uniformly random initial state with all speeds 0, `warmup` discarded steps,
/// then `steps` measured steps with a sample after every `sample_every`-th (after step 4).
/// `progress` is told, every million car-updates or so, how many steps were done since its last
/// call; the counts add up to `warmup + steps`.
pub fn run_with_progress(
    params: &RunParams,
    progress: &mut dyn FnMut(u64),
) -> Result<RunResult, ParamError> {
    params.validate()?;
    match params.model {
        Model::Nasch { vmax, p } => {
            let brake = BrakeMasks::new(p);
            let vmax = vmax as u8;
            let mut masks = Vec::new();
            let r = drive(params, progress, |ring, rng| {
                ring.step_nasch(vmax, &brake, rng, &mut masks);
                None
            });
            Ok(RunResult {
                effective_p: brake.effective_p(),
                ..r
            })
        }
        Model::Asep => Ok(drive(params, progress, |ring, rng| {
            Some(ring.step_asep(rng))
        })),
    }
}

/// The time loop shared by every engine (the reference one included): `step` advances the ring
/// by one time step and returns the displacement if it is not the sum of the speeds.
pub(crate) fn drive(
    params: &RunParams,
    progress: &mut dyn FnMut(u64),
    mut step: impl FnMut(&mut Ring, &mut ChaCha8Rng) -> Option<u64>,
) -> RunResult {
    let mut rng = unit_rng(params.seed, params.stream);
    let mut ring = Ring::random(params.length, params.vehicles, &mut rng);
    let mut acc = Accumulator {
        half: params.steps / params.sample_every / 2,
        ..Accumulator::default()
    };
    let report_every = (1u64 << 20).div_ceil(params.vehicles).max(1);
    let mut unreported = 0;
    for t in 0..params.warmup + params.steps {
        let displacement = step(&mut ring, &mut rng);
        if t >= params.warmup && (t - params.warmup + 1).is_multiple_of(params.sample_every) {
            acc.sample(&ring, displacement);
        }
        unreported += 1;
        if unreported == report_every {
            progress(unreported);
            unreported = 0;
        }
    }
    if unreported > 0 {
        progress(unreported);
    }
    RunResult {
        length: params.length,
        vehicles: params.vehicles,
        samples: acc.samples,
        gap: acc.gap,
        jam: acc.jam,
        speed: acc.speed,
        displacement: acc.displacement,
        jammed: acc.jammed,
        displacement_first_half: acc.displacement_first_half,
        effective_p: 0.0,
    }
}
