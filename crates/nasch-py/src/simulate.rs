//! `nasch.simulate`: one density's distributions and scalars from the engine.

use crate::arrays::{distribution, estimate};
use crate::config::{panel, run_error, set, table, whole, Common};
use crate::interrupt::interruptible;
use crate::progress::Bar;
use nasch_panels::config::ObservableName;
use nasch_panels::runner::{self, PanelResult};
use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use toml::{Table, Value};

/// The largest value any replica saw of `observable`, on the ring or in a window (the x range
/// a simulation returns).
fn largest(results: &[nasch_core::RunResult], observable: ObservableName) -> u64 {
    let top = |h: &nasch_core::Histogram| h.iter().map(|(x, _)| x).max().unwrap_or(0);
    results
        .iter()
        .map(|r| {
            let ring = match observable {
                ObservableName::Gap => &r.gap,
                ObservableName::JamDistance => &r.jam,
                ObservableName::Speed => &r.speed,
                _ => &r.time_headway,
            };
            let windows = r.sites.as_deref().map_or(0, |m| {
                let w = m.windows.iter().map(|w| match observable {
                    ObservableName::Gap => top(&w.gap),
                    ObservableName::JamDistance => top(&w.jam),
                    ObservableName::Speed => top(&w.speed),
                    _ => 0,
                });
                w.chain(m.detectors.iter().map(top)).max().unwrap_or(0)
            });
            top(ring).max(windows)
        })
        .max()
        .unwrap_or(0)
}

/// Per window of the run, its distributions (those of `wanted`) and scalars; `variant(name,
/// window)` is the config of observable `name` shown in `window`.
fn window_results<'py>(
    py: Python<'py>,
    windows: &[crate::config::WindowArg],
    wanted: &[(&'static str, ObservableName)],
    results: &[nasch_core::RunResult],
    variant: &dyn Fn(&str, Option<&str>) -> PyResult<Table>,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (name, ..) in windows {
        let (w, configs) = (PyDict::new(py), PyDict::new(py));
        for &(observable, _) in wanted {
            let (panel, text) = self::panel(&variant(observable, Some(name))?, "nasch.simulate")?;
            let r = runner::assemble(&panel, results.to_vec()).map_err(run_error)?;
            w.set_item(observable, distribution(py, &r, 0)?)?;
            configs.set_item(observable, text)?;
            if let Some(mc) = r.series[0].mc.as_ref() {
                if let Some(d) = &mc.window_density {
                    w.set_item("density", estimate(py, d)?)?;
                }
                w.set_item("mean_speed", estimate(py, &mc.mean_speed)?)?;
                w.set_item("jammed_fraction", estimate(py, &mc.jammed_fraction)?)?;
            }
        }
        w.set_item("configs", configs)?;
        out.set_item(name, w)?;
    }
    Ok(out)
}

/// A road of several lanes: its lane summary, and each wanted distribution lane by lane (`p`
/// and `stderr` with the lane axis first; lane 1, the right-hand one, first). `variant(name,
/// lane)` is the config of observable `name` shown in the 1-based `lane`.
fn lane_results<'py>(
    py: Python<'py>,
    summary: &nasch_panels::result::LaneSummary,
    wanted: &[(&'static str, ObservableName)],
    results: &[nasch_core::RunResult],
    variant: &dyn Fn(&str, i64) -> PyResult<Table>,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let k = summary.share.len();
    out.set_item("count", k)?;
    out.set_item("change_rate", estimate(py, &summary.change_rate)?)?;
    out.set_item("share", estimates(py, &summary.share)?)?;
    out.set_item("flux", estimates(py, &summary.flux)?)?;
    for &(name, _) in wanted {
        let configs = (1..=k as i64).map(|lane| variant(name, lane));
        out.set_item(name, stacked(py, configs, results)?)?;
    }
    Ok(out)
}

/// A road with slow vehicles: each kind's mean speed, share of the flux, lane-change rate and
/// lane usage, and each wanted distribution kind by kind (`p` and `stderr` with the kind axis first, the
/// road's own vehicles first). `variant(name, kind)` is the config of observable `name` shown
/// for kind `"fast"` or `"slow"`.
fn kind_results<'py>(
    py: Python<'py>,
    summary: &nasch_panels::result::KindSummary,
    wanted: &[(&'static str, ObservableName)],
    results: &[nasch_core::RunResult],
    variant: &dyn Fn(&str, &str) -> PyResult<Table>,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("mean_speed", estimates(py, &summary.mean_speed)?)?;
    out.set_item("flux", estimates(py, &summary.flux)?)?;
    out.set_item("change_rate", estimates(py, &summary.change_rate)?)?;
    // Lane usage: one row per kind, one column per lane.
    let share = PyDict::new(py);
    for (key, f) in [("mean", true), ("stderr", false)] {
        let rows: Vec<Vec<f64>> = (0..2)
            .map(|kind| {
                let of = |e: &[nasch_core::Estimate; 2]| match f {
                    true => e[kind].mean,
                    false => e[kind].stderr,
                };
                summary.share.iter().map(of).collect()
            })
            .collect();
        share.set_item(key, numpy::PyArray2::from_vec2(py, &rows)?)?;
    }
    out.set_item("lane_share", share)?;
    for &(name, _) in wanted {
        let configs = ["fast", "slow"].into_iter().map(|kind| variant(name, kind));
        out.set_item(name, stacked(py, configs, results)?)?;
    }
    Ok(out)
}

/// Estimates as `{"mean": array, "stderr": array}`.
fn estimates<'py>(py: Python<'py>, v: &[nasch_core::Estimate]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let mean: Vec<f64> = v.iter().map(|e| e.mean).collect();
    let se: Vec<f64> = v.iter().map(|e| e.stderr).collect();
    d.set_item("mean", mean.into_pyarray(py))?;
    d.set_item("stderr", se.into_pyarray(py))?;
    Ok(d)
}

/// One distribution of `results` as each of `configs` shows it (a lane, a kind), stacked:
/// `x`, and `p` and `stderr` with one row per config.
fn stacked<'py>(
    py: Python<'py>,
    configs: impl Iterator<Item = PyResult<Table>>,
    results: &[nasch_core::RunResult],
) -> PyResult<Bound<'py, PyDict>> {
    let (mut x, mut p, mut se, mut rows) = (Vec::new(), Vec::new(), Vec::new(), 0);
    for config in configs {
        let (panel, _) = self::panel(&config?, "nasch.simulate")?;
        let r = runner::assemble(&panel, results.to_vec()).map_err(run_error)?;
        let s = &r.series[0];
        x = (0..s.points.len() as u64)
            .map(|i| i + r.panel.first_x())
            .collect();
        p.extend(s.points.iter().map(|e| e.mean));
        se.extend(s.points.iter().map(|e| e.stderr));
        rows += 1;
    }
    let d = PyDict::new(py);
    let n = x.len();
    d.set_item("x", x.into_pyarray(py))?;
    d.set_item("p", p.into_pyarray(py).reshape([rows, n])?)?;
    d.set_item("stderr", se.into_pyarray(py).reshape([rows, n])?)?;
    Ok(d)
}

