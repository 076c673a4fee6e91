//! Validation of `[sweep]` / `[[sweep]]`: a grid over `(vmax, p, c)` expanded into one Monte
//! Carlo series per grid point, so that a sweep runs, shards, merges and is checked exactly like
//! any panel (one random stream per grid point × replica).
//!
//! Each axis is a number, a list, or `{ from, to, step }` (inclusive at both ends; `to − from`
//! must be a multiple of `step`). A range is computed in integers scaled by `10^d`, `d` the
//! decimals written in the config, so `{ from = 0.01, to = 0.6, step = 0.01 }` gives exactly the
//! doubles `0.01, 0.02, …, 0.6` that typing them would, with no accumulated drift.
//!
//! Grid points are in table order, then `vmax`, then `p`, then `c`; the `k`-th point is series `k`
//! (its stream). `length`, `warmup` and `steps` of a table override `[run]` for its points.

use super::models::ModelKind;
use super::names::{InitialName, SweepPlot};
use super::raw::{RawConfig, RawSeries, RawSweep, RawSweepTheory};
use super::run::Defaults;
use super::sources::Source;
use super::span::{ConfigError, ConfigText};
use serde::Serialize;
use toml::Spanned;

/// Most grid points one config may have (each is a series with its own replicas).
pub const MAX_GRID_POINTS: usize = 100_000;

/// Most decimals a range endpoint or step may have.
const MAX_DECIMALS: usize = 12;

/// Default `figure.fit_half_width`: the flux maximum is fitted on the largest grid value and this
/// many points either side.
pub const FIT_HALF_WIDTH: usize = 2;

/// What a sweep panel draws and how its flux maxima are estimated.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sweep {
    /// What the panel draws.
    pub plot: SweepPlot,
    /// Points either side of the largest flux the maximum is fitted on.
    pub fit_half_width: usize,
    /// A fundamental diagram's second chart, of the densities up to this one (`figure.zoom`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zoom: Option<f64>,
    /// The grids as resolved, one per `[[sweep]]` table.
    pub grids: Vec<Grid>,
}

/// One `[[sweep]]` table's axes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Grid {
    /// The model.
    pub kind: ModelKind,
    /// The vmax axis.
    pub vmax: Vec<u32>,
    /// The p axis.
    pub p: Vec<f64>,
    /// The slow-to-start model's braking at rest (`sweep.p0` or `model.p0`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p0: Option<f64>,
    /// The start of every ring of the table (`sweep.initial` or `run.initial`).
    #[serde(skip_serializing_if = "InitialName::is_random")]
    pub initial: InitialName,
    /// The density axis.
    pub density: Vec<f64>,
    /// An open road's entry and exit axes (empty for a ring's table).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub alpha: Vec<f64>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    /// An open road's exit axis.
    pub beta: Vec<f64>,
    /// The table's theory lines.
    pub theory: Vec<GridTheory>,
    /// The axes of the panel's first zone: its `p`, sites and `vmax` (empty: unchanged).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub zone_p: Vec<f64>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    /// The zone's sites axis.
    pub zone_sites: Vec<u64>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    /// The zone's vmax axis.
    pub zone_vmax: Vec<u64>,
}

/// A theory line of a table, drawn for each of its `(vmax, p)` at `density`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GridTheory {
    /// The theory.
    pub source: Source,
    /// Its cluster size, for the n-cluster approximation.
    pub n: Option<u64>,
    /// Its densities.
    pub density: Vec<f64>,
}

