//! Runs a validated [`Panel`]: Monte Carlo series on the engine, theory series from
//! `nasch-theory`, into per-bin estimates with error bars.
//!
//! Each Monte Carlo series × replica is one [`Unit`] of work with its own random stream,
//! `stream = series_index · 2^32 + replica` under the panel's `seed`. Units run in parallel on the
//! current rayon pool; their results are collected in unit order and combined in that order, so
//! the data are bit-identical whatever the number of threads and whichever panels run.

use crate::config::{McRun, ObservableName, Panel, PanelKind, Series, SeriesSource, TheoryCurve};
use crate::progress::Progress;
use crate::result::{KindSummary, LaneSummary, McSummary, SeriesResult, PRECISION_FLOOR};
use crate::sweep::SweepResult;
use crate::Error;
use nasch_core::{histogram_estimates, Estimate, Histogram, RunParams, RunResult};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Instant;

/// A panel's data.
#[derive(Clone, Debug)]
pub struct PanelResult {
    /// The panel run.
    pub panel: Panel,
    /// Its series' data, in config order.
    pub series: Vec<SeriesResult>,
    /// What the panel's kind makes of its series: nothing more for distributions, a sweep's
    /// analysis, a space-time panel's diagrams.
    pub shown: Shown,
    /// Seconds the panel took.
    pub wall_time_s: f64,
    /// Thread-seconds spent in the panel's Monte Carlo units and in its theory curves (solves
    /// shared with an earlier panel cost this one nothing): where its wall time went, the two
    /// running side by side. Zero for a panel merged from shards.
    pub mc_cpu_s: f64,
    /// Thread-seconds of its theory curves.
    pub theory_cpu_s: f64,
    /// Threads it ran on.
    pub threads: usize,
    /// The theory solves the panel's curves came from, which its claims read again.
    pub solves: Arc<Solves>,
}

/// The data a panel's kind adds to its series, made once when the panel is assembled and read
/// by its CSV, JSON, picture, claims and tables.
#[derive(Clone, Debug)]
pub enum Shown {
    /// A panel of distributions: its series are everything.
    Distributions,
    /// A sweep panel's grid points reduced to flux maxima, peaks and regimes.
    Sweep(SweepResult),
    /// A space-time panel's diagrams, one per series.
    SpaceTime(Vec<nasch_core::SpaceTime>),
}

impl PanelResult {
    /// A sweep panel's analysis.
    pub fn sweep(&self) -> Option<&SweepResult> {
        match &self.shown {
            Shown::Sweep(sw) => Some(sw),
            Shown::Distributions | Shown::SpaceTime(_) => None,
        }
    }

    /// A space-time panel's diagrams (none for other panels).
    pub fn diagrams(&self) -> &[nasch_core::SpaceTime] {
        match &self.shown {
            Shown::SpaceTime(d) => d,
            Shown::Distributions | Shown::Sweep(_) => &[],
        }
    }
}

/// The stationary states of the iterated theories (COMF, pair COMF, n-cluster) solved in one
/// run, each once: the panels of a run share many (a density of Fig. 2(b) is also one of the
/// cluster panels', a jam-distance panel's solve is its gap panel's), and a panel's claims
/// read its curves' again. Keyed by the exact theory, `vmax` and density, and filled by pure
/// functions, so a value does not depend on which panel solved it first: numbers stay the
/// same whatever panels run, in whatever order, on however many threads. Lives as long as
/// the run (nothing is kept across runs).
#[derive(Debug, Default)]
pub struct Solves {
    solved: Mutex<HashMap<nasch_theory::SolveKey, Arc<OnceLock<SolveResult>>>>,
}

type SolveResult = Result<Option<nasch_theory::Solved>, nasch_theory::DomainError>;

