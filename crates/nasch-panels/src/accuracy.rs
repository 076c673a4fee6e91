//! Theory against Monte Carlo: for every theory curve, the Monte Carlo series of its panel at the
//! same density and model (`vmax`, `p`), their fluxes and the total-variation distance between
//! their distributions, with standard errors from the replicas. `cargo xtask figures
//! --update-readme` writes the table into the README.

use crate::config::ModelColumns;
use crate::config::PanelKind;
use crate::distance::replica_distance;
use crate::runner::PanelResult;
use nasch_core::Estimate;

/// One theory curve against its Monte Carlo series.
pub struct Row {
    /// The panel's id.
    pub panel: String,
    /// The theory's source name, with the cluster size of an n-cluster curve.
    pub theory: String,
    /// The Monte Carlo series' density.
    pub density: f64,
    /// Largest speed.
    pub vmax: u32,
    /// Braking probability (`None` for the ASEP).
    pub p: Option<f64>,
    /// The Monte Carlo flux with its error.
    pub flux_mc: Estimate,
    /// The theory's flux, where it gives one.
    pub flux_theory: Option<f64>,
    /// Total-variation distance over `0..=x_max` (mass beyond lumped), and its error.
    /// The total-variation distance of the distributions (`None` for a density profile, which
    /// is not a distribution).
    pub tv: Option<Estimate>,
}

/// The rows of one panel, in series order; none for a sweep (its theory lines' flux errors are
/// in its JSON, `theory_lines`).
pub fn rows(r: &PanelResult) -> Vec<Row> {
    let mut out = Vec::new();
    if let PanelKind::Sweep(_) = r.panel.kind {
        return out;
    }
    for th in r.series.iter().filter(|s| !s.series.is_mc()) {
        let Some(mc) = r
            .series
            .iter()
            .find(|s| s.series.is_mc() && s.series.same_point(&th.series))
        else {
            continue;
        };
        let Some(summary) = &mc.mc else { continue };
        let curve: Vec<f64> = th.points.iter().map(|e| e.mean).collect();
        let ModelColumns { vmax, p, .. } = th.series.model_columns();
        out.push(Row {
            panel: r.panel.id.clone(),
            theory: match &th.series.source {
                crate::config::SeriesSource::Theory(t) => match t.n {
                    Some(n) => format!("{} (n = {n})", th.series.source_name()),
                    None => th.series.source_name().to_string(),
                },
                crate::config::SeriesSource::MonteCarlo(_) => th.series.source_name().to_string(),
            },
            density: mc.series.density(),
            vmax,
            p,
            flux_mc: summary.flux,
            flux_theory: th.theory_flux,
            tv: (!r.panel.observable.is_profile())
                .then(|| replica_distance(&mc.per_replica, &curve)),
        });
    }
    out
}

/// The rows as a Markdown table.
pub fn markdown(rows: &[Row]) -> String {
    let mut t = String::from(
        "| panel | theory | vmax | p | c | flux, Monte Carlo | flux, theory | theory − MC | TV distance |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let (theory, diff) = match r.flux_theory {
            Some(f) => (
                format!("{f:.5}"),
                format!(
                    "{:+.5} ({:+.1} %)",
                    f - r.flux_mc.mean,
                    100.0 * (f / r.flux_mc.mean - 1.0)
                ),
            ),
            None => ("—".into(), "—".into()),
        };
        let tv =
            r.tv.map_or("—".into(), |e| format!("{:.4} ± {:.4}", e.mean, e.stderr));
        t += &format!(
            "| {} | {} | {} | {} | {} | {:.5} ± {:.5} | {theory} | {diff} | {tv} |\n",
            r.panel,
            r.theory,
            r.vmax,
            r.p.map_or("—".into(), |p| p.to_string()),
            r.density,
            r.flux_mc.mean,
            r.flux_mc.stderr,
        );
    }
    t
}

/// `P(0)` is compared where the Monte Carlo's is at least this: below it a relative error
/// measures the noise of a few zero gaps, not the theory.
pub const GAP_ZERO_FLOOR: f64 = 0.01;

/// A sweep theory line against the Monte Carlo grid over the densities both have.
pub struct LineRow {
    /// The panel's id.
    pub panel: String,
    /// The line's legend label.
    pub label: String,
    /// Largest speed.
    pub vmax: u32,
    /// Braking probability.
    pub p: Option<f64>,
    /// The errors at each density the line and the grid share.
    pub points: Vec<LineError>,
    /// Against the naive COMF line of the same `(vmax, p)`, at the densities both have.
    pub beats_comf: Option<BeatsComf>,
}

