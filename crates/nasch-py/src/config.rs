//! The config a user would write, built from keyword arguments: TOML tables for `[figure]`,
//! `[model]`, `[run]` and `[[series]]`, validated as a panel, its errors as `ValueError`s
//! naming the Python parameter.

use nasch_panels::config::{ConfigError, Panel};
use nasch_panels::Error;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::path::Path;
use toml::{Table, Value};

/// The Python parameter a config field stands for (`series[0].density` → `density`,
/// `model.kind` → `model`, `zone[1].p` → `zones[1].p`).
fn parameter(field: &str) -> String {
    if let Some(rest) = field.strip_prefix("zone[") {
        return format!("zones[{rest}");
    }
    if let Some(rest) = field.strip_prefix("window[") {
        return format!("windows[{rest}");
    }
    if let Some(rest) = field.strip_prefix("observe.") {
        return format!("bulk.{rest}");
    }
    let last = field.rsplit('.').next().unwrap_or(field);
    match last {
        "kind" => "model",
        "p_change" => "lane_change.p_change",
        "lane_rule" => "lane_change.rule",
        "lane_ahead" => "lane_change.ahead",
        "look_back" => "lane_change.look_back",
        "pass_on_right" => "lane_change.pass_on_right",
        "" => "config",
        _ => last,
    }
    .to_string()
}

/// A config error as Python sees it from a keyword call: `ValueError("density: …")`.
fn argument_error(e: &ConfigError) -> PyErr {
    PyValueError::new_err(format!("{}: {}", parameter(&e.field), e.message))
}

/// One zone as Python passes it: `(first_site, sites, p, vmax)`.
pub(crate) type ZoneArg = (i64, i64, Option<f64>, Option<i64>);

/// The lane change as Python passes it: `(p_change, rule, ahead, look_back, pass_on_right)`.
pub(crate) type LaneArg = (
    Option<f64>,
    Option<String>,
    Option<String>,
    Option<i64>,
    Option<bool>,
);

/// Slow vehicles as Python passes them: `(slow_fraction, slow_vmax, slow_p)`.
pub(crate) type SlowArg = (Option<f64>, Option<i64>, Option<f64>);

/// One window as Python passes it: `(name, first_site, sites, detector)`.
pub(crate) type WindowArg = (String, i64, i64, Option<i64>);

/// Adds `windows` to config `root` as `[[window]]` tables.
pub(crate) fn add_windows(root: &mut Table, windows: &[WindowArg]) -> PyResult<()> {
    let mut tables = Vec::new();
    for (i, (name, first_site, sites, detector)) in windows.iter().enumerate() {
        let key = |k: &str| format!("windows[{i}].{k}");
        let mut w = Table::new();
        w.insert("name".into(), Value::String(name.clone()));
        set(
            &mut w,
            "first_site",
            whole(&key("first_site"), Some(*first_site))?,
        );
        set(&mut w, "sites", whole(&key("sites"), Some(*sites))?);
        set(&mut w, "detector", whole(&key("detector"), *detector)?);
        tables.push(Value::Table(w));
    }
    if !tables.is_empty() {
        root.insert("window".into(), Value::Array(tables));
    }
    Ok(())
}

