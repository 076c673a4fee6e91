//! What a sweep panel's grid points say: per point the flux, jammed fraction and the peaks of
//! its gap distribution (with a continuous measure of the second peak), per curve of equal
//! `(model, vmax, p)` the flux maximum `J_max` at `c_m`.
//!
//! # The flux maximum
//!
//! `c_m` and `J_max` are the vertex of the weighted least-squares parabola through the grid
//! point of largest measured flux and `fit_half_width` points either side (weights `1/σ²` from
//! the replicas), with standard errors from the fit's covariance by the delta method. The grid
//! points are independent (one stream each), so the covariance is exact for the fitted form;
//! what it does not contain is the bias of a parabola on an asymmetric maximum, which the
//! reduced `χ²` written beside it shows (≫ 1: narrow the window or refine the grid). No estimate
//! is made when the largest flux is within `fit_half_width` points of the grid's edge or the
//! parabola is not concave.

use crate::config::ModelColumns;
use crate::config::PEAK_SIGMAS;
use crate::config::{
    InitialName, LaneRuleName, LaneSpec, ModelKind, Regime, SeriesSource, SlowSpec, Sweep,
    TheoryName, ZoneChange,
};
use crate::peaks::{find_peaks, Peak};
use crate::result::SeriesResult;
use crate::result::{KindSummary, LaneSummary};
use nasch_core::Estimate;

/// One grid point.
#[derive(Clone, Debug)]
pub struct Point {
    /// Index of the point's series in the panel.
    pub series: usize,
    /// The model.
    pub kind: ModelKind,
    /// Largest speed.
    pub vmax: u32,
    /// Braking probability.
    pub p: Option<f64>,
    /// The slow-to-start braking at rest.
    pub p0: Option<f64>,
    /// The start.
    pub initial: InitialName,
    /// Density (an open road's in its window).
    pub density: f64,
    /// Ring length.
    pub length: u64,
    /// Steps discarded before measuring.
    pub warmup: u64,
    /// What the point changes of the panel's first zone.
    pub zone: ZoneChange,
    /// Whether the point's ring runs without the panel's zones.
    pub homogeneous: bool,
    /// The point's lanes and lane changes.
    pub lanes: LaneSpec,
    /// What its lanes measured (`None` on one lane).
    pub lane_summary: Option<LaneSummary>,
    /// The point's slow vehicles (`None`: one kind).
    pub slow: Option<SlowSpec>,
    /// What each kind measured (`None` with one kind).
    pub kind_summary: Option<KindSummary>,
    /// Flux.
    pub flux: Estimate,
    /// Fraction of vehicles at speed 0.
    pub jammed_fraction: Estimate,
    /// `P(0)`, the chance of a zero gap.
    pub gap_zero: Estimate,
    /// Flux of the second half of the measurement minus the first: consistent with 0 when the
    /// warm-up was long enough.
    pub flux_drift: Estimate,
    /// Positions of the significant peaks of the gap distribution (the project's peak rule).
    pub peaks: Vec<u64>,
    /// The local maximum second in prominence (significant or not), if there are two maxima.
    pub second: Option<Peak>,
    /// Replicas with a jam: a share of at least [`JAMMED_FRACTION`] of zero gaps (in free flow
    /// at small `p` there are none, a jam holds a finite fraction of the vehicles).
    pub jammed_replicas: usize,
    /// Replicas in all.
    pub replicas: usize,
    /// The share of the gap distribution in `0..=x_max`, the range the peaks were looked for in.
    pub mass_in_range: f64,
}

/// One significant peak or none decides a grid point's regime only when the range `0..=x_max`
/// holds at least this share of its gap distribution; below it (a sparse ring whose gaps spread
/// past `x_max`) a second peak may lie beyond the range, and the point is undecided. Two peaks
/// in range decide whatever lies beyond: more peaks there would not change the regime.
pub const MIN_MASS_IN_RANGE: f64 = 0.99;

impl Point {
    /// Free flow and jams coexist: significant peaks at `j = 0` and at some `j > 0`.
    pub fn coexists(&self) -> bool {
        self.verdict() == Some(Regime::JammedAndFree)
    }

    /// What the significant peaks of the point's gap distribution say.
    pub fn regime(&self) -> Regime {
        crate::peaks::regime(&self.peaks)
    }

    /// Whether the peaks in range decide the regime: two of them do, one or none only when the
    /// range holds [`MIN_MASS_IN_RANGE`] of the distribution.
    pub fn decided(&self) -> bool {
        self.regime() != Regime::OnePeak || self.mass_in_range >= MIN_MASS_IN_RANGE
    }

