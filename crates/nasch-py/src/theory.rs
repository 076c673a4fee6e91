//! `nasch.theory`: one theory curve, computed as a panel's theory series is.

use crate::arrays::distribution;
use crate::config::{panel, set, whole};
use crate::interrupt::interruptible;
use nasch_panels::runner;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;
use toml::{Table, Value};

/// See `nasch.theory`.
#[pyfunction]
#[pyo3(signature = (source, observable, vmax, p, density, x_max, n, length, alpha, beta))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn theory<'py>(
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
        runner::run_panel_until(
            &panel,
            &nasch_panels::progress::Silent,
            &Arc::default(),
            stop,
        )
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
