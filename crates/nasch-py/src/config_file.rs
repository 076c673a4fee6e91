//! `nasch.load_panel` and `nasch.run_config`: a config file, validated or run.

use crate::arrays::{columns, distribution};
use crate::config::file_error;
use crate::config::whole;
use crate::interrupt::interruptible;
use crate::progress::Bar;
use nasch_panels::config::Panel;
use nasch_panels::runner;
use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::Arc;

/// See `nasch.load_panel`: the validated panel of a config file, as JSON text.
#[pyfunction]
pub(crate) fn load_panel(path: std::path::PathBuf) -> PyResult<String> {
    let panel = Panel::load(&path).map_err(|e| file_error(&e))?;
    serde_json::to_string(&panel).map_err(|e| PyRuntimeError::new_err(e.to_string()))
}

/// See `nasch.run_config`: a config file's data as its CSV and JSON texts, with each series'
/// points and each space-time diagram as arrays.
#[pyfunction]
#[pyo3(signature = (path, quick, seed, threads, progress))]
pub(crate) fn run_config<'py>(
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
        runner::run_panel_until(&panel, &Bar::new(progress), &Arc::default(), stop)
    })?;
    let (csv, json) = nasch_panels::output::data(&r, None);
    let out = PyDict::new(py);
    out.set_item("csv", csv)?;
    out.set_item("columns", columns(py, &r)?)?;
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
    for d in r.diagrams() {
        let shape = [d.steps as usize, d.sites as usize];
        diagrams.append(d.cells.clone().into_pyarray(py).reshape(shape)?)?;
    }
    out.set_item("diagrams", diagrams)?;
    Ok(out)
}