    /// The point's regime, or `None` where its range cannot decide it.
    pub fn verdict(&self) -> Option<Regime> {
        self.decided().then(|| self.regime())
    }
}

/// The points of one `(model, vmax, p)`, in increasing density, and their flux maximum. Curves
/// are ordered by model, `vmax`, `p`.
#[derive(Clone, Debug)]
pub struct Curve {
    /// The model.
    pub kind: ModelKind,
    /// Largest speed.
    pub vmax: u32,
    /// Braking probability.
    pub p: Option<f64>,
    /// The slow-to-start braking at rest and the start of the curve's rings.
    pub p0: Option<f64>,
    /// The start.
    pub initial: InitialName,
    /// Ring length and warm-up of the curve's points, and whether the legend names them (when
    /// another curve of the same model differs in them).
    pub length: u64,
    /// Warm-up steps.
    pub warmup: u64,
    /// Whether the legend names the ring length and the warm-up (they differ between curves).
    pub names_ring: (bool, bool),
    /// What the curve's points change of the panel's first zone.
    pub zone: ZoneChange,
    /// Whether its rings run without the panel's zones.
    pub homogeneous: bool,
    /// The lanes of its roads.
    pub lanes: LaneSpec,
    /// Its roads' slow vehicles.
    pub slow: Option<SlowSpec>,
    /// Indices into [`SweepResult::points`].
    pub points: Vec<usize>,
    /// The fitted flux maximum, or why there is none.
    pub maximum: Result<FluxMax, NoMaximum>,
}

impl Curve {
    /// The densities of the curve's points in the coexistence region, increasing.
    pub fn coexistence_densities(&self, points: &[Point]) -> Vec<f64> {
        self.regime_densities(points, Regime::JammedAndFree)
    }

    /// The densities of the curve's points in `regime`, increasing (undecided points are in
    /// none).
    pub fn regime_densities(&self, points: &[Point], regime: Regime) -> Vec<f64> {
        self.verdict_densities(points, Some(regime))
    }

    /// The densities of the curve's points whose verdict is `verdict` (`None`: undecided).
    pub fn verdict_densities(&self, points: &[Point], verdict: Option<Regime>) -> Vec<f64> {
        self.points
            .iter()
            .map(|&i| &points[i])
            .filter(|pt| pt.verdict() == verdict)
            .map(|pt| pt.density)
            .collect()
    }

    /// The legend's name for the curve.
    pub fn label(&self) -> String {
        self.name(&[])
    }

    /// The legend's name for the curve among `all`: its label without the model parameters
    /// every curve shares (the title states them).
    pub fn legend_label(&self, all: &[Curve]) -> String {
        self.name(all)
    }

    /// The curve's model, start and (where other curves of its model differ in them) ring, less
    /// what every curve of `all` shares; the full label when that leaves nothing.
    fn name(&self, all: &[Curve]) -> String {
        let shared =
            |f: &dyn Fn(&Curve) -> String| !all.is_empty() && all.iter().all(|c| f(c) == f(self));
        let mut parts: Vec<String> = Vec::new();
        if self.kind == ModelKind::Asep {
            parts.push("ASEP".into());
        } else if !shared(&|c| c.vmax.to_string()) {
            parts.push(format!("vmax = {}", self.vmax));
        }
        if let Some(p) = self.p.filter(|_| !shared(&|c| format!("{:?}", c.p))) {
            parts.push(format!("p = {p}"));
        }
        if let Some(p0) = self.p0.filter(|_| !shared(&|c| format!("{:?}", c.p0))) {
            parts.push(format!("p0 = {p0}"));
        }
        if !self.initial.is_random() {
            parts.push(format!("{} start", self.initial.as_str()));
        }
        if self.names_ring.0 {
            parts.push(format!("L = {}", self.length));
        }
        if self.names_ring.1 {
            parts.push(format!("warm-up {}", self.warmup));
        }
        if !self.zone.is_none() {
            parts.push(self.zone.tag());
        }
        if self.homogeneous {
            parts.push("no zone".into());
        }
        // A road of one lane says so only beside curves of several (in a legend among them).
        if !shared(&|c| c.lanes.tag()) && !self.lanes.is_one() {
            // Beside keep-right curves a symmetric one says so.
            let other_rule = all
                .iter()
                .any(|c| !c.lanes.is_one() && c.lanes.rule != self.lanes.rule);
            let rule = match self.lanes.rule {
                LaneRuleName::Symmetric if other_rule => ", symmetric",
                _ => "",
            };
            parts.push(self.lanes.tag() + rule);
        } else if !shared(&|c| c.lanes.tag()) && !all.is_empty() {
            parts.push("1 lane".into());
        }
        if let Some(slow) = self.slow.filter(|_| !shared(&|c| format!("{:?}", c.slow))) {
            parts.push(slow.tag());
        }
        if parts.is_empty() {
            self.name(&[])
        } else {
            parts.join(", ")
        }
    }

