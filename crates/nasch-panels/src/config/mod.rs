//! Figure configs: the TOML schema, its defaults, and validation into a [`Panel`].
//!
//! A config is read in two stages. `serde` + `toml` turn the text into the raw schema
//! ([`raw`]: syntax errors, unknown keys, wrong types, missing required keys), then validation,
//! one module per section ([`run`] for `[model]` and `[run]`, [`series`], [`sweep`], [`title`],
//! [`expect`]),
//! checks every value against the engine's and the theory's domains. Either stage's error is a
//! [`ConfigError`] naming the file, line, column and field and saying what is allowed.
//!
//! Defaults (every key not listed here is required):
//!
//! | key | default |
//! |---|---|
//! | `figure.title` | built from the observable, model, `vmax` and `p` (see [`title`]) |
//! | `figure.y_scale` | `"linear"` |
//! | `figure.y_min` | `1e-5` (lower end of a log axis) |
//! | `figure.layout` | `"single"` (or `"facets"`: one facet per density, shared axes) |
//! | `figure.legend` | `"upper_right"` (or `upper_left`, `upper_middle`, `middle_left`, `middle_right`, `lower_left`, `lower_middle`, `lower_right`) |
//! | `model.kind` | `"nasch"` |
//! | `run.length` | 10000 |
//! | `run.warmup` | 10000 |
//! | `run.steps` | 100000 |
//! | `run.sample_every` | 10 |
//! | `run.replicas` | 8 |
//! | `run.seed` | 1997 |
//! | `run.detectors` (time headways only) | one on every bond of the ring (`L`); must divide `L` |
//! | `series.source` | `"mc"` |
//! | `series.label` | `c = <density>`, plus the overrides and the source (see [`title`]) |
//! | `series.vmax`, `.p`, `.length`, `.kind`, `.warmup`, `.steps` | the `[model]` / `[run]` values |
//! | `series.marker` | +, □, ◇, ×, △ in series order (per source: MC and theory cycle apart) |
//! | `figure.plot` (sweeps only) | `"fundamental_diagram"` (or `"coexistence"`) |
//! | `figure.fit_half_width` (sweeps only) | 2 grid points either side of the largest flux |
//! | `figure.zoom` (fundamental diagrams only) | none; a density `0 < zoom <` the grid's largest adds a chart of `c ≤ zoom` below the whole range |
//! | `sweep.vmax`, `.p`, `.kind`, `.length`, `.warmup`, `.steps` | the `[model]` / `[run]` values |
//!
//! `[[zone]]` tables give the road stretches with their own `p` and/or `vmax` ([`ZoneSpec`]).
//!
//! A panel has either `[[series]]` (distributions, one curve each) or a sweep: `[sweep]` or
//! several `[[sweep]]` tables whose grids over `vmax × p × density` are concatenated, one Monte
//! Carlo series per grid point ([`sweep`]). A sweep needs `figure.observable = "gap"`: each point
//! records the peaks of its gap distribution in `0..=x_max`.
mod curve;
mod expect;
mod kinds;
mod lanes;
pub mod memory;
#[macro_use]
mod names;
pub mod models;
mod raw;
mod run;
mod series;
pub mod sources;
mod space_time;
mod span;
pub mod sweep;
pub mod title;
mod windows;
mod zones;

pub use curve::{theory_label, McRun, TheoryCurve};
pub use expect::{Bound, Claim, Expectation, AGREE_SIGMAS, PEAK_SIGMAS};
pub use kinds::SlowSpec;
pub use lanes::LaneSpec;
pub use models::{ModelInfo, ModelKind, ModelSpec};
pub use names::{
    AheadName, BoundaryName, InitialName, LaneRuleName, Layout, LegendPosition, Marker,
    ObservableName, Regime, SweepPlot, YScale,
};
pub use sources::{Source, SourceInfo, TheoryName};
pub use space_time::{Window, MAX_DIAGRAMS};
pub use span::{ConfigError, ConfigText};
pub use sweep::{Grid, Sweep};
pub use windows::WindowSpec;
pub use zones::{ZoneChange, ZoneSpec};