/// `figure.plot` and `figure.fit_half_width`, which only a sweep may set.
pub(super) fn sweep_spec(
    src: &ConfigText,
    raw: &RawConfig,
    grids: Vec<Grid>,
) -> Result<Option<Sweep>, ConfigError> {
    let f = &raw.figure;
    if raw.sweep.is_none() {
        if let Some(v) = &f.plot {
            return Err(src.at(v, "figure.plot", "only a [sweep] panel has a plot kind"));
        }
        if let Some(v) = &f.fit_half_width {
            return Err(src.at(
                v,
                "figure.fit_half_width",
                "only a [sweep] panel fits flux maxima",
            ));
        }
        if let Some(v) = &f.zoom {
            return Err(src.at(
                v,
                "figure.zoom",
                "only a [sweep] panel drawn as a fundamental diagram has a zoomed chart",
            ));
        }
        return Ok(None);
    }
    if f.observable != super::ObservableName::Gap {
        return Err(src.error(
            None,
            "figure.observable",
            "a sweep counts the peaks of the gap distribution at each grid point: \
             observable must be \"gap\"",
        ));
    }
    let open = grids.iter().filter(|g| !g.alpha.is_empty()).count();
    let phase = f
        .plot
        .as_ref()
        .is_some_and(|p| *p.get_ref() == SweepPlot::PhaseDiagram);
    if open > 0 && (!phase || open < grids.len()) {
        return Err(src.error(
            f.plot.as_ref().map(|p| p.span().start),
            "figure.plot",
            "an open road's sweep (alpha and beta tables) is drawn as plot = \"phase_diagram\", \
             and every table of it must sweep alpha and beta",
        ));
    }
    if phase && open == 0 {
        return Err(src.error(
            f.plot.as_ref().map(|p| p.span().start),
            "figure.plot",
            "plot = \"phase_diagram\" draws an open road's current over alpha and beta: its \
             tables sweep alpha and beta (and model.boundary = \"open\" is implied)",
        ));
    }
    let fit_half_width = match &f.fit_half_width {
        None => FIT_HALF_WIDTH,
        Some(v) if (1..=20).contains(v.get_ref()) => *v.get_ref() as usize,
        Some(v) => {
            return Err(src.at(
                v,
                "figure.fit_half_width",
                format!(
                    "fit_half_width must be 1 to 20 grid points (a parabola needs 3), got {}",
                    v.get_ref()
                ),
            ))
        }
    };
    let plot = f
        .plot
        .as_ref()
        .map_or(SweepPlot::FundamentalDiagram, |p| *p.get_ref());
    check_lane_plot(src, raw, plot)?;
    Ok(Some(Sweep {
        plot,
        fit_half_width,
        zoom: zoom(src, f.zoom.as_ref(), plot, &grids)?,
        grids,
    }))
}

/// A lane plot needs roads of several lanes, the slow-fraction plot slow vehicles.
fn check_lane_plot(src: &ConfigText, raw: &RawConfig, plot: SweepPlot) -> Result<(), ConfigError> {
    let tables = || raw.sweep.as_ref().into_iter().flat_map(|t| t.as_slice());
    let lanes_set = raw.model.as_ref().is_some_and(|m| m.lanes.is_some())
        || tables().any(|t| t.lanes.is_some());
    let slow_set = raw
        .model
        .as_ref()
        .is_some_and(|m| m.slow_fraction.is_some())
        || tables().any(|t| t.slow_fraction.is_some());
    let needs = match plot {
        SweepPlot::LaneChangeRate | SweepPlot::LaneUsage if !lanes_set => {
            "roads of several lanes measure: set lanes (2 or more)"
        }
        SweepPlot::SlowFraction if !slow_set => {
            "roads with slow vehicles measure: set slow_fraction"
        }
        _ => return Ok(()),
    };
    Err(src.error(
        raw.figure.plot.as_ref().map(|p| p.span().start),
        "figure.plot",
        format!(
            "plot = \"{}\" draws what {needs} in [model] or in a [sweep] table",
            plot.as_str()
        ),
    ))
}

/// `figure.zoom`: a density inside the grids' range, for a fundamental diagram.
fn zoom(
    src: &ConfigText,
    zoom: Option<&Spanned<f64>>,
    plot: SweepPlot,
    grids: &[Grid],
) -> Result<Option<f64>, ConfigError> {
    let Some(v) = zoom else {
        return Ok(None);
    };
    if plot != SweepPlot::FundamentalDiagram {
        return Err(src.at(
            v,
            "figure.zoom",
            "only a fundamental diagram (plot = \"fundamental_diagram\") has a zoomed chart",
        ));
    }
    let top = grids
        .iter()
        .flat_map(|g| g.density.iter().copied())
        .fold(0.0, f64::max);
    let z = *v.get_ref();
    if !(z > 0.0 && z < top) {
        return Err(src.at(
            v,
            "figure.zoom",
            format!(
                "zoom is the largest density of the zoomed chart: above 0 and below the grid's \
                 largest density {top}, got {z}"
            ),
        ));
    }
    Ok(Some(z))
}

/// A grid point as a `[[series]]` table, with the name messages give it (`sweep[0]`).
type NamedSeries = (String, Spanned<RawSeries>);