/// A theory line's errors at one density of the Monte Carlo grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineError {
    /// The density.
    pub density: f64,
    /// The theory's flux over the Monte Carlo's, minus 1.
    pub flux: f64,
    /// The same for `P(0)`, where the Monte Carlo's is at least [`GAP_ZERO_FLOOR`].
    pub gap_zero: Option<f64>,
    /// The total-variation distance of the Monte Carlo's gap distribution to the theory's.
    pub tv: Option<Estimate>,
}

/// How a line does against the naive COMF at the densities both have.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BeatsComf {
    /// Densities where the line's flux error is the smaller.
    pub flux: usize,
    /// Densities where its TV is the smaller.
    pub tv: usize,
    /// Densities both have.
    pub of: usize,
}

/// The per-density errors of every theory line of a sweep.
pub fn line_rows(panel: &str, sw: &crate::sweep::SweepResult) -> Vec<LineRow> {
    let errors = |l: &crate::sweep::TheoryLine| {
        l.points
            .iter()
            .filter_map(|pt| {
                let mc = l.mc_at(sw, pt.density)?;
                let zero = (mc.gap_zero.mean >= GAP_ZERO_FLOOR)
                    .then(|| pt.gap_zero / mc.gap_zero.mean - 1.0);
                Some(LineError {
                    density: pt.density,
                    flux: pt.flux / mc.flux.mean - 1.0,
                    gap_zero: zero,
                    tv: pt.tv,
                })
            })
            .collect::<Vec<_>>()
    };
    sw.lines
        .iter()
        .map(|l| {
            let points = errors(l);
            let naive = sw.lines.iter().find(|m| {
                m.theory == crate::config::TheoryName::Comf
                    && l.theory != crate::config::TheoryName::Comf
                    && (m.kind, m.vmax, m.p) == (l.kind, l.vmax, l.p)
            });
            let beats_comf = naive.map(|m| {
                let theirs = errors(m);
                let (mut flux, mut tv, mut both) = (0, 0, 0);
                for a in &points {
                    let Some(b) = theirs.iter().find(|b| b.density == a.density) else {
                        continue;
                    };
                    both += 1;
                    flux += usize::from(a.flux.abs() < b.flux.abs());
                    if let (Some(x), Some(y)) = (a.tv, b.tv) {
                        tv += usize::from(x.mean < y.mean);
                    }
                }
                BeatsComf { flux, tv, of: both }
            });
            LineRow {
                panel: panel.to_string(),
                label: crate::config::theory_label(l.theory, l.n),
                vmax: l.vmax,
                p: l.p,
                points,
                beats_comf,
            }
        })
        .collect()
}

/// The sweep lines as a Markdown table: each line's largest errors and where they are.
pub fn lines_markdown(rows: &[LineRow]) -> String {
    let mut t = String::from(
        "| panel | theory | vmax | p | densities | flux error, largest | flux error, mean | \
         P(0) error, largest | gap TV, largest | beats naive COMF (flux / TV) |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    let largest = |xs: Vec<(f64, f64)>| {
        xs.into_iter()
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
    };
    for r in rows {
        let Some(first) = r.points.first() else {
            continue;
        };
        let last = r.points.last().unwrap_or(first);
        let flux = largest(r.points.iter().map(|x| (x.density, x.flux)).collect());
        let mean = r.points.iter().map(|x| x.flux.abs()).sum::<f64>() / r.points.len() as f64;
        let zero = largest(
            r.points
                .iter()
                .filter_map(|x| Some((x.density, x.gap_zero?)))
                .collect(),
        );
        let tv = r
            .points
            .iter()
            .filter_map(|x| Some((x.density, x.tv?)))
            .max_by(|a, b| a.1.mean.total_cmp(&b.1.mean));
        let pct = |v: Option<(f64, f64)>| {
            v.map_or("—".into(), |(c, e)| {
                format!("{:+.1} % (c = {c})", 100.0 * e)
            })
        };
        t += &format!(
            "| {} | {} | {} | {} | {} … {} ({}) | {} | {:.1} % | {} | {} | {} |\n",
            r.panel,
            r.label,
            r.vmax,
            r.p.map_or("—".into(), |p| p.to_string()),
            first.density,
            last.density,
            r.points.len(),
            pct(flux),
            100.0 * mean,
            pct(zero),
            tv.map_or("—".into(), |(c, e)| format!(
                "{:.3} ± {:.3} (c = {c})",
                e.mean, e.stderr
            )),
            r.beats_comf.map_or("—".into(), |b| format!(
                "{} / {} of {}",
                b.flux, b.tv, b.of
            )),
        );
    }
    t
}