const OBSERVABLES: [(&str, ObservableName); 4] = [
    ("gap", ObservableName::Gap),
    ("jam_distance", ObservableName::JamDistance),
    ("speed", ObservableName::Speed),
    ("time_headway", ObservableName::TimeHeadway),
];

/// The observables asked for, each once, in the order given.
fn wanted(observables: &[String]) -> PyResult<Vec<(&'static str, ObservableName)>> {
    let mut wanted = Vec::new();
    for o in observables {
        match OBSERVABLES.iter().find(|(n, _)| n == o) {
            Some(&(n, kind)) if !wanted.iter().any(|&(m, _)| m == n) => wanted.push((n, kind)),
            Some(_) => {}
            None => {
                return Err(PyValueError::new_err(format!(
                    "observables: unknown observable \"{o}\", expected some of \"gap\", \
                     \"jam_distance\", \"speed\", \"time_headway\""
                )))
            }
        }
    }
    if wanted.is_empty() {
        return Err(PyValueError::new_err(
            "observables: give at least one of \"gap\", \"jam_distance\", \"speed\", \"time_headway\"",
        ));
    }
    Ok(wanted)
}

/// The series' flux, jammed fraction, speeds and counts, and where its random numbers came
/// from.
fn scalars(py: Python<'_>, out: &Bound<'_, PyDict>, r: &PanelResult) -> PyResult<()> {
    let s = &r.series[0];
    let Some(mc) = s.mc.as_ref() else {
        return Err(PyRuntimeError::new_err(
            "a simulation without Monte Carlo data",
        ));
    };
    out.set_item("flux", estimate(py, &mc.flux)?)?;
    out.set_item("jammed_fraction", estimate(py, &mc.jammed_fraction)?)?;
    out.set_item("mean_speed", estimate(py, &mc.mean_speed)?)?;
    out.set_item("flux_drift", estimate(py, &mc.flux_drift)?)?;
    match s.series.source.open() {
        // An open road has no fixed density or number of vehicles: its bulk window's density
        // is measured.
        Some((alpha, beta)) => {
            out.set_item("alpha", alpha)?;
            out.set_item("beta", beta)?;
            if let Some(d) = &mc.window_density {
                out.set_item("bulk_density", estimate(py, d)?)?;
            }
        }
        None => {
            out.set_item("density", s.series.density())?;
            out.set_item("vehicles", s.series.vehicles())?;
        }
    }
    out.set_item("length", s.series.length())?;
    out.set_item("replicas", r.panel.run.replicas)?;
    out.set_item("samples_per_replica", mc.samples_per_replica)?;
    out.set_item("car_updates", mc.car_updates)?;
    out.set_item("effective_p", mc.effective_p)?;
    out.set_item(
        "stream",
        format!(
            "ChaCha8Rng, seed {}, one stream per replica r = 0..{}: stream (0 << 32) | r \
             (nasch_core::unit_rng; series 0 of the equivalent config)",
            r.panel.run.seed, r.panel.run.replicas
        ),
    )?;
    Ok(())
}