use serde::Serialize;
use std::path::{Path, PathBuf};

/// Largest ring a config may ask for: 5 bytes per vehicle, so a full ring of 10^9 sites takes
/// 5 GB, and one ring per thread is in memory at a time.
pub const MAX_CONFIG_LENGTH: u64 = 1_000_000_000;

/// `--quick` divides `run.steps` by this (warm-up and replicas are kept, so the data stay
/// stationary and keep their error bars; the error bars grow by about sqrt(10)).
pub const QUICK_FACTOR: u64 = 10;

/// `[run]`, defaults filled in.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunConfig {
    /// `run.length`: sites of each ring.
    pub length: u64,
    /// `run.warmup`: steps before measuring.
    pub warmup: u64,
    /// `run.steps`: steps measured.
    pub steps: u64,
    /// `run.sample_every`: steps between samples.
    pub sample_every: u64,
    /// `run.replicas`: independent runs per series.
    pub replicas: u64,
    /// `run.seed`: the seed of every unit's stream.
    pub seed: u64,
    /// Time-headway detectors per ring (`None`: one on every bond).
    pub detectors: Option<u64>,
}

/// Where a series' numbers come from.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SeriesSource {
    /// A run of the engine.
    MonteCarlo(McRun),
    /// A theory curve.
    Theory(TheoryCurve),
}

/// The model a series is for, as its CSV rows write it and as a theory is asked for it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelColumns {
    /// The model.
    pub kind: ModelKind,
    /// Largest speed (1 for the ASEP).
    pub vmax: u32,
    /// Braking probability, where the model has one.
    pub p: Option<f64>,
}

impl ModelColumns {
    /// The columns of a fully specified model.
    pub fn of(m: ModelSpec) -> ModelColumns {
        ModelColumns {
            kind: m.kind(),
            vmax: m.vmax(),
            p: m.p(),
        }
    }
}

impl SeriesSource {
    /// The model of a run, or the model a theory curve stands for.
    pub fn model_columns(&self) -> ModelColumns {
        match self {
            SeriesSource::MonteCarlo(m) => ModelColumns::of(m.model),
            SeriesSource::Theory(t) => ModelColumns {
                kind: t.model,
                vmax: t.vmax,
                p: t.p,
            },
        }
    }

    /// An open road's `(alpha, beta)` (`None` on a ring).
    pub fn open(&self) -> Option<(f64, f64)> {
        match self {
            SeriesSource::MonteCarlo(m) => m.open.map(|o| (o.alpha, o.beta)),
            SeriesSource::Theory(t) => t.open,
        }
    }

    /// `(p0, initial)` of a run: the slow-to-start braking at rest (`None` unless the model is
    /// VDR) and the initial state; a theory curve has neither (`None`, random).
    pub fn start_columns(&self) -> (Option<f64>, InitialName) {
        match self {
            SeriesSource::MonteCarlo(m) => (m.model.p0(), m.initial),
            SeriesSource::Theory(_) => (None, InitialName::Random),
        }
    }
}

/// One curve of a panel, every parameter resolved.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Series {
    /// The legend label.
    pub label: String,
    /// Density asked for in the config (the realised one is [`Series::density`]).
    pub density_requested: f64,
    /// Where the numbers come from.
    pub source: SeriesSource,
    /// The Monte Carlo symbol.
    pub marker: Marker,
    /// 1-based line of the `[[series]]` header, for messages.
    #[serde(skip)]
    pub line: usize,
}

impl Series {
    /// The Monte Carlo run, if this is a Monte Carlo series.
    pub fn mc(&self) -> Option<&McRun> {
        match &self.source {
            SeriesSource::MonteCarlo(m) => Some(m),
            SeriesSource::Theory(_) => None,
        }
    }

    /// Whether the series is Monte Carlo.
    pub fn is_mc(&self) -> bool {
        self.mc().is_some()
    }