/// The grid points of every table as `[[series]]`-like tables, each named for messages, and the
/// resolved axes. The Monte Carlo points come first (series `k` is grid point `k`, whatever
/// theory lines are added), then every table's theory lines as theory series.
pub(super) fn grid(
    src: &ConfigText,
    tables: &[RawSweep],
    defaults: &Defaults,
) -> Result<(Vec<NamedSeries>, Vec<Grid>), ConfigError> {
    if tables.is_empty() {
        return Err(src.error(None, "sweep", "[[sweep]] has no tables: give at least one"));
    }
    let mut out = Vec::new();
    let mut grids = Vec::new();
    // Each table's axes as written (`None`: from [model]), for its theory lines.
    let mut axes = Vec::new();
    for (i, t) in tables.iter().enumerate() {
        let name = format!("sweep[{i}]");
        let field = |k: &str| format!("{name}.{k}");
        let (cells, density, (alpha, beta)) = cells(src, t, defaults, &field)?;
        let table_span = t
            .density
            .as_ref()
            .or(t.alpha.as_ref())
            .or(t.beta.as_ref())
            .map_or(0..0, |v| v.span());
        let (vmax, p) = model_axes(src, t, &field)?;
        let zone = zone_axes(src, t, &field)?;
        let changes = zone.changes();
        let slow = match &t.slow_fraction {
            Some(v) => axis(src, v, &field("slow_fraction"))?
                .into_iter()
                .map(Some)
                .collect(),
            None => vec![None],
        };
        let points = cells.len() * p.len() * vmax.len() * changes.len() * slow.len();
        if out.len() + points > MAX_GRID_POINTS {
            return Err(src.error(
                Some(table_span.start),
                name.clone(),
                format!(
                    "the sweep has more than {MAX_GRID_POINTS} grid points ({} so far with this \
                     table); split it into several configs or use a coarser step",
                    out.len() + points
                ),
            ));
        }
        let kind = t.kind.unwrap_or(defaults.kind);
        let p0 = match &t.p0 {
            Some(v) if !kind.has_p0() => {
                return Err(src.at(v, field("p0"), super::run::P0_ONLY_VDR))
            }
            Some(v) => Some(super::run::check_p0(src, v, &field("p0"))?),
            None => defaults.p0.filter(|_| kind.has_p0()),
        };
        let initial = t
            .initial
            .as_ref()
            .map_or(defaults.initial, |v| *v.get_ref());
        grids.push(Grid {
            kind,
            p0,
            initial,
            vmax: vmax
                .iter()
                .filter_map(|v| v.or(defaults.vmax.map(u64::from)))
                .map(|v| v as u32)
                .collect(),
            p: p.iter().filter_map(|v| v.or(defaults.p)).collect(),
            density: density.clone(),
            alpha,
            beta,
            theory: Vec::new(),
            zone_p: zone.p.iter().flatten().copied().collect(),
            zone_sites: zone.sites.iter().flatten().copied().collect(),
            zone_vmax: zone.vmax.iter().flatten().copied().collect(),
        });
        let table = Table {
            t,
            name: &name,
            span: &table_span,
            kind,
            start: (p0, initial),
        };
        out.extend(table.points(defaults, (&vmax, &p, &changes, &slow), &cells));
        axes.push((vmax, p, density));
    }
    add_theory_lines(src, tables, &mut grids, &axes, defaults, &mut out)?;
    Ok((out, grids))
}

/// One `[[sweep]]` table, for its grid points.
struct Table<'a> {
    t: &'a RawSweep,
    name: &'a str,
    span: &'a std::ops::Range<usize>,
    kind: ModelKind,
    /// `(p0, initial)`.
    start: (Option<f64>, InitialName),
}

