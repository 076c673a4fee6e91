//! Running one unit of work: initial state, warm-up, measurement.

use crate::observe::{Accumulator, Detectors, Frame};
use crate::{
    unit_rng, Boundary, BrakeMasks, Histogram, Initial, Isa, Model, ParamError, Ring, RunParams,
    SlowStart,
};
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
    pub open: Option<Box<crate::open::OpenMeasure>>,
}

impl RunResult {
    /// Flux `J = Σ v / L`, averaged over samples; on an open road the current through the
    /// exit, every measured step.
    pub fn flux(&self) -> f64 {
        if let Some(o) = &self.open {
            return o.current();
        }
        self.displacement as f64 / (self.length as f64 * self.samples as f64)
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
            return o.current_halves();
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

/// Runs `params` to the end. See [`run_with_progress`].
pub fn run(params: &RunParams) -> Result<RunResult, ParamError> {
    run_with_progress(params, &mut |_| {})
}

/// Runs `params`: the initial state [`RunParams::initial`], `warmup` discarded steps,
/// then `steps` measured steps with a sample after every `sample_every`-th (after step 4).
/// `progress` is told, every million car-updates or so, how many steps were done since its last
/// call; the counts add up to `warmup + steps`.
pub fn run_with_progress(
    params: &RunParams,
    progress: &mut dyn FnMut(u64),
) -> Result<RunResult, ParamError> {
    run_on(params, Isa::detect(), progress)
}

/// [`run_with_progress`] that can be stopped: `keep_going` is told the steps done, as
/// `progress` is, and the run stops there when it returns `false` (`Ok(None)`; a few
/// milliseconds of work after the request at most). A run that is not stopped gives the
/// same result as [`run`].
pub fn run_until(
    params: &RunParams,
    keep_going: &mut dyn FnMut(u64) -> bool,
) -> Result<Option<RunResult>, ParamError> {
    run_on_until(params, Isa::detect(), keep_going)
}

/// [`run_with_progress`] on the NaSch kernel for `isa` (the portable one if the CPU lacks it):
/// the same result whatever `isa` is; the benchmark times each.
pub fn run_on(
    params: &RunParams,
    isa: Isa,
    progress: &mut dyn FnMut(u64),
) -> Result<RunResult, ParamError> {
    let r = run_on_until(params, isa, &mut |n| {
        progress(n);
        true
    })?;
    Ok(r.expect("a run that is never stopped ends"))
}

/// [`run_on`] that stops when `keep_going` returns `false` ([`run_until`]).
fn run_on_until(
    params: &RunParams,
    isa: Isa,
    progress: &mut dyn FnMut(u64) -> bool,
) -> Result<Option<RunResult>, ParamError> {
    params.validate()?;
    if let Boundary::Open(b) = &params.boundary {
        let (Model::Nasch { p, .. } | Model::Vdr { p, p0: _, .. }) = params.model else {
            return Err(ParamError {
                field: "boundary",
                message: "an open road runs NaSch or the slow-to-start model".into(),
            });
        };
        let p0 = match params.model {
            Model::Vdr { p0, .. } => p0,
            _ => p,
        };
        let slow = SlowStart::new(p, p0);
        return Ok(crate::open::run(params, b, slow, progress));
    }
    match params.model {
        Model::Nasch { vmax, p } => {
            Ok(run_nasch(params, isa, vmax, SlowStart::new(p, p), progress))
        }
        Model::Vdr { vmax, p, p0 } => Ok(run_nasch(
            params,
            isa,
            vmax,
            SlowStart::new(p, p0),
            progress,
        )),
        Model::Asep => Ok(drive(params, progress, fast_sampler(isa), |ring, rng| {
            Some(ring.step_asep(rng))
        })),
    }
}

/// A run's result with the braking probability it simulated (`None`: the run was stopped).
fn finished(r: Option<RunResult>, effective_p: f64) -> Option<RunResult> {
    r.map(|r| RunResult { effective_p, ..r })
}

/// A NaSch or slow-to-start run: `slow` is the brake draw (NaSch's when `p0 = p`).
fn run_nasch(
    params: &RunParams,
    isa: Isa,
    vmax: u32,
    slow: SlowStart,
    progress: &mut dyn FnMut(u64) -> bool,
) -> Option<RunResult> {
    let vmax = vmax as u8;
    let mut ahead = crate::dynamics::Ahead::default();
    let (total, mut t) = (params.warmup + params.steps, 0);
    let r = drive(params, progress, fast_sampler(isa), |ring, rng| {
        t += 1;
        crate::dynamics::nasch_step_ahead(ring, isa, vmax, &slow, rng, &mut ahead, t < total);
        None
    });
    finished(r, slow.effective_p())
}

/// The ring a unit starts from ([`RunParams::initial`]); only the random start draws words.
pub(crate) fn initial_ring(params: &RunParams, rng: &mut ChaCha8Rng) -> Ring {
    match params.initial {
        Initial::Random => Ring::random(params.length, params.vehicles, rng),
        Initial::Homogeneous => {
            Ring::homogeneous(params.length, params.vehicles, params.model.vmax() as u8)
        }
        Initial::Megajam => Ring::megajam(params.length, params.vehicles),
    }
}

/// The engine's sampler on kernel `isa`, for [`drive`] (the baseline engine passes its own,
/// which gives the same result).
pub(crate) fn fast_sampler(isa: Isa) -> impl FnMut(&mut Accumulator, &Ring, Option<u64>) {
    move |acc, ring, displacement| acc.sample(isa, ring, displacement)
}

/// The time loop shared by every engine (the reference one included): `step` advances the ring
/// by one time step and returns the displacement if it is not the sum of the speeds.
pub(crate) fn drive(
    params: &RunParams,
    progress: &mut dyn FnMut(u64) -> bool,
    mut sample: impl FnMut(&mut Accumulator, &Ring, Option<u64>),
    mut step: impl FnMut(&mut Ring, &mut ChaCha8Rng) -> Option<u64>,
) -> Option<RunResult> {
    let mut rng = unit_rng(params.seed, params.stream);
    let mut ring = initial_ring(params, &mut rng);
    let mut acc = Accumulator::new(params.steps / params.sample_every / 2);
    let mut detectors = params.detectors.map(|n| Detectors::new(params.length, n));
    let mut report = Reporter::new(params.vehicles);
    for t in 0..params.warmup + params.steps {
        let measuring = t >= params.warmup;
        if let Some(d) = detectors.as_mut().filter(|_| measuring) {
            d.before_step(&ring);
        }
        let displacement = step(&mut ring, &mut rng);
        if let Some(d) = detectors.as_mut().filter(|_| measuring) {
            let moved = displacement.unwrap_or_else(|| ring.speeds.iter().map(|&v| v as u64).sum());
            d.after_step(&ring, moved, t - params.warmup);
        }
        if measuring && (t - params.warmup + 1).is_multiple_of(params.sample_every) {
            sample(&mut acc, &ring, displacement);
        }
        if !report.step(progress) {
            return None;
        }
    }
    report.finish(progress);
    Some(RunResult {
        length: params.length,
        vehicles: params.vehicles,
        samples: acc.samples,
        gap: acc.gap,
        jam: acc.jam,
        speed: acc.speed,
        time_headway: detectors.map(|d| d.headways).unwrap_or_default(),
        displacement: acc.displacement,
        jammed: acc.jammed,
        displacement_first_half: acc.displacement_first_half,
        effective_p: 0.0,
        open: None,
    })
}

/// Tells a run's `progress` the steps done, about every 2^20 car-updates, and asks it whether to
/// go on.
pub(crate) struct Reporter {
    every: u64,
    unreported: u64,
}

impl Reporter {
    /// For a run of `work_per_step` car-updates per step.
    pub fn new(work_per_step: u64) -> Reporter {
        Reporter {
            every: (1u64 << 20).div_ceil(work_per_step.max(1)).max(1),
            unreported: 0,
        }
    }

    /// One step done; `false` if `progress` asks the run to stop.
    pub fn step(&mut self, progress: &mut dyn FnMut(u64) -> bool) -> bool {
        self.unreported += 1;
        if self.unreported < self.every {
            return true;
        }
        self.unreported = 0;
        progress(self.every)
    }

    /// The steps not reported yet, at the end of the run.
    pub fn finish(self, progress: &mut dyn FnMut(u64) -> bool) {
        if self.unreported > 0 {
            progress(self.unreported);
        }
    }
}

/// Most cells a space–time window may have (one byte each).
pub const MAX_SPACE_TIME_CELLS: u64 = 1 << 27;

/// A window of the ring over time: `steps` rows of `sites` cells, row `t` the state after
/// measured step `t + 1`, cell `x` the speed of the vehicle on site `first_site + x` (its
/// move in that step) or [`SpaceTime::EMPTY`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SpaceTime {
    pub first_site: u64,
    pub sites: u64,
    pub steps: u64,
    pub cells: Vec<u8>,
}

impl SpaceTime {
    /// An empty site.
    pub const EMPTY: u8 = u8::MAX;

