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
    pub tv: Estimate,
}

/// Whether Monte Carlo series `mc` is at the density and model of theory series `th`.
pub(crate) fn same_point(mc: &SeriesResult, th: &SeriesResult) -> bool {
    mc.series.density_requested == th.series.density_requested
        && mc.series.model_columns() == th.series.model_columns()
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
            tv: Estimate::from_replicas(&per),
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
        t += &format!(
            "| {} | {} | {} | {} | {} | {:.5} ± {:.5} | {theory} | {diff} | {:.4} ± {:.4} |\n",
            r.panel,
            r.theory,
            r.vmax,
            r.p.map_or("—".into(), |p| p.to_string()),
            r.density,
            r.flux_mc.mean,
            r.flux_mc.stderr,
            r.tv.mean,
            r.tv.stderr
        );
    }
    t
}