impl Table<'_> {
    /// Its grid points, `vmax` outermost, then `p`, the zone's axes, the slow fraction and
    /// the cells.
    fn points(
        &self,
        defaults: &Defaults,
        (vmax, p, changes, slow): (&Axis<u64>, &Axis<f64>, &[ZonePoint], &Axis<f64>),
        cells: &[Cell],
    ) -> Vec<NamedSeries> {
        let (t, kind) = (self.t, self.kind);
        let mut out = Vec::new();
        let grid = changes
            .iter()
            .flat_map(|&z| slow.iter().map(move |&f| (z, f)));
        for &v in vmax {
            for &q in p {
                for (z, f) in grid.clone() {
                    for &cell in cells {
                        let (vmax, p) = (v.or(defaults.vmax.map(u64::from)), q.or(defaults.p));
                        let label = match cell {
                            Cell::Ring(c) => point_label(kind, vmax, p, self.start, c),
                            Cell::Open(a, b) => point_label(kind, vmax, p, self.start, 0.0)
                                .replace("c = 0", &format!("α = {a}, β = {b}")),
                        } + &zone_tag(z)
                            + &f.map_or(String::new(), |f| format!(", slow fraction {f}"))
                            + &ring_tag(t);
                        let series = point_series(t, self.span, (v, q, z, f), cell, label);
                        out.push((
                            self.name.to_string(),
                            Spanned::new(self.span.clone(), series),
                        ));
                    }
                }
            }
        }
        out
    }
}

/// One axis of a table as written: its values, or `[None]` for the [model] value.
type Axis<T> = Vec<Option<T>>;

/// A table's `vmax` and `p` axes.
fn model_axes(
    src: &ConfigText,
    t: &RawSweep,
    field: &dyn Fn(&str) -> String,
) -> Result<(Axis<u64>, Axis<f64>), ConfigError> {
    let p = match &t.p {
        Some(v) => axis(src, v, &field("p"))?.into_iter().map(Some).collect(),
        None => vec![None],
    };
    let vmax = match &t.vmax {
        Some(v) => axis(src, v, &field("vmax"))?
            .into_iter()
            .map(|x| whole(src, v, &field("vmax"), x).map(Some))
            .collect::<Result<Vec<_>, _>>()?,
        None => vec![None],
    };
    Ok((vmax, p))
}

/// A table's axes of the panel's first zone, each `[None]` when not given.
struct ZoneAxes {
    p: Axis<f64>,
    sites: Axis<u64>,
    vmax: Axis<u64>,
}

/// One grid point's values of the zone axes.
type ZonePoint = (Option<f64>, Option<u64>, Option<u64>);

impl ZoneAxes {
    /// Every combination, sites outermost, then `p`, then `vmax`.
    fn changes(&self) -> Vec<ZonePoint> {
        let mut out = Vec::new();
        for &n in &self.sites {
            for &q in &self.p {
                for &v in &self.vmax {
                    out.push((q, n, v));
                }
            }
        }
        out
    }
}

/// `zone_p`, `zone_sites` and `zone_vmax` of table `t`.
fn zone_axes(
    src: &ConfigText,
    t: &RawSweep,
    field: &dyn Fn(&str) -> String,
) -> Result<ZoneAxes, ConfigError> {
    let whole_axis = |v: &Option<Spanned<toml::Value>>, key: &str| match v {
        Some(v) => axis(src, v, &field(key))?
            .into_iter()
            .map(|x| whole(src, v, &field(key), x).map(Some))
            .collect::<Result<Vec<_>, _>>(),
        None => Ok(vec![None]),
    };
    Ok(ZoneAxes {
        p: match &t.zone_p {
            Some(v) => axis(src, v, &field("zone_p"))?
                .into_iter()
                .map(Some)
                .collect(),
            None => vec![None],
        },
        sites: whole_axis(&t.zone_sites, "zone_sites")?,
        vmax: whole_axis(&t.zone_vmax, "zone_vmax")?,
    })
}

/// What a grid point changes of the first zone, for its label (`, zone p = 0.6`).
fn zone_tag((p, sites, vmax): ZonePoint) -> String {
    let tag = super::ZoneChange {
        p,
        sites,
        vmax: vmax.map(|v| v.min(u32::MAX as u64) as u32),
    }
    .tag();
    if tag.is_empty() {
        tag
    } else {
        format!(", {tag}")
    }
}

/// Every table's theory lines, as theory series after all grid points (`out`), and resolved
/// into their table's grid.
fn add_theory_lines(
    src: &ConfigText,
    tables: &[RawSweep],
    grids: &mut [Grid],
    axes: &[Axes],
    defaults: &Defaults,
    out: &mut Vec<NamedSeries>,
) -> Result<(), ConfigError> {
    for (i, ((t, g), axes)) in tables.iter().zip(grids.iter_mut()).zip(axes).enumerate() {
        for (j, line) in t.theory.iter().enumerate() {
            let name = format!("sweep[{i}].theory[{j}]");
            let (series, resolved) = theory_line(src, &name, t, axes, line.get_ref(), defaults)?;
            if out.len() + series.len() > MAX_GRID_POINTS {
                return Err(src.at(
                    line,
                    name,
                    format!(
                        "the sweep has more than {MAX_GRID_POINTS} grid points and theory \
                         points; give the theory line a coarser density grid"
                    ),
                ));
            }
            out.extend(series.into_iter().map(|s| (name.clone(), s)));
            g.theory.push(resolved);
        }
    }
    Ok(())
}