impl Solves {
    /// `curve`'s `P(x)` of `observable` for `x = 0..=x_max`, with its flux and jammed fraction
    /// where the theory has them: the numbers [`TheoryCurve::evaluate`] gives, from a solve
    /// made once per run.
    pub fn curve(
        &self,
        curve: &TheoryCurve,
        observable: ObservableName,
        x_max: u64,
    ) -> Result<nasch_theory::Curve, nasch_theory::DomainError> {
        self.curve_until(curve, observable, x_max, &AtomicBool::new(false))
    }

    /// [`Solves::curve`], its solve ended by `stop` ([`nasch_theory::DomainError::Stopped`]).
    /// A stopped solve is remembered as stopped: a run that was stopped is not resumed.
    pub fn curve_until(
        &self,
        curve: &TheoryCurve,
        observable: ObservableName,
        x_max: u64,
        stop: &AtomicBool,
    ) -> Result<nasch_theory::Curve, nasch_theory::DomainError> {
        let theory = curve.computed();
        let Some(key) = theory.solve_key(curve.vmax, curve.density) else {
            return curve.evaluate(observable, x_max);
        };
        let Some(theory_observable) = observable.theory() else {
            return curve.evaluate(observable, x_max);
        };
        nasch_theory::check(theory, theory_observable, curve.vmax, curve.density)?;
        let cell = {
            let mut solved = self.solved.lock().unwrap_or_else(|e| e.into_inner());
            solved.entry(key).or_default().clone()
        };
        // Outside the lock: other solves go on; a second asker of this one waits for it.
        let solve = || nasch_theory::solve_until(theory, curve.vmax, curve.density, stop);
        match cell.get_or_init(solve) {
            Ok(Some(solved)) => Ok(solved.curve(theory_observable, x_max)),
            Ok(None) => curve.evaluate(observable, x_max),
            Err(e) => Err(e.clone()),
        }
    }
}

/// One unit of work: replica `replica` of Monte Carlo series `series`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Unit {
    /// The series index.
    pub series: usize,
    /// The replica.
    pub replica: u64,
}

impl Unit {
    /// The unit's random stream under the panel's seed.
    pub fn stream(self) -> u64 {
        ((self.series as u64) << 32) | self.replica
    }
}

/// Every unit of a panel, in the order results are combined (none for a space-time panel,
/// whose diagrams are drawn by [`run_space_time`]).
pub fn units(panel: &Panel) -> Vec<Unit> {
    if let PanelKind::SpaceTime(_) = panel.kind {
        return Vec::new();
    }
    let replicas = panel.run.replicas;
    (0..panel.series.len())
        .filter(|&i| panel.series[i].is_mc())
        .flat_map(|series| (0..replicas).map(move |replica| Unit { series, replica }))
        .collect()
}

/// The engine parameters of a unit of Monte Carlo series `mc`.
pub fn unit_params(panel: &Panel, mc: &McRun, unit: Unit) -> RunParams {
    RunParams {
        model: mc.model.engine(),
        length: mc.length,
        vehicles: mc.vehicles,
        warmup: mc.warmup,
        steps: mc.steps,
        sample_every: panel.run.sample_every,
        seed: panel.run.seed,
        stream: unit.stream(),
        detectors: mc.detectors,
        initial: mc.initial.engine(),
        boundary: mc.boundary(),
        zones: mc.zones(&panel.zones).iter().map(|z| z.engine()).collect(),
        observe: observe(panel, mc),
        lanes: mc.lanes.engine(),
        slow_vehicles: mc.slow.map(|s| s.engine()),
    }
}

/// What the road of `mc` observes site by site: the panel's windows (with their detectors on a
/// time-headway panel), and on a ring its sites on a profile panel (an open road records them
/// anyway).
fn observe(panel: &Panel, mc: &McRun) -> nasch_core::Observe {
    let ring = mc.open.is_none();
    let headways = panel.observable == ObservableName::TimeHeadway;
    nasch_core::Observe {
        windows: panel.windows.iter().map(|w| w.engine()).collect(),
        detectors: match headways {
            true => panel.windows.iter().map(|w| w.detector).collect(),
            false => Vec::new(),
        },
        profile: ring && (panel.observable.is_profile() || panel.record_profile),
    }
}

