//! The claims about roads of several lanes: lanes alike under a symmetric rule, one lane holding
//! more than its share, and where the lane-change rate peaks against the flux maximum. Each
//! compares estimates whose errors come from the replicas, with a Student-t threshold for a
//! family-wise false-alarm probability of [`FLUX_FAMILY_ALPHA`] unless `sigmas` is given.

use super::claims::FLUX_FAMILY_ALPHA;
use super::student::two_sided_quantile;
use super::Outcome;
use crate::config::Expectation;
use crate::result::{LaneSummary, SeriesResult};
use crate::runner::PanelResult;
use nasch_core::Estimate;

/// The series' lane summary, or why there is none.
fn summary(s: &SeriesResult) -> Result<&LaneSummary, Outcome> {
    s.mc.as_ref().and_then(|m| m.lanes.as_ref()).ok_or_else(|| {
        Outcome::failed(format!(
            "\"{}\": no lane summary (one lane, or theory)",
            s.series.label
        ))
    })
}

/// How a message names a series: `c = 0.1` on a ring, its label on an open road (whose density
/// is an outcome).
fn point(s: &SeriesResult) -> String {
    match s.series.source.open() {
        Some(_) => format!("\"{}\"", s.series.label),
        None => format!("c = {}", s.series.density()),
    }
}

/// The threshold of one of `tests` comparisons: `e.sigmas`, or the family-wise Student-t one.
pub(super) fn threshold(r: &PanelResult, e: &Expectation, tests: usize) -> f64 {
    if e.sigmas > 0.0 {
        return e.sigmas;
    }
    let nu = r.panel.run.replicas as f64 - 1.0;
    two_sided_quantile(FLUX_FAMILY_ALPHA / tests.max(1) as f64, nu)
}

/// `z` of `a − b` for independent-looking estimates (lanes of one road are positively
/// correlated in their fluxes, which makes this conservative).
fn z_of(a: Estimate, b: Estimate) -> f64 {
    ratio(a.mean - b.mean, a.stderr.hypot(b.stderr))
}

/// `d / se`, 0 when both are 0 (a road so dense that no vehicle ever changes lane).
fn ratio(d: f64, se: f64) -> f64 {
    if d == 0.0 {
        0.0
    } else {
        d / se
    }
}

/// `lanes_alike`: in every selected series the lanes a mirror takes into each other (lane `k`
/// and lane `K + 1 − k`) hold the same share of the vehicles and carry the same flux, within
/// the threshold; on two lanes, each holds `1/2`. (On three lanes the middle one, which has
/// neighbours on both sides, is not like the outer ones.)
pub fn lanes_alike(r: &PanelResult, e: &Expectation) -> Outcome {
    let mut sums = Vec::new();
    for &j in &e.series {
        match summary(&r.series[j]) {
            Ok(l) => sums.push((point(&r.series[j]), l)),
            Err(o) => return o,
        }
    }
    let tests: usize = sums.iter().map(|(_, l)| 2 * (l.share.len() / 2)).sum();
    let t = threshold(r, e, tests);
    let (mut worst, mut at, mut bad) = (0.0f64, "none".to_string(), Vec::new());
    for (c, l) in &sums {
        let n = l.share.len();
        for k in 0..n / 2 {
            let m = n - 1 - k;
            let pairs = [
                ("share", l.share[k], l.share[m]),
                ("flux", l.flux[k], l.flux[m]),
            ];
            for (what, a, b) in pairs {
                // Two lanes' shares sum to one: their difference is 2 share - 1, exactly.
                let z = match (what, n) {
                    ("share", 2) => ratio(a.mean - 0.5, a.stderr),
                    _ => z_of(a, b),
                };
                if z.is_nan() || z.abs() > worst {
                    (worst, at) = (z.abs(), c.clone());
                }
                if z.is_nan() || z.abs() > t {
                    bad.push(format!(
                        "{c}: lanes {} and {} differ in {what} by {z:.1}σ",
                        k + 1,
                        m + 1
                    ));
                }
            }
        }
    }
    Outcome {
        passed: bad.is_empty(),
        summary: format!(
            "{} series: lanes_alike: mirror lanes' shares and fluxes equal within {t:.2}σ \
             ({tests} comparisons; largest {worst:.1}σ at {at})",
            sums.len()
        ),
        details: bad.join("; "),
    }
}