/// One point of a table's last axes: a ring's density, or an open road's entry and exit.
#[derive(Clone, Copy, Debug)]
enum Cell {
    Ring(f64),
    Open(f64, f64),
}

/// A table's cells, its density axis and its `(alpha, beta)` axes.
type TableCells = (Vec<Cell>, Vec<f64>, (Vec<f64>, Vec<f64>));

/// A table's cells: its densities (a ring), or `alpha × beta` (an open road: either axis
/// given, the other from [model]), with the axes as resolved.
fn cells(
    src: &ConfigText,
    t: &RawSweep,
    defaults: &Defaults,
    field: &dyn Fn(&str) -> String,
) -> Result<TableCells, ConfigError> {
    let open_axis = t.alpha.as_ref().or(t.beta.as_ref());
    match (&t.density, open_axis) {
        (Some(d), None) => {
            let density = axis(src, d, &field("density"))?;
            let cells = density.iter().map(|&c| Cell::Ring(c)).collect();
            Ok((cells, density, (Vec::new(), Vec::new())))
        }
        (Some(d), Some(_)) => Err(src.at(
            d,
            field("density"),
            "a table sweeps a ring's density or an open road's alpha and beta, not both: \
             move one into another [[sweep]] table",
        )),
        (None, None) => Err(src.error(
            None,
            field("density"),
            "missing field `density`: a sweep table needs density (a ring) or alpha and beta \
             (an open road)",
        )),
        (None, Some(_)) => {
            let one = |v: &Option<Spanned<toml::Value>>, default: Option<f64>, key: &str| match v {
                Some(v) => {
                    let xs = axis(src, v, &field(key))?;
                    match xs.iter().find(|x| !(0.0..=1.0).contains(*x)) {
                        Some(x) => {
                            Err(src.at(v, field(key), format!("{key} must be in [0, 1], got {x}")))
                        }
                        None => Ok(xs),
                    }
                }
                None => default.map(|x| vec![x]).ok_or_else(|| {
                    src.error(
                        None,
                        field(key),
                        format!(
                            "an open road's table needs {key}: give the axis here or \
                                 model.{key}"
                        ),
                    )
                }),
            };
            let alpha = one(&t.alpha, defaults.alpha, "alpha")?;
            let beta = one(&t.beta, defaults.beta, "beta")?;
            let cells = alpha
                .iter()
                .flat_map(|&a| beta.iter().map(move |&b| Cell::Open(a, b)))
                .collect();
            Ok((cells, Vec::new(), (alpha, beta)))
        }
    }
}

/// A grid point's `vmax`, `p`, zone change and slow fraction (`None`: from [model]).
type GridPoint = (Option<u64>, Option<f64>, ZonePoint, Option<f64>);

/// A table's axes as written: `vmax` and `p` (`None`: from [model]) and the densities.
type Axes = (Vec<Option<u64>>, Vec<Option<f64>>, Vec<f64>);