/// What run `r` of a series of `mc` measured in the series' `[[window]]`, if it has one.
fn window_of<'a>(mc: &McRun, r: &'a RunResult) -> Option<&'a nasch_core::WindowMeasure> {
    r.sites.as_deref()?.windows.get(mc.window?)
}

/// What run `r` of a series of `mc` measured in the series' lane, if it shows one.
fn lane_of<'a>(mc: &McRun, r: &'a RunResult) -> Option<&'a nasch_core::LaneMeasure> {
    r.lanes.as_deref()?.lanes.get(mc.lane? as usize)
}

/// The flux of the lane a series of `mc` shows in run `r` (its current on an open road).
fn lane_flux(mc: &McRun, r: &RunResult) -> f64 {
    match (r.lanes.as_deref(), mc.lane) {
        (Some(m), Some(k)) if (k as usize) < m.lanes.len() => {
            m.flux(k as usize, mc.length, r.samples)
        }
        _ => 0.0,
    }
}

/// What run `r` of a series of `mc` measured of the kind of vehicle it shows, if one.
fn kind_of<'a>(mc: &McRun, r: &'a RunResult) -> Option<&'a nasch_core::KindMeasure> {
    r.lanes.as_deref()?.kinds.get(mc.kind_shown?.index())
}

/// The histogram of `panel`'s observable in run `r` of a series of `mc`: the whole ring's
/// (the open road's window's), or its `[[window]]`'s, its lane's or its kind's.
fn histogram_of<'a>(panel: &Panel, mc: &McRun, r: &'a RunResult) -> &'a Histogram {
    if let Some(k) = kind_of(mc, r) {
        match panel.observable {
            ObservableName::Gap => return &k.gap,
            ObservableName::JamDistance => return &k.jam,
            ObservableName::Speed => return &k.speed,
            ObservableName::TimeHeadway => return &k.time_headway,
            _ => {}
        }
    }
    if let Some(l) = lane_of(mc, r) {
        match panel.observable {
            ObservableName::Gap => return &l.gap,
            ObservableName::JamDistance => return &l.jam,
            ObservableName::Speed => return &l.speed,
            ObservableName::TimeHeadway => return &l.time_headway,
            _ => {}
        }
    }
    let window = window_of(mc, r).zip(mc.window).map(|(w, i)| (i, w));
    let sites = r.sites.as_deref();
    match (panel.observable, window) {
        (ObservableName::Gap, Some((_, w))) => &w.gap,
        (ObservableName::JamDistance, Some((_, w))) => &w.jam,
        (ObservableName::Speed, Some((_, w))) => &w.speed,
        (ObservableName::TimeHeadway, Some((i, _))) => sites
            .and_then(|m| m.detectors.get(i))
            .unwrap_or(&r.time_headway),
        (ObservableName::Gap, _) => &r.gap,
        (ObservableName::JamDistance, _) => &r.jam,
        (ObservableName::TimeHeadway, _) => &r.time_headway,
        // A space-time panel has no histogram units (see `run_space_time`); a profile is not
        // a histogram (`profile_estimates`).
        (
            ObservableName::Speed
            | ObservableName::SpaceTime
            | ObservableName::DensityProfile
            | ObservableName::SpeedProfile,
            _,
        ) => &r.speed,
    }
}

fn params_of(panel: &Panel, unit: Unit) -> Option<RunParams> {
    let mc = panel.series.get(unit.series)?.mc()?;
    Some(unit_params(panel, mc, unit))
}

/// Car-updates the given units take.
pub fn work(panel: &Panel, units: &[Unit]) -> u128 {
    units
        .iter()
        .filter_map(|&u| params_of(panel, u))
        .map(|p| (p.warmup + p.steps) as u128 * p.work_per_step() as u128)
        .sum()
}

