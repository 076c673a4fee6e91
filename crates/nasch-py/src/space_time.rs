//! `nasch.space_time`: one space–time diagram as a 2-D NumPy array.

use crate::config::{panel, set, whole, Common};
use crate::interrupt::interruptible;
use nasch_panels::runner;
use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use toml::{Table, Value};

/// See `nasch.space_time`.
#[pyfunction]
#[pyo3(signature = (model, vmax, p, p0, density, length, warmup, seed, initial, sites, steps,
    first_site))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn space_time<'py>(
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
        zones: Vec::new(),
        lanes: None,
        lane_change: Default::default(),
        slow: Default::default(),
        boundary: None,
        bulk: None,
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
    let r = interruptible(py, Some(1), move |_| runner::run_space_time(&panel))?;
    let Some(d) = r.diagrams().first().cloned() else {
        return Err(PyRuntimeError::new_err(
            "a space-time panel drew no diagram",
        ));
    };
    let shape = [d.steps as usize, d.sites as usize];
    // The cells move into NumPy as they are; the reshape is a view.
    Ok(d.cells.into_pyarray(py).reshape(shape)?.into_any())
}
