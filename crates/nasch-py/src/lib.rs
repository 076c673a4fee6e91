//! `nasch._nasch`: the native half of the Python package `nasch`.
//!
//! Every function writes the config a user would write (TOML), validates it with
//! `nasch_figs::config`, runs it with `nasch_figs::runner` and hands the numbers back as NumPy
//! arrays: the same validation, runner, theory code and CSV writers as `cargo xtask figures`,
//! so the same parameters and seed give the same bits, and a bad argument gets the config's
//! own message (as a `ValueError` naming the Python parameter). Nothing here simulates or
//! computes a theory itself.
//!
//! Long runs happen on a worker thread without the GIL; the calling thread checks for signals
//! every 50 ms and, on Ctrl-C, tells the runner to stop (it does within milliseconds) and
//! raises `KeyboardInterrupt`. Nothing is written anywhere.

use nasch_figs::config::{ConfigError, ObservableName, Panel};
use nasch_figs::runner::{self, PanelResult, Progress};
use nasch_figs::Error;
use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Duration;
use toml::{Table, Value};

/// The Python parameter a config field stands for (`series[0].density` → `density`,
/// `model.kind` → `model`).
fn parameter(field: &str) -> &str {
    let last = field.rsplit('.').next().unwrap_or(field);
    match last {
        "kind" => "model",
        "" => "config",
        _ => last,
    }
}

/// A config error as Python sees it from a keyword call: `ValueError("density: …")`.
fn argument_error(e: &ConfigError) -> PyErr {
    PyValueError::new_err(format!("{}: {}", parameter(&e.field), e.message))
}

/// A config file's error: file, line and field, as the CLI prints it.
fn file_error(e: &ConfigError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn run_error(e: Error) -> PyErr {
    match e {
        Error::Config(c) => file_error(&c),
        Error::Usage(m) | Error::Input(m) => PyValueError::new_err(m),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

/// Runs `work` on a worker thread (in a pool of `threads`, default all cores) while this
/// thread, without the GIL, waits for it and checks for signals; Ctrl-C stops the work.
fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    threads: Option<i64>,
    work: impl FnOnce(&AtomicBool) -> Result<T, Error> + Send + 'static,
) -> PyResult<T> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    match threads {
        None => {}
        Some(n) if n >= 1 => pool = pool.num_threads(n as usize),
        Some(n) => {
            return Err(PyValueError::new_err(format!(
                "threads: at least 1 worker thread (None: all cores), got {n}"
            )))
        }
    }
    let pool = pool
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start worker threads: {e}")))?;
    let stop = Arc::new(AtomicBool::new(false));
    let (tx, mut rx) = mpsc::channel();
    let flag = stop.clone();
    std::thread::spawn(move || {
        let r = pool.install(|| work(&flag));
        let _ = tx.send(r);
    });
    loop {
        let (got, back) = py.detach(move || (rx.recv_timeout(Duration::from_millis(50)), rx));
        rx = back;
        match got {
            Ok(r) => return r.map_err(run_error),
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals() {
                    stop.store(true, Ordering::Relaxed);
                    // The engine stops within milliseconds; a theory solve in progress ends on
                    // its own, its result dropped.
                    py.detach(move || {
                        let _ = rx.recv_timeout(Duration::from_millis(500));
                    });
                    return Err(e);
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(PyRuntimeError::new_err(
                    "the run's worker thread ended without a result (a bug: please report it)",
                ))
            }
        }
    }
}

/// A whole number for the config, refused if negative.
fn whole(name: &str, v: Option<i64>) -> PyResult<Option<Value>> {
    match v {
        Some(x) if x < 0 => Err(PyValueError::new_err(format!(
            "{name}: must be a whole number >= 0, got {x}"
        ))),
        Some(x) => Ok(Some(Value::Integer(x))),
        None => Ok(None),
    }
}

fn set(t: &mut Table, key: &str, v: Option<Value>) {
    if let Some(v) = v {
        t.insert(key.to_string(), v);
    }
}

fn table(t: &mut Table, key: &str) -> Table {
    match t.remove(key) {
        Some(Value::Table(x)) => x,
        _ => Table::new(),
    }
}

/// The model and run keys shared by every call: `[model]` and `[run]` of a config.
#[derive(Clone)]
struct Common {
    model: String,
    vmax: Option<i64>,
    p: Option<f64>,
    p0: Option<f64>,
    length: Option<i64>,
    warmup: Option<i64>,
    steps: Option<i64>,
    sample_every: Option<i64>,
    replicas: Option<i64>,
    seed: Option<i64>,
    initial: Option<String>,
}

impl Common {
    /// The config with `[figure]` id and observable, `[model]`, `[run]`.
    fn config(&self, observable: &str) -> PyResult<Table> {
        let mut root = Table::new();
        let mut figure = Table::new();
        figure.insert("id".into(), Value::String("nasch-py".into()));
        figure.insert("observable".into(), Value::String(observable.into()));
        root.insert("figure".into(), Value::Table(figure));
        let mut model = Table::new();
        model.insert("kind".into(), Value::String(self.model.clone()));
        let asep = self.model == "asep";
        // NaSch's defaults (vmax 5, p 0.5) where the model has them; the ASEP has neither.
        let vmax = self.vmax.or((!asep).then_some(5));
        let p = self.p.or((!asep).then_some(0.5));
        set(&mut model, "vmax", whole("vmax", vmax)?);
        set(&mut model, "p", p.map(Value::Float));
        set(&mut model, "p0", self.p0.map(Value::Float));
        root.insert("model".into(), Value::Table(model));
        let mut run = Table::new();
        for (key, v) in [
            ("length", self.length),
            ("warmup", self.warmup),
            ("steps", self.steps),
            ("sample_every", self.sample_every),
            ("replicas", self.replicas),
            ("seed", self.seed),
        ] {
            set(&mut run, key, whole(key, v)?);
        }
        set(&mut run, "initial", self.initial.clone().map(Value::String));
        root.insert("run".into(), Value::Table(run));
        Ok(root)
    }
}

/// Validates config `root` as a panel (errors as `ValueError`s naming the parameter).
fn panel(root: &Table, name: &str) -> PyResult<(Panel, String)> {
    let text = toml::to_string(root)
        .map_err(|e| PyValueError::new_err(format!("cannot write the config: {e}")))?;
    let panel = Panel::from_toml(Path::new(name), &text).map_err(|e| argument_error(&e))?;
    Ok((panel, text))
}

/// A distribution of one series as a dict of arrays: `x`, `p`, `stderr`, `per_replica`.
fn distribution<'py>(
    py: Python<'py>,
    r: &PanelResult,
    series: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let s = &r.series[series];
    let first = r.panel.first_x();
    let d = PyDict::new(py);
    let n = s.points.len();
    d.set_item(
        "x",
        (0..n as u64)
            .map(|i| i + first)
            .collect::<Vec<u64>>()
            .into_pyarray(py),
    )?;
    let column = |f: fn(&nasch_core::Estimate) -> f64| {
        s.points
            .iter()
            .map(f)
            .collect::<Vec<f64>>()
            .into_pyarray(py)
    };
    d.set_item("p", column(|e| e.mean))?;
    d.set_item("stderr", column(|e| e.stderr))?;
    let replicas = s.per_replica.len();
    let flat: Vec<f64> = s.per_replica.iter().flatten().copied().collect();
    let per = flat
        .into_pyarray(py)
        .reshape([replicas, if replicas > 0 { n } else { 0 }])?;
    d.set_item("per_replica", per)?;
    Ok(d)
}

