//! `nasch.simulate`: one density's distributions and scalars from the engine.

use crate::arrays::{distribution, estimate};
use crate::config::{panel, run_error, set, table, whole, Common};
use crate::interrupt::interruptible;
use crate::progress::Bar;
use nasch_panels::config::ObservableName;
use nasch_panels::runner::{self, PanelResult};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use toml::{Table, Value};

/// The largest value any replica saw of `observable` (the x range a simulation returns).
fn largest(results: &[nasch_core::RunResult], observable: ObservableName) -> u64 {
    results
        .iter()
        .filter_map(|r| {
            let h = match observable {
                ObservableName::Gap => &r.gap,
                ObservableName::JamDistance => &r.jam,
                ObservableName::Speed => &r.speed,
                _ => &r.time_headway,
            };
            h.iter().map(|(x, _)| x).max()
        })
        .max()
        .unwrap_or(0)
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
    out.set_item("density", s.series.density())?;
    out.set_item("vehicles", s.series.vehicles())?;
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

/// See `nasch.simulate`.
#[pyfunction]
#[pyo3(signature = (model, vmax, p, p0, density, length, warmup, steps, sample_every, replicas,
    seed, initial, observables, detectors, x_max, threads, progress, zones))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate<'py>(
    py: Python<'py>,
    model: String,
    vmax: Option<i64>,
    p: Option<f64>,
    p0: Option<f64>,
    density: f64,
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
) -> PyResult<Bound<'py, PyDict>> {
    let wanted = wanted(&observables)?;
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
    };
    let headways = wanted.iter().any(|&(n, _)| n == "time_headway");
    // The config of the observable `name` with `x_max` (detectors only for time headways,
    // which do not change the trajectory: every observable comes from the same runs).
    let config_for = |name: &str, x: i64| -> PyResult<Table> {
        let mut root = common.config(name)?;
        let mut figure = table(&mut root, "figure");
        set(&mut figure, "x_max", whole("x_max", Some(x))?);
        root.insert("figure".into(), Value::Table(figure));
        if name == "time_headway" {
            let mut run = table(&mut root, "run");
            set(&mut run, "detectors", whole("detectors", detectors)?);
            root.insert("run".into(), Value::Table(run));
        }
        let mut series = Table::new();
        series.insert("density".into(), Value::Float(density));
        root.insert("series".into(), Value::Array(vec![Value::Table(series)]));
        Ok(root)
    };
    if detectors.is_some() && !headways {
        return Err(PyValueError::new_err(
            "detectors: only time headways have detectors; add \"time_headway\" to observables",
        ));
    }
    let run_as = if headways { "time_headway" } else { "gap" };
    let (panel, _) = self::panel(&config_for(run_as, x_max.unwrap_or(0))?, "nasch.simulate")?;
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
    Ok(out)
}