/// Runs `units` of `panel` in parallel; results in the order of `units`.
pub fn run_units(
    panel: &Panel,
    units: &[Unit],
    progress: &dyn Progress,
) -> Result<Vec<RunResult>, Error> {
    run_units_until(panel, units, progress, &AtomicBool::new(false))
}

/// [`run_units`] that stops, within milliseconds, once `stop` is set (by another thread: a
/// Python caller's Ctrl-C): then [`Error::Interrupted`], and no result.
pub fn run_units_until(
    panel: &Panel,
    units: &[Unit],
    progress: &dyn Progress,
    stop: &AtomicBool,
) -> Result<Vec<RunResult>, Error> {
    run_units_timed(panel, units, progress, stop, &AtomicU64::new(0))
}

/// [`run_units_until`], the units' nanoseconds added to `busy_ns` (summed over threads).
fn run_units_timed(
    panel: &Panel,
    units: &[Unit],
    progress: &dyn Progress,
    stop: &AtomicBool,
    busy_ns: &AtomicU64,
) -> Result<Vec<RunResult>, Error> {
    let total = work(panel, units).min(u64::MAX as u128) as u64;
    progress.start(&panel.id, total);
    let results = units
        .par_iter()
        .map(|&u| {
            let s = &panel.series[u.series];
            let params = params_of(panel, u)
                .ok_or_else(|| Error::Run(format!("series \"{}\" is not Monte Carlo", s.label)))?;
            let n = params.work_per_step();
            let r = timed(busy_ns, || {
                nasch_core::run_until(&params, &mut |steps| {
                    progress.advance(steps * n);
                    !stop.load(Ordering::Relaxed)
                })
            });
            let r = r.map_err(|e| Error::Run(format!("series \"{}\": {e}", s.label)))?;
            r.ok_or(Error::Interrupted)
        })
        .collect();
    progress.finish();
    results
}

/// Runs every series of `panel`, telling `progress` the car-updates done.
pub fn run_panel(panel: &Panel, progress: &dyn Progress) -> Result<PanelResult, Error> {
    run_panel_with(panel, progress, &Arc::default())
}

/// [`run_panel`] with the theory solves of a run that several panels share.
pub fn run_panel_with(
    panel: &Panel,
    progress: &dyn Progress,
    solves: &Arc<Solves>,
) -> Result<PanelResult, Error> {
    run_panel_until(panel, progress, solves, &AtomicBool::new(false))
}

/// [`run_panel_with`] that stops once `stop` is set ([`run_units_until`]).
pub fn run_panel_until(
    panel: &Panel,
    progress: &dyn Progress,
    solves: &Arc<Solves>,
    stop: &AtomicBool,
) -> Result<PanelResult, Error> {
    let start = Instant::now();
    if let PanelKind::SpaceTime(_) = panel.kind {
        let mut r = run_space_time(panel)?;
        r.wall_time_s = start.elapsed().as_secs_f64();
        return Ok(r);
    }
    let all = units(panel);
    // The theory curves are solved beside the Monte Carlo, in the same pool, so that a long
    // solve (seconds to a minute) does not leave the other threads idle once the units are
    // done, nor the units wait for it. Both are pure, so the order changes no number.
    let mc_ns = AtomicU64::new(0);
    let theory_ns = AtomicU64::new(0);
    let (results, curves) = rayon::join(
        || run_units_timed(panel, &all, progress, stop, &mc_ns),
        || theory_curves(panel, solves, stop, &theory_ns),
    );
    if stop.load(Ordering::Relaxed) {
        return Err(Error::Interrupted);
    }
    let mut r = assemble_curves(panel, results?, curves, solves)?;
    r.mc_cpu_s = mc_ns.load(Ordering::Relaxed) as f64 * 1e-9;
    r.theory_cpu_s = theory_ns.load(Ordering::Relaxed) as f64 * 1e-9;
    r.wall_time_s = start.elapsed().as_secs_f64();
    Ok(r)
}

