//! The claims about roads with slow vehicles: on one lane no vehicle passes another, so both
//! kinds have one mean speed and the flux is held to the slow vehicles' free flow (on several
//! lanes both are false where the fast vehicles overtake); a second lane lifts it. Thresholds are family-wise Student-t ones from the replicas (as in
//! [`super::lanes`]) unless `sigmas` is given; the one-lane bounds add the exact finite-time
//! slack `L / T` (over `T` measured steps two vehicles' displacements differ by less than `L`).

use super::lanes::threshold;
use super::Outcome;
use crate::config::Expectation;
use crate::result::{KindSummary, SeriesResult};
use crate::runner::PanelResult;

/// The series' kind summary, or why there is none.
fn summary(s: &SeriesResult) -> Result<&KindSummary, Outcome> {
    s.mc.as_ref().and_then(|m| m.kinds.as_ref()).ok_or_else(|| {
        Outcome::failed(format!(
            "\"{}\": no kind summary (one kind, or theory)",
            s.series.label
        ))
    })
}

/// `L / T` of a Monte Carlo series: how far apart two vehicles' mean speeds can be on one
/// lane after `T` measured steps on a ring of `L` sites.
fn slack(s: &SeriesResult) -> f64 {
    s.series
        .mc()
        .map_or(0.0, |m| m.length as f64 / m.steps as f64)
}

/// `kinds_same_speed`: in every selected series the two kinds' mean speeds differ
/// by at most the threshold times the standard error of the difference, plus `L / T`.
pub fn kinds_same_speed(r: &PanelResult, e: &Expectation) -> Outcome {
    let t = threshold(r, e, e.series.len());
    let (mut worst, mut at, mut bad) = (0.0f64, f64::NAN, Vec::new());
    for &j in &e.series {
        let s = &r.series[j];
        let k = match summary(s) {
            Ok(k) => k,
            Err(o) => return o,
        };
        let [fast, slow] = k.mean_speed;
        let (d, se) = (
            (fast.mean - slow.mean).abs(),
            fast.stderr.hypot(slow.stderr),
        );
        let allowed = t * se + slack(s);
        let z = d / allowed;
        if z.is_nan() || z > worst {
            (worst, at) = (z, s.series.density());
        }
        if z.is_nan() || z > 1.0 {
            bad.push(format!(
                "\"{}\": fast {:.4} ± {:.4}, slow {:.4} ± {:.4} (allowed {allowed:.4})",
                s.series.label, fast.mean, fast.stderr, slow.mean, slow.stderr
            ));
        }
    }
    Outcome {
        passed: bad.is_empty(),
        summary: format!(
            "{} series: kinds_same_speed: the kinds' mean speeds within {t:.2}σ + L/T (largest \
             {:.0} % of that, at c = {at})",
            e.series.len(),
            100.0 * worst
        ),
        details: bad.join("; "),
    }
}

/// `flux_capped_by_slow`: in every selected series the flux is at most
/// `c (vmax_s − p_s)`, the slow vehicles' free flow, plus `c L / T` and the threshold times
/// its standard error.
pub fn flux_capped_by_slow(r: &PanelResult, e: &Expectation) -> Outcome {
    let t = threshold(r, e, e.series.len());
    let (mut nearest, mut at, mut bad) = (f64::INFINITY, f64::NAN, Vec::new());
    for &j in &e.series {
        let s = &r.series[j];
        let (Some(m), Some(mc)) = (s.series.mc(), s.mc.as_ref()) else {
            return Outcome::failed(format!("\"{}\": not a Monte Carlo series", s.series.label));
        };
        let Some(slow) = m.slow else {
            return Outcome::failed(format!("\"{}\": no slow vehicles", s.series.label));
        };
        let c = m.vehicles as f64 / m.length as f64;
        let ps = slow.p.or(m.model.p()).unwrap_or(0.0);
        let cap = c * (slow.vmax as f64 - ps);
        let allowed = cap + c * slack(s) + t * mc.flux.stderr;
        // How far below what is allowed, in the flux's standard errors.
        let room = (allowed - mc.flux.mean) / mc.flux.stderr;
        if room.is_nan() || room < nearest {
            (nearest, at) = (room, s.series.density());
        }
        if room.is_nan() || room < 0.0 {
            bad.push(format!(
                "\"{}\": J = {:.5} ± {:.5} above c (vmax_s − p_s) = {cap:.5} (allowed {allowed:.5})",
                s.series.label, mc.flux.mean, mc.flux.stderr
            ));
        }
    }
    Outcome {
        passed: bad.is_empty(),
        summary: format!(
            "{} series: flux_capped_by_slow: J ≤ c (vmax_s − p_s) + c L/T + {t:.2}σ (closest \
             {nearest:.1}σ below, at c = {at})",
            e.series.len()
        ),
        details: bad.join("; "),
    }
}

/// The Monte Carlo series of `r` like series `j` (model, density, ring or open road's ends,
/// slow vehicles) but on a road of `lanes` lanes.
fn partner(r: &PanelResult, j: usize, lanes: u32) -> Option<usize> {
    let m = r.series[j].series.mc()?;
    r.series.iter().position(|s| {
        s.series.mc().is_some_and(|o| {
            o.lanes.count == lanes
                && (o.model, o.length, o.warmup, o.steps, o.slow, o.open)
                    == (m.model, m.length, m.warmup, m.steps, m.slow, m.open)
                && s.series.density() == r.series[j].series.density()
        })
    })
}

/// `flux_above_lanes = k`: every selected series' flux is above its partner's on a road of `k`
/// lanes by more than the threshold times the standard error of the difference.
pub fn flux_above_lanes(r: &PanelResult, e: &Expectation, lanes: u32) -> Outcome {
    let t = threshold(r, e, e.series.len());
    let (mut least, mut at, mut bad) = (f64::INFINITY, String::new(), Vec::new());
    for &j in &e.series {
        let s = &r.series[j];
        let Some(i) = partner(r, j, lanes) else {
            return Outcome::failed(format!(
                "\"{}\": no series of the same model, density and slow vehicles on {lanes} \
                 lane(s)",
                s.series.label
            ));
        };
        let (Some(a), Some(b)) = (s.mc.as_ref(), r.series[i].mc.as_ref()) else {
            return Outcome::failed(format!("\"{}\": not a Monte Carlo series", s.series.label));
        };
        let z = (a.flux.mean - b.flux.mean) / a.flux.stderr.hypot(b.flux.stderr);
        if z.is_nan() || z < least {
            (least, at) = (z, s.series.label.clone());
        }
        if z.is_nan() || z <= t {
            bad.push(format!(
                "\"{}\": J = {:.5} ± {:.5} against {:.5} ± {:.5} ({z:.1}σ)",
                s.series.label, a.flux.mean, a.flux.stderr, b.flux.mean, b.flux.stderr
            ));
        }
    }
    Outcome {
        passed: bad.is_empty(),
        summary: format!(
            "{} series: flux_above_lanes = {lanes}: each flux above the road of {lanes} lane(s) \
             by more than {t:.2}σ (least {least:.1}σ, \"{at}\")",
            e.series.len()
        ),
        details: bad.join("; "),
    }
}
