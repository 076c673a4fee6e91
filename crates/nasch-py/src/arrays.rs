//! A series' numbers as NumPy arrays and dicts, without copies where the data can move.

use nasch_panels::rows::Column;
use nasch_panels::runner::PanelResult;
use numpy::{IntoPyArray, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A distribution of one series as a dict of arrays: `x`, `p`, `stderr`, `per_replica`.
pub(crate) fn distribution<'py>(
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

pub(crate) fn estimate<'py>(
    py: Python<'py>,
    e: &nasch_core::Estimate,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("mean", e.mean)?;
    d.set_item("stderr", e.stderr)?;
    Ok(d)
}

/// A panel's CSV by columns, as the CSV has them: numbers as `float64` arrays (NaN for an empty
/// cell), text as lists of `str`.
pub(crate) fn columns<'py>(py: Python<'py>, r: &PanelResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, column) in nasch_panels::output::columns(r) {
        match column {
            Column::Numbers(v) => d.set_item(name, v.into_pyarray(py))?,
            Column::Text(v) => d.set_item(name, v)?,
        }
    }
    Ok(d)
}
