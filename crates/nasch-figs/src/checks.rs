//! The paper's claims as declarative expectations (`[[expect]]` in a panel config), and their
//! evaluation on freshly computed data.
//!
//! # Kinds
//!
//! | key | claim about each selected series |
//! |---|---|
//! | `peaks = n` | exactly `n` significant local maxima in `0..=x_max` |
//! | `peak_at = x` | one of the significant maxima is at `x` |
//! | `mode_at = x`, `mode_at_least = x`, `mode_at_most = x` | position of the largest `P(x)` |
//! | `mass_below = { x, max, min }` | `Σ_{x' < x} P(x')` within the bounds given |
//! | `mass_at = { x, max, min }` | `P(x)` within the bounds given |
//! | `agrees_with = "two_cluster"` | every bin of a Monte Carlo series agrees with the theory at its density |
//! | `stationary = true` | the flux of the second half of the measurement equals that of the first half within the error bars: the warm-up removed the initial state |
//!
//! and about the selected series taken together, in increasing density:
//!
//! | key | claim |
//! |---|---|
//! | `increasing_at = x` | `P(x)` grows with the density, each step significant |
//! | `outer_peak_decreasing = true` | the largest-x significant peak moves to smaller x (never up, strictly down overall) |
//! | `differs_more_at_lower_density = "two_cluster"` | the total-variation distance to the `vmax = 1` theory at the same `c` and `p` (mass beyond `x_max` lumped into one bin) shrinks as `c` grows, each step significant |
//!
//! `series` selects by density (`series = 0.08`), by label (`series = "c = 0.08"`) or a list of
//! either; without it, every series (the Monte Carlo ones for `agrees_with`, `stationary` and
//! `differs_more_at_lower_density`). A density picks the Monte Carlo series at that density if
//! there is one, else the theory curve. `sigmas = k` overrides the significance threshold.
//!
//! # What counts as a peak
//!
//! A local maximum at `x` is *significant* when its prominence (the height above the higher of
//! the two minima that separate it from higher ground, or from the ends of `0..=x_max`) is
//!
//! * at least `k` standard errors of that height difference, estimated from the replicas as the
//!   spread of the per-replica differences `P_r(x) − P_r(base)` (so correlations between bins are
//!   accounted for), with `k = 4` by default; and
//! * at least 1 % of the largest `P` in the series, so that a wiggle too small to see in the
//!   figure is not a peak however precise the data.
//!
//! For a theory curve (no error bars) only the second condition applies. A 4σ threshold makes a
//! noise maximum in one of the ~30 bins of a series a rare event (one-sided normal tail 3e-5 per
//! bin); `cargo xtask check --quick --seeds 20` shows that every claim holds for 20 seeds at
//! quick statistics, and the full-statistics run agrees.
//!
//! Agreement with a theory allows `k σ + 1/L` per bin (`k = 5` by default), `1/L` being the
//! finite-ring difference measured in `nasch-theory`'s `finite_size` example (at most `0.56/L`).

use crate::config::{Panel, Source, SourceName};
use crate::runner::{PanelResult, SeriesResult};
use nasch_theory::Theory;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use toml::Spanned;

/// Default significance, in standard errors, for peaks and orderings.
pub const PEAK_SIGMAS: f64 = 4.0;
/// Default agreement tolerance, in standard errors, for `agrees_with`.
pub const AGREE_SIGMAS: f64 = 5.0;
/// A peak's prominence must also be this fraction of the series' largest `P`.
pub const MIN_PROMINENCE_FRACTION: f64 = 0.01;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawExpect {
    series: Option<Spanned<toml::Value>>,
    peaks: Option<u64>,
    peak_at: Option<u64>,
    mode_at: Option<u64>,
    mode_at_least: Option<u64>,
    mode_at_most: Option<u64>,
    mass_below: Option<Spanned<RawBound>>,
    mass_at: Option<Spanned<RawBound>>,
    agrees_with: Option<SourceName>,
    increasing_at: Option<u64>,
    outer_peak_decreasing: Option<bool>,
    differs_more_at_lower_density: Option<SourceName>,
    stationary: Option<bool>,
    sigmas: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBound {
    x: u64,
    max: Option<f64>,
    min: Option<f64>,
}

/// Bounds on a probability mass.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Bound {
    pub x: u64,
    pub min: f64,
    pub max: f64,
}