    /// Whether `other` is at this series' requested density, model and road: a Monte Carlo
    /// series and the theory curve it is compared with.
    pub fn same_point(&self, other: &Series) -> bool {
        self.density_requested == other.density_requested
            && self.model_columns() == other.model_columns()
            && self.source.open() == other.source.open()
    }

    /// Density used: `N/L` for Monte Carlo (`N = round(c·L)`), the requested one for theory.
    pub fn density(&self) -> f64 {
        match &self.source {
            SeriesSource::MonteCarlo(m) => m.density(),
            SeriesSource::Theory(t) => t.density,
        }
    }

    /// Ring length: a Monte Carlo run's, or an `exact_ring` curve's (`None`: infinite ring).
    pub fn length(&self) -> Option<u64> {
        match &self.source {
            SeriesSource::MonteCarlo(m) => Some(m.length),
            SeriesSource::Theory(t) => t.length,
        }
    }

    /// Vehicles on the ring (`None`: infinite ring).
    pub fn vehicles(&self) -> Option<u64> {
        match &self.source {
            SeriesSource::MonteCarlo(m) => Some(m.vehicles),
            SeriesSource::Theory(t) => t.vehicles,
        }
    }

    /// The model the series is for, as written in the CSV.
    pub fn model_columns(&self) -> ModelColumns {
        self.source.model_columns()
    }

    /// `"mc"` or the theory's config name.
    pub fn source_name(&self) -> &'static str {
        match &self.source {
            SeriesSource::MonteCarlo(_) => Source::Mc.as_str(),
            SeriesSource::Theory(t) => t.theory.as_str(),
        }
    }
}

/// What a panel shows, which decides how it is run, written and drawn. A new kind of panel is a
/// new variant; every place that treats kinds differently matches on this enum.
#[derive(Clone, Debug)]
pub enum PanelKind {
    /// One distribution of the panel's observable per series (or an open road's density
    /// profile).
    Distributions,
    /// A grid of points reduced to flux maxima, peak counts and regimes (its series are the
    /// grid points, then its theory lines).
    Sweep(Sweep),
    /// A space-time diagram of a window of sites × steps per series
    /// (`figure.observable = "space_time"`).
    SpaceTime(Window),
}

impl PanelKind {
    /// A sweep panel's plot and grids.
    pub fn sweep(&self) -> Option<&Sweep> {
        match self {
            PanelKind::Sweep(s) => Some(s),
            PanelKind::Distributions | PanelKind::SpaceTime(_) => None,
        }
    }
}

// The JSON of a panel (its fingerprint and the `config` of every JSON output) keeps one key per
// kind with data, `null` for the others, as a reader of older outputs expects.
impl Serialize for PanelKind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(2))?;
        m.serialize_entry("sweep", &self.sweep())?;
        let window = match self {
            PanelKind::SpaceTime(w) => Some(w),
            PanelKind::Distributions | PanelKind::Sweep(_) => None,
        };
        m.serialize_entry("space_time", &window)?;
        m.end()
    }
}

