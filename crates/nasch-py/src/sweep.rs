//! `nasch.sweep`: a grid over vmax × p × c, as the sweep CSV's columns.

use crate::arrays::columns;
use crate::config::{panel, set, table, whole, Common};
use crate::interrupt::interruptible;
use crate::progress::Bar;
use nasch_panels::runner;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;
use toml::{Table, Value};

/// The first zone's axes as Python passes them: its `p`, sites and `vmax`.
type ZoneAxes = (Option<Vec<f64>>, Option<Vec<i64>>, Option<Vec<i64>>);

/// The road's axes as Python passes them: `(boundary, density, (alpha, beta))`, a ring's
/// densities or an open road's entry and exit rates.
type RoadAxes = (
    Option<String>,
    Option<Vec<f64>>,
    (Option<Vec<f64>>, Option<Vec<f64>>),
);

/// See `nasch.sweep`: the sweep CSV's columns (built in Rust from its rows) and the config's text.
#[pyfunction]
#[pyo3(signature = (model, vmax, p, p0, road, length, warmup, steps, sample_every, replicas,
    seed, initial, x_max, threads, progress, zones, zone_axes))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn sweep(
    py: Python<'_>,
    model: String,
    vmax: Option<Vec<i64>>,
    p: Option<Vec<f64>>,
    p0: Option<f64>,
    road: RoadAxes,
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
    zones: Vec<crate::config::ZoneArg>,
    zone_axes: ZoneAxes,
) -> PyResult<(Bound<'_, PyDict>, String)> {
    let asep = model == "asep";
    let (boundary, density, (alpha, beta)) = road;
    let open = boundary.as_deref() == Some("open");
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
        zones,
        lanes: None,
        lane_change: Default::default(),
        slow: Default::default(),
        boundary,
        bulk: None,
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
    // An open road's grid is drawn (in the CLI) as its phase diagram.
    let plot = open.then(|| Value::String("phase_diagram".into()));
    set(&mut figure, "plot", plot);
    root.insert("figure".into(), Value::Table(figure));
    let mut grid = Table::new();
    let list = |xs: Vec<Value>| Value::Array(xs);
    if let Some(v) = vmax.filter(|_| !asep) {
        let mut xs = Vec::new();
        for x in v {
            xs.extend(whole("vmax", Some(x))?);
        }
        grid.insert("vmax".into(), list(xs));
    }
    if let Some(q) = p.filter(|_| !asep) {
        grid.insert("p".into(), list(q.into_iter().map(Value::Float).collect()));
    }
    for (key, axis) in [("density", density), ("alpha", alpha), ("beta", beta)] {
        if let Some(xs) = axis {
            grid.insert(key.into(), list(xs.into_iter().map(Value::Float).collect()));
        }
    }
    // The first zone's axes: its p, sites and vmax.
    let (zone_p, zone_sites, zone_vmax) = zone_axes;
    if let Some(q) = zone_p {
        grid.insert(
            "zone_p".into(),
            list(q.into_iter().map(Value::Float).collect()),
        );
    }
    for (key, axis) in [("zone_sites", zone_sites), ("zone_vmax", zone_vmax)] {
        if let Some(v) = axis {
            let mut xs = Vec::new();
            for x in v {
                xs.extend(whole(key, Some(x))?);
            }
            grid.insert(key.into(), list(xs));
        }
    }
    root.insert("sweep".into(), Value::Table(grid));
    let (panel, text) = self::panel(&root, "nasch.sweep")?;
    let r = interruptible(py, threads, move |stop| {
        runner::run_panel_until(&panel, &Bar::new(progress), &Arc::default(), stop)
    })?;
    Ok((columns(py, &r)?, text))
}