/// Grid point `(v, q, zone, slow fraction, c)` of table `t` as a Monte Carlo `[[series]]`
/// table labelled `label`.
fn point_series(
    t: &RawSweep,
    span: &std::ops::Range<usize>,
    (v, q, (zone_p, zone_sites, zone_vmax), slow_fraction): GridPoint,
    cell: Cell,
    label: String,
) -> RawSeries {
    let spanned =
        |axis: &Option<Spanned<toml::Value>>| axis.as_ref().map_or(span.clone(), |a| a.span());
    let at = |axis: &Option<Spanned<toml::Value>>, x: f64| Spanned::new(spanned(axis), x);
    let (density, boundary, alpha, beta) = match cell {
        Cell::Ring(c) => (Some(at(&t.density, c)), None, None, None),
        Cell::Open(a, b) => (
            None,
            Some(Spanned::new(span.clone(), super::names::BoundaryName::Open)),
            Some(at(&t.alpha, a)),
            Some(at(&t.beta, b)),
        ),
    };
    RawSeries {
        density,
        boundary,
        alpha,
        beta,
        source: None,
        n: None,
        label: Some(Spanned::new(span.clone(), label)),
        kind: t.kind,
        vmax: v.map(|v| Spanned::new(t.vmax.as_ref().map_or(span.clone(), |a| a.span()), v)),
        p: q.map(|q| Spanned::new(t.p.as_ref().map_or(span.clone(), |a| a.span()), q)),
        p0: t.p0.clone(),
        initial: t.initial.clone(),
        length: t.length.clone(),
        warmup: t.warmup,
        steps: t.steps.clone(),
        marker: None,
        window: None,
        homogeneous: t.homogeneous.clone(),
        zone_p: zone_p.map(|x| Spanned::new(spanned(&t.zone_p), x)),
        zone_sites: zone_sites.map(|x| Spanned::new(spanned(&t.zone_sites), x)),
        zone_vmax: zone_vmax.map(|x| Spanned::new(spanned(&t.zone_vmax), x)),
        lanes: t.lanes.clone(),
        p_change: t.p_change.clone(),
        lane_rule: t.lane_rule.clone(),
        lane_ahead: t.lane_ahead.clone(),
        look_back: t.look_back.clone(),
        pass_on_right: t.pass_on_right.clone(),
        lane: None,
        slow_fraction: slow_fraction.map(|f| Spanned::new(spanned(&t.slow_fraction), f)),
        slow_vmax: t.slow_vmax.clone(),
        slow_p: t.slow_p.clone(),
        vehicles: None,
    }
}

/// One theory line of table `t` (axes `axes`) as theory series, one per `(vmax, p)` of the
/// table and density of the line.
fn theory_line(
    src: &ConfigText,
    name: &str,
    t: &RawSweep,
    (vmax, p, table_density): &Axes,
    line: &RawSweepTheory,
    defaults: &Defaults,
) -> Result<(Vec<Spanned<RawSeries>>, GridTheory), ConfigError> {
    let source = *line.source.get_ref();
    let field = |k: &str| format!("{name}.{k}");
    let why = match source {
        Source::Mc => Some(
            "a theory line needs a theory: source = \"comf\" or \"n_cluster\" (the grid \
             points are the Monte Carlo)",
        ),
        Source::Theory(t) => t.info().not_in_sweeps,
    };
    if let Some(why) = why {
        return Err(src.at(&line.source, field("source"), why));
    }
    if table_density.is_empty() {
        return Err(src.at(
            &line.source,
            field("source"),
            "theory lines are drawn over a ring's densities; an open road's table has none \
             (its phase diagram draws the exact boundaries for vmax = 1)",
        ));
    }
    let density = match &line.density {
        Some(d) => axis(src, d, &field("density"))?,
        None => table_density.clone(),
    };
    let n = line
        .n
        .as_ref()
        .and_then(|n| u32::try_from(*n.get_ref()).ok());
    let label = source
        .theory()
        .map_or(String::new(), |x| super::curve::theory_label(x, n));
    let kind = t.kind.unwrap_or(defaults.kind);
    let span = line
        .density
        .as_ref()
        .map_or(line.source.span(), |d| d.span());
    let mut out = Vec::new();
    for &v in vmax {
        for &q in p {
            for &c in &density {
                let at = point_label(
                    kind,
                    v.or(defaults.vmax.map(u64::from)),
                    q.or(defaults.p),
                    (None, InitialName::Random),
                    c,
                );
                let series = RawSeries {
                    source: Some(source),
                    n: line.n.clone(),
                    length: None,
                    warmup: None,
                    steps: None,
                    // A theory is of one lane: its line is drawn beside every curve of its
                    // (vmax, p), whatever their lanes.
                    lanes: None,
                    p_change: None,
                    lane_rule: None,
                    lane_ahead: None,
                    look_back: None,
                    pass_on_right: None,
                    // And of one kind of vehicle.
                    slow_vmax: None,
                    slow_p: None,
                    ..point_series(
                        t,
                        &span,
                        (v, q, (None, None, None), None),
                        Cell::Ring(c),
                        format!("{label}, {at}"),
                    )
                };
                out.push(Spanned::new(span.clone(), series));
            }
        }
    }
    let resolved = GridTheory {
        source,
        n: line.n.as_ref().map(|n| *n.get_ref()),
        density,
    };
    Ok((out, resolved))
}