/// `more_in_lane = k`: in every selected series lane `k` holds more than `1/K` of the
/// vehicles, by more than the threshold.
pub fn more_in_lane(r: &PanelResult, e: &Expectation, k: usize) -> Outcome {
    let t = threshold(r, e, e.series.len());
    let (mut least, mut at, mut bad) = (f64::INFINITY, "none".to_string(), Vec::new());
    for &j in &e.series {
        let l = match summary(&r.series[j]) {
            Ok(l) => l,
            Err(o) => return o,
        };
        let c = point(&r.series[j]);
        let Some(s) = l.share.get(k) else {
            return Outcome::failed(format!("{c}: no lane {}", k + 1));
        };
        let z = (s.mean - 1.0 / l.share.len() as f64) / s.stderr;
        if z.is_nan() || z < least {
            (least, at) = (z, c.clone());
        }
        if z.is_nan() || z <= t {
            bad.push(format!(
                "{c}: share {:.4} ± {:.4} ({z:.1}σ)",
                s.mean, s.stderr
            ));
        }
    }
    Outcome {
        passed: bad.is_empty(),
        summary: format!(
            "{} series: more_in_lane = {}: its share above 1/K by more than {t:.2}σ each \
             (least {least:.1}σ at {at})",
            e.series.len(),
            k + 1
        ),
        details: bad.join("; "),
    }
}

/// `change_rate_peak_above_flux_maximum`: over one curve's grid points, the largest
/// lane-change rate lies at a density `c*` above the flux maximum `c_m` (the parabola vertex of
/// [`crate::sweep::flux_maximum`], `c* − c_m` beyond the threshold times `c_m`'s stderr), and
/// the rate there exceeds the rate at the grid point nearest `c_m` beyond the threshold.
pub fn change_rate_peak(r: &PanelResult, e: &Expectation) -> Outcome {
    let mut pts = Vec::new();
    for &j in &e.series {
        let s = &r.series[j];
        let (Some(mc), Ok(l)) = (s.mc.as_ref(), summary(s)) else {
            return Outcome::failed(format!("\"{}\": no lane summary", s.series.label));
        };
        pts.push((s.series.density(), mc.flux, l.change_rate));
    }
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let flux: Vec<(f64, Estimate)> = pts.iter().map(|p| (p.0, p.1)).collect();
    let c_m = match crate::sweep::flux_maximum(&flux, 2) {
        Ok(m) => m.c_m,
        Err(why) => return Outcome::failed(format!("no flux maximum: {why}")),
    };
    let peak = pts
        .iter()
        .max_by(|a, b| a.2.mean.total_cmp(&b.2.mean))
        .copied();
    let near = pts
        .iter()
        .min_by(|a, b| (a.0 - c_m.mean).abs().total_cmp(&(b.0 - c_m.mean).abs()))
        .copied();
    let (Some(peak), Some(near)) = (peak, near) else {
        return Outcome::failed("no grid points".into());
    };
    let t = threshold(r, e, 2);
    let dc = (peak.0 - c_m.mean) / c_m.stderr;
    let dr = z_of(peak.2, near.2);
    Outcome {
        passed: dc > t && dr > t,
        summary: format!(
            "{} points: change_rate_peak_above_flux_maximum: rate largest at c* = {} ({:.5} ± \
             {:.5}), c_m = {:.4} ± {:.4} ({dc:.1}σ below c*), rate at c = {} {:.5} ± {:.5} \
             ({dr:.1}σ below; threshold {t:.2}σ)",
            pts.len(),
            peak.0,
            peak.2.mean,
            peak.2.stderr,
            c_m.mean,
            c_m.stderr,
            near.0,
            near.2.mean,
            near.2.stderr
        ),
        details: String::new(),
    }
}
