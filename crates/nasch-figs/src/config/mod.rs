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
//! | `sweep.vmax`, `.p`, `.kind`, `.length`, `.warmup`, `.steps` | the `[model]` / `[run]` values |
//!
//! A panel has either `[[series]]` (distributions, one curve each) or a sweep: `[sweep]` or
//! several `[[sweep]]` tables whose grids over `vmax × p × density` are concatenated, one Monte
//! Carlo series per grid point ([`sweep`]). A sweep needs `figure.observable = "gap"`: each point
//! records the peaks of its gap distribution in `0..=x_max`.
mod curve;
mod expect;
mod names;
mod raw;
mod run;
mod series;
mod space_time;
mod span;
pub mod sweep;
pub mod title;

pub use curve::{theory_label, McRun, ModelSpec, TheoryCurve};
pub use expect::{Bound, Claim, Expectation, AGREE_SIGMAS, PEAK_SIGMAS};
pub use names::{
    InitialName, Layout, LegendPosition, Marker, ModelKind, ObservableName, Regime, SourceName,
    SweepPlot, TheoryName, YScale,
};
pub use space_time::{Window, MAX_DIAGRAMS};
pub use span::{ConfigError, Source};
pub use sweep::{Grid, Sweep};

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
    pub length: u64,
    pub warmup: u64,
    pub steps: u64,
    pub sample_every: u64,
    pub replicas: u64,
    pub seed: u64,
    /// Time-headway detectors per ring (`None`: one on every bond).
    pub detectors: Option<u64>,
}

/// Where a series' numbers come from.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SeriesSource {
    MonteCarlo(McRun),
    Theory(TheoryCurve),
}

impl SeriesSource {
    /// `(model, vmax, p)` of a run, or the model a theory curve stands for.
    pub fn model_columns(&self) -> (ModelKind, u32, Option<f64>) {
        match self {
            SeriesSource::MonteCarlo(m) => (m.model.kind(), m.model.vmax(), m.model.p()),
            SeriesSource::Theory(t) => (t.model, t.vmax, t.p),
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
    pub label: String,
    /// Density asked for in the config (the realised one is [`Series::density`]).
    pub density_requested: f64,
    pub source: SeriesSource,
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

    pub fn is_mc(&self) -> bool {
        self.mc().is_some()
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

    /// `(model, vmax, p)` the series is for, as written in the CSV.
    pub fn model_columns(&self) -> (ModelKind, u32, Option<f64>) {
        self.source.model_columns()
    }

    /// `"mc"` or the theory's config name.
    pub fn source_name(&self) -> &'static str {
        match &self.source {
            SeriesSource::MonteCarlo(_) => SourceName::Mc.as_str(),
            SeriesSource::Theory(t) => t.theory.as_str(),
        }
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
    pub legend: LegendPosition,
    pub layout: Layout,
    pub run: RunConfig,
    pub series: Vec<Series>,
    /// A sweep panel's plot and grids (its series are the grid points); `None` for a panel of
    /// distributions.
    pub sweep: Option<Sweep>,
    /// A space-time panel's window (`figure.observable = "space_time"`).
    pub space_time: Option<Window>,
    pub expect: Vec<Expectation>,
    /// The config file, and its text (shard files carry it, so that a merge rebuilds the panel).
    #[serde(skip)]
    pub path: PathBuf,
    #[serde(skip)]
    pub text: String,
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
        let raw: raw::RawConfig = toml::from_str(text).map_err(|e| src.parse_error(&e))?;
        let f = &raw.figure;
        let id = run::figure_id(&src, &f.id)?;
        let (defaults, run) = run::model_and_run(&src, &raw)?;
        let (series, grids) = series::all(&src, &raw, &defaults)?;
        let sweep = sweep::sweep_spec(&src, &raw, grids)?;
        let window = space_time::window(&src, &raw, &series)?;
        let x_max = match (&f.x_max, window) {
            (Some(x), _) if f.observable == ObservableName::DensityProfile => {
                return Err(src.at(
                    x,
                    "figure.x_max",
                    "a density profile has one point per site of its road: remove the key",
                ))
            }
            (None, _) if f.observable == ObservableName::DensityProfile => {
                profile_length(&src, &raw, &series)?
            }
            (Some(x), _) => *x.get_ref(),
            // A space-time panel has no x axis of values; its colours are the speeds.
            (None, Some(_)) => 0,
            (None, None) => {
                return Err(src.at(
                    &f.id,
                    "figure.x_max",
                    "missing field `x_max`: the largest gap, distance, speed or headway \
                     written and plotted",
                ))
            }
        };
        if let Some(o) = &raw.observe {
            if !series.iter().any(|s| s.source.open().is_some()) {
                return Err(src.at(
                    o,
                    "observe",
                    "[observe] is the bulk window of an open road; this panel has none \
                     (set model.boundary = \"open\") : remove the table",
                ));
            }
        }
        let what = sweep
            .as_ref()
            .map_or(f.observable.title(), |s| s.plot.title());
        let title = title::panel_title(&src, f.title.as_ref(), what, &defaults, &series)?;
        let mut panel = Panel {
            id,
            title,
            observable: f.observable,
            x_max,
            y_scale: f.y_scale.unwrap_or(YScale::Linear),
            y_min: run::y_min(&src, f.y_min.as_ref())?,
            legend: f.legend.unwrap_or(LegendPosition::UpperRight),
            layout: match &f.layout {
                None => Layout::Single,
                Some(l)
                    if *l.get_ref() == Layout::Facets && (sweep.is_some() || window.is_some()) =>
                {
                    return Err(src.at(
                        l,
                        "figure.layout",
                        "layout = \"facets\" splits a panel of distributions by density; a \
                         sweep or a space-time panel has its own layout (use \"single\")",
                    ))
                }
                Some(l) => *l.get_ref(),
            },
            run,
            series,
            sweep,
            space_time: window,
            expect: Vec::new(),
            path: src.path.to_path_buf(),
            text: text.to_string(),
            quick: false,
        };
        panel.expect = expect::all(&src, &raw.expect, &panel)?;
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
        (self.observable == ObservableName::DensityProfile) as u64
    }
}

/// A density profile's x axis, sites `1..=L`: every Monte Carlo series is an open road, all of
/// one length.
fn profile_length(
    src: &Source,
    raw: &raw::RawConfig,
    series: &[Series],
) -> Result<u64, ConfigError> {
    let roads: Vec<&McRun> = series.iter().filter_map(|s| s.mc()).collect();
    if let Some(s) = series
        .iter()
        .find(|s| s.is_mc() && s.source.open().is_none())
    {
        return Err(src.at(
            &raw.figure.id,
            "figure.observable",
            format!(
                "a density profile is an open road's; series \"{}\" (line {}) is a ring (set \
                 boundary = \"open\" with alpha and beta)",
                s.label, s.line
            ),
        ));
    }
    match roads.first() {
        None => Err(src.at(
            &raw.figure.id,
            "figure.observable",
            "a density profile needs at least one Monte Carlo open road to set its sites",
        )),
        Some(first) => match roads.iter().find(|m| m.length != first.length) {
            Some(m) => Err(src.at(
                &raw.figure.id,
                "run.length",
                format!(
                    "a density profile's series share one road: lengths {} and {} differ",
                    first.length, m.length
                ),
            )),
            None => Ok(first.length),
        },
    }
}