    /// The model of the curve, without its ring.
    fn model_key(&self) -> (ModelKind, u32, Option<f64>, Option<f64>, InitialName) {
        (self.kind, self.vmax, self.p, self.p0, self.initial)
    }
}

/// The flux maximum of a curve.
#[derive(Clone, Debug, PartialEq)]
pub struct FluxMax {
    /// The density of the largest flux.
    pub c_m: Estimate,
    /// The largest flux.
    pub j_max: Estimate,
    /// The densities of the fitted points.
    pub window: (f64, f64),
    /// The fit's χ² per degree of freedom.
    pub chi2_per_dof: f64,
}

/// A sweep panel's grid points and curves, and its theory lines.
#[derive(Clone, Debug)]
pub struct SweepResult {
    /// The grid points, in grid order.
    pub points: Vec<Point>,
    /// The curves of equal model, vmax, p, start, ring and warm-up.
    pub curves: Vec<Curve>,
    /// The theory lines.
    pub lines: Vec<TheoryLine>,
}

/// A theory's flux over density at one `(model, vmax, p)`: a `[[sweep]]` table's `theory` entry.
#[derive(Clone, Debug)]
pub struct TheoryLine {
    /// Which theory.
    pub theory: TheoryName,
    /// Cluster size of an n-cluster line.
    pub n: Option<u32>,
    /// The model.
    pub kind: ModelKind,
    /// Largest speed.
    pub vmax: u32,
    /// Braking probability.
    pub p: Option<f64>,
    /// In increasing density.
    pub points: Vec<TheoryPoint>,
}

/// A theory line at one density.
#[derive(Clone, Debug)]
pub struct TheoryPoint {
    /// Index of the point's series in the panel.
    pub series: usize,
    /// Density.
    pub density: f64,
    /// The theory's flux.
    pub flux: f64,
    /// The theory's jammed fraction.
    pub jammed_fraction: f64,
    /// The theory's `P(0)`.
    pub gap_zero: f64,
    /// Total-variation distance of the theory's gap distribution to the Monte Carlo grid point
    /// at this density and model, with its error from the replicas (the accuracy table's
    /// measure), where the grid has that point.
    pub tv: Option<Estimate>,
    /// Every local maximum of the theory's gap distribution in `0..=x_max` (the peak rule
    /// without error bars).
    pub peaks: Vec<u64>,
}

impl TheoryPoint {
    /// What the theory's local maxima say (the regime rule of the Monte Carlo points).
    pub fn regime(&self) -> Regime {
        crate::peaks::regime(&self.peaks)
    }
}

impl TheoryLine {
    /// The legend's name for the line ("4-cluster, vmax = 2, p = 0.5").
    pub fn label(&self) -> String {
        let name = crate::config::theory_label(self.theory, self.n);
        match self.p {
            Some(p) => format!("{name}, vmax = {}, p = {p}", self.vmax),
            None => format!("{name}, vmax = {}", self.vmax),
        }
    }

    /// The densities of the line's points in `regime`, increasing.
    pub fn regime_densities(&self, regime: Regime) -> Vec<f64> {
        self.points
            .iter()
            .filter(|pt| pt.regime() == regime)
            .map(|pt| pt.density)
            .collect()
    }

    /// At how many of the densities it shares with the grid's decided points the line's regime
    /// is the Monte Carlo's, and how many it shares.
    pub fn regime_agreement(&self, sw: &SweepResult) -> (usize, usize) {
        let shared: Vec<bool> = self
            .points
            .iter()
            .filter_map(|pt| Some(self.mc_at(sw, pt.density)?.verdict()? == pt.regime()))
            .collect();
        (shared.iter().filter(|&&same| same).count(), shared.len())
    }

    /// The Monte Carlo point of `sw` at this line's model and density, if the grid has one.
    pub fn mc_at<'a>(&self, sw: &'a SweepResult, density: f64) -> Option<&'a Point> {
        sw.points.iter().find(|pt| {
            pt.kind == self.kind && pt.vmax == self.vmax && pt.p == self.p && pt.density == density
        })
    }
}