/// One claim.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Claim {
    Peaks(usize),
    PeakAt(u64),
    ModeAt(u64),
    ModeAtLeast(u64),
    ModeAtMost(u64),
    MassBelow(Bound),
    MassAt(Bound),
    AgreesWith(String),
    IncreasingAt(u64),
    OuterPeakDecreasing,
    DiffersMoreAtLowerDensity(String),
    Stationary,
}

/// A claim about one series (or, for the orderings, a list of series), with where it came from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Expectation {
    pub claim: Claim,
    /// Indices into the panel's series.
    pub series: Vec<usize>,
    pub sigmas: f64,
    /// 1-based line of the `[[expect]]` table.
    pub line: usize,
}

fn is_ordering(c: &Claim) -> bool {
    matches!(
        c,
        Claim::IncreasingAt(_) | Claim::OuterPeakDecreasing | Claim::DiffersMoreAtLowerDensity(_)
    )
}

/// Resolves one selector (a density or a label) to a series index.
fn select(
    src: &Source,
    value: &toml::Value,
    at: usize,
    panel: &Panel,
    field: &str,
) -> Result<usize, crate::config::ConfigError> {
    let labels = || {
        panel
            .series
            .iter()
            .map(|s| format!("\"{}\"", s.label))
            .collect::<Vec<_>>()
            .join(", ")
    };
    match value {
        toml::Value::String(l) => {
            panel
                .series
                .iter()
                .position(|s| &s.label == l)
                .ok_or_else(|| {
                    src.error(
                        Some(at),
                        field,
                        format!("no series is labelled \"{l}\"; the labels are {}", labels()),
                    )
                })
        }
        toml::Value::Float(_) | toml::Value::Integer(_) => {
            let c = match value {
                toml::Value::Float(f) => *f,
                toml::Value::Integer(i) => *i as f64,
                _ => unreachable!(),
            };
            let matching: Vec<usize> = (0..panel.series.len())
                .filter(|&i| (panel.series[i].density_requested - c).abs() < 1e-12)
                .collect();
            let mc: Vec<usize> = matching
                .iter()
                .copied()
                .filter(|&i| panel.series[i].is_mc())
                .collect();
            let pick = if mc.is_empty() { matching } else { mc };
            match pick.as_slice() {
                [i] => Ok(*i),
                [] => Err(src.error(
                    Some(at),
                    field,
                    format!("no series has density {c}; the series are {}", labels()),
                )),
                _ => Err(src.error(
                    Some(at),
                    field,
                    format!(
                        "several series have density {c}; select one by its label: {}",
                        labels()
                    ),
                )),
            }
        }
        other => Err(src.error(
            Some(at),
            field,
            format!(
                "expected a density, a label or a list of them, got {}",
                other.type_str()
            ),
        )),
    }
}

