//! Figure configs: the TOML schema, its defaults, and validation into a [`Panel`].
//!
//! A config is read in two stages. `serde` + `toml` turn the text into raw structs (syntax
//! errors, unknown keys, wrong types, missing required keys), then [`Panel::from_toml`] checks
//! every value against the engine's and the theory's domains. Either stage's error is a
//! [`ConfigError`] naming the file, line, column and field and saying what is allowed.
//!
//! Defaults (every key not listed here is required):
//!
//! | key | default |
//! |---|---|
//! | `figure.title` | built from the model, `vmax` and `p` |
//! | `figure.y_scale` | `"linear"` |
//! | `figure.y_min` | `1e-5` (lower end of a log axis) |
//! | `model.kind` | `"nasch"` |
//! | `run.length` | 10000 |
//! | `run.warmup` | 10000 |
//! | `run.steps` | 100000 |
//! | `run.sample_every` | 10 |
//! | `run.replicas` | 8 |
//! | `run.seed` | 1997 |
//! | `series.source` | `"mc"` |
//! | `series.label` | `c = <density>`, plus the source and any overrides |
//! | `series.vmax`, `.p`, `.length`, `.kind`, `.warmup` | the `[model]` / `[run]` values |
//! | `series.marker` | +, □, ◇, ×, △ in series order (per source: MC and theory cycle apart) |

use nasch_core::{Model, MAX_VMAX};
use nasch_theory::{Observable, Theory};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// Largest ring a config may ask for: 5 bytes per vehicle, so a full ring of 10^9 sites takes
/// 5 GB, and one ring per thread is in memory at a time.
pub const MAX_CONFIG_LENGTH: u64 = 1_000_000_000;

/// `--quick` divides `run.steps` by this (warm-up and replicas are kept, so the data stay
/// stationary and keep their error bars; the error bars grow by about sqrt(10)).
pub const QUICK_FACTOR: u64 = 10;

/// A config that cannot be used, located in its file.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError {
    pub file: PathBuf,
    /// 1-based line and column, where the problem has a place in the file.
    pub line: Option<(usize, usize)>,
    /// The field, as a path (`series[2].density`); empty when the whole file is at fault.
    pub field: String,
    pub message: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some((line, col)) = self.line {
            write!(f, ":{line}:{col}")?;
        }
        if self.field.is_empty() {
            write!(f, ": {}", self.message)
        } else {
            write!(f, ": {}: {}", self.field, self.message)
        }
    }
}

impl std::error::Error for ConfigError {}

/// The text of a config and where it came from, for locating errors.
pub struct Source<'a> {
    pub path: &'a Path,
    pub text: &'a str,
}

impl Source<'_> {
    /// An error at byte `offset` (or nowhere in particular).
    pub fn error(
        &self,
        offset: Option<usize>,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> ConfigError {
        ConfigError {
            file: self.path.to_path_buf(),
            line: offset.map(|o| line_col(self.text, o)),
            field: field.into(),
            message: message.into(),
        }
    }

    fn at<T>(
        &self,
        v: &Spanned<T>,
        field: impl Into<String>,
        msg: impl Into<String>,
    ) -> ConfigError {
        self.error(Some(v.span().start), field, msg)
    }
}

/// 1-based line and column of byte `offset`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// The field at byte `offset` as a path like `series[2].density`, read off the text: the
/// innermost table header above it and the key on its line.
fn field_at(text: &str, offset: usize) -> String {
    let offset = offset.min(text.len());
    // Every line up to and including the one holding `offset`.
    let line_end = text[offset..].find('\n').map_or(text.len(), |i| offset + i);
    let upto = &text[..line_end];
    let mut table = String::new();
    let mut counts: Vec<(String, usize)> = Vec::new();
    let mut current = "";
    for line in upto.lines() {
        current = line;
        let t = line.trim();
        if let Some(name) = t.strip_prefix("[[").and_then(|r| r.split("]]").next()) {
            let name = name.trim().to_string();
            let n = match counts.iter_mut().find(|(k, _)| *k == name) {
                Some((_, n)) => {
                    *n += 1;
                    *n
                }
                None => {
                    counts.push((name.clone(), 0));
                    0
                }
            };
            table = format!("{name}[{n}]");
        } else if let Some(name) = t.strip_prefix('[').and_then(|r| r.split(']').next()) {
            table = name.trim().to_string();
        }
    }
    let key = current
        .split_once('=')
        .map(|(k, _)| k.trim().trim_matches('"').to_string())
        .filter(|k| !k.is_empty() && !k.starts_with('['))
        .unwrap_or_default();
    match (table.is_empty(), key.is_empty()) {
        (true, _) => key,
        (false, true) => table,
        (false, false) => format!("{table}.{key}"),
    }
}