/// A validated figure panel: everything needed to run, write, plot and check it.
#[derive(Clone, Debug, Serialize)]
pub struct Panel {
    /// `figure.id`: the name of its files.
    pub id: String,
    /// The title drawn over it.
    pub title: String,
    /// What it measures.
    pub observable: ObservableName,
    /// The largest `x` written and drawn.
    pub x_max: u64,
    /// Linear or logarithmic y axis.
    pub y_scale: YScale,
    /// The bottom of a logarithmic y axis.
    pub y_min: f64,
    /// Where the legend goes.
    pub legend: LegendPosition,
    /// One chart, or one facet per density.
    pub layout: Layout,
    /// The run lengths, replicas and seed.
    pub run: RunConfig,
    /// The curves, in config order.
    pub series: Vec<Series>,
    /// What the panel shows: distributions, a sweep or space-time diagrams.
    #[serde(flatten)]
    pub kind: PanelKind,
    /// `[[zone]]`: the road's stretches with their own `p` and/or `vmax`, for every Monte Carlo
    /// series (left out of the JSON when there are none, so other panels keep their
    /// fingerprints).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub zones: Vec<ZoneSpec>,
    /// `[[window]]`: stretches of the ring observed on their own (left out of the JSON when
    /// there are none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub windows: Vec<WindowSpec>,
    /// The claims to check.
    pub expect: Vec<Expectation>,
    /// The config file, and its text (shard files carry it, so that a merge rebuilds the panel).
    #[serde(skip)]
    pub path: PathBuf,
    #[serde(skip)]
    /// The config's text.
    pub text: String,
    /// Whether `--quick` reduced `run.steps`.
    pub quick: bool,
    /// Whether the rings record their site profile whatever the observable (`nasch.simulate`
    /// returns profiles beside distributions from the same runs); not part of a config.
    #[serde(skip)]
    pub record_profile: bool,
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
        let src = ConfigText { path, text };
        let raw: raw::RawConfig = toml::from_str(text).map_err(|e| src.parse_error(&e))?;
        let f = &raw.figure;
        let id = run::figure_id(&src, &f.id)?;
        let (defaults, run) = run::model_and_run(&src, &raw)?;
        let (mut series, grids) = series::all(&src, &raw, &defaults)?;
        let sweep = sweep::sweep_spec(&src, &raw, grids)?;
        let window = space_time::window(&src, &raw, &series)?;
        let kind = match (sweep, window) {
            (Some(s), _) => PanelKind::Sweep(s),
            (None, Some(w)) => PanelKind::SpaceTime(w),
            (None, None) => PanelKind::Distributions,
        };
        let (zones, windows) = road(&src, &raw, &mut series, &kind, run.length)?;
        let x_max = x_max(&src, &raw, &kind, &series)?;
        if let Some(o) = &raw.observe {
            if !series.iter().any(|s| s.source.open().is_some()) {
                return Err(src.at(
                    o,
                    "observe",
                    "[observe] is the bulk window of an open road; this panel has none \
                     (set model.boundary = \"open\"): remove the table, or name stretches of \
                     a ring with [[window]] tables",
                ));
            }
        }
        let what = match &kind {
            PanelKind::Sweep(s) => s.plot.title(),
            PanelKind::Distributions | PanelKind::SpaceTime(_) => f.observable.title(),
        };
        let title = title::panel_title(&src, f.title.as_ref(), what, &defaults, &series)?;
        let mut panel = Panel {
            id,
            title,
            observable: f.observable,
            x_max,
            y_scale: f.y_scale.unwrap_or(YScale::Linear),
            y_min: run::y_min(&src, f.y_min.as_ref())?,
            legend: f.legend.unwrap_or(LegendPosition::UpperRight),
            layout: layout(&src, f.layout.as_ref(), &kind)?,
            run,
            series,
            kind,
            zones,
            windows,
            expect: Vec::new(),
            path: src.path.to_path_buf(),
            text: text.to_string(),
            quick: false,
            record_profile: false,
        };
        panel.expect = expect::all(&src, &raw.expect, &panel)?;
        let replicas_at = raw.run.as_ref().and_then(|r| r.replicas.as_ref());
        memory::check(&src, &panel, replicas_at.map(|v| v.span().start))?;
        Ok(panel)
    }

    /// The panel at `--quick` statistics: `steps / QUICK_FACTOR`, at least one sample.
    pub fn quick(mut self) -> Panel {
        let every = self.run.sample_every;
        let reduce = |steps: u64| (steps / QUICK_FACTOR).max(every);
        self.run.steps = reduce(self.run.steps);
        for s in &mut self.series {
            if let SeriesSource::MonteCarlo(m) = &mut s.source {
                m.steps = reduce(m.steps);
            }
        }
        self.quick = true;
        self
    }

    /// The panel with another seed.
    pub fn with_seed(mut self, seed: u64) -> Panel {
        self.run.seed = seed;
        self
    }

    /// Number of distinct x values written and plotted, `first_x..=x_max`.
    pub fn bins(&self) -> usize {
        (self.x_max - self.first_x()) as usize + 1
    }

    /// The first x value: site 1 of a density profile, else 0.
    pub fn first_x(&self) -> u64 {
        self.observable.is_profile() as u64
    }
}