pub(crate) fn parse_expectations(
    src: &Source,
    raw: &[Spanned<RawExpect>],
    panel: &Panel,
) -> Result<Vec<Expectation>, crate::config::ConfigError> {
    let mut out = Vec::new();
    for (i, e) in raw.iter().enumerate() {
        let field = |k: &str| format!("expect[{i}].{k}");
        let start = e.span().start;
        let line = src.error(Some(start), "", "").line.map_or(0, |l| l.0);
        let r = e.get_ref();
        let sigmas = match r.sigmas {
            Some(k) if k.is_finite() && k > 0.0 => Some(k),
            Some(k) => {
                return Err(src.error(
                    Some(start),
                    field("sigmas"),
                    format!("sigmas must be a positive number, got {k}"),
                ))
            }
            None => None,
        };
        let selected: Option<Vec<usize>> = match &r.series {
            None => None,
            Some(v) => {
                let at = v.span().start;
                Some(match v.get_ref() {
                    toml::Value::Array(items) => items
                        .iter()
                        .map(|x| select(src, x, at, panel, &field("series")))
                        .collect::<Result<_, _>>()?,
                    x => vec![select(src, x, at, panel, &field("series"))?],
                })
            }
        };
        let bound =
            |b: &Spanned<RawBound>, name: &str| -> Result<Bound, crate::config::ConfigError> {
                let rb = b.get_ref();
                let (min, max) = (rb.min.unwrap_or(0.0), rb.max.unwrap_or(1.0));
                if rb.min.is_none() && rb.max.is_none() {
                    return Err(src.error(
                        Some(b.span().start),
                        field(name),
                        "give `max`, `min` or both",
                    ));
                }
                if !(min.is_finite() && max.is_finite() && min <= max) {
                    return Err(src.error(
                        Some(b.span().start),
                        field(name),
                        format!("need finite min <= max, got min = {min}, max = {max}"),
                    ));
                }
                if rb.x > panel.x_max + 1 {
                    return Err(src.error(
                        Some(b.span().start),
                        field(name),
                        format!(
                            "x = {} is beyond figure.x_max + 1 = {}",
                            rb.x,
                            panel.x_max + 1
                        ),
                    ));
                }
                Ok(Bound { x: rb.x, min, max })
            };
        let theory_name =
            |s: SourceName, name: &str| -> Result<String, crate::config::ConfigError> {
                if s == SourceName::Mc {
                    Err(src.error(
                        Some(start),
                        field(name),
                        "name a theory: \"mean_field\" or \"two_cluster\"",
                    ))
                } else {
                    Ok(s.as_str().to_string())
                }
            };
        let mut claims: Vec<(Claim, &str)> = Vec::new();
        if let Some(n) = r.peaks {
            claims.push((Claim::Peaks(n as usize), "peaks"));
        }
        if let Some(x) = r.peak_at {
            claims.push((Claim::PeakAt(x), "peak_at"));
        }
        if let Some(x) = r.mode_at {
            claims.push((Claim::ModeAt(x), "mode_at"));
        }
        if let Some(x) = r.mode_at_least {
            claims.push((Claim::ModeAtLeast(x), "mode_at_least"));
        }
        if let Some(x) = r.mode_at_most {
            claims.push((Claim::ModeAtMost(x), "mode_at_most"));
        }
        if let Some(b) = &r.mass_below {
            claims.push((Claim::MassBelow(bound(b, "mass_below")?), "mass_below"));
        }
        if let Some(b) = &r.mass_at {
            claims.push((Claim::MassAt(bound(b, "mass_at")?), "mass_at"));
        }
        if let Some(t) = r.agrees_with {
            claims.push((
                Claim::AgreesWith(theory_name(t, "agrees_with")?),
                "agrees_with",
            ));
        }
        if let Some(x) = r.increasing_at {
            claims.push((Claim::IncreasingAt(x), "increasing_at"));
        }
        for (set, claim, name) in [
            (
                r.outer_peak_decreasing,
                Claim::OuterPeakDecreasing,
                "outer_peak_decreasing",
            ),
            (r.stationary, Claim::Stationary, "stationary"),
        ] {
            match set {
                Some(true) => claims.push((claim, name)),
                Some(false) => {
                    return Err(src.error(
                        Some(start),
                        field(name),
                        "only `true` is meaningful; remove the key otherwise",
                    ))
                }
                None => {}
            }
        }
        if let Some(t) = r.differs_more_at_lower_density {
            claims.push((
                Claim::DiffersMoreAtLowerDensity(theory_name(t, "differs_more_at_lower_density")?),
                "differs_more_at_lower_density",
            ));
        }
        if claims.is_empty() {
            return Err(src.error(
                Some(start),
                format!("expect[{i}]"),
                "no claim: give one of peaks, peak_at, mode_at, mode_at_least, mode_at_most, mass_below, mass_at, agrees_with, stationary, increasing_at, outer_peak_decreasing, differs_more_at_lower_density",
            ));
        }
        for (claim, name) in claims {
            let x_limit = match claim {
                Claim::PeakAt(x)
                | Claim::ModeAt(x)
                | Claim::ModeAtLeast(x)
                | Claim::ModeAtMost(x)
                | Claim::IncreasingAt(x) => Some(x),
                _ => None,
            };
            if let Some(x) = x_limit {
                if x > panel.x_max {
                    return Err(src.error(
                        Some(start),
                        field(name),
                        format!("x = {x} is beyond figure.x_max = {}", panel.x_max),
                    ));
                }
            }
            let mc_only = matches!(
                claim,
                Claim::AgreesWith(_) | Claim::DiffersMoreAtLowerDensity(_) | Claim::Stationary
            );
            let series: Vec<usize> = match &selected {
                Some(s) => s.clone(),
                None => (0..panel.series.len())
                    .filter(|&j| !mc_only || panel.series[j].is_mc())
                    .collect(),
            };
            if mc_only {
                if let Some(&j) = series.iter().find(|&&j| !panel.series[j].is_mc()) {
                    return Err(src.error(
                        Some(start),
                        field(name),
                        format!(
                            "series \"{}\" is a theory curve; this claim is about Monte Carlo data",
                            panel.series[j].label
                        ),
                    ));
                }
            }
            if series.is_empty() {
                return Err(src.error(Some(start), field(name), "no series to check"));
            }
            if let Claim::AgreesWith(t) = &claim {
                let theory = SourceName::parse_name(t)
                    .and_then(|s| s.theory())
                    .expect("validated above");
                for &j in &series {
                    let s = &panel.series[j];
                    nasch_theory::distribution(
                        theory,
                        panel.observable.theory(),
                        s.vmax,
                        s.density,
                        s.p.unwrap_or(0.0),
                        0,
                    )
                    .map_err(|e| {
                        src.error(
                            Some(start),
                            field(name),
                            format!("series \"{}\": {e}", s.label),
                        )
                    })?;
                }
            }
            let sigmas = sigmas.unwrap_or(if matches!(claim, Claim::AgreesWith(_)) {
                AGREE_SIGMAS
            } else {
                PEAK_SIGMAS
            });
            if is_ordering(&claim) {
                if series.len() < 2 {
                    return Err(src.error(
                        Some(start),
                        field(name),
                        "an ordering needs at least two series",
                    ));
                }
                let mut sorted = series.clone();
                sorted
                    .sort_by(|&a, &b| panel.series[a].density.total_cmp(&panel.series[b].density));
                out.push(Expectation {
                    claim,
                    series: sorted,
                    sigmas,
                    line,
                });
            } else {
                for j in series {
                    out.push(Expectation {
                        claim: claim.clone(),
                        series: vec![j],
                        sigmas,
                        line,
                    });
                }
            }
        }
    }
    Ok(out)
}