fn estimate<'py>(py: Python<'py>, e: &nasch_core::Estimate) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("mean", e.mean)?;
    d.set_item("stderr", e.stderr)?;
    Ok(d)
}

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

/// See `nasch.simulate`.
#[pyfunction]
#[pyo3(signature = (model, vmax, p, p0, density, length, warmup, steps, sample_every, replicas,
    seed, initial, observables, detectors, x_max, threads, progress))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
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
) -> PyResult<Bound<'py, PyDict>> {
    let mut wanted = Vec::new();
    for o in &observables {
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
    let to_run = panel.clone();
    let (panel, results) = interruptible(py, threads, move |stop| {
        let units = runner::units(&to_run);
        let bar = Progress::new(&to_run, &units, progress);
        runner::run_units_until(&to_run, &units, &bar, stop).map(|r| (to_run, r))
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
    let r = first.expect("at least one observable");
    let s = &r.series[0];
    let mc = s.mc.as_ref().expect("a Monte Carlo series");
    out.set_item("flux", estimate(py, &mc.flux)?)?;
    out.set_item("jammed_fraction", estimate(py, &mc.jammed_fraction)?)?;
    out.set_item("mean_speed", estimate(py, &mc.mean_speed)?)?;
    out.set_item("flux_drift", estimate(py, &mc.flux_drift)?)?;
    out.set_item("density", s.series.density())?;
    out.set_item("vehicles", s.series.vehicles())?;
    out.set_item("length", s.series.length())?;
    out.set_item("replicas", panel.run.replicas)?;
    out.set_item("samples_per_replica", mc.samples_per_replica)?;
    out.set_item("car_updates", mc.car_updates)?;
    out.set_item("effective_p", mc.effective_p)?;
    out.set_item(
        "stream",
        format!(
            "ChaCha8Rng, seed {}, one stream per replica r = 0..{}: stream (0 << 32) | r \
             (nasch_core::unit_rng; series 0 of the equivalent config)",
            panel.run.seed, panel.run.replicas
        ),
    )?;
    out.set_item("configs", configs)?;
    Ok(out)
}

/// See `nasch.theory`.
#[pyfunction]
#[pyo3(signature = (source, observable, vmax, p, density, x_max, n, length, alpha, beta))]
#[allow(clippy::too_many_arguments)]
fn theory<'py>(
    py: Python<'py>,
    source: String,
    observable: String,
    vmax: Option<i64>,
    p: Option<f64>,
    density: Option<f64>,
    x_max: Option<i64>,
    n: Option<i64>,
    length: Option<i64>,
    alpha: Option<f64>,
    beta: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut root = Table::new();
    let mut figure = Table::new();
    figure.insert("id".into(), Value::String("nasch-py".into()));
    figure.insert("observable".into(), Value::String(observable));
    set(&mut figure, "x_max", whole("x_max", x_max)?);
    root.insert("figure".into(), Value::Table(figure));
    let mut model = Table::new();
    set(&mut model, "vmax", whole("vmax", vmax)?);
    set(&mut model, "p", p.map(Value::Float));
    let open = alpha.is_some() || beta.is_some();
    if open {
        model.insert("boundary".into(), Value::String("open".into()));
    }
    root.insert("model".into(), Value::Table(model));
    let mut run = Table::new();
    // An exact ring's length, and an open road's (its profile has one point per site).
    set(&mut run, "length", whole("length", length)?);
    root.insert("run".into(), Value::Table(run));
    let mut series = Table::new();
    series.insert("source".into(), Value::String(source));
    set(&mut series, "density", density.map(Value::Float));
    set(&mut series, "n", whole("n", n)?);
    set(&mut series, "alpha", alpha.map(Value::Float));
    set(&mut series, "beta", beta.map(Value::Float));
    let mut rows = vec![Value::Table(series)];
    if open {
        // A density profile takes its sites from a Monte Carlo road of the panel: one that
        // never runs (the theory series is computed alone below).
        let mut road = Table::new();
        set(&mut road, "alpha", alpha.map(Value::Float));
        set(&mut road, "beta", beta.map(Value::Float));
        rows.push(Value::Table(road));
    }
    root.insert("series".into(), Value::Array(rows));
    let (mut panel, _) = self::panel(&root, "nasch.theory")?;
    panel.series.truncate(1);
    let r = interruptible(py, None, move |stop| {
        runner::run_panel_until(&panel, false, &Arc::default(), stop)
    })?;
    let out = distribution(py, &r, 0)?;
    out.del_item("per_replica")?;
    out.del_item("stderr")?;
    let s = &r.series[0];
    out.set_item("flux", s.theory_flux)?;
    out.set_item("jammed_fraction", s.theory_jammed_fraction)?;
    out.set_item("density", s.series.density())?;
    Ok(out)
}

/// See `nasch.space_time`.
#[pyfunction]
#[pyo3(signature = (model, vmax, p, p0, density, length, warmup, seed, initial, sites, steps,
    first_site))]