/// serde's type names in plain words.
fn plain_types(message: &str) -> String {
    message
        .replace("expected u64", "expected a whole number >= 0")
        .replace("expected f64", "expected a number")
}

// ---------------------------------------------------------------------------------------------
// The raw schema, as serde reads it.

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawConfig {
    figure: RawFigure,
    model: Option<RawModel>,
    run: Option<RawRun>,
    #[serde(default)]
    series: Vec<Spanned<RawSeries>>,
    #[serde(default)]
    expect: Vec<Spanned<crate::checks::RawExpect>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFigure {
    id: Spanned<String>,
    title: Option<String>,
    observable: ObservableName,
    x_max: Spanned<u64>,
    y_scale: Option<YScale>,
    y_min: Option<Spanned<f64>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawModel {
    kind: Option<Kind>,
    vmax: Option<Spanned<u64>>,
    p: Option<Spanned<f64>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawRun {
    length: Option<Spanned<u64>>,
    warmup: Option<Spanned<u64>>,
    steps: Option<Spanned<u64>>,
    sample_every: Option<Spanned<u64>>,
    replicas: Option<Spanned<u64>>,
    seed: Option<u64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSeries {
    density: Spanned<f64>,
    source: Option<SourceName>,
    label: Option<Spanned<String>>,
    kind: Option<Kind>,
    vmax: Option<Spanned<u64>>,
    p: Option<Spanned<f64>>,
    length: Option<Spanned<u64>>,
    warmup: Option<u64>,
    marker: Option<Marker>,
}

/// `figure.observable`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ObservableName {
    Gap,
    JamDistance,
}

impl ObservableName {
    pub fn theory(self) -> Observable {
        match self {
            ObservableName::Gap => Observable::Gap,
            ObservableName::JamDistance => Observable::JamDistance,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            ObservableName::Gap => "gap",
            ObservableName::JamDistance => "jam_distance",
        }
    }
}

/// `figure.y_scale`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum YScale {
    Linear,
    Log,
}

/// `model.kind` / `series.kind`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    Nasch,
    Asep,
}

/// `series.source`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SourceName {
    Mc,
    MeanField,
    TwoCluster,
}

impl SourceName {
    pub fn as_str(self) -> &'static str {
        match self {
            SourceName::Mc => "mc",
            SourceName::MeanField => "mean_field",
            SourceName::TwoCluster => "two_cluster",
        }
    }

    pub fn theory(self) -> Option<Theory> {
        match self {
            SourceName::Mc => None,
            SourceName::MeanField => Some(Theory::MeanField),
            SourceName::TwoCluster => Some(Theory::TwoCluster),
        }
    }
}

/// `series.marker`: the symbols of the paper's captions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Marker {
    Plus,
    Square,
    Diamond,
    Cross,
    Triangle,
}

const MARKERS: [Marker; 5] = [
    Marker::Plus,
    Marker::Square,
    Marker::Diamond,
    Marker::Cross,
    Marker::Triangle,
];

// ---------------------------------------------------------------------------------------------
// The validated panel.

/// `[run]`, defaults filled in.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunConfig {
    pub length: u64,
    pub warmup: u64,
    pub steps: u64,
    pub sample_every: u64,
    pub replicas: u64,
    pub seed: u64,
}

/// One curve of a panel, every parameter resolved.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Series {
    pub label: String,
    pub source: SourceName,
    pub kind: Kind,
    pub vmax: u32,
    /// `None` for the ASEP.
    pub p: Option<f64>,
    /// Density asked for in the config.
    pub density_requested: f64,
    /// Density used: `N/L` for Monte Carlo (`N = round(c·L)`), the requested one for theory.
    pub density: f64,
    /// Ring length `L` and vehicles `N`; `None` for theory (infinite ring).
    pub length: Option<u64>,
    pub vehicles: Option<u64>,
    /// Warm-up steps of this series (Monte Carlo only; `run.warmup` unless overridden).
    pub warmup: u64,
    pub marker: Marker,
    /// 1-based line of the `[[series]]` header, for messages.
    #[serde(skip)]
    pub line: usize,
}