/// The panel's data from the results of all its units, given in the order of [`units`];
/// theory series are tabulated here.
pub fn assemble(panel: &Panel, results: Vec<RunResult>) -> Result<PanelResult, Error> {
    assemble_with(panel, results, &Arc::default())
}

/// [`assemble`] with the theory solves of a run that several panels share.
pub fn assemble_with(
    panel: &Panel,
    results: Vec<RunResult>,
    solves: &Arc<Solves>,
) -> Result<PanelResult, Error> {
    let curves = theory_curves(panel, solves, &AtomicBool::new(false), &AtomicU64::new(0));
    assemble_curves(panel, results, curves, solves)
}

/// `work()`, its nanoseconds added to `busy_ns` (a sum over the threads that run such work).
fn timed<T>(busy_ns: &AtomicU64, work: impl FnOnce() -> T) -> T {
    let began = Instant::now();
    let out = work();
    let took = began.elapsed().as_nanos().min(u64::MAX as u128) as u64;
    busy_ns.fetch_add(took, Ordering::Relaxed);
    out
}

/// A theory series' curve, or why it has none (`None` for a Monte Carlo series).
type CurveSlot = Option<Result<nasch_theory::Curve, nasch_theory::DomainError>>;

/// Every theory curve of `panel`, in series order. Theory curves are pure functions (COMF
/// iterates for seconds): computed in parallel. Once `stop` is set no further solve starts
/// (the caller then returns [`Error::Interrupted`], not these curves). `busy_ns` gathers the
/// nanoseconds the curves took, summed over threads.
fn theory_curves(
    panel: &Panel,
    solves: &Solves,
    stop: &AtomicBool,
    busy_ns: &AtomicU64,
) -> Vec<CurveSlot> {
    panel
        .series
        .par_iter()
        // One series a task: a panel's solves differ in cost by 10^4 (a pair-COMF line at
        // p = 0.9 against a mean-field one), and pieces of several run one after another.
        .with_max_len(1)
        .map(|s| match &s.source {
            SeriesSource::Theory(_) if stop.load(Ordering::Relaxed) => None,
            SeriesSource::Theory(t) => Some(timed(busy_ns, || {
                solves.curve_until(t, panel.observable, panel.x_max, stop)
            })),
            SeriesSource::MonteCarlo(_) => None,
        })
        .collect()
}

/// [`assemble_with`] with the theory curves computed.
fn assemble_curves(
    panel: &Panel,
    results: Vec<RunResult>,
    mut curves: Vec<CurveSlot>,
    solves: &Arc<Solves>,
) -> Result<PanelResult, Error> {
    let replicas = panel.run.replicas as usize;
    let mut runs = results.chunks(replicas.max(1));
    let mut series = Vec::new();
    for (s, curve) in panel.series.iter().zip(curves.iter_mut()) {
        let data = match &s.source {
            SeriesSource::MonteCarlo(mc) => {
                let chunk = runs.next().filter(|c| c.len() == replicas).ok_or_else(|| {
                    Error::Run(format!("series \"{}\": results missing", s.label))
                })?;
                summarise_mc(panel, s, mc, chunk)
            }
            SeriesSource::Theory(_) => {
                let Some(curve) = curve.take() else {
                    return Err(Error::Interrupted);
                };
                let curve = match curve {
                    Ok(c) => c,
                    Err(e) if matches!(panel.kind, PanelKind::Sweep(_)) => {
                        series.push(SeriesResult {
                            refused: Some(e.to_string()),
                            ..SeriesResult::bare(s)
                        });
                        continue;
                    }
                    Err(e) => return Err(Error::Run(format!("series \"{}\": {e}", s.label))),
                };
                SeriesResult {
                    series: s.clone(),
                    points: curve
                        .p
                        .into_iter()
                        .skip(panel.first_x() as usize)
                        .map(|mean| Estimate { mean, stderr: 0.0 })
                        .collect(),
                    per_replica: Vec::new(),
                    mc: None,
                    theory_flux: curve.flux,
                    theory_jammed_fraction: curve.jammed_fraction,
                    refused: None,
                }
            }
        };
        series.push(data);
    }
    let shown = match &panel.kind {
        PanelKind::Sweep(sweep) => Shown::Sweep(crate::sweep::analyse(
            sweep,
            &series,
            !panel.zones.is_empty(),
        )),
        PanelKind::Distributions | PanelKind::SpaceTime(_) => Shown::Distributions,
    };
    Ok(PanelResult {
        panel: panel.clone(),
        series,
        shown,
        wall_time_s: 0.0,
        mc_cpu_s: 0.0,
        theory_cpu_s: 0.0,
        threads: rayon::current_num_threads(),
        solves: solves.clone(),
    })
}