/// A sweep panel's analysis, from its series' data (`zoned`: the panel has zones).
pub fn analyse(sweep: &Sweep, series: &[SeriesResult], zoned: bool) -> SweepResult {
    let points: Vec<Point> = series
        .iter()
        .enumerate()
        .filter_map(|(i, s)| {
            let mc = s.mc.as_ref()?;
            let ModelColumns { kind, vmax, p } = s.series.model_columns();
            let (p0, initial) = s.series.source.start_columns();
            let all = find_peaks(&s.points, &s.per_replica, PEAK_SIGMAS);
            let mut by_prominence: Vec<&Peak> = all.iter().collect();
            by_prominence.sort_by(|a, b| b.prominence.total_cmp(&a.prominence));
            Some(Point {
                series: i,
                kind,
                vmax,
                p,
                p0,
                initial,
                // An open road's density is measured in its window.
                density: mc.window_density.map_or(s.series.density(), |w| w.mean),
                length: s.series.length().unwrap_or(0),
                warmup: s.series.mc().map_or(0, |m| m.warmup),
                zone: s.series.mc().map_or(ZoneChange::default(), |m| m.zone),
                homogeneous: s.series.mc().is_some_and(|m| m.homogeneous),
                lanes: s.series.mc().map_or(LaneSpec::ONE, |m| m.lanes),
                lane_summary: mc.lanes.clone(),
                slow: s.series.mc().and_then(|m| m.slow),
                kind_summary: mc.kinds.clone(),
                flux: mc.flux,
                jammed_fraction: mc.jammed_fraction,
                gap_zero: s.points.first().copied().unwrap_or(Estimate {
                    mean: 0.0,
                    stderr: 0.0,
                }),
                flux_drift: mc.flux_drift,
                peaks: all.iter().filter(|k| k.significant).map(|k| k.x).collect(),
                second: by_prominence.get(1).map(|&k| k.clone()),
                jammed_replicas: s
                    .per_replica
                    .iter()
                    .filter(|h| h.first().is_some_and(|&p0| p0 >= JAMMED_FRACTION))
                    .count(),
                replicas: s.per_replica.len(),
                mass_in_range: s.points.iter().map(|e| e.mean).sum(),
            })
        })
        .collect();
    let curves = curves(&points, sweep, zoned);
    SweepResult {
        points,
        curves,
        lines: theory_lines(series),
    }
}

/// The panel's theory series grouped into lines of equal theory, `n`, model, `vmax` and `p`, in
/// the order they first appear, each in increasing density.
fn theory_lines(series: &[SeriesResult]) -> Vec<TheoryLine> {
    let mut out: Vec<TheoryLine> = Vec::new();
    for (i, s) in series.iter().enumerate() {
        let SeriesSource::Theory(t) = &s.series.source else {
            continue;
        };
        let (Some(flux), Some(jammed_fraction)) = (s.theory_flux, s.theory_jammed_fraction) else {
            continue;
        };
        let curve: Vec<f64> = s.points.iter().map(|e| e.mean).collect();
        let tv = series
            .iter()
            .find(|m| m.series.is_mc() && m.series.same_point(&s.series))
            .map(|m| crate::distance::replica_distance(&m.per_replica, &curve));
        let point = TheoryPoint {
            series: i,
            density: t.density,
            flux,
            jammed_fraction,
            gap_zero: curve.first().copied().unwrap_or(0.0),
            tv,
            peaks: find_peaks(&s.points, &[], PEAK_SIGMAS)
                .iter()
                .filter(|k| k.significant)
                .map(|k| k.x)
                .collect(),
        };
        let same = |l: &TheoryLine| {
            l.theory == t.theory
                && l.n == t.n
                && l.kind == t.model
                && l.vmax == t.vmax
                && l.p == t.p
        };
        match out.iter_mut().find(|l| same(l)) {
            Some(l) => l.points.push(point),
            None => out.push(TheoryLine {
                theory: t.theory,
                n: t.n,
                kind: t.model,
                vmax: t.vmax,
                p: t.p,
                points: vec![point],
            }),
        }
    }
    for l in &mut out {
        l.points.sort_by(|a, b| a.density.total_cmp(&b.density));
    }
    out
}

