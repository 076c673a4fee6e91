//! Runs a validated [`Panel`]: Monte Carlo series on the engine, theory series from
//! `nasch-theory`, into per-bin estimates with error bars.
//!
//! Each Monte Carlo series × replica is one unit of work with its own random stream,
//! `stream = series_index · 2^32 + replica` under the panel's `seed`. Units run in parallel on the
//! current rayon pool; their results are collected in unit order and combined in that order, so
//! the data are bit-identical whatever the number of threads and whichever panels run.

use crate::config::{Panel, Series};
use indicatif::{ProgressBar, ProgressStyle};
use nasch_core::{histogram_estimates, Estimate, Histogram, RunParams, RunResult};
use rayon::prelude::*;
use std::time::Instant;

/// Bins with at least this probability are the ones whose relative error the configs control.
pub const PRECISION_FLOOR: f64 = 1e-3;

/// Monte Carlo scalars of one series.
#[derive(Clone, Debug)]
pub struct McSummary {
    pub flux: Estimate,
    pub jammed_fraction: Estimate,
    pub mean_speed: Estimate,
    /// Flux of the second half of the samples minus that of the first half: consistent with 0
    /// when the warm-up removed the initial state.
    pub flux_drift: Estimate,
    pub samples_per_replica: u64,
    /// Histogram entries summed over replicas.
    pub observations: u64,
    pub car_updates: u128,
    pub effective_p: Option<f64>,
    /// Largest `stderr / P` over bins with `P ≥ PRECISION_FLOOR`, and its `x`.
    pub max_rel_stderr: Option<(f64, u64)>,
}

/// One curve's data.
#[derive(Clone, Debug)]
pub struct SeriesResult {
    pub series: Series,
    /// `P(x) ± stderr` for `x = 0..=x_max` (stderr 0 for theory).
    pub points: Vec<Estimate>,
    /// Each replica's normalised histogram over `0..=x_max` (empty for theory).
    pub per_replica: Vec<Vec<f64>>,
    pub mc: Option<McSummary>,
}

/// A panel's data.
#[derive(Clone, Debug)]
pub struct PanelResult {
    pub panel: Panel,
    pub series: Vec<SeriesResult>,
    pub wall_time_s: f64,
    pub threads: usize,
}

/// The engine parameters of replica `replica` of series `index`.
pub fn unit_params(panel: &Panel, index: usize, replica: u64) -> RunParams {
    let s = &panel.series[index];
    RunParams {
        model: s.model(),
        length: s.length.unwrap_or(1),
        vehicles: s.vehicles.unwrap_or(1),
        warmup: s.warmup,
        steps: panel.run.steps,
        sample_every: panel.run.sample_every,
        seed: panel.run.seed,
        stream: ((index as u64) << 32) | replica,
    }
}

/// Car-updates a panel's Monte Carlo series take.
pub fn panel_work(panel: &Panel) -> u128 {
    (0..panel.series.len())
        .filter(|&i| panel.series[i].is_mc())
        .map(|i| unit_params(panel, i, 0).car_updates() * panel.run.replicas as u128)
        .sum()
}

/// Runs every series of `panel`. `progress` shows car-updates done with an ETA (it hides itself
/// when stderr is not a terminal).
pub fn run_panel(panel: &Panel, progress: bool) -> Result<PanelResult, String> {
    let start = Instant::now();
    let bar = if progress {
        let b = ProgressBar::new(panel_work(panel).min(u64::MAX as u128) as u64);
        b.set_style(
            ProgressStyle::with_template(
                "{prefix:>8} [{bar:30}] {percent:>3}% {human_pos}/{human_len} car-updates, ETA {eta}",
            )
            .expect("constant template")
            .progress_chars("=> "),
        );
        b.set_prefix(panel.id.clone());
        b
    } else {
        ProgressBar::hidden()
    };
    let units: Vec<(usize, u64)> = (0..panel.series.len())
        .filter(|&i| panel.series[i].is_mc())
        .flat_map(|i| (0..panel.run.replicas).map(move |r| (i, r)))
        .collect();
    let results: Vec<RunResult> = units
        .par_iter()
        .map(|&(i, r)| {
            let params = unit_params(panel, i, r);
            let n = params.vehicles;
            nasch_core::run_with_progress(&params, &mut |steps| bar.inc(steps * n))
                .map_err(|e| format!("series \"{}\": {e}", panel.series[i].label))
        })
        .collect::<Result<_, _>>()?;
    bar.finish_and_clear();

    let mut series = Vec::new();
    let mut next = 0;
    for (i, s) in panel.series.iter().enumerate() {
        if s.is_mc() {
            let runs = &results[next..next + panel.run.replicas as usize];
            next += panel.run.replicas as usize;
            series.push(summarise_mc(panel, i, runs));
        } else {
            let theory = s.source.theory().expect("not mc");
            let p = nasch_theory::distribution(
                theory,
                panel.observable.theory(),
                s.vmax,
                s.density,
                s.p.unwrap_or(0.0),
                panel.x_max,
            )
            .map_err(|e| format!("series \"{}\": {e}", s.label))?;
            series.push(SeriesResult {
                series: s.clone(),
                points: p
                    .into_iter()
                    .map(|mean| Estimate {
                        mean,
                        stderr: 0.0,
                        replicas: 0,
                    })
                    .collect(),
                per_replica: Vec::new(),
                mc: None,
            });
        }
    }
    Ok(PanelResult {
        panel: panel.clone(),
        series,
        wall_time_s: start.elapsed().as_secs_f64(),
        threads: rayon::current_num_threads(),
    })
}

fn summarise_mc(panel: &Panel, index: usize, runs: &[RunResult]) -> SeriesResult {
    let s = &panel.series[index];
    let hists: Vec<&Histogram> = runs
        .iter()
        .map(|r| match panel.observable {
            crate::config::ObservableName::Gap => &r.gap,
            crate::config::ObservableName::JamDistance => &r.jam,
        })
        .collect();
    let points = histogram_estimates(&hists, panel.x_max);
    let per_replica = hists
        .iter()
        .map(|h| (0..=panel.x_max).map(|x| h.probability(x)).collect())
        .collect();
    let scalar = |f: &dyn Fn(&RunResult) -> f64| {
        Estimate::from_replicas(&runs.iter().map(f).collect::<Vec<_>>())
    };
    let max_rel_stderr = points
        .iter()
        .enumerate()
        .filter(|(_, e)| e.mean >= PRECISION_FLOOR)
        .map(|(x, e)| (e.stderr / e.mean, x as u64))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    let car_updates = unit_params(panel, index, 0).car_updates() * runs.len() as u128;
    SeriesResult {
        series: s.clone(),
        points,
        per_replica,
        mc: Some(McSummary {
            flux: scalar(&|r| r.flux()),
            jammed_fraction: scalar(&|r| r.jammed_fraction()),
            mean_speed: scalar(&|r| r.mean_speed()),
            flux_drift: scalar(&|r| {
                let (a, b) = r.flux_halves();
                b - a
            }),
            samples_per_replica: runs[0].samples,
            observations: hists.iter().map(|h| h.total()).sum(),
            car_updates,
            effective_p: s.p.map(|_| runs[0].effective_p),
            max_rel_stderr,
        }),
    }
}