/// A config file's error: file, line and field, as the CLI prints it.
pub(crate) fn file_error(e: &ConfigError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

pub(crate) fn run_error(e: Error) -> PyErr {
    match e {
        Error::Config(c) => file_error(&c),
        Error::Usage(m) | Error::Input(m) => PyValueError::new_err(m),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

/// A whole number for the config, refused if negative.
pub(crate) fn whole(name: &str, v: Option<i64>) -> PyResult<Option<Value>> {
    match v {
        Some(x) if x < 0 => Err(PyValueError::new_err(format!(
            "{name}: must be a whole number >= 0, got {x}"
        ))),
        Some(x) => Ok(Some(Value::Integer(x))),
        None => Ok(None),
    }
}

pub(crate) fn set(t: &mut Table, key: &str, v: Option<Value>) {
    if let Some(v) = v {
        t.insert(key.to_string(), v);
    }
}

pub(crate) fn table(t: &mut Table, key: &str) -> Table {
    match t.remove(key) {
        Some(Value::Table(x)) => x,
        _ => Table::new(),
    }
}

/// The model and run keys shared by every call: `[model]` and `[run]` of a config.
#[derive(Clone)]
pub(crate) struct Common {
    pub(crate) model: String,
    pub(crate) vmax: Option<i64>,
    pub(crate) p: Option<f64>,
    pub(crate) p0: Option<f64>,
    pub(crate) length: Option<i64>,
    pub(crate) warmup: Option<i64>,
    pub(crate) steps: Option<i64>,
    pub(crate) sample_every: Option<i64>,
    pub(crate) replicas: Option<i64>,
    pub(crate) seed: Option<i64>,
    pub(crate) initial: Option<String>,
    /// `[[zone]]` tables.
    pub(crate) zones: Vec<ZoneArg>,
    /// Lanes (`None`: one) and the lane change.
    pub(crate) lanes: Option<i64>,
    pub(crate) lane_change: LaneArg,
    /// Slow vehicles (`None` fraction: one kind).
    pub(crate) slow: SlowArg,
    /// `"ring"` or `"open"` (`None`: a ring).
    pub(crate) boundary: Option<String>,
    /// An open road's bulk window, `(first_site, sites)` (`None`: the middle half).
    pub(crate) bulk: Option<(i64, i64)>,
}

impl Common {
    /// The config with `[figure]` id and observable, `[model]`, `[run]`.
    pub(crate) fn config(&self, observable: &str) -> PyResult<Table> {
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
        set(&mut model, "lanes", whole("lanes", self.lanes)?);
        let (p_change, rule, ahead, look_back, pass_on_right) = &self.lane_change;
        set(
            &mut model,
            "pass_on_right",
            pass_on_right.map(Value::Boolean),
        );
        set(&mut model, "p_change", p_change.map(Value::Float));
        set(&mut model, "lane_rule", rule.clone().map(Value::String));
        set(&mut model, "lane_ahead", ahead.clone().map(Value::String));
        let look_back = whole("lane_change.look_back", *look_back)?;
        set(&mut model, "look_back", look_back);
        let (fraction, slow_vmax, slow_p) = self.slow;
        set(&mut model, "slow_fraction", fraction.map(Value::Float));
        set(&mut model, "slow_vmax", whole("slow_vmax", slow_vmax)?);
        set(&mut model, "slow_p", slow_p.map(Value::Float));
        set(
            &mut model,
            "boundary",
            self.boundary.clone().map(Value::String),
        );
        root.insert("model".into(), Value::Table(model));
        if let Some((first_site, sites)) = self.bulk {
            let mut observe = Table::new();
            let first_site = whole("bulk.first_site", Some(first_site))?;
            set(&mut observe, "first_site", first_site);
            set(&mut observe, "sites", whole("bulk.sites", Some(sites))?);
            root.insert("observe".into(), Value::Table(observe));
        }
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
        let mut zones = Vec::new();
        for (i, &(first_site, sites, p, vmax)) in self.zones.iter().enumerate() {
            let name = |key: &str| format!("zones[{i}].{key}");
            let mut z = Table::new();
            set(
                &mut z,
                "first_site",
                whole(&name("first_site"), Some(first_site))?,
            );
            set(&mut z, "sites", whole(&name("sites"), Some(sites))?);
            set(&mut z, "p", p.map(Value::Float));
            set(&mut z, "vmax", whole(&name("vmax"), vmax)?);
            zones.push(Value::Table(z));
        }
        if !zones.is_empty() {
            root.insert("zone".into(), Value::Array(zones));
        }
        Ok(root)
    }
}

/// Validates config `root` as a panel (errors as `ValueError`s naming the parameter).
pub(crate) fn panel(root: &Table, name: &str) -> PyResult<(Panel, String)> {
    let text = toml::to_string(root)
        .map_err(|e| PyValueError::new_err(format!("cannot write the config: {e}")))?;
    let panel = Panel::from_toml(Path::new(name), &text).map_err(|e| argument_error(&e))?;
    Ok((panel, text))
}