fn curves(points: &[Point], sweep: &Sweep, zoned: bool) -> Vec<Curve> {
    let mut out: Vec<Curve> = Vec::new();
    for (i, pt) in points.iter().enumerate() {
        let key = (pt.kind, pt.vmax, pt.p, pt.p0, pt.initial);
        let same = |c: &Curve| {
            c.model_key() == key
                && (c.length, c.warmup) == (pt.length, pt.warmup)
                && (c.zone, c.homogeneous) == (pt.zone, pt.homogeneous)
                && c.lanes == pt.lanes
                && c.slow == pt.slow
        };
        match out.iter_mut().find(|c| same(c)) {
            Some(c) => c.points.push(i),
            None => out.push(Curve {
                kind: pt.kind,
                vmax: pt.vmax,
                p: pt.p,
                p0: pt.p0,
                initial: pt.initial,
                length: pt.length,
                warmup: pt.warmup,
                names_ring: (false, false),
                zone: pt.zone,
                homogeneous: pt.homogeneous,
                lanes: pt.lanes,
                slow: pt.slow,
                points: vec![i],
                maximum: Err(NoMaximum::NoPoints),
            }),
        }
    }
    // Curves by model, vmax, p, p0 and start, whatever the order of the tables.
    out.sort_by(|a, b| {
        (a.kind.as_str(), a.vmax)
            .cmp(&(b.kind.as_str(), b.vmax))
            .then(a.p.unwrap_or(0.0).total_cmp(&b.p.unwrap_or(0.0)))
            .then(a.p0.unwrap_or(0.0).total_cmp(&b.p0.unwrap_or(0.0)))
            .then(a.initial.as_str().cmp(b.initial.as_str()))
            .then((a.length, a.warmup).cmp(&(b.length, b.warmup)))
            .then(a.lanes.count.cmp(&b.lanes.count))
    });
    for i in 0..out.len() {
        let others = || out.iter().filter(|c| c.model_key() == out[i].model_key());
        let names_ring = (
            others().any(|c| c.length != out[i].length),
            others().any(|c| c.warmup != out[i].warmup),
        );
        out[i].names_ring = names_ring;
    }
    for c in &mut out {
        c.points
            .sort_by(|&a, &b| points[a].density.total_cmp(&points[b].density));
        let xy: Vec<(f64, Estimate)> = c
            .points
            .iter()
            .map(|&i| (points[i].density, points[i].flux))
            .collect();
        c.maximum = if sweep.plot == crate::config::SweepPlot::PhaseDiagram {
            // An open road's grid is over entry and exit: its density is an outcome.
            Err(NoMaximum::OpenRoad)
        } else if zoned && !c.homogeneous {
            // A bottleneck's J(c) has a plateau, not a maximum to fit a parabola to.
            Err(NoMaximum::Zoned)
        } else if c.initial.is_random() {
            flux_maximum(&xy, sweep.fit_half_width)
        } else {
            // A branch followed from a prepared start ends where its state does not survive;
            // its largest flux is that end, not a maximum of J(c).
            Err(NoMaximum::Branch)
        };
    }
    out
}

/// Why a curve of a sweep has no fitted flux maximum.
#[derive(Clone, Debug, PartialEq)]
pub enum NoMaximum {
    /// The curve has no points.
    NoPoints,
    /// The largest flux, at `c`, is within `h` grid points of an end of the density range.
    AtEnd {
        /// Its density.
        c: f64,
        /// The fit's half-width.
        h: usize,
    },
    /// The fit's normal equations are singular.
    Singular,
    /// The fitted parabola around `c` is not concave.
    NotConcave {
        /// The density of the largest flux.
        c: f64,
        /// The fitted curvature (`>= 0`).
        curvature: f64,
    },
    /// The vertex, at `c`, lies outside the fitted points.
    Outside {
        /// The vertex's density.
        c: f64,
    },
    /// An open road's sweep, whose density is an outcome of entry and exit.
    OpenRoad,
    /// A branch followed from a prepared start: its largest flux is where the branch ends.
    Branch,
    /// A ring with zones, whose flux has a plateau (`flux_plateau` claims measure it).
    Zoned,
}

impl std::fmt::Display for NoMaximum {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            NoMaximum::NoPoints => write!(f, "no grid points"),
            NoMaximum::AtEnd { c, h } => write!(
                f,
                "the largest flux is at c = {c}, within {h} grid points of the end of the \
                 density range: extend the range to fit the maximum"
            ),
            NoMaximum::Singular => write!(f, "the fit's normal equations are singular"),
            NoMaximum::NotConcave { c, curvature } => write!(
                f,
                "the flux around c = {c} is not concave (fitted curvature {curvature:.3e}): no \
                 maximum"
            ),
            NoMaximum::Outside { c } => write!(
                f,
                "the fitted maximum lies outside the fitted points (c = {c}): refine the grid"
            ),
            NoMaximum::OpenRoad => write!(f, "an open road's sweep: no maximum of J(c) fitted"),
            NoMaximum::Zoned => write!(
                f,
                "a ring with zones: its flux has a plateau, no maximum of J(c) is fitted"
            ),
            NoMaximum::Branch => write!(
                f,
                "a branch from a prepared start: no maximum fitted (see branch_end)"
            ),
        }
    }
}