    /// Row `t`.
    pub fn row(&self, t: u64) -> &[u8] {
        let w = self.sites as usize;
        &self.cells[t as usize * w..(t as usize + 1) * w]
    }
}

/// Runs `params`' warm-up, then records sites `first_site .. first_site + sites` for `steps`
/// steps (`params.steps` and the observables are not used). Sites are counted in the frame that
/// puts vehicle 0 at site 0 when the recording starts, as the time-headway detectors do.
pub fn space_time(
    params: &RunParams,
    first_site: u64,
    sites: u64,
    steps: u64,
) -> Result<SpaceTime, ParamError> {
    params.validate()?;
    let bad = |message: String| ParamError {
        field: "space_time",
        message,
    };
    if sites == 0 || steps == 0 {
        return Err(bad("the window needs at least one site and one step".into()));
    }
    if first_site
        .checked_add(sites)
        .is_none_or(|end| end > params.length)
    {
        return Err(bad(format!(
            "the window (sites {first_site} to {}) is larger than the ring of {} sites",
            first_site as u128 + sites as u128 - 1,
            params.length
        )));
    }
    if sites
        .checked_mul(steps)
        .is_none_or(|n| n > MAX_SPACE_TIME_CELLS)
    {
        return Err(bad(format!(
            "a window of {sites} sites × {steps} steps takes {} bytes; at most \
             {MAX_SPACE_TIME_CELLS} (one byte per cell)",
            sites as u128 * steps as u128
        )));
    }
    let window = (first_site, sites, steps);
    Ok(match params.model {
        Model::Nasch { vmax, p } => {
            let brake = BrakeMasks::new(p);
            let mut masks = Vec::new();
            record(params, window, |ring, rng| {
                ring.step_nasch(vmax as u8, &brake, rng, &mut masks);
                None
            })
        }
        Model::Vdr { vmax, p, p0 } => {
            let slow = SlowStart::new(p, p0);
            let mut masks = Default::default();
            record(params, window, |ring, rng| {
                ring.step_vdr_on(Isa::detect(), vmax as u8, &slow, rng, &mut masks);
                None
            })
        }
        Model::Asep => record(params, window, |ring, rng| Some(ring.step_asep(rng))),
    })
}

fn record(
    params: &RunParams,
    (first_site, sites, steps): (u64, u64, u64),
    mut step: impl FnMut(&mut Ring, &mut ChaCha8Rng) -> Option<u64>,
) -> SpaceTime {
    let mut rng = unit_rng(params.seed, params.stream);
    let mut ring = initial_ring(params, &mut rng);
    for _ in 0..params.warmup {
        step(&mut ring, &mut rng);
    }
    let mut cells = vec![SpaceTime::EMPTY; (sites * steps) as usize];
    let mut frame = Frame::default();
    for row in cells.chunks_exact_mut(sites as usize) {
        frame.before_step(&ring);
        let moved = step(&mut ring, &mut rng)
            .unwrap_or_else(|| ring.speeds.iter().map(|&v| v as u64).sum());
        frame.advance(&ring, moved, params.length);
        let mut x = frame.x0;
        for (&g, &v) in ring.gaps.iter().zip(&ring.speeds) {
            let site = x % params.length;
            if site >= first_site && site < first_site + sites {
                row[(site - first_site) as usize] = v;
            }
            x += g as u64 + 1;
        }
    }
    SpaceTime {
        first_site,
        sites,
        steps,
        cells,
    }
}