#[allow(clippy::too_many_arguments)]
fn space_time<'py>(
    py: Python<'py>,
    model: String,
    vmax: Option<i64>,
    p: Option<f64>,
    p0: Option<f64>,
    density: f64,
    length: Option<i64>,
    warmup: Option<i64>,
    seed: Option<i64>,
    initial: Option<String>,
    sites: i64,
    steps: i64,
    first_site: Option<i64>,
) -> PyResult<Bound<'py, PyAny>> {
    let common = Common {
        model,
        vmax,
        p,
        p0,
        length,
        warmup,
        steps: None,
        sample_every: None,
        replicas: None,
        seed,
        initial,
    };
    let mut root = common.config("space_time")?;
    let mut window = Table::new();
    set(&mut window, "sites", whole("sites", Some(sites))?);
    set(&mut window, "steps", whole("steps", Some(steps))?);
    set(&mut window, "first_site", whole("first_site", first_site)?);
    root.insert("space_time".into(), Value::Table(window));
    let mut series = Table::new();
    series.insert("density".into(), Value::Float(density));
    root.insert("series".into(), Value::Array(vec![Value::Table(series)]));
    let (panel, _) = self::panel(&root, "nasch.space_time")?;
    let mut r = interruptible(py, Some(1), move |_| runner::run_space_time(&panel))?;
    let d = r.diagrams.swap_remove(0);
    let shape = [d.steps as usize, d.sites as usize];
    // The cells move into NumPy as they are; the reshape is a view.
    Ok(d.cells.into_pyarray(py).reshape(shape)?.into_any())
}

