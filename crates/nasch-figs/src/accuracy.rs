//! Theory against Monte Carlo: for every theory curve, the Monte Carlo series of its panel at the
//! same density and model (`vmax`, `p`), their fluxes and the total-variation distance between
//! their distributions, with standard errors from the replicas. `cargo xtask figures
//! --update-readme` writes the table into the README.

use crate::checks::total_variation;
use crate::runner::{PanelResult, SeriesResult};
use nasch_core::Estimate;

/// One theory curve against its Monte Carlo series.
pub struct Row {
    pub panel: String,
    /// The theory's source name, with the cluster size of an n-cluster curve.
    pub theory: String,
    pub density: f64,
    pub vmax: u32,
    pub p: Option<f64>,
    pub flux_mc: Estimate,
    pub flux_theory: Option<f64>,
    /// Total-variation distance over `0..=x_max` (mass beyond lumped), and its error.
    /// The total-variation distance of the distributions (`None` for a density profile, which
    /// is not a distribution).
    pub tv: Option<Estimate>,
}

/// Whether Monte Carlo series `mc` is at the density and model of theory series `th`.
pub(crate) fn same_point(mc: &SeriesResult, th: &SeriesResult) -> bool {
    mc.series.density_requested == th.series.density_requested
        && mc.series.model_columns() == th.series.model_columns()
        && mc.series.source.open() == th.series.source.open()
}

/// The rows of one panel, in series order; none for a sweep (its theory lines' flux errors are
/// in its JSON, `theory_lines`).
pub fn rows(r: &PanelResult) -> Vec<Row> {
    let mut out = Vec::new();
    if r.panel.sweep.is_some() {
        return out;
    }
    for th in r.series.iter().filter(|s| !s.series.is_mc()) {
        let Some(mc) = r
            .series
            .iter()
            .find(|s| s.series.is_mc() && same_point(s, th))
        else {
            continue;
        };
        let Some(summary) = &mc.mc else { continue };
        let curve: Vec<f64> = th.points.iter().map(|e| e.mean).collect();
        let per: Vec<f64> = mc
            .per_replica
            .iter()
            .map(|v| total_variation(v, &curve))
            .collect();
        let (_, vmax, p) = th.series.model_columns();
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
            tv: (r.panel.observable != crate::config::ObservableName::DensityProfile)
                .then(|| Estimate::from_replicas(&per)),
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
    pub panel: String,
    pub label: String,
    pub vmax: u32,
    pub p: Option<f64>,
    /// `(density, relative flux error, relative P(0) error where the Monte Carlo's is at least
    /// [`GAP_ZERO_FLOOR`], gap TV)` per shared density.
    pub points: Vec<(f64, f64, Option<f64>, Option<Estimate>)>,
    /// Against the naive COMF line of the same `(vmax, p)`, at the densities both have: how
    /// many points have the smaller flux error, the smaller TV, and of how many.
    pub beats_comf: Option<(usize, usize, usize)>,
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
                Some((pt.density, pt.flux / mc.flux.mean - 1.0, zero, pt.tv))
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
                    let Some(b) = theirs.iter().find(|b| b.0 == a.0) else {
                        continue;
                    };
                    both += 1;
                    flux += usize::from(a.1.abs() < b.1.abs());
                    if let (Some(x), Some(y)) = (a.3, b.3) {
                        tv += usize::from(x.mean < y.mean);
                    }
                }
                (flux, tv, both)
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
        let flux = largest(r.points.iter().map(|x| (x.0, x.1)).collect());
        let mean = r.points.iter().map(|x| x.1.abs()).sum::<f64>() / r.points.len() as f64;
        let zero = largest(r.points.iter().filter_map(|x| Some((x.0, x.2?))).collect());
        let tv = r
            .points
            .iter()
            .filter_map(|x| Some((x.0, x.3?)))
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
            first.0,
            last.0,
            r.points.len(),
            pct(flux),
            100.0 * mean,
            pct(zero),
            tv.map_or("—".into(), |(c, e)| format!(
                "{:.3} ± {:.3} (c = {c})",
                e.mean, e.stderr
            )),
            r.beats_comf
                .map_or("—".into(), |(f, v, n)| format!("{f} / {v} of {n}")),
        );
    }
    t
}