/// The density and speed profiles of the run (`config(name)` is the config of profile `name`).
fn profiles(
    py: Python<'_>,
    out: &Bound<'_, PyDict>,
    results: &[nasch_core::RunResult],
    config: &dyn Fn(&str) -> PyResult<Table>,
) -> PyResult<()> {
    for name in ["density_profile", "speed_profile"] {
        let (p, _) = self::panel(&config(name)?, "nasch.simulate")?;
        let r = runner::assemble(&p, results.to_vec()).map_err(run_error)?;
        out.set_item(name, distribution(py, &r, 0)?)?;
    }
    Ok(())
}

/// The part of the road a series shows: a series key and its value (`lane = 2`,
/// `vehicles = "slow"`).
type Shown = Option<(&'static str, Value)>;

/// The config of an observable with `x_max` (none for a profile), shown in a window, a lane or
/// one kind of vehicle.
type ConfigIn<'a> = dyn Fn(&str, Option<i64>, Option<&str>, Shown) -> PyResult<Table> + 'a;

/// What a simulation measured besides the ring's distributions and scalars, from its runs.
struct Parts<'a> {
    results: &'a [nasch_core::RunResult],
    wanted: &'a [(&'static str, ObservableName)],
    windows: &'a [crate::config::WindowArg],
    profile: bool,
    x_max: Option<i64>,
}

impl Parts<'_> {
    /// Each window's distributions and scalars, the profiles if asked for, and the lanes' part
    /// of a road of several lanes, into `out`.
    fn add(
        &self,
        py: Python<'_>,
        out: &Bound<'_, PyDict>,
        r: &PanelResult,
        config_in: &ConfigIn,
    ) -> PyResult<()> {
        let results = self.results;
        let x_of = |name: &str| {
            let kind = OBSERVABLES.iter().find(|(n, _)| *n == name).map(|o| o.1);
            let largest = || kind.map_or(0, |k| largest(results, k) as i64);
            self.x_max.unwrap_or_else(largest)
        };
        let variant =
            |name: &str, window: Option<&str>| config_in(name, Some(x_of(name)), window, None);
        let in_windows = window_results(py, self.windows, self.wanted, results, &variant)?;
        out.set_item("windows", in_windows)?;
        if self.profile {
            profiles(py, out, results, &|name| config_in(name, None, None, None))?;
        }
        if let Some(summary) = r.series[0].mc.as_ref().and_then(|m| m.lanes.as_ref()) {
            let in_lane = |name: &str, lane: i64| {
                config_in(
                    name,
                    Some(x_of(name)),
                    None,
                    Some(("lane", Value::Integer(lane))),
                )
            };
            let per_lane = lane_results(py, summary, self.wanted, results, &in_lane)?;
            out.set_item("lanes", per_lane)?;
        }
        if let Some(summary) = r.series[0].mc.as_ref().and_then(|m| m.kinds.as_ref()) {
            let in_kind = |name: &str, kind: &str| {
                let shown = ("vehicles", Value::String(kind.into()));
                config_in(name, Some(x_of(name)), None, Some(shown))
            };
            let per_kind = kind_results(py, summary, self.wanted, results, &in_kind)?;
            out.set_item("kinds", per_kind)?;
        }
        Ok(())
    }
}

/// Detectors are for time headways only.
fn check_detectors(detectors: Option<i64>, headways: bool) -> PyResult<()> {
    if detectors.is_some() && !headways {
        return Err(PyValueError::new_err(
            "detectors: only time headways have detectors; add \"time_headway\" to observables",
        ));
    }
    Ok(())
}

/// The road as Python passes it: `(boundary, density, (alpha, beta), bulk window)`; a ring has
/// a density, an open road its ends' rates and perhaps the `(first_site, sites)` it is measured
/// in.
type RoadArg = (
    Option<String>,
    Option<f64>,
    (Option<f64>, Option<f64>),
    Option<(i64, i64)>,
);