impl Series {
    /// The engine's model for this series.
    pub fn model(&self) -> Model {
        match self.kind {
            Kind::Nasch => Model::Nasch {
                vmax: self.vmax,
                p: self.p.unwrap_or(0.0),
            },
            Kind::Asep => Model::Asep,
        }
    }

    pub fn is_mc(&self) -> bool {
        self.source == SourceName::Mc
    }
}

/// A validated figure panel: everything needed to run, write, plot and check it.
#[derive(Clone, Debug, Serialize)]
pub struct Panel {
    pub id: String,
    pub title: String,
    pub observable: ObservableName,
    pub x_max: u64,
    pub y_scale: YScale,
    pub y_min: f64,
    pub model_kind: Kind,
    pub run: RunConfig,
    pub series: Vec<Series>,
    pub expect: Vec<crate::checks::Expectation>,
    /// The config file.
    #[serde(skip)]
    pub path: PathBuf,
    /// Whether `--quick` reduced `run.steps`.
    pub quick: bool,
}

impl Panel {
    /// Reads and validates a config file.
    pub fn load(path: &Path) -> Result<Panel, ConfigError> {
        let err = |message: String| ConfigError {
            file: path.to_path_buf(),
            line: None,
            field: String::new(),
            message,
        };
        if path.is_dir() {
            return Err(err("is a directory, not a config file".into()));
        }
        let bytes = std::fs::read(path).map_err(|e| err(format!("cannot read: {e}")))?;
        let text = String::from_utf8(bytes).map_err(|e| {
            err(format!(
                "not UTF-8 text (invalid byte at offset {}); TOML files must be UTF-8",
                e.utf8_error().valid_up_to()
            ))
        })?;
        Panel::from_toml(path, &text)
    }

    /// Parses and validates config text; `path` is used in messages only.
    pub fn from_toml(path: &Path, text: &str) -> Result<Panel, ConfigError> {
        let src = Source { path, text };
        let raw: RawConfig = toml::from_str(text).map_err(|e| {
            let offset = e.span().map(|s| s.start);
            let field = offset.map(|o| field_at(text, o)).unwrap_or_default();
            src.error(offset, field, plain_types(e.message().trim()))
        })?;
        Panel::validate(&src, raw)
    }