/// See `nasch.sweep`: the sweep CSV's text, which the Python side turns into columns.
#[pyfunction]
#[pyo3(signature = (model, vmax, p, p0, density, length, warmup, steps, sample_every, replicas,
    seed, initial, x_max, threads, progress))]
#[allow(clippy::too_many_arguments)]
fn sweep(
    py: Python<'_>,
    model: String,
    vmax: Option<Vec<i64>>,
    p: Option<Vec<f64>>,
    p0: Option<f64>,
    density: Vec<f64>,
    length: Option<i64>,
    warmup: Option<i64>,
    steps: Option<i64>,
    sample_every: Option<i64>,
    replicas: Option<i64>,
    seed: Option<i64>,
    initial: Option<String>,
    x_max: i64,
    threads: Option<i64>,
    progress: bool,
) -> PyResult<(String, String)> {
    let asep = model == "asep";
    let common = Common {
        model,
        vmax: None,
        p: None,
        p0,
        length,
        warmup,
        steps,
        sample_every,
        replicas,
        seed,
        initial,
    };
    let mut root = common.config("gap")?;
    let mut model_table = table(&mut root, "model");
    if vmax.is_some() {
        model_table.remove("vmax");
    }
    if p.is_some() {
        model_table.remove("p");
    }
    root.insert("model".into(), Value::Table(model_table));
    let mut figure = table(&mut root, "figure");
    set(&mut figure, "x_max", whole("x_max", Some(x_max))?);
    root.insert("figure".into(), Value::Table(figure));
    let mut grid = Table::new();
    let list = |xs: Vec<Value>| Value::Array(xs);
    if let Some(v) = vmax.filter(|_| !asep) {
        let mut xs = Vec::new();
        for x in v {
            xs.push(whole("vmax", Some(x))?.expect("given"));
        }
        grid.insert("vmax".into(), list(xs));
    }
    if let Some(q) = p.filter(|_| !asep) {
        grid.insert("p".into(), list(q.into_iter().map(Value::Float).collect()));
    }
    grid.insert(
        "density".into(),
        list(density.into_iter().map(Value::Float).collect()),
    );
    root.insert("sweep".into(), Value::Table(grid));
    let (panel, text) = self::panel(&root, "nasch.sweep")?;
    let r = interruptible(py, threads, move |stop| {
        runner::run_panel_until(&panel, progress, &Arc::default(), stop)
    })?;
    Ok((nasch_figs::output::data(&r, None).0, text))
}

/// See `nasch.load_panel`: the validated panel of a config file, as JSON text.
#[pyfunction]
fn load_panel(path: std::path::PathBuf) -> PyResult<String> {
    let panel = Panel::load(&path).map_err(|e| file_error(&e))?;
    serde_json::to_string(&panel).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// See `nasch.run_config`: a config file's data as its CSV and JSON texts, with each series'
/// points and each space-time diagram as arrays.
#[pyfunction]
#[pyo3(signature = (path, quick, seed, threads, progress))]
fn run_config<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    quick: bool,
    seed: Option<i64>,
    threads: Option<i64>,
    progress: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let mut panel = Panel::load(&path).map_err(|e| file_error(&e))?;
    if quick {
        panel = panel.quick();
    }
    if let Some(s) = whole("seed", seed)? {
        panel = panel.with_seed(s.as_integer().unwrap_or(0) as u64);
    }
    let r = interruptible(py, threads, move |stop| {
        runner::run_panel_until(&panel, progress, &Arc::default(), stop)
    })?;
    let (csv, json) = nasch_figs::output::data(&r, None);
    let out = PyDict::new(py);
    out.set_item("csv", csv)?;
    out.set_item("json", json)?;
    let series = PyList::empty(py);
    for (i, s) in r.series.iter().enumerate() {
        let d = distribution(py, &r, i)?;
        d.set_item("label", &s.series.label)?;
        d.set_item("source", s.series.source_name())?;
        series.append(d)?;
    }
    out.set_item("series", series)?;
    let diagrams = PyList::empty(py);
    for d in r.diagrams.iter() {
        let shape = [d.steps as usize, d.sites as usize];
        diagrams.append(d.cells.clone().into_pyarray(py).reshape(shape)?)?;
    }
    out.set_item("diagrams", diagrams)?;
    Ok(out)
}

#[pymodule]
fn _nasch(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(theory, m)?)?;
    m.add_function(wrap_pyfunction!(space_time, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(load_panel, m)?)?;
    m.add_function(wrap_pyfunction!(run_config, m)?)?;
    m.add("EMPTY", nasch_core::SpaceTime::EMPTY)?;
    Ok(())
}