/// The one `[[series]]` of a simulation: a ring's density or an open road's ends, in a window,
/// a lane or one kind of vehicle if `window` or `shown`.
fn series_table(
    (density, (alpha, beta)): (Option<f64>, (Option<f64>, Option<f64>)),
    window: Option<&str>,
    shown: Shown,
) -> Table {
    let mut series = Table::new();
    set(&mut series, "density", density.map(Value::Float));
    set(&mut series, "alpha", alpha.map(Value::Float));
    set(&mut series, "beta", beta.map(Value::Float));
    if let Some(w) = window {
        series.insert("window".into(), Value::String(w.into()));
    }
    if let Some((key, value)) = shown {
        series.insert(key.into(), value);
    }
    series
}

/// See `nasch.simulate`.
#[pyfunction]
#[pyo3(signature = (model, vmax, p, p0, road, length, warmup, steps, sample_every, replicas,
    seed, initial, observables, detectors, x_max, threads, progress, zones, windows, profile,
    lanes, lane_change, slow))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate<'py>(
    py: Python<'py>,
    model: String,
    vmax: Option<i64>,
    p: Option<f64>,
    p0: Option<f64>,
    road: RoadArg,
    length: Option<i64>,
    warmup: Option<i64>,
    steps: Option<i64>,
    sample_every: Option<i64>,
    replicas: Option<i64>,
    seed: Option<i64>,
    initial: Option<String>,
    observables: Vec<String>,
    detectors: Option<i64>,
    x_max: Option<i64>,
    threads: Option<i64>,
    progress: bool,
    zones: Vec<crate::config::ZoneArg>,
    windows: Vec<crate::config::WindowArg>,
    profile: bool,
    lanes: Option<i64>,
    lane_change: crate::config::LaneArg,
    slow: crate::config::SlowArg,
) -> PyResult<Bound<'py, PyDict>> {
    let wanted = wanted(&observables)?;
    let (boundary, density, ends, bulk) = road;
    let common = Common {
        model,
        vmax,
        p,
        p0,
        length,
        warmup,
        steps,
        sample_every,
        replicas,
        seed,
        initial,
        zones,
        lanes,
        lane_change,
        slow,
        boundary,
        bulk,
    };
    let headways = wanted.iter().any(|&(n, _)| n == "time_headway");
    // The config of the observable `name` with `x_max` (none for a profile), shown in
    // `window` (detectors only for time headways, which do not change the trajectory: every
    // observable comes from the same runs).
    let config_in = |name: &str, x: Option<i64>, window: Option<&str>, shown: Shown| {
        let mut root = common.config(name)?;
        let mut figure = table(&mut root, "figure");
        set(&mut figure, "x_max", whole("x_max", x)?);
        root.insert("figure".into(), Value::Table(figure));
        if name == "time_headway" {
            let mut run = table(&mut root, "run");
            set(&mut run, "detectors", whole("detectors", detectors)?);
            root.insert("run".into(), Value::Table(run));
        }
        crate::config::add_windows(&mut root, &windows)?;
        let series = series_table((density, ends), window, shown);
        root.insert("series".into(), Value::Array(vec![Value::Table(series)]));
        Ok::<Table, PyErr>(root)
    };
    let config_for = |name: &str, x: i64| config_in(name, Some(x), None, None);
    check_detectors(detectors, headways)?;
    let run_as = if headways { "time_headway" } else { "gap" };
    let (mut panel, _) = self::panel(&config_for(run_as, x_max.unwrap_or(0))?, "nasch.simulate")?;
    panel.record_profile = profile;
    let results = interruptible(py, threads, move |stop| {
        let units = runner::units(&panel);
        runner::run_units_until(&panel, &units, &Bar::new(progress), stop)
    })?;
    let out = PyDict::new(py);
    let configs = PyDict::new(py);
    let mut first: Option<PanelResult> = None;
    for &(name, kind) in &wanted {
        let x = match x_max {
            Some(x) => x,
            None => largest(&results, kind) as i64,
        };
        let (variant, text) = self::panel(&config_for(name, x)?, "nasch.simulate")?;
        let r = runner::assemble(&variant, results.clone()).map_err(run_error)?;
        out.set_item(name, distribution(py, &r, 0)?)?;
        configs.set_item(name, text)?;
        first.get_or_insert(r);
    }
    let Some(r) = first else {
        return Err(PyValueError::new_err("observables: none given"));
    };
    scalars(py, &out, &r)?;
    out.set_item("configs", configs)?;
    let parts = Parts {
        results: &results,
        wanted: &wanted,
        windows: &windows,
        profile,
        x_max,
    };
    parts.add(py, &out, &r, &config_in)?;
    Ok(out)
}