    fn validate(src: &Source, raw: RawConfig) -> Result<Panel, ConfigError> {
        let f = &raw.figure;
        let id = f.id.get_ref().clone();
        if id.is_empty()
            || !id
                .chars()
                .all(|ch| ch.is_ascii_alphanumeric() || ch == '_' || ch == '-')
        {
            return Err(src.at(
                &f.id,
                "figure.id",
                format!("\"{id}\" is not a usable file name: use letters, digits, '_' and '-'"),
            ));
        }
        let model = raw.model.unwrap_or_default();
        let run_raw = raw.run.unwrap_or_default();
        let kind = model.kind.unwrap_or(Kind::Nasch);

        let positive =
            |v: &Option<Spanned<u64>>, name: &str, default: u64| -> Result<u64, ConfigError> {
                match v {
                    None => Ok(default),
                    Some(s) if *s.get_ref() == 0 => {
                        Err(src.at(s, format!("run.{name}"), "must be at least 1"))
                    }
                    Some(s) => Ok(*s.get_ref()),
                }
            };
        let run = RunConfig {
            length: positive(&run_raw.length, "length", 10_000)?,
            warmup: run_raw.warmup.as_ref().map_or(10_000, |s| *s.get_ref()),
            steps: positive(&run_raw.steps, "steps", 100_000)?,
            sample_every: positive(&run_raw.sample_every, "sample_every", 10)?,
            replicas: positive(&run_raw.replicas, "replicas", 8)?,
            seed: run_raw.seed.unwrap_or(1997),
        };
        if run.replicas < 2 {
            return Err(src.at(
                run_raw.replicas.as_ref().expect("1 is not the default"),
                "run.replicas",
                "at least 2 replicas are needed: error bars are estimated from them",
            ));
        }
        if run.replicas > u32::MAX as u64 {
            return Err(src.at(
                run_raw.replicas.as_ref().expect("not the default"),
                "run.replicas",
                format!("at most {} replicas (one random stream each)", u32::MAX),
            ));
        }
        if run.steps < run.sample_every {
            let at = run_raw.steps.as_ref().or(run_raw.sample_every.as_ref());
            return Err(src.error(
                at.map(|s| s.span().start),
                "run.steps",
                format!(
                    "steps ({}) must be at least sample_every ({}) so that there is a sample",
                    run.steps, run.sample_every
                ),
            ));
        }
        let too_long = |w: u64| w.checked_add(run.steps).is_none();
        if too_long(run.warmup) {
            return Err(src.error(
                run_raw.warmup.as_ref().map(|s| s.span().start),
                "run.warmup",
                "warmup + steps must fit in 64 bits",
            ));
        }
        if let Some((i, s)) = raw
            .series
            .iter()
            .enumerate()
            .find(|(_, s)| s.get_ref().warmup.is_some_and(too_long))
        {
            return Err(src.at(
                s,
                format!("series[{i}].warmup"),
                "warmup + steps must fit in 64 bits",
            ));
        }
        let check_vmax = |v: &Spanned<u64>, field: &str| -> Result<u32, ConfigError> {
            let x = *v.get_ref();
            if x == 0 || x > MAX_VMAX as u64 {
                Err(src.at(
                    v,
                    field,
                    format!("vmax must be between 1 and {MAX_VMAX}, got {x}"),
                ))
            } else {
                Ok(x as u32)
            }
        };
        let check_p = |v: &Spanned<f64>, field: &str| -> Result<f64, ConfigError> {
            let x = *v.get_ref();
            if (0.0..=1.0).contains(&x) {
                Ok(x)
            } else {
                Err(src.at(v, field, format!("p must be a number in [0, 1], got {x}")))
            }
        };
        let check_length = |v: &Spanned<u64>, field: &str| -> Result<u64, ConfigError> {
            let x = *v.get_ref();
            if x == 0 || x > MAX_CONFIG_LENGTH {
                Err(src.at(
                    v,
                    field,
                    format!(
                        "ring length must be between 1 and {MAX_CONFIG_LENGTH} sites \
                         (5 bytes per vehicle, one ring per thread in memory), got {x}"
                    ),
                ))
            } else {
                Ok(x)
            }
        };
        if let Some(l) = &run_raw.length {
            check_length(l, "run.length")?;
        }
        let model_vmax = model
            .vmax
            .as_ref()
            .map(|v| check_vmax(v, "model.vmax"))
            .transpose()?;
        let model_p = model
            .p
            .as_ref()
            .map(|v| check_p(v, "model.p"))
            .transpose()?;
        if kind == Kind::Asep {
            if let Some(v) = &model.vmax {
                return Err(src.at(
                    v,
                    "model.vmax",
                    "the ASEP has no vmax (its speeds are 0 or 1); remove the key",
                ));
            }
            if let Some(v) = &model.p {
                return Err(src.at(
                    v,
                    "model.p",
                    "the ASEP has no braking probability; remove the key",
                ));
            }
        }

        if raw.series.is_empty() {
            return Err(src.error(
                None,
                "series",
                "no [[series]]: a panel needs at least one curve (a [[series]] table with a density)",
            ));
        }
        let mut series = Vec::new();
        let (mut mc_markers, mut theory_markers) = (0, 0);
        for (i, s) in raw.series.iter().enumerate() {
            let field = |k: &str| format!("series[{i}].{k}");
            let line = line_col(src.text, s.span().start).0;
            let s_ref = s.get_ref();
            let source = s_ref.source.unwrap_or(SourceName::Mc);
            let kind = s_ref.kind.unwrap_or(kind);
            let c = *s_ref.density.get_ref();
            let density_ok = if source == SourceName::Mc {
                c > 0.0 && c <= 1.0
            } else {
                c > 0.0 && c < 1.0
            };
            if !density_ok {
                let allowed = if source == SourceName::Mc {
                    "0 < c <= 1"
                } else {
                    "0 < c < 1 for a theory curve"
                };
                return Err(src.at(
                    &s_ref.density,
                    field("density"),
                    format!("density must be in {allowed}, got {c}"),
                ));
            }
            let vmax = match (&s_ref.vmax, kind) {
                (Some(v), Kind::Asep) => {
                    return Err(src.at(v, field("vmax"), "the ASEP has no vmax; remove the key"))
                }
                (Some(v), Kind::Nasch) => check_vmax(v, &field("vmax"))?,
                (None, Kind::Asep) => 1,
                (None, Kind::Nasch) => match model_vmax {
                    Some(v) => v,
                    None if source == SourceName::MeanField => 1,
                    None => {
                        return Err(src.at(
                            s,
                            field("vmax"),
                            "no vmax: set model.vmax or series.vmax (1 to 255)",
                        ))
                    }
                },
            };
            let p = match (&s_ref.p, kind) {
                (Some(v), Kind::Asep) => {
                    return Err(src.at(
                        v,
                        field("p"),
                        "the ASEP has no braking probability; remove the key",
                    ))
                }
                (Some(v), Kind::Nasch) => Some(check_p(v, &field("p"))?),
                (None, Kind::Asep) => None,
                (None, Kind::Nasch) => match model_p {
                    Some(p) => Some(p),
                    None if source == SourceName::MeanField => None,
                    None => {
                        return Err(src.at(
                            s,
                            field("p"),
                            "no braking probability: set model.p or series.p (0 to 1)",
                        ))
                    }
                },
            };
            let (length, vehicles, density) = if source == SourceName::Mc {
                let l = match &s_ref.length {
                    Some(v) => check_length(v, &field("length"))?,
                    None => run.length,
                };
                let n = (c * l as f64).round() as u64;
                if n == 0 {
                    return Err(src.at(
                        &s_ref.density,
                        field("density"),
                        format!("c = {c} puts N = round(c·L) = 0 vehicles on a ring of L = {l} sites; the smallest density is 1/L = {}", 1.0 / l as f64),
                    ));
                }
                let n = n.min(l);
                if *f.x_max.get_ref() > l - 1 {
                    return Err(src.at(
                        &f.x_max,
                        "figure.x_max",
                        format!(
                            "x_max = {} is larger than any gap or distance on series[{i}]'s ring of L = {l} sites (at most L − 1 = {})",
                            f.x_max.get_ref(),
                            l - 1
                        ),
                    ));
                }
                (Some(l), Some(n), n as f64 / l as f64)
            } else {
                if let Some(v) = &s_ref.length {
                    return Err(src.at(
                        v,
                        field("length"),
                        "a theory curve is for an infinite ring; remove the key",
                    ));
                }
                (None, None, c)
            };
            if let Some(theory) = source.theory() {
                if theory == Theory::TwoCluster && kind != Kind::Nasch {
                    return Err(src.at(s, field("source"), "the 2-cluster results are for the NaSch model (kind = \"nasch\") with vmax = 1"));
                }
                let obs = f.observable.theory();
                nasch_theory::distribution(theory, obs, vmax, c, p.unwrap_or(0.5), 0).map_err(|e| {
                    let why = match (theory, e.parameter) {
                        (Theory::TwoCluster, "vmax") => format!(
                            "source = \"two_cluster\" needs vmax = 1, but this series has vmax = {vmax}: the 2-cluster results (Eqs. 12, 49-50) hold for vmax = 1 only"
                        ),
                        (Theory::MeanField, "observable") => {
                            "source = \"mean_field\" is a gap distribution (Eq. 2); it needs figure.observable = \"gap\"".to_string()
                        }
                        _ => e.to_string(),
                    };
                    src.at(s, field("source"), why)
                })?;
            }
            let marker = s_ref.marker.unwrap_or_else(|| {
                let k = if source == SourceName::Mc {
                    &mut mc_markers
                } else {
                    &mut theory_markers
                };
                *k += 1;
                MARKERS[(*k - 1) % MARKERS.len()]
            });
            let label = match &s_ref.label {
                Some(l) => l.get_ref().clone(),
                None => {
                    let mut label = format!("c = {c}");
                    let mut extra = Vec::new();
                    match source {
                        SourceName::Mc
                            if kind == Kind::Asep
                                && raw.series.iter().any(|t| {
                                    t.get_ref().source.unwrap_or(SourceName::Mc) != SourceName::Mc
                                }) =>
                        {
                            extra.push("ASEP MC".to_string())
                        }
                        SourceName::Mc => {}
                        SourceName::MeanField => extra.push("mean field".into()),
                        SourceName::TwoCluster => extra.push("2-cluster".into()),
                    }
                    if s_ref.kind.is_some() && kind != Kind::Asep {
                        extra.push(format!("{kind:?}"));
                    }
                    if s_ref.vmax.is_some() {
                        extra.push(format!("vmax = {vmax}"));
                    }
                    if let (Some(_), Some(p)) = (&s_ref.p, p) {
                        extra.push(format!("p = {p}"));
                    }
                    if let Some(l) = &s_ref.length {
                        extra.push(format!("L = {}", l.get_ref()));
                    }
                    if !extra.is_empty() {
                        label = format!("{label} ({})", extra.join(", "));
                    }
                    label
                }
            };
            if let Some(j) = series.iter().position(|t: &Series| t.label == label) {
                let at = s_ref
                    .label
                    .as_ref()
                    .map_or(s.span().start, |l| l.span().start);
                return Err(src.error(
                    Some(at),
                    field("label"),
                    format!("two series have the label \"{label}\" (series[{j}] and series[{i}]); give one a different `label`"),
                ));
            }
            series.push(Series {
                label,
                source,
                kind,
                vmax,
                p,
                density_requested: c,
                density,
                length,
                vehicles,
                warmup: s_ref.warmup.unwrap_or(run.warmup),
                marker,
                line,
            });
        }

        let y_scale = f.y_scale.unwrap_or(YScale::Linear);
        let y_min = match &f.y_min {
            None => 1e-5,
            Some(v) if *v.get_ref() > 0.0 && *v.get_ref() < 1.0 => *v.get_ref(),
            Some(v) => {
                return Err(src.at(
                    v,
                    "figure.y_min",
                    format!("y_min must be in (0, 1), got {}", v.get_ref()),
                ))
            }
        };
        let title = f
            .title
            .clone()
            .unwrap_or_else(|| default_title(f.observable, kind, model_vmax, model_p));
        let mut panel = Panel {
            id,
            title,
            observable: f.observable,
            x_max: *f.x_max.get_ref(),
            y_scale,
            y_min,
            model_kind: kind,
            run,
            series,
            expect: Vec::new(),
            path: src.path.to_path_buf(),
            quick: false,
        };
        panel.expect = crate::checks::parse_expectations(src, &raw.expect, &panel)?;
        Ok(panel)
    }