/// The vertex of the weighted parabola through the largest `y` and `h` points either side.
pub fn flux_maximum(xy: &[(f64, Estimate)], h: usize) -> Result<FluxMax, NoMaximum> {
    let m = xy
        .iter()
        .enumerate()
        .max_by(|a, b| a.1 .1.mean.total_cmp(&b.1 .1.mean))
        .map(|(i, _)| i)
        .ok_or(NoMaximum::NoPoints)?;
    if m < h || m + h >= xy.len() {
        return Err(NoMaximum::AtEnd { c: xy[m].0, h });
    }
    let window = &xy[m - h..=m + h];
    let x0 = xy[m].0;
    let dx = (window[window.len() - 1].0 - window[0].0) / 2.0;
    // Grid points that no replica distinguished (flux exactly known, e.g. a full ring) get the
    // smallest positive error of the window, so that weights stay finite.
    let floor = window
        .iter()
        .map(|(_, e)| e.stderr)
        .filter(|&s| s > 0.0)
        .fold(f64::INFINITY, f64::min);
    let floor = if floor.is_finite() { floor } else { 1.0 };
    let mut a = [[0.0f64; 3]; 3];
    let mut rhs = [0.0f64; 3];
    for (x, e) in window {
        let u = (x - x0) / dx;
        let w = 1.0 / e.stderr.max(floor).powi(2);
        let f = [1.0, u, u * u];
        for i in 0..3 {
            rhs[i] += w * f[i] * e.mean;
            for j in 0..3 {
                a[i][j] += w * f[i] * f[j];
            }
        }
    }
    let cov = invert3(a).ok_or(NoMaximum::Singular)?;
    let beta: Vec<f64> = (0..3)
        .map(|i| (0..3).map(|j| cov[i][j] * rhs[j]).sum())
        .collect();
    let (b0, b1, b2) = (beta[0], beta[1], beta[2]);
    if b2 >= 0.0 {
        return Err(NoMaximum::NotConcave {
            c: x0,
            curvature: b2,
        });
    }
    let u = -b1 / (2.0 * b2);
    if u.abs() > 1.0 {
        return Err(NoMaximum::Outside { c: x0 + u * dx });
    }
    let var = |g: [f64; 3]| -> f64 {
        (0..3)
            .map(|i| (0..3).map(|j| g[i] * cov[i][j] * g[j]).sum::<f64>())
            .sum()
    };
    let gu = [0.0, -1.0 / (2.0 * b2), b1 / (2.0 * b2 * b2)];
    let gj = [1.0, -b1 / (2.0 * b2), b1 * b1 / (4.0 * b2 * b2)];
    let chi2: f64 = window
        .iter()
        .map(|(x, e)| {
            let u = (x - x0) / dx;
            ((e.mean - (b0 + b1 * u + b2 * u * u)) / e.stderr.max(floor)).powi(2)
        })
        .sum();
    Ok(FluxMax {
        c_m: Estimate {
            mean: x0 + u * dx,
            stderr: var(gu).max(0.0).sqrt() * dx,
        },
        j_max: Estimate {
            mean: b0 - b1 * b1 / (4.0 * b2),
            stderr: var(gj).max(0.0).sqrt(),
        },
        window: (window[0].0, window[window.len() - 1].0),
        chi2_per_dof: chi2 / (window.len() as f64 - 3.0).max(1.0),
    })
}

fn invert3(m: [[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let c = |i: usize, j: usize| {
        let (r0, r1) = ((i + 1) % 3, (i + 2) % 3);
        let (c0, c1) = ((j + 1) % 3, (j + 2) % 3);
        m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]
    };
    let det = m[0][0] * c(0, 0) + m[0][1] * c(0, 1) + m[0][2] * c(0, 2);
    if det.abs() < 1e-300 {
        return None;
    }
    let mut inv = [[0.0; 3]; 3];
    for (i, row) in inv.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            // The inverse is the transposed cofactor matrix over the determinant.
            *v = c(j, i) / det;
        }
    }
    Some(inv)
}