impl SourceName {
    fn parse_name(s: &str) -> Option<SourceName> {
        match s {
            "mc" => Some(SourceName::Mc),
            "mean_field" => Some(SourceName::MeanField),
            "two_cluster" => Some(SourceName::TwoCluster),
            _ => None,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Evaluation.

/// A local maximum and how significant it is.
#[derive(Clone, Debug, PartialEq)]
pub struct Peak {
    pub x: u64,
    pub height: f64,
    pub height_err: f64,
    pub prominence: f64,
    /// Standard error of the prominence (0 for theory).
    pub prominence_err: f64,
    /// Where the separating minimum is.
    pub base: u64,
    pub significant: bool,
}

/// Standard error of `P(a) − P(b)` from the replicas (0 without replicas).
fn diff_err(s: &SeriesResult, a: usize, b: usize) -> f64 {
    let r = &s.per_replica;
    if r.len() < 2 {
        return 0.0;
    }
    let d: Vec<f64> = r.iter().map(|v| v[a] - v[b]).collect();
    nasch_core::Estimate::from_replicas(&d).stderr
}

/// Every local maximum of the series with its prominence; see the module docs for the rule.
pub fn peaks(s: &SeriesResult, sigmas: f64) -> Vec<Peak> {
    let p: Vec<f64> = s.points.iter().map(|e| e.mean).collect();
    let n = p.len();
    let top = p.iter().cloned().fold(0.0, f64::max);
    let mut out = Vec::new();
    let mut x = 0;
    while x < n {
        // A plateau [x, end] of equal values.
        let mut end = x;
        while end + 1 < n && p[end + 1] == p[x] {
            end += 1;
        }
        let rises = x == 0 || p[x - 1] < p[x];
        let falls = end == n - 1 || p[end + 1] < p[x];
        if rises && falls && p[x] > 0.0 {
            // Minimum between x and the nearest higher point on each side (or the end).
            let mut left: Option<usize> = None;
            let mut i = x;
            while i > 0 {
                i -= 1;
                if p[i] > p[x] {
                    break;
                }
                if left.is_none_or(|l| p[i] < p[l]) {
                    left = Some(i);
                }
            }
            let mut right: Option<usize> = None;
            let mut i = end;
            while i + 1 < n {
                i += 1;
                if p[i] > p[x] {
                    break;
                }
                if right.is_none_or(|r| p[i] < p[r]) {
                    right = Some(i);
                }
            }
            let base = match (left, right) {
                (Some(l), Some(r)) => Some(if p[l] >= p[r] { l } else { r }),
                (a, b) => a.or(b),
            };
            let (prominence, prominence_err, base) = match base {
                Some(b) => (p[x] - p[b], diff_err(s, x, b), b),
                None => (p[x], s.points[x].stderr, x),
            };
            let significant = prominence >= MIN_PROMINENCE_FRACTION * top
                && prominence >= sigmas * prominence_err;
            out.push(Peak {
                x: x as u64,
                height: p[x],
                height_err: s.points[x].stderr,
                prominence,
                prominence_err,
                base: base as u64,
                significant,
            });
        }
        x = end + 1;
    }
    out
}

/// The outcome of one expectation.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub passed: bool,
    /// One line: the claim, the series, what was observed.
    pub summary: String,
    /// On failure: the numbers that decided.
    pub details: String,
}

fn fmt_peaks(ps: &[Peak]) -> String {
    if ps.is_empty() {
        return "no local maxima".into();
    }
    ps.iter()
        .map(|k| {
            let z = if k.prominence_err > 0.0 {
                format!(" = {:.1}σ", k.prominence / k.prominence_err)
            } else {
                String::new()
            };
            format!(
                "x={} P={:.5}±{:.5} prominence {:.5}±{:.5}{z} over x={}{}",
                k.x,
                k.height,
                k.height_err,
                k.prominence,
                k.prominence_err,
                k.base,
                if k.significant {
                    ""
                } else {
                    " (not significant)"
                }
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

fn mode(s: &SeriesResult) -> u64 {
    let mut best = 0;
    for (i, e) in s.points.iter().enumerate() {
        if e.mean > s.points[best].mean {
            best = i;
        }
    }
    best as u64
}

/// `Σ_{x' in range} P(x')` and its standard error from the replicas.
fn mass(s: &SeriesResult, range: std::ops::Range<usize>) -> (f64, f64) {
    let m: f64 = s.points[range.clone()].iter().map(|e| e.mean).sum();
    if s.per_replica.len() < 2 {
        return (m, 0.0);
    }
    let per: Vec<f64> = s
        .per_replica
        .iter()
        .map(|v| v[range.clone()].iter().sum())
        .collect();
    (m, nasch_core::Estimate::from_replicas(&per).stderr)
}

fn theory_curve(panel: &Panel, s: &SeriesResult, t: &str, vmax: u32) -> Vec<f64> {
    let theory = SourceName::parse_name(t)
        .and_then(|x| x.theory())
        .unwrap_or(Theory::TwoCluster);
    nasch_theory::distribution(
        theory,
        panel.observable.theory(),
        vmax,
        s.series.density,
        s.series.p.unwrap_or(0.0),
        panel.x_max,
    )
    .unwrap_or_else(|_| vec![f64::NAN; panel.bins()])
}

/// Evaluates one expectation on a panel's data.
pub fn evaluate(e: &Expectation, r: &PanelResult) -> Outcome {
    let panel = &r.panel;
    let one = &r.series[e.series[0]];
    let name = |s: &SeriesResult| format!("\"{}\"", s.series.label);
    let mut details = String::new();
    let (passed, summary) = match &e.claim {
        Claim::Peaks(n) => {
            let ps = peaks(one, e.sigmas);
            let sig: Vec<u64> = ps.iter().filter(|k| k.significant).map(|k| k.x).collect();
            let _ = write!(details, "maxima: {}", fmt_peaks(&ps));
            (
                sig.len() == *n,
                format!(
                    "{}: peaks = {n}: found {} at x = {sig:?}",
                    name(one),
                    sig.len()
                ),
            )
        }
        Claim::PeakAt(x) => {
            let ps = peaks(one, e.sigmas);
            let sig: Vec<u64> = ps.iter().filter(|k| k.significant).map(|k| k.x).collect();
            let _ = write!(details, "maxima: {}", fmt_peaks(&ps));
            (
                sig.contains(x),
                format!(
                    "{}: peak_at = {x}: significant peaks at x = {sig:?}",
                    name(one)
                ),
            )
        }
        Claim::ModeAt(x) | Claim::ModeAtLeast(x) | Claim::ModeAtMost(x) => {
            let m = mode(one);
            let ok = match e.claim {
                Claim::ModeAt(_) => m == *x,
                Claim::ModeAtLeast(_) => m >= *x,
                _ => m <= *x,
            };
            let what = match e.claim {
                Claim::ModeAt(_) => "mode_at",
                Claim::ModeAtLeast(_) => "mode_at_least",
                _ => "mode_at_most",
            };
            let pm = one.points[m as usize];
            let _ = write!(
                details,
                "largest P at x = {m}: {:.5} ± {:.5}",
                pm.mean, pm.stderr
            );
            (
                ok,
                format!("{}: {what} = {x}: most probable x = {m}", name(one)),
            )
        }
        Claim::MassBelow(b) | Claim::MassAt(b) => {
            let below = matches!(e.claim, Claim::MassBelow(_));
            let range = if below {
                0..b.x as usize
            } else {
                b.x as usize..b.x as usize + 1
            };
            let (m, err) = mass(one, range);
            let what = if below {
                format!("P(x < {})", b.x)
            } else {
                format!("P({})", b.x)
            };
            let _ = write!(
                details,
                "{what} = {m:.6} ± {err:.6}, allowed [{}, {}]",
                b.min, b.max
            );
            (
                m >= b.min && m <= b.max,
                format!(
                    "{}: {what} = {m:.5} ± {err:.5} in [{}, {}]",
                    name(one),
                    b.min,
                    b.max
                ),
            )
        }
        Claim::AgreesWith(t) => {
            let th = theory_curve(panel, one, t, one.series.vmax);
            let allowance = 1.0 / one.series.length.unwrap_or(u64::MAX) as f64;
            let mut worst = (0usize, 0.0f64);
            let mut bad = Vec::new();
            for (x, (pt, &tv)) in one.points.iter().zip(&th).enumerate() {
                let tol = e.sigmas * pt.stderr + allowance;
                let d = (pt.mean - tv).abs();
                let z = if pt.stderr > 0.0 { d / pt.stderr } else { 0.0 };
                if z > worst.1 {
                    worst = (x, z);
                }
                if d > tol || !tv.is_finite() {
                    bad.push(format!(
                        "x={x}: MC {:.6} ± {:.6}, theory {tv:.6}, |diff| {d:.2e} > {tol:.2e}",
                        pt.mean, pt.stderr
                    ));
                }
            }
            let _ = write!(details, "{}", bad.join("; "));
            (
                bad.is_empty(),
                format!(
                    "{}: agrees_with = {t} in all {} bins within {}σ + 1/L (largest deviation {:.1}σ at x = {})",
                    name(one),
                    th.len(),
                    e.sigmas,
                    worst.1,
                    worst.0
                ),
            )
        }
        Claim::Stationary => {
            let d = one
                .mc
                .as_ref()
                .map(|m| m.flux_drift)
                .expect("Monte Carlo series");
            let z = if d.stderr > 0.0 {
                d.mean.abs() / d.stderr
            } else {
                0.0
            };
            let _ = write!(
                details,
                "flux(second half) − flux(first half) = {:.3e} ± {:.3e}: the warm-up is too short",
                d.mean, d.stderr
            );
            (
                z <= e.sigmas,
                format!("{}: stationary: flux drift between the halves of the run {:.2e} ± {:.2e} ({z:.1}σ)", name(one), d.mean, d.stderr),
            )
        }
        Claim::IncreasingAt(x) => {
            let xs = *x as usize;
            let vals: Vec<_> = e
                .series
                .iter()
                .map(|&j| (&r.series[j], r.series[j].points[xs]))
                .collect();
            let mut ok = true;
            let mut parts = Vec::new();
            for w in vals.windows(2) {
                let (a, b) = (w[0].1, w[1].1);
                let err = (a.stderr.powi(2) + b.stderr.powi(2)).sqrt();
                let step_ok = b.mean - a.mean > e.sigmas * err && b.mean > a.mean;
                ok &= step_ok;
                parts.push(format!(
                    "c={}→{}: {:.5}→{:.5} (Δ = {:.5} ± {:.5}){}",
                    w[0].0.series.density,
                    w[1].0.series.density,
                    a.mean,
                    b.mean,
                    b.mean - a.mean,
                    err,
                    if step_ok { "" } else { " not significant" }
                ));
            }
            let _ = write!(details, "{}", parts.join("; "));
            let seq: Vec<String> = vals.iter().map(|(_, v)| format!("{:.4}", v.mean)).collect();
            (
                ok,
                format!(
                    "increasing_at = {x}: P({x}) = {} for c = {}",
                    seq.join(" < "),
                    densities(r, &e.series)
                ),
            )
        }
        Claim::OuterPeakDecreasing => {
            let pos: Vec<Option<u64>> = e
                .series
                .iter()
                .map(|&j| {
                    peaks(&r.series[j], e.sigmas)
                        .iter()
                        .filter(|k| k.significant)
                        .map(|k| k.x)
                        .max()
                })
                .collect();
            let known: Vec<u64> = pos.iter().flatten().copied().collect();
            let ok = known.len() == pos.len()
                && known.windows(2).all(|w| w[1] <= w[0])
                && known.first() > known.last();
            for &j in &e.series {
                let _ = write!(
                    details,
                    "{}: {}. ",
                    name(&r.series[j]),
                    fmt_peaks(&peaks(&r.series[j], e.sigmas))
                );
            }
            (
                ok,
                format!(
                    "outer_peak_decreasing: outermost significant peak at x = {} for c = {}",
                    pos.iter()
                        .map(|p| p.map_or("none".into(), |x| x.to_string()))
                        .collect::<Vec<String>>()
                        .join(", "),
                    densities(r, &e.series)
                ),
            )
        }
        Claim::DiffersMoreAtLowerDensity(t) => {
            let mut tv = Vec::new();
            for &j in &e.series {
                let s = &r.series[j];
                let th = theory_curve(panel, s, t, 1);
                let per: Vec<f64> = s
                    .per_replica
                    .iter()
                    .map(|v| total_variation(v, &th))
                    .collect();
                tv.push(nasch_core::Estimate::from_replicas(&per));
            }
            let mut ok = true;
            let mut parts = Vec::new();
            for (w, js) in tv.windows(2).zip(e.series.windows(2)) {
                let err = (w[0].stderr.powi(2) + w[1].stderr.powi(2)).sqrt();
                let step_ok = w[0].mean - w[1].mean > e.sigmas * err && w[0].mean > w[1].mean;
                ok &= step_ok;
                parts.push(format!(
                    "c={}→{}: {:.4}→{:.4} (±{:.4}){}",
                    r.series[js[0]].series.density,
                    r.series[js[1]].series.density,
                    w[0].mean,
                    w[1].mean,
                    err,
                    if step_ok {
                        ""
                    } else {
                        " not significantly smaller"
                    }
                ));
            }
            let _ = write!(details, "{}", parts.join("; "));
            let seq: Vec<String> = tv.iter().map(|v| format!("{:.3}", v.mean)).collect();
            (
                ok,
                format!(
                    "differs_more_at_lower_density = {t}: total-variation distance to the vmax = 1 theory {} for c = {}",
                    seq.join(" > "),
                    densities(r, &e.series)
                ),
            )
        }
    };
    Outcome {
        passed,
        summary,
        details,
    }
}

/// Total-variation distance between two distributions tabulated on `0..=x_max`, the mass beyond
/// `x_max` lumped into one overflow bin (a lower bound on the distance over all `x`).
pub fn total_variation(a: &[f64], b: &[f64]) -> f64 {
    let inside: f64 = a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum();
    let overflow = (a.iter().sum::<f64>() - b.iter().sum::<f64>()).abs();
    0.5 * (inside + overflow)
}

fn densities(r: &PanelResult, idx: &[usize]) -> String {
    idx.iter()
        .map(|&j| format!("{}", r.series[j].series.density))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Evaluates every expectation of a panel, in config order.
pub fn evaluate_panel(r: &PanelResult) -> Vec<(Expectation, Outcome)> {
    r.panel
        .expect
        .iter()
        .map(|e| (e.clone(), evaluate(e, r)))
        .collect()
}

/// The line printed for an outcome: `PASS fig1a (configs/fig1a.toml:40) …`, with the
/// deciding numbers on failure.
pub fn report_line(r: &PanelResult, e: &Expectation, o: &Outcome) -> String {
    let head = format!(
        "{} {} ({}:{}) {}",
        if o.passed { "PASS" } else { "FAIL" },
        r.panel.id,
        r.panel.path.display(),
        e.line,
        o.summary
    );
    if o.passed || o.details.is_empty() {
        head
    } else {
        format!("{head}\n    {}", o.details)
    }
}