/// The label of a grid point: unique within a sweep, so it names the point in claims and CSVs.
/// `(p0, initial)` are the slow-to-start braking at rest and the initial state, named when
/// they are not NaSch's and random.
pub fn point_label(
    kind: ModelKind,
    vmax: Option<u64>,
    p: Option<f64>,
    (p0, initial): (Option<f64>, InitialName),
    c: f64,
) -> String {
    let mut l = String::new();
    if !kind.has_vmax_and_p() {
        l += &format!("{}, ", kind.title());
    } else {
        if let Some(v) = vmax {
            l += &format!("vmax = {v}, ");
        }
        if let Some(p) = p {
            l += &format!("p = {p}, ");
        }
        if let Some(p0) = p0 {
            l += &format!("p0 = {p0}, ");
        }
    }
    if !initial.is_random() {
        l += &format!("{} start, ", initial.as_str());
    }
    l + &format!("c = {c}")
}

/// What a table's grid points set of their ring (`, L = 1000`, `, warm-up 5000`): part of
/// their labels, so that tables differing only in these do not collide.
fn ring_tag(t: &RawSweep) -> String {
    let mut tag = String::new();
    if let Some(l) = &t.length {
        tag += &format!(", L = {}", l.get_ref());
    }
    if let Some(w) = t.warmup {
        tag += &format!(", warm-up {w}");
    }
    if t.homogeneous.as_ref().is_some_and(|h| *h.get_ref()) {
        tag += ", no zone";
    }
    if let Some(k) = &t.lanes {
        tag += &format!(", {} lanes", k.get_ref());
    }
    if let Some(r) = &t.lane_rule {
        tag += &format!(", {}", r.get_ref().as_str());
    }
    if let Some(p) = &t.p_change {
        tag += &format!(", p_change = {}", p.get_ref());
    }
    if let Some(a) = &t.lane_ahead {
        tag += &format!(", {}", a.get_ref().as_str());
    }
    if let Some(b) = &t.look_back {
        tag += &format!(", look_back = {}", b.get_ref());
    }
    if t.pass_on_right.as_ref().is_some_and(|b| !*b.get_ref()) {
        tag += ", no passing on the right";
    }
    if let Some(v) = &t.slow_vmax {
        tag += &format!(", slow vmax {}", v.get_ref());
    }
    if let Some(p) = &t.slow_p {
        tag += &format!(", slow p {}", p.get_ref());
    }
    tag
}

fn whole(
    src: &ConfigText,
    v: &Spanned<toml::Value>,
    field: &str,
    x: f64,
) -> Result<u64, ConfigError> {
    if x.fract() == 0.0 && x >= 1.0 && x <= u64::MAX as f64 {
        Ok(x as u64)
    } else {
        Err(src.at(
            v,
            field,
            format!("vmax must be a whole number of sites per step, got {x}"),
        ))
    }
}

/// The values of one axis: a number, a list of numbers, or `{ from, to, step }`.
fn axis(src: &ConfigText, v: &Spanned<toml::Value>, field: &str) -> Result<Vec<f64>, ConfigError> {
    let err = |m: String| src.at(v, field, m);
    let number = |x: &toml::Value| match x {
        toml::Value::Float(f) if f.is_finite() => Ok(*f),
        toml::Value::Integer(i) => Ok(*i as f64),
        toml::Value::Float(f) => Err(err(format!("{f} is not a usable value"))),
        other => Err(err(format!(
            "expected a number, got {}; an axis is a number, a list of numbers or \
             {{ from, to, step }}",
            other.type_str()
        ))),
    };
    match v.get_ref() {
        toml::Value::Array(items) if items.is_empty() => Err(err(
            "the list is empty: the grid would have no points".into(),
        )),
        toml::Value::Array(items) => items.iter().map(number).collect(),
        toml::Value::Table(t) => {
            let key = |k: &str| {
                t.get(k).ok_or_else(|| {
                    err(format!(
                        "a range needs `from`, `to` and `step`; `{k}` is missing"
                    ))
                })
            };
            if let Some(k) = t
                .keys()
                .find(|k| !["from", "to", "step"].contains(&k.as_str()))
            {
                return Err(err(format!(
                    "unknown key `{k}` in a range: use `from`, `to` and `step`"
                )));
            }
            let (from, to, step) = (
                number(key("from")?)?,
                number(key("to")?)?,
                number(key("step")?)?,
            );
            range(from, to, step).map_err(|e| err(e.to_string()))
        }
        x => number(x).map(|x| vec![x]),
    }
}