/// The exact `vmax = 1` flux (Eq. 49–50's infinite ring) on a fine density grid, for the
/// fundamental diagram's line; `None` where it is not defined (`p` outside `(0, 1)`).
pub fn exact_vmax1_flux(p: f64) -> Option<Vec<(f64, f64)>> {
    (1..400)
        .map(|k| {
            let c = k as f64 / 400.0;
            nasch_theory::two_cluster::flux(c, p).ok().map(|j| (c, j))
        })
        .collect()
}

/// A curve's label and the lowest and highest density of its coexistence region, if any.
pub type Edges = (String, Option<(f64, f64)>);

/// A replica counts as jammed for [`Curve::branch_end`] from this share of zero gaps on.
pub const JAMMED_FRACTION: f64 = 0.01;

/// Where a curve started from a prepared state leaves its branch, in increasing density. A
/// metastable state ends by a random event (a jam nucleates, or a jam dissolves), so per point
/// the replicas are counted that have a jam ([`Point::jammed_replicas`]), and the branch ends
/// where the majority changes side: the first density from which at least half the replicas
/// are jammed at every point (homogeneous start: the free branch ends; megajam start: the jam
/// survives). `None`: the curve has no such point (its grid does not reach the end).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BranchEnd {
    /// The largest density at which fewer than half the replicas jammed: the branch's end.
    pub free_up_to: Option<f64>,
    /// The next density of the curve, at which at least half of them did.
    pub jammed_from: Option<f64>,
}

impl Curve {
    /// Where the curve leaves its branch; `None` for a random start (no branch to leave).
    pub fn branch_end(&self, points: &[Point]) -> Option<BranchEnd> {
        if self.initial.is_random() {
            return None;
        }
        let pts: Vec<&Point> = self.points.iter().map(|&i| &points[i]).collect();
        let jammed = |p: &Point| 2 * p.jammed_replicas >= p.replicas.max(1);
        let k = pts.iter().rposition(|p| !jammed(p)).map_or(0, |k| k + 1);
        Some(BranchEnd {
            free_up_to: k.checked_sub(1).map(|i| pts[i].density),
            jammed_from: pts.get(k).map(|p| p.density),
        })
    }
}

/// The branch ends of every curve started from a prepared state, one Markdown row each:
/// `runs` holds each panel's id and sweep.
pub fn branch_table(runs: &[(String, SweepResult)]) -> String {
    let fmt = |x: Option<f64>| x.map_or("beyond the grid".to_string(), |x| format!("{x}"));
    let mut out = String::from(
        "| panel | curve | start | L | warm-up | free up to c | jammed from c | replicas jammed, by density |\n|---|---|---|---|---|---|---|---|\n",
    );
    for (id, sw) in runs {
        for c in &sw.curves {
            let Some(e) = c.branch_end(&sw.points) else {
                continue;
            };
            // The counts around the end: the points from two before the end to two after.
            let k = c
                .points
                .iter()
                .position(|&i| Some(sw.points[i].density) == e.jammed_from)
                .unwrap_or(c.points.len());
            let near: Vec<String> = c.points[k.saturating_sub(3)..(k + 2).min(c.points.len())]
                .iter()
                .map(|&i| {
                    let p = &sw.points[i];
                    format!("{}: {}/{}", p.density, p.jammed_replicas, p.replicas)
                })
                .collect();
            out += &format!(
                "| {id} | {} | {} | {} | {} | {} | {} | {} |\n",
                c.label(),
                c.initial.as_str(),
                c.length,
                c.warmup,
                fmt(e.free_up_to),
                fmt(e.jammed_from),
                near.join(", ")
            );
        }
    }
    out
}

/// The densities where each curve's points coexist (lowest and highest), per curve in order.
pub fn coexistence_edges(sw: &SweepResult) -> Vec<Edges> {
    sw.curves
        .iter()
        .map(|c| {
            let cs = c.coexistence_densities(&sw.points);
            let edges = cs.first().map(|&lo| (lo, cs[cs.len() - 1]));
            (c.label(), edges)
        })
        .collect()
}