/// For each series of a space-time panel, the series whose run it shows: itself, or for a
/// series that shows one lane (`lane`), the first series that differs from it in the lane
/// only, so that the lanes of one road come from one run.
pub fn space_time_runs(panel: &Panel) -> Vec<usize> {
    let key = |j: usize| {
        let mc = panel.series[j].mc()?;
        mc.lane.map(|_| McRun { lane: None, ..*mc })
    };
    (0..panel.series.len())
        .map(|i| match key(i) {
            Some(k) => (0..i).find(|&j| key(j) == Some(k)).unwrap_or(i),
            None => i,
        })
        .collect()
}

/// The diagrams of a space-time panel, in parallel: each run of [`space_time_runs`], series
/// `i` on stream `i << 32` (its replica 0) under the panel's seed, the window recorded after
/// the warm-up.
pub fn run_space_time(panel: &Panel) -> Result<PanelResult, Error> {
    let PanelKind::SpaceTime(w) = panel.kind else {
        return Err(Error::Run(format!(
            "{} is not a space-time panel",
            panel.id
        )));
    };
    let runs = space_time_runs(panel);
    let firsts: Vec<usize> = (0..runs.len()).filter(|&i| runs[i] == i).collect();
    // Each run once (every lane of a road of several), then each series' lane of its run.
    let recorded = firsts
        .par_iter()
        .map(|&i| {
            let s = &panel.series[i];
            let mc = s
                .mc()
                .ok_or_else(|| Error::Run(format!("series \"{}\" is not Monte Carlo", s.label)))?;
            let params = unit_params(
                panel,
                mc,
                Unit {
                    series: i,
                    replica: 0,
                },
            );
            nasch_core::space_time_lanes(&params, w.first_site, w.sites, w.steps)
                .map_err(|e| Error::Run(format!("series \"{}\": {e}", s.label)))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let diagrams = (0..runs.len())
        .map(|i| {
            let run = firsts.iter().position(|&f| f == runs[i]).unwrap_or(0);
            let lane = panel.series[i].mc().and_then(|m| m.lane).unwrap_or(0);
            recorded[run][lane as usize].clone()
        })
        .collect();
    let series = panel.series.iter().map(SeriesResult::bare).collect();
    Ok(PanelResult {
        panel: panel.clone(),
        series,
        shown: Shown::SpaceTime(diagrams),
        wall_time_s: 0.0,
        mc_cpu_s: 0.0,
        theory_cpu_s: 0.0,
        threads: rayon::current_num_threads(),
        solves: Arc::default(),
    })
}

fn summarise_mc(panel: &Panel, s: &Series, mc: &McRun, runs: &[RunResult]) -> SeriesResult {
    let (points, per_replica, observations) = if panel.observable.is_profile() {
        profile_estimates(runs, panel.observable == ObservableName::SpeedProfile)
    } else {
        let hists: Vec<&Histogram> = runs.iter().map(|r| histogram_of(panel, mc, r)).collect();
        let per_replica = hists
            .iter()
            .map(|h| (0..=panel.x_max).map(|x| h.probability(x)).collect())
            .collect();
        (
            histogram_estimates(&hists, panel.x_max),
            per_replica,
            hists.iter().map(|h| h.total()).sum(),
        )
    };
    let scalar = |f: &dyn Fn(&RunResult) -> f64| {
        Estimate::from_replicas(&runs.iter().map(f).collect::<Vec<_>>())
    };
    let max_rel_stderr = points
        .iter()
        .enumerate()
        .filter(|(_, e)| e.mean >= PRECISION_FLOOR)
        .map(|(x, e)| (e.stderr / e.mean, x as u64))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    let one = Unit {
        series: 0,
        replica: 0,
    };
    let car_updates = match mc.open {
        // An open road's vehicles come and go: the engine counted its updates.
        Some(_) => runs
            .iter()
            .map(|r| r.open.as_ref().map_or(0, |o| o.car_updates))
            .sum(),
        None => unit_params(panel, mc, one).car_updates() * runs.len() as u128,
    };
    SeriesResult {
        series: s.clone(),
        points,
        per_replica,
        mc: Some(McSummary {
            flux: scalar(&|r| match (lane_of(mc, r), kind_of(mc, r)) {
                (Some(_), _) => lane_flux(mc, r),
                (None, Some(k)) => k.flux(r.length, r.samples),
                (None, None) => r.flux(),
            }),
            jammed_fraction: scalar(&|r| jammed_fraction_of(mc, r)),
            mean_speed: scalar(&|r| mean_speed_of(mc, r)),
            flux_drift: scalar(&|r| {
                let (a, b) = r.flux_halves();
                b - a
            }),
            samples_per_replica: runs[0].samples,
            observations,
            car_updates,
            window_density: match (mc.open, mc.window) {
                _ if mc.lane.is_some() => Some(scalar(&|r| {
                    // An open road's lane is measured in its window.
                    let sites = mc.open.map_or(mc.length, |o| o.sites);
                    lane_of(mc, r).map_or(0.0, |l| l.density(sites, r.samples))
                })),
                (_, Some(i)) => Some(scalar(&|r| {
                    window_of(mc, r).map_or(0.0, |w| w.density(panel.windows[i].sites, r.samples))
                })),
                (Some(o), None) => Some(scalar(&|r| {
                    // Per lane, as the current reads.
                    let w = r.open.as_ref().map_or(0, |m| m.window_vehicles);
                    w as f64 / ((o.sites * mc.lanes.count as u64) as f64 * r.samples as f64)
                })),
                (None, None) => None,
            },
            effective_p: mc.model.p().map(|_| runs[0].effective_p),
            max_rel_stderr,
            lanes: lane_summary(mc, runs),
            kinds: kind_summary(mc, runs),
        }),
        theory_flux: None,
        theory_jammed_fraction: None,
        refused: None,
    }
}

/// The jammed fraction of run `r` where series `mc` looks: its window, its lane, its kind of
/// vehicle or the road.
fn jammed_fraction_of(mc: &McRun, r: &RunResult) -> f64 {
    match (window_of(mc, r), lane_of(mc, r), kind_of(mc, r)) {
        (Some(w), _, _) => w.jammed as f64 / (w.vehicles as f64).max(1.0),
        (None, Some(l), _) => l.jammed as f64 / (l.vehicles as f64).max(1.0),
        (None, None, Some(k)) => k.jammed as f64 / (k.vehicles as f64).max(1.0),
        (None, None, None) => r.jammed_fraction(),
    }
}

/// The mean speed of run `r` where series `mc` looks: its window, its lane, its kind of
/// vehicle or the road.
fn mean_speed_of(mc: &McRun, r: &RunResult) -> f64 {
    match (window_of(mc, r), lane_of(mc, r), kind_of(mc, r)) {
        (Some(w), _, _) => w.mean_speed(),
        (None, Some(l), _) => l.displacement as f64 / (l.vehicles as f64).max(1.0),
        (None, None, Some(k)) => k.displacement as f64 / (k.vehicles as f64).max(1.0),
        (None, None, None) => r.mean_speed(),
    }
}

/// A road with slow vehicles: each kind's mean speed and share of the flux, over the replicas.
fn kind_summary(mc: &McRun, runs: &[RunResult]) -> Option<KindSummary> {
    mc.slow?;
    let measures: Vec<(&nasch_core::LanesMeasure, &RunResult)> = runs
        .iter()
        .filter_map(|r| Some((r.lanes.as_deref()?, r)))
        .collect();
    let each = |f: &dyn Fn(&nasch_core::KindMeasure, &RunResult) -> f64| -> [Estimate; 2] {
        std::array::from_fn(|k| {
            let values: Vec<f64> = measures.iter().map(|(m, r)| f(&m.kinds[k], r)).collect();
            Estimate::from_replicas(&values)
        })
    };
    let lanes = mc.lanes.count as usize;
    Some(KindSummary {
        mean_speed: each(&|k, _| k.displacement as f64 / (k.vehicles as f64).max(1.0)),
        flux: each(&|k, r| k.flux(r.length, r.samples)),
        change_rate: each(&|k, _| k.changes as f64 / (k.vehicle_steps as f64).max(1.0)),
        share: (0..lanes).map(|j| each(&|k, _| k.lane_share(j))).collect(),
    })
}

/// A road of several lanes' changes and each lane's share and flux, over the replicas.
fn lane_summary(mc: &McRun, runs: &[RunResult]) -> Option<LaneSummary> {
    if mc.lanes.is_one() {
        return None;
    }
    let measures: Vec<&nasch_core::LanesMeasure> =
        runs.iter().filter_map(|r| r.lanes.as_deref()).collect();
    let each = |f: &dyn Fn(&nasch_core::LanesMeasure) -> f64| {
        Estimate::from_replicas(&measures.iter().map(|m| f(m)).collect::<Vec<_>>())
    };
    let lanes = mc.lanes.count as usize;
    let samples = runs.first().map_or(1, |r| r.samples);
    Some(LaneSummary {
        change_rate: each(&|m| m.change_rate()),
        share: (0..lanes)
            .map(|k| {
                each(&|m| {
                    let all: u128 = m.lanes.iter().map(|l| l.vehicles).sum();
                    m.lanes[k].vehicles as f64 / (all as f64).max(1.0)
                })
            })
            .collect(),
        flux: (0..lanes)
            .map(|k| each(&|m| m.flux(k, mc.length, samples)))
            .collect(),
    })
}

/// A road's occupation of sites `1..=L` (point `i` is site `i + 1`), or with `speed` the mean
/// speed of the vehicles at each site, with errors from the replicas, each replica's profile,
/// and the observations behind each point (samples summed over replicas). A replica's mean
/// speed at a site is its speed sum over its visits there (0 at a site it never saw occupied).
fn profile_estimates(runs: &[RunResult], speed: bool) -> (Vec<Estimate>, Vec<Vec<f64>>, u64) {
    let per_replica: Vec<Vec<f64>> = runs
        .iter()
        .map(|r| {
            let n = r.samples as f64;
            let (occupied, speed_sum) = match (&r.open, &r.sites) {
                (Some(o), _) => (&o.occupied, &o.speed_sum),
                (None, Some(m)) => (&m.occupied, &m.speed_sum),
                (None, None) => return Vec::new(),
            };
            match speed {
                false => occupied.iter().map(|&k| k as f64 / n).collect(),
                true => occupied
                    .iter()
                    .zip(speed_sum)
                    .map(|(&k, &v)| v as f64 / (k as f64).max(1.0))
                    .collect(),
            }
        })
        .collect();
    let sites = per_replica.iter().map(Vec::len).min().unwrap_or(0);
    let points = (0..sites)
        .map(|i| Estimate::from_replicas(&per_replica.iter().map(|p| p[i]).collect::<Vec<_>>()))
        .collect();
    (points, per_replica, runs.iter().map(|r| r.samples).sum())
}