/// Decimals in the shortest representation of `x` (Rust's `Display` never uses an exponent).
fn decimals(x: f64) -> usize {
    let s = format!("{x}");
    s.split_once('.').map_or(0, |(_, f)| f.len())
}

/// Why `from`, `to` and `step` make no grid.
#[derive(Debug)]
enum BadRange {
    NotPositive { step: f64 },
    Reversed { from: f64, to: f64 },
    TooManyDecimals,
    OffGrid { span: f64, step: f64, last: f64 },
    TooLong { values: i128 },
}

impl std::fmt::Display for BadRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            BadRange::NotPositive { step } => write!(f, "step must be positive, got {step}"),
            BadRange::Reversed { from, to } => write!(f, "`to` ({to}) is below `from` ({from})"),
            BadRange::TooManyDecimals => write!(
                f,
                "from, to and step may have at most {MAX_DECIMALS} decimals (the grid is \
                 computed exactly in units of 10^-{MAX_DECIMALS})"
            ),
            BadRange::OffGrid { span, step, last } => write!(
                f,
                "to − from = {span} is not a multiple of step = {step}; the range is inclusive \
                 at both ends, so `to` must be on the grid (e.g. to = {last})"
            ),
            BadRange::TooLong { values } => write!(
                f,
                "the range has {values} values; a sweep may have at most {MAX_GRID_POINTS} grid \
                 points"
            ),
        }
    }
}

/// `from, from + step, …, to`, exactly: computed as integers in units of `10^-d`.
fn range(from: f64, to: f64, step: f64) -> Result<Vec<f64>, BadRange> {
    if step <= 0.0 {
        return Err(BadRange::NotPositive { step });
    }
    if to < from {
        return Err(BadRange::Reversed { from, to });
    }
    let d = decimals(from).max(decimals(to)).max(decimals(step));
    if d > MAX_DECIMALS {
        return Err(BadRange::TooManyDecimals);
    }
    let scale = 10f64.powi(d as i32);
    let int = |x: f64| (x * scale).round() as i128;
    let (a, b, s) = (int(from), int(to), int(step));
    if (b - a) % s != 0 {
        return Err(BadRange::OffGrid {
            span: (b - a) as f64 / scale,
            step,
            last: (a + (b - a) / s * s) as f64 / scale,
        });
    }
    let n = (b - a) / s + 1;
    if n > MAX_GRID_POINTS as i128 {
        return Err(BadRange::TooLong { values: n });
    }
    Ok((0..n).map(|k| (a + k * s) as f64 / scale).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_the_decimals_written() {
        let r = range(0.01, 0.6, 0.01).unwrap();
        assert_eq!(r.len(), 60);
        for (k, x) in r.iter().enumerate() {
            let typed: f64 = format!("0.{:02}", k + 1).parse().unwrap();
            assert_eq!(*x, typed, "grid point {k}");
        }
        // Accumulating would drift: 0.1 added three times is not 0.3.
        assert_ne!((0..3).fold(0.0, |s, _| s + 0.1), 0.3);
        assert_eq!(range(0.1, 0.5, 0.1).unwrap()[2], 0.3);
        assert_eq!(range(1.0, 5.0, 2.0).unwrap(), vec![1.0, 3.0, 5.0]);
        assert_eq!(range(0.5, 0.5, 0.1).unwrap(), vec![0.5]);
    }

    #[test]
    fn bad_ranges_say_why() {
        assert!(range(0.1, 0.5, 0.0)
            .unwrap_err()
            .to_string()
            .contains("positive"));
        assert!(range(0.5, 0.1, 0.1)
            .unwrap_err()
            .to_string()
            .contains("below"));
        assert!(range(0.1, 0.55, 0.1)
            .unwrap_err()
            .to_string()
            .contains("multiple"));
        assert!(range(0.0, 1.0, 1e-9)
            .unwrap_err()
            .to_string()
            .contains("at most"));
        assert!(range(0.0, 1.0, 1e-13)
            .unwrap_err()
            .to_string()
            .contains("decimals"));
    }
}