/// How far the edges of the coexistence region move between seeds: a Markdown table with one
/// row per curve, the edges of each seed and their largest differences. `runs` holds each
/// seed and its sweep.
pub fn edges_table(runs: &[(u64, SweepResult)]) -> String {
    let Some((_, first)) = runs.first() else {
        return String::new();
    };
    let per_seed: Vec<Vec<Edges>> = runs.iter().map(|(_, sw)| coexistence_edges(sw)).collect();
    let seeds: Vec<String> = runs.iter().map(|(s, _)| s.to_string()).collect();
    let mut out = format!(
        "| curve | lower edge c (seeds {}) | upper edge c | largest move of an edge |\n|---|---|---|---|\n",
        seeds.join(", ")
    );
    let fmt = |x: Option<f64>| x.map_or("–".to_string(), |x| format!("{x}"));
    let mut worst: f64 = 0.0;
    for (k, curve) in first.curves.iter().enumerate() {
        let edges: Vec<Option<(f64, f64)>> = per_seed.iter().map(|e| e[k].1).collect();
        let lows: Vec<String> = edges.iter().map(|e| fmt(e.map(|e| e.0))).collect();
        let highs: Vec<String> = edges.iter().map(|e| fmt(e.map(|e| e.1))).collect();
        let spread = |f: fn((f64, f64)) -> f64| {
            let v: Vec<f64> = edges.iter().flatten().map(|&e| f(e)).collect();
            if v.is_empty() {
                return None;
            }
            let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            Some(hi - lo)
        };
        let present = edges.iter().filter(|e| e.is_some()).count();
        let moved = match (spread(|e| e.0), spread(|e| e.1)) {
            _ if present == 0 => "no region for any seed".to_string(),
            (Some(a), Some(b)) if present == edges.len() => {
                worst = worst.max(a).max(b);
                format!("{:.2}", a.max(b))
            }
            _ => format!("region found for {present} of {} seeds", edges.len()),
        };
        out += &format!(
            "| {} | {} | {} | {moved} |\n",
            curve.label(),
            lows.join(", "),
            highs.join(", ")
        );
    }
    out += &format!(
        "\nWhere every seed finds the region, no edge moves by more than {worst:.2} in c.\n"
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn e(mean: f64, stderr: f64) -> Estimate {
        Estimate { mean, stderr }
    }

    #[test]
    fn a_parabola_is_fitted_exactly() {
        let xy: Vec<(f64, Estimate)> = (0..11)
            .map(|k| {
                let x = k as f64 * 0.1;
                (x, e(0.3 - 2.0 * (x - 0.43).powi(2), 0.01))
            })
            .collect();
        let m = flux_maximum(&xy, 2).unwrap();
        assert!((m.c_m.mean - 0.43).abs() < 1e-12, "{m:?}");
        assert!((m.j_max.mean - 0.3).abs() < 1e-12);
        assert!(m.chi2_per_dof < 1e-20);
        assert!((m.window.0 - 0.2).abs() < 1e-12 && (m.window.1 - 0.6).abs() < 1e-12);
        // The errors scale with the data's.
        let noisy: Vec<_> = xy.iter().map(|&(x, y)| (x, e(y.mean, 0.02))).collect();
        let n = flux_maximum(&noisy, 2).unwrap();
        assert!((n.c_m.stderr / m.c_m.stderr - 2.0).abs() < 1e-9);
    }

    #[test]
    fn the_error_is_the_spread_of_refits() {
        // The delta-method error against the spread of fits to noisy copies of the data.
        let truth = |x: f64| 0.25 - 3.0 * (x - 0.52).powi(2);
        let sigma = 0.002;
        let mut state = 12345u64;
        let mut gauss = || {
            // Box-Muller on a small LCG: deterministic noise for a test.
            let mut u = || {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
            };
            let (a, b) = (u(), u());
            (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
        };
        let fits: Vec<FluxMax> = (0..2000)
            .map(|_| {
                let xy: Vec<_> = (0..11)
                    .map(|k| {
                        let x = 0.3 + k as f64 * 0.05;
                        (x, e(truth(x) + sigma * gauss(), sigma))
                    })
                    .collect();
                flux_maximum(&xy, 2).unwrap()
            })
            .collect();
        let cs: Vec<f64> = fits.iter().map(|f| f.c_m.mean).collect();
        let spread = Estimate::from_replicas(&cs).stderr * (cs.len() as f64).sqrt();
        let predicted = fits[0].c_m.stderr;
        assert!(
            (spread / predicted - 1.0).abs() < 0.1,
            "{spread} vs {predicted}"
        );
    }

    #[test]
    fn no_maximum_at_the_edge() {
        let xy: Vec<_> = (0..6).map(|k| (k as f64, e(k as f64, 0.1))).collect();
        assert!(matches!(
            flux_maximum(&xy, 2),
            Err(NoMaximum::AtEnd { h: 2, .. })
        ));
        let why = flux_maximum(&xy, 2).unwrap_err().to_string();
        assert!(why.contains("extend"));
    }
}
