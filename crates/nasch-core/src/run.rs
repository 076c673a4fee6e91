//! Running one unit of work: initial state, warm-up, measurement.

use crate::observe::{Accumulator, Detectors};
use crate::progress::Reporter;
use crate::sites::SiteObserver;
use crate::{
    unit_rng, Boundary, Initial, Isa, ParamError, Ring, RunParams, RunResult, SlowStart, Update,
};
use rand_chacha::ChaCha8Rng;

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
    if let (Boundary::Open(b), Update::Parallel { p, p0, .. }) =
        (&params.boundary, params.model.update())
    {
        if params.lanes.count > 1 {
            let slow = SlowStart::new(p, p0);
            return Ok(crate::open_lanes::run(params, b, slow, progress));
        }
    }
    let road = params.lanes.count > 1 || params.slow_vehicles.is_some();
    if let (true, Update::Parallel { p, p0, .. }) = (road, params.model.update()) {
        return Ok(crate::road::run(
            params,
            isa,
            SlowStart::new(p, p0),
            progress,
        ));
    }
    if let Boundary::Open(b) = &params.boundary {
        let Update::Parallel { p, p0, .. } = params.model.update() else {
            return Err(ParamError {
                field: "boundary",
                message: "an open road runs NaSch or the slow-to-start model".into(),
            });
        };
        let slow = SlowStart::new(p, p0);
        return Ok(crate::open::run(params, b, slow, progress));
    }
    match params.model.update() {
        Update::Parallel { vmax, p, p0 } => Ok(run_nasch(
            params,
            isa,
            vmax,
            SlowStart::new(p, p0),
            progress,
        )),
        Update::RandomSequential => Ok(drive(params, progress, fast_sampler(isa), |ring, rng| {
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
    let (total, mut t) = (params.warmup + params.steps, 0);
    let p = params.model.p().unwrap_or(0.0);
    let mut steps = crate::dynamics::ZonedSteps::new(&params.zones, vmax, p, &slow);
    let r = drive(params, progress, fast_sampler(isa), |ring, rng| {
        t += 1;
        steps.step(ring, isa, rng, t < total);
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
    let mut detectors = None;
    let mut sites =
        (!params.observe.is_empty()).then(|| SiteObserver::new(&params.observe, params.length));
    let mut report = Reporter::new(params.vehicles);
    for t in 0..params.warmup + params.steps {
        let measuring = t >= params.warmup;
        if t == params.warmup {
            // On a road with zones the detectors stand at fixed sites of the road; without,
            // their frame starts from vehicle 0 (the published time headways were measured so).
            let (vmax, p) = (params.model.vmax(), params.model.p().unwrap_or(0.0));
            let fixed = crate::zones::change_anything(&params.zones, vmax, p);
            let x0 = if fixed { ring.origin() } else { 0 };
            detectors = params
                .detectors
                .map(|n| Detectors::new(params.length, n, x0));
        }
        if let Some(d) = detectors.as_mut().filter(|_| measuring) {
            d.before_step(&ring);
        }
        if let Some(o) = sites.as_mut().filter(|_| measuring) {
            o.before_step(&ring);
        }
        let displacement = step(&mut ring, &mut rng);
        if let Some(d) = detectors.as_mut().filter(|_| measuring) {
            let moved = displacement.unwrap_or_else(|| ring.speeds.iter().map(|&v| v as u64).sum());
            d.after_step(&ring, moved, t - params.warmup);
        }
        if let Some(o) = sites.as_mut().filter(|_| measuring) {
            o.after_step(&ring, t - params.warmup);
        }
        if measuring && (t - params.warmup + 1).is_multiple_of(params.sample_every) {
            sample(&mut acc, &ring, displacement);
            if let Some(o) = sites.as_mut() {
                o.sample(&ring);
            }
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
        sites: sites.map(|o| Box::new(o.measure)),
        lanes: None,
    })
}