    /// The panel at `--quick` statistics: `steps / QUICK_FACTOR`, at least one sample.
    pub fn quick(mut self) -> Panel {
        self.run.steps = (self.run.steps / QUICK_FACTOR).max(self.run.sample_every);
        self.quick = true;
        self
    }

    /// Number of distinct x values written and plotted, `0..=x_max`.
    pub fn bins(&self) -> usize {
        self.x_max as usize + 1
    }
}

fn default_title(obs: ObservableName, kind: Kind, vmax: Option<u32>, p: Option<f64>) -> String {
    let what = match obs {
        ObservableName::Gap => "Distance-headway distribution",
        ObservableName::JamDistance => "Distance between jams",
    };
    match kind {
        Kind::Asep => format!("{what}, ASEP"),
        Kind::Nasch => {
            let mut t = format!("{what}, NS model");
            if let Some(v) = vmax {
                t += &format!(", vmax = {v}");
            }
            if let Some(p) = p {
                t += &format!(", p = {p}");
            }
            t
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_paths_are_read_off_the_text() {
        let t = "[figure]\nid = \"a\"\n[[series]]\ndensity = 0.1\n[[series]]\ndensity = 2\n";
        let o = t.rfind('2').unwrap();
        assert_eq!(field_at(t, o), "series[1].density");
        assert_eq!(line_col(t, o), (6, 11));
        assert_eq!(field_at(t, t.find("\"a\"").unwrap()), "figure.id");
        assert_eq!(field_at(t, 0), "figure");
        assert_eq!(field_at(t, t.rfind("[[").unwrap()), "series[1]");
    }
}
