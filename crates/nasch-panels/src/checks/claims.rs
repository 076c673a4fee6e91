//! One function per claim kind: each looks at a panel's data and says whether the claim holds,
//! in one summary line, with the deciding numbers for a failure.

use super::Outcome;
use crate::config::{Bound, Expectation, McRun, Regime, TheoryCurve, TheoryName};
use crate::distance::replica_distance;
use crate::peaks::{coexists, peaks, regime, Peak};
use crate::result::SeriesResult;
use crate::runner::PanelResult;
use crate::Error;
use nasch_core::Estimate;

fn name(s: &SeriesResult) -> String {
    format!("\"{}\"", s.series.label)
}

fn significant(ps: &[Peak]) -> Vec<u64> {
    ps.iter().filter(|k| k.significant).map(|k| k.x).collect()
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

fn densities(r: &PanelResult, idx: &[usize]) -> String {
    idx.iter()
        .map(|&j| format!("{}", r.series[j].series.density()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `peaks = n`.
pub fn peak_count(s: &SeriesResult, n: usize, sigmas: f64) -> Outcome {
    let ps = peaks(s, sigmas);
    let sig = significant(&ps);
    Outcome {
        passed: sig.len() == n,
        summary: format!(
            "{}: peaks = {n}: found {} at x = {sig:?}",
            name(s),
            sig.len()
        ),
        details: format!("maxima: {}", fmt_peaks(&ps)),
    }
}

/// `peak_at = x`.
pub fn peak_at(s: &SeriesResult, x: u64, sigmas: f64) -> Outcome {
    let ps = peaks(s, sigmas);
    let sig = significant(&ps);
    Outcome {
        passed: sig.contains(&x),
        summary: format!(
            "{}: peak_at = {x}: significant peaks at x = {sig:?}",
            name(s)
        ),
        details: format!("maxima: {}", fmt_peaks(&ps)),
    }
}

/// The most probable `x` (the first, on ties).
fn mode(s: &SeriesResult) -> u64 {
    let mut best = 0;
    for (i, e) in s.points.iter().enumerate() {
        if e.mean > s.points[best].mean {
            best = i;
        }
    }
    best as u64
}

/// `mode_at`, `mode_at_least`, `mode_at_most`: `key` names which, `holds` compares the mode.
pub fn mode_claim(s: &SeriesResult, key: &str, x: u64, holds: fn(u64, u64) -> bool) -> Outcome {
    let m = mode(s);
    let pm = s.points[m as usize];
    Outcome {
        passed: holds(m, x),
        summary: format!("{}: {key} = {x}: most probable x = {m}", name(s)),
        details: format!("largest P at x = {m}: {:.5} ± {:.5}", pm.mean, pm.stderr),
    }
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
    (m, Estimate::from_replicas(&per).stderr)
}

/// `mass_below` (`below`) or `mass_at`.
pub fn mass_claim(s: &SeriesResult, b: &Bound, below: bool) -> Outcome {
    let x = b.x as usize;
    let (range, what) = if below {
        (0..x, format!("P(x < {x})"))
    } else {
        (x..x + 1, format!("P({x})"))
    };
    let (m, err) = mass(s, range);
    Outcome {
        passed: m >= b.min && m <= b.max,
        summary: format!(
            "{}: {what} = {m:.5} ± {err:.5} in [{}, {}]",
            name(s),
            b.min,
            b.max
        ),
        details: format!("{what} = {m:.6} ± {err:.6}, allowed [{}, {}]", b.min, b.max),
    }
}

/// A Monte Carlo series' theory curve, or the failed claim saying why there is none.
fn curve_for(
    r: &PanelResult,
    s: &SeriesResult,
    curve: Result<TheoryCurve, Error>,
) -> Result<Vec<f64>, Outcome> {
    let failed = |e: &dyn std::fmt::Display| Outcome::failed(format!("{}: {e}", name(s)));
    let curve = curve.map_err(|e| Outcome::failed(e.to_string()))?;
    // A theory's curve starts at x = 0, a profile's points at site 1.
    let first = r.panel.first_x() as usize;
    r.solves
        .curve(&curve, r.panel.observable, r.panel.x_max)
        .map(|c| c.p.into_iter().skip(first).collect())
        .map_err(|e| failed(&e))
}

/// `agrees_with = theory`.
pub fn agrees_with(r: &PanelResult, s: &SeriesResult, t: TheoryName, sigmas: f64) -> Outcome {
    let Some(run) = s.series.mc() else {
        return Outcome::failed(format!("{}: not a Monte Carlo series", name(s)));
    };
    let curve = TheoryCurve::for_run(t, r.panel.observable, run, &r.panel.zones);
    let infinite = curve.as_ref().map_or(true, |c| c.infinite_road());
    let th = match curve_for(r, s, curve) {
        Ok(th) => th,
        Err(failed) => return failed,
    };
    // An infinite-ring theory differs from a ring of L sites by O(1/L) (measured: at most
    // 0.56/L); the exact finite-ring result, and an exact small road with zones, do not.
    let allowance = if infinite {
        1.0 / run.length as f64
    } else {
        0.0
    };
    // A bin that the replicas saw (almost) never has an estimated error near 0; the error of a
    // count with expectation P·n is at least that of independent observations, sqrt(P/n).
    let observations = s.mc.as_ref().map_or(1, |m| m.observations).max(1) as f64;
    let mut worst = (0usize, 0.0f64);
    let mut bad = Vec::new();
    let first = r.panel.first_x() as usize;
    for (i, (pt, &tv)) in s.points.iter().zip(&th).enumerate() {
        let x = i + first;
        let sigma = pt.stderr.max((tv.max(0.0) / observations).sqrt());
        let tol = sigmas * sigma + allowance;
        let d = (pt.mean - tv).abs();
        let z = if sigma > 0.0 { d / sigma } else { 0.0 };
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
    let within = if infinite {
        format!("{sigmas}σ + 1/L")
    } else {
        format!("{sigmas}σ")
    };
    Outcome {
        passed: bad.is_empty(),
        summary: format!(
            "{}: agrees_with = {} in all {} bins within {within} (largest deviation {:.1}σ at \
             x = {})",
            name(s),
            t.as_str(),
            th.len(),
            worst.1,
            worst.0
        ),
        details: bad.join("; "),
    }
}

/// `stationary = true`.
pub fn stationary(s: &SeriesResult, sigmas: f64) -> Outcome {
    let Some(d) = s.mc.as_ref().map(|m| m.flux_drift) else {
        return Outcome::failed(format!("{}: not a Monte Carlo series", name(s)));
    };
    let z = if d.stderr > 0.0 {
        d.mean.abs() / d.stderr
    } else {
        0.0
    };
    Outcome {
        passed: z <= sigmas,
        summary: format!(
            "{}: stationary: flux drift between the halves of the run {:.2e} ± {:.2e} ({z:.1}σ)",
            name(s),
            d.mean,
            d.stderr
        ),
        details: format!(
            "flux(second half) − flux(first half) = {:.3e} ± {:.3e}: the warm-up is too short",
            d.mean, d.stderr
        ),
    }
}

/// `increasing_at = x`, over the expectation's series in increasing density.
pub fn increasing_at(r: &PanelResult, e: &Expectation, x: u64) -> Outcome {
    let vals: Vec<(&SeriesResult, Estimate)> = e
        .series
        .iter()
        .map(|&j| (&r.series[j], r.series[j].points[x as usize]))
        .collect();
    let mut passed = true;
    let mut parts = Vec::new();
    for w in vals.windows(2) {
        let (a, b) = (w[0].1, w[1].1);
        let err = (a.stderr.powi(2) + b.stderr.powi(2)).sqrt();
        let step_ok = b.mean - a.mean > e.sigmas * err && b.mean > a.mean;
        passed &= step_ok;
        parts.push(format!(
            "c={}→{}: {:.5}→{:.5} (Δ = {:.5} ± {:.5}){}",
            w[0].0.series.density(),
            w[1].0.series.density(),
            a.mean,
            b.mean,
            b.mean - a.mean,
            err,
            if step_ok { "" } else { " not significant" }
        ));
    }
    let seq: Vec<String> = vals.iter().map(|(_, v)| format!("{:.4}", v.mean)).collect();
    Outcome {
        passed,
        summary: format!(
            "increasing_at = {x}: P({x}) = {} for c = {}",
            seq.join(" < "),
            densities(r, &e.series)
        ),
        details: parts.join("; "),
    }
}

/// `outer_peak_decreasing = true`.
pub fn outer_peak_decreasing(r: &PanelResult, e: &Expectation) -> Outcome {
    let all: Vec<Vec<Peak>> = e
        .series
        .iter()
        .map(|&j| peaks(&r.series[j], e.sigmas))
        .collect();
    let pos: Vec<Option<u64>> = all
        .iter()
        .map(|ps| significant(ps).into_iter().max())
        .collect();
    let known: Vec<u64> = pos.iter().flatten().copied().collect();
    let passed = known.len() == pos.len()
        && known.windows(2).all(|w| w[1] <= w[0])
        && known.first() > known.last();
    let details: String = e
        .series
        .iter()
        .zip(&all)
        .map(|(&j, ps)| format!("{}: {}. ", name(&r.series[j]), fmt_peaks(ps)))
        .collect();
    Outcome {
        passed,
        summary: format!(
            "outer_peak_decreasing: outermost significant peak at x = {} for c = {}",
            pos.iter()
                .map(|p| p.map_or("none".into(), |x| x.to_string()))
                .collect::<Vec<String>>()
                .join(", "),
            densities(r, &e.series)
        ),
        details,
    }
}

/// Total-variation distance of each series to the `vmax = 1` theory at its `c` and `p`.
fn distances(r: &PanelResult, e: &Expectation, t: TheoryName) -> Result<Vec<Estimate>, Outcome> {
    e.series
        .iter()
        .map(|&j| {
            let s = &r.series[j];
            let run = s
                .series
                .mc()
                .ok_or_else(|| Outcome::failed("not a Monte Carlo series".into()))?;
            let th = curve_for(r, s, TheoryCurve::at_vmax_1(t, r.panel.observable, run))?;
            Ok(replica_distance(&s.per_replica, &th))
        })
        .collect()
}

/// `differs_more_at_lower_density = theory`.
pub fn differs_more_at_lower_density(r: &PanelResult, e: &Expectation, t: TheoryName) -> Outcome {
    let tv = match distances(r, e, t) {
        Ok(tv) => tv,
        Err(failed) => return failed,
    };
    let mut passed = true;
    let mut parts = Vec::new();
    for (w, js) in tv.windows(2).zip(e.series.windows(2)) {
        let err = (w[0].stderr.powi(2) + w[1].stderr.powi(2)).sqrt();
        let step_ok = w[0].mean - w[1].mean > e.sigmas * err && w[0].mean > w[1].mean;
        passed &= step_ok;
        parts.push(format!(
            "c={}→{}: {:.4}→{:.4} (±{:.4}){}",
            r.series[js[0]].series.density(),
            r.series[js[1]].series.density(),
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
    let seq: Vec<String> = tv.iter().map(|v| format!("{:.3}", v.mean)).collect();
    Outcome {
        passed,
        summary: format!(
            "differs_more_at_lower_density = {}: total-variation distance to the vmax = 1 theory \
             {} for c = {}",
            t.as_str(),
            seq.join(" > "),
            densities(r, &e.series)
        ),
        details: parts.join("; "),
    }
}

/// `regime = "…"`.
pub fn regime_claim(s: &SeriesResult, expected: Regime, sigmas: f64) -> Outcome {
    let ps = peaks(s, sigmas);
    let sig = significant(&ps);
    let found = regime(&sig);
    Outcome {
        passed: found == expected,
        summary: format!(
            "{}: regime = {} ({}): significant peaks at x = {:?}, {}",
            name(s),
            expected.as_str(),
            expected.label(),
            sig,
            found.label()
        ),
        details: fmt_peaks(&ps),
    }
}

/// `coexistence = true | false`.
pub fn coexistence(s: &SeriesResult, expected: bool, sigmas: f64) -> Outcome {
    let ps = peaks(s, sigmas);
    let sig = significant(&ps);
    Outcome {
        passed: coexists(&sig) == expected,
        summary: format!(
            "{}: coexistence = {expected} (significant peaks at 0 and j > 0): peaks at x = {:?}",
            name(s),
            sig
        ),
        details: fmt_peaks(&ps),
    }
}

/// `coexistence_somewhere = true | false`, over the expectation's series.
pub fn coexistence_somewhere(r: &PanelResult, e: &Expectation, expected: bool) -> Outcome {
    let with: Vec<String> = e
        .series
        .iter()
        .filter(|&&j| coexists(&significant(&peaks(&r.series[j], e.sigmas))))
        .map(|&j| r.series[j].series.density().to_string())
        .collect();
    Outcome {
        passed: with.is_empty() != expected,
        summary: format!(
            "{} series (c = {} … {}): coexistence_somewhere = {expected}: two-peak densities {}",
            e.series.len(),
            r.series[e.series[0]].series.density(),
            r.series[e.series[e.series.len() - 1]].series.density(),
            if with.is_empty() {
                "none".to_string()
            } else {
                format!("c = {}", with.join(", "))
            }
        ),
        details: String::new(),
    }
}

/// Family-wise false-alarm probability of `flux_agrees_with` when `sigmas` is not given: each
/// of `n` points is allowed the Student-t deviation with tail `FLUX_FAMILY_ALPHA / n`.
pub const FLUX_FAMILY_ALPHA: f64 = 1e-4;

/// `flux_agrees_with = theory`, over the expectation's series: each Monte Carlo flux equals the
/// theory's at its density (and ring, for `exact_ring`).
pub fn flux_agrees_with(r: &PanelResult, e: &Expectation, t: TheoryName) -> Outcome {
    // With zones exact_open is the exact chain of the small road itself.
    let slack = t.infinite_ring() && (t != TheoryName::ExactOpen || r.panel.zones.is_empty());
    // The exact open road's current comes with its profile, whatever the panel draws.
    let observable = match t {
        TheoryName::ExactOpen => crate::config::ObservableName::DensityProfile,
        _ => r.panel.observable,
    };
    let theory = |run: &McRun| {
        TheoryCurve::for_run(t, observable, run, &r.panel.zones)
            .and_then(|c| {
                let refused = |e: nasch_theory::DomainError| Error::Run(e.to_string());
                r.solves.curve(&c, observable, 0).map_err(refused)
            })
            .and_then(|c| {
                c.flux
                    .ok_or_else(|| Error::Run(format!("{} gives no flux", t.as_str())))
            })
    };
    flux_within(
        r,
        e,
        &format!("flux_agrees_with = {}", t.as_str()),
        slack,
        &theory,
    )
}

/// `flux_on_jam_branch`: the flux of each slow-to-start run equals the jammed branch's
/// `J = (1 − p0)(1 − c)` (an infinite-ring result: `+ 1/L`), as [`flux_agrees_with`] checks a
/// theory.
pub fn flux_on_jam_branch(r: &PanelResult, e: &Expectation) -> Outcome {
    let theory = |run: &McRun| {
        run.model
            .p0()
            .map(|p0| jam_branch_flux(p0, run.density()))
            .ok_or_else(|| Error::Run("not the slow-to-start model".into()))
    };
    flux_within(r, e, "flux_on_jam_branch = (1 − p0)(1 − c)", true, &theory)
}

/// `flux_plateau`: the selected Monte Carlo fluxes are one constant, their inverse-variance
/// weighted mean, each within the threshold of [`flux_within`].
pub fn flux_plateau(r: &PanelResult, e: &Expectation) -> Outcome {
    let (mut sum, mut weights) = (0.0, 0.0);
    for &j in &e.series {
        if let Some(mc) = r.series[j].mc.as_ref() {
            let w = 1.0 / (mc.flux.stderr * mc.flux.stderr);
            if w.is_finite() {
                sum += w * mc.flux.mean;
                weights += w;
            }
        }
    }
    if weights <= 0.0 {
        return Outcome::failed("flux_plateau: no flux with an error bar".into());
    }
    let plateau = sum / weights;
    let what = format!("flux_plateau (J = {plateau:.6}, their weighted mean)");
    flux_within(r, e, &what, false, &|_| Ok(plateau))
}

/// `flux_plateau_limit`: the selected fluxes, each on a ring whose first zone has `ℓ` sites and
/// its own `p_z` (one for all), fit `J(ℓ) = J∞ + a/ℓ` by weighted least squares; every point
/// within the family-wise Student-t threshold of the fitted line, and `J∞` within it of
/// `(1 − √p_z)/2`, the maximal flux of the homogeneous NaSch `vmax = 1` road at `p_z` (Eq. 12's
/// flux at `c = 1/2`). The fitted `a` is the zone's finite-length correction, measured.
pub fn flux_plateau_limit(r: &PanelResult, e: &Expectation) -> Outcome {
    let mut pts: Vec<(f64, Estimate, f64)> = Vec::new();
    for &j in &e.series {
        let s = &r.series[j];
        let (Some(run), Some(mc)) = (s.series.mc(), s.mc.as_ref()) else {
            return Outcome::failed(format!("{}: not a Monte Carlo series", name(s)));
        };
        let zones = run.zones(&r.panel.zones);
        let (Some(z), 1) = (zones.first(), run.model.vmax()) else {
            return Outcome::failed(format!("{}: needs a zone and vmax = 1", name(s)));
        };
        let Some(pz) = z.p else {
            return Outcome::failed(format!("{}: its first zone has no p of its own", name(s)));
        };
        pts.push((1.0 / z.sites as f64, mc.flux, pz));
    }
    let pz = pts[0].2;
    let mut lengths: Vec<u64> = pts.iter().map(|p| p.0.to_bits()).collect();
    lengths.sort_unstable();
    lengths.dedup();
    if pts.iter().any(|p| p.2 != pz) || lengths.len() < 3 {
        return Outcome::failed(
            "flux_plateau_limit: needs three zone lengths or more, with one zone p".into(),
        );
    }
    // Weighted least squares of J on x = 1/ℓ.
    let (mut s0, mut s1, mut s2, mut t0, mut t1) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(x, j, _) in &pts {
        let w = 1.0 / (j.stderr * j.stderr);
        (s0, s1, s2) = (s0 + w, s1 + w * x, s2 + w * x * x);
        (t0, t1) = (t0 + w * j.mean, t1 + w * x * j.mean);
    }
    let det = s0 * s2 - s1 * s1;
    let (j_inf, a) = ((s2 * t0 - s1 * t1) / det, (s0 * t1 - s1 * t0) / det);
    let (j_err, a_err) = ((s2 / det).sqrt(), (s0 / det).sqrt());
    let n = pts.len() as f64;
    let nu = r.panel.run.replicas as f64 - 1.0;
    // Each point's error is estimated from its replicas; J∞'s from all of them together.
    let quantile = |nu: f64| super::student::two_sided_quantile(FLUX_FAMILY_ALPHA / (n + 1.0), nu);
    let (threshold, limit_threshold) = match e.sigmas {
        s if s > 0.0 => (s, s),
        _ => (quantile(nu), quantile(n * nu - 2.0)),
    };
    let exact = (1.0 - pz.sqrt()) / 2.0;
    let lengths = lengths.len();
    let z_inf = (j_inf - exact) / j_err;
    let worst = pts
        .iter()
        .map(|&(x, j, _)| ((j.mean - j_inf - a * x) / j.stderr).abs())
        .fold(0.0, f64::max);
    Outcome {
        passed: z_inf.abs() <= limit_threshold && worst <= threshold,
        summary: format!(
            "{} points of {lengths} zone lengths: flux_plateau_limit: J(ℓ) = J∞ + a/ℓ with J∞ = \
             {j_inf:.6} ± {j_err:.6} ({z_inf:.1}σ from (1 − √{pz})/2 = {exact:.6}, threshold \
             {limit_threshold:.1}σ), a = {a:.4} ± {a_err:.4}; largest residual {worst:.1}σ \
             (threshold {threshold:.1}σ)",
            pts.len()
        ),
        details: format!(
            "points (1/ℓ, J): {}",
            pts.iter()
                .map(|(x, j, _)| format!("({x:.4}, {:.6} ± {:.6})", j.mean, j.stderr))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// `higher_in` (`higher`) or `equal_in`: the mean of series `s`'s profile over window `a`
/// minus its mean over window `b`, replica by replica; its mean over the replicas above the
/// Student-t threshold of its standard error (tail [`FLUX_FAMILY_ALPHA`]), or within it.
pub fn profile_windows(
    r: &PanelResult,
    s: &SeriesResult,
    (a, b): (usize, usize),
    higher: bool,
) -> Outcome {
    let (wa, wb) = (&r.panel.windows[a], &r.panel.windows[b]);
    let mean_over = |p: &[f64], w: &crate::config::WindowSpec| {
        let sites = p.get(w.first_site as usize - 1..w.last_site() as usize);
        sites.map(|v| v.iter().sum::<f64>() / v.len() as f64)
    };
    let diffs: Option<Vec<f64>> = s
        .per_replica
        .iter()
        .map(|p| Some(mean_over(p, wa)? - mean_over(p, wb)?))
        .collect();
    let Some(diffs) = diffs.filter(|d| d.len() >= 2) else {
        return Outcome::failed(format!(
            "{}: no profile of two replicas or more over windows \"{}\" and \"{}\"",
            name(s),
            wa.name,
            wb.name
        ));
    };
    let d = Estimate::from_replicas(&diffs);
    let threshold = super::student::two_sided_quantile(FLUX_FAMILY_ALPHA, diffs.len() as f64 - 1.0);
    let z = d.mean / d.stderr;
    let (passed, key, verb) = match higher {
        true => (z > threshold, "higher_in", "above"),
        false => (z.abs() <= threshold, "equal_in", "equal to"),
    };
    Outcome {
        passed,
        summary: format!(
            "{}: {key}: \"{}\" {verb} \"{}\": mean difference {:.4} ± {:.4} ({z:.1}σ, \
             threshold {threshold:.1}σ)",
            name(s),
            wa.name,
            wb.name,
            d.mean,
            d.stderr
        ),
        details: format!(
            "the profile's mean over sites {}..={} minus its mean over {}..={}, replica by \
             replica",
            wa.first_site,
            wa.last_site(),
            wb.first_site,
            wb.last_site()
        ),
    }
}

/// The jammed branch of the slow-to-start model on an infinite ring: one jam whose front
/// recedes at `1 − p0` sites per step, so `J = (1 − p0)(1 − c)` (README, "Slow to start").
pub fn jam_branch_flux(p0: f64, c: f64) -> f64 {
    (1.0 - p0) * (1.0 - c)
}

/// Each selected Monte Carlo series' flux within `threshold` standard errors (`+ 1/L` if
/// `slack`: an infinite-ring prediction) of `theory(run)`; the threshold is `e.sigmas` or, when
/// not given, the Student-t quantile for a family-wise error rate of `FLUX_FAMILY_ALPHA`.
fn flux_within(
    r: &PanelResult,
    e: &Expectation,
    what: &str,
    slack: bool,
    theory: &dyn Fn(&McRun) -> Result<f64, Error>,
) -> Outcome {
    let n = e.series.len();
    let mut worst = (f64::NAN, 0.0f64);
    let mut bad = Vec::new();
    let mut threshold = e.sigmas;
    for &j in &e.series {
        let s = &r.series[j];
        let (Some(run), Some(mc)) = (s.series.mc(), s.mc.as_ref()) else {
            return Outcome::failed(format!("{}: not a Monte Carlo series", name(s)));
        };
        let tv = match theory(run) {
            Ok(v) => v,
            Err(why) => return Outcome::failed(format!("{}: {why}", name(s))),
        };
        if e.sigmas == 0.0 {
            let nu = r.panel.run.replicas as f64 - 1.0;
            threshold = super::student::two_sided_quantile(FLUX_FAMILY_ALPHA / n as f64, nu);
        }
        let allowance = if slack { 1.0 / run.length as f64 } else { 0.0 };
        let d = (mc.flux.mean - tv).abs();
        let z = d / mc.flux.stderr;
        // NaN (no error bar) counts as the worst and as a failure.
        let within = d <= threshold * mc.flux.stderr + allowance;
        if z.is_nan() || z > worst.1 {
            worst = (s.series.density(), z);
        }
        if !within {
            bad.push(format!(
                "c = {}: MC {:.6} ± {:.6}, theory {tv:.6} ({z:.1}σ)",
                s.series.density(),
                mc.flux.mean,
                mc.flux.stderr
            ));
        }
    }
    let slack = if slack { " + 1/L" } else { "" };
    Outcome {
        passed: bad.is_empty(),
        summary: format!(
            "{n} series: {what} within {threshold:.2}σ{slack} each (largest deviation {:.1}σ at \
             c = {})",
            worst.1, worst.0
        ),
        details: bad.join("; "),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regimes_by_the_significant_peaks() {
        assert_eq!(regime(&[]), Regime::OnePeak);
        assert_eq!(regime(&[0]), Regime::OnePeak);
        assert_eq!(regime(&[7]), Regime::OnePeak);
        assert_eq!(regime(&[0, 7]), Regime::JammedAndFree);
        assert_eq!(regime(&[0, 3, 9]), Regime::JammedAndFree);
        assert_eq!(regime(&[1, 3]), Regime::TwoPeaksOffZero);
        assert!(coexists(&[0, 7]) && !coexists(&[1, 3]) && !coexists(&[0]));
    }
}