/// The `[[zone]]` and `[[window]]` tables of `raw`, checked against its series (the exact
/// theories solved with the zones, each series' window named); `road` is `run.length`.
fn road(
    src: &ConfigText,
    raw: &raw::RawConfig,
    series: &mut [Series],
    kind: &PanelKind,
    road: u64,
) -> Result<(Vec<ZoneSpec>, Vec<WindowSpec>), ConfigError> {
    let observable = raw.figure.observable;
    let zones = zones::all(src, &raw.zone, series, kind)?;
    let theories = (observable, road);
    zones::on_theories(src, &zones, &raw.zone, series, &raw.series, theories)?;
    let tables = raw.sweep.as_ref().map_or(&[][..], |t| t.as_slice());
    let homogeneous = raw
        .series
        .iter()
        .find_map(|s| s.get_ref().homogeneous.as_ref())
        .or(tables.iter().find_map(|t| t.homogeneous.as_ref()));
    if let (true, Some(h)) = (zones.is_empty(), homogeneous) {
        return Err(src.at(
            h,
            "homogeneous",
            "homogeneous = true runs a series without the panel's zones; this panel has no \
             [[zone]]: remove the key",
        ));
    }
    let windows = windows::all(src, &raw.window, &raw.series, series, kind, observable)?;
    Ok((zones, windows))
}

/// `figure.x_max`: required, except for a density profile (one point per site, never written)
/// and a space-time panel (no x axis of values).
fn x_max(
    src: &ConfigText,
    raw: &raw::RawConfig,
    kind: &PanelKind,
    series: &[Series],
) -> Result<u64, ConfigError> {
    let f = &raw.figure;
    Ok(match (&f.x_max, kind) {
        (Some(x), _) if f.observable.is_profile() => {
            return Err(src.at(
                x,
                "figure.x_max",
                "a profile has one point per site of its road: remove the key",
            ))
        }
        (None, _) if f.observable.is_profile() => profile_length(src, raw, series)?,
        (Some(x), _) => *x.get_ref(),
        // A space-time panel has no x axis of values; its colours are the speeds.
        (None, PanelKind::SpaceTime(_)) => 0,
        (None, PanelKind::Distributions | PanelKind::Sweep(_)) => {
            return Err(src.at(
                &f.id,
                "figure.x_max",
                "missing field `x_max`: the largest gap, distance, speed or headway \
                 written and plotted",
            ))
        }
    })
}

/// `figure.layout`: facets are for panels of distributions only.
fn layout(
    src: &ConfigText,
    layout: Option<&toml::Spanned<Layout>>,
    kind: &PanelKind,
) -> Result<Layout, ConfigError> {
    Ok(match layout {
        None => Layout::Single,
        Some(l) if *l.get_ref() == Layout::Facets && !matches!(kind, PanelKind::Distributions) => {
            return Err(src.at(
                l,
                "figure.layout",
                "layout = \"facets\" splits a panel of distributions by density; a \
                 sweep or a space-time panel has its own layout (use \"single\")",
            ))
        }
        Some(l) => *l.get_ref(),
    })
}

/// A profile's x axis, sites `1..=L`: every Monte Carlo series is a road (open, or a ring) of
/// one length.
fn profile_length(
    src: &ConfigText,
    raw: &raw::RawConfig,
    series: &[Series],
) -> Result<u64, ConfigError> {
    let roads: Vec<&McRun> = series.iter().filter_map(|s| s.mc()).collect();
    match roads.first() {
        None => Err(src.at(
            &raw.figure.id,
            "figure.observable",
            "a profile needs at least one Monte Carlo road to set its sites",
        )),
        Some(first) => match roads.iter().find(|m| m.length != first.length) {
            Some(m) => Err(src.at(
                &raw.figure.id,
                "run.length",
                format!(
                    "a profile's series share one road: lengths {} and {} differ",
                    first.length, m.length
                ),
            )),
            None => Ok(first.length),
        },
    }
}
