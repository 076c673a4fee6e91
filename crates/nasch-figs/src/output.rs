//! The files behind a figure: tidy CSV, JSON metadata, the output directory, and the atomic
//! writer every output goes through.

use crate::runner::PanelResult;
use crate::Error;
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The CSV header, in order.
pub const CSV_HEADER: &str =
    "series,source,observable,model,vmax,p,density,length,x,probability,stderr";

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, flushed to disk,
/// then renamed over `path`. An interrupted or failed write leaves the old `path` untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| Error::io(path, "not a file name"))?;
    let tmp: PathBuf = dir.join(format!(
        ".{}.{}.{:x}.tmp",
        name.to_string_lossy(),
        std::process::id(),
        host_tag()
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, format!("cannot write: {e}"))
    })
}

/// A tag of this machine's host name (FNV-1a), part of every temporary file's name beside the
/// process id: the shards of a job array write into one directory, from one or several nodes,
/// and a file is only ever taken for a dead run's leftover by a process on its own host.
fn host_tag() -> u64 {
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::env::var("HOSTNAME"))
        .unwrap_or_default();
    host.trim().bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Whether `name` is a temporary file of [`write_atomic`] that no live process will rename:
/// written on this host by a process that has exited (Linux's `/proc` tells), or older than a
/// day (any other host, or no `/proc`). A live writer's file, another shard's among them, is
/// never one.
fn is_leftover(dir: &Path, name: &str) -> bool {
    let Some(stem) = name.strip_prefix('.').and_then(|n| n.strip_suffix(".tmp")) else {
        return false;
    };
    let mut parts = stem.rsplitn(3, '.');
    let (host, pid) = (parts.next(), parts.next());
    let ours = host.and_then(|h| u64::from_str_radix(h, 16).ok()) == Some(host_tag());
    if let (true, Some(pid), true) = (ours, pid, Path::new("/proc/self").exists()) {
        return !Path::new("/proc").join(pid).exists();
    }
    let age = std::fs::metadata(dir.join(name))
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| t.elapsed().ok());
    age.is_some_and(|a| a.as_secs() > 24 * 3600)
}

/// Creates `dir` if needed, proves it writable, and removes temporary files an interrupted
/// earlier run left there (never one a running process is writing: [`is_leftover`]).
pub fn prepare_dir(dir: &Path) -> Result<(), Error> {
    let bad = |what: &str, e: std::io::Error| {
        Error::Input(format!("--out {}: {what}: {e}", dir.display()))
    };
    std::fs::create_dir_all(dir).map_err(|e| bad("cannot create the directory", e))?;
    let probe = dir.join(format!(".write-probe.{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| bad("cannot write there", e))?;
    let _ = std::fs::remove_file(&probe);
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().to_string();
            if is_leftover(dir, &name) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    Ok(())
}

/// Renders and writes one panel's four files; nothing is renamed into place unless all four
/// were produced.
pub fn write_panel(r: &PanelResult, dir: &Path) -> Result<Vec<PathBuf>, Error> {
    let (png, svg) = crate::plot::render_panel(r)?;
    let (csv, json) = data(r, git_commit().as_deref());
    let files = [
        ("csv", csv.into_bytes()),
        ("json", json.into_bytes()),
        ("svg", svg.into_bytes()),
        ("png", png),
    ];
    let mut written = Vec::new();
    for (ext, bytes) in files {
        let path = dir.join(format!("{}.{ext}", r.panel.id));
        write_atomic(&path, &bytes)?;
        written.push(path);
    }
    Ok(written)
}

/// A panel's CSV and JSON texts, whatever its kind (distributions, sweep, space-time): what
/// [`write_panel`] writes and what the Python package hands back.
pub fn data(r: &PanelResult, commit: Option<&str>) -> (String, String) {
    match crate::sweep::analyse(r) {
        Some(sw) => (sweep_csv(r, &sw), sweep_json(r, &sw, commit)),
        None if r.panel.space_time.is_some() => (space_time_csv(r), space_time_json(r, commit)),
        None => (csv(r), json(r, commit)),
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The columns a panel with a slow-to-start model or a non-random start has after the others:
/// `p0` (empty unless the model is VDR) and `initial`.
pub const START_COLUMNS: &str = ",p0,initial";

/// Whether `r`'s CSV has the [`START_COLUMNS`]: only if some series needs them, so that every
/// other panel's CSV keeps its columns.
fn has_start_columns(r: &PanelResult) -> bool {
    r.series.iter().any(|s| {
        let (p0, initial) = s.series.source.start_columns();
        p0.is_some() || !initial.is_random()
    })
}

/// The [`START_COLUMNS`] cells of series `d` (with their leading comma), or nothing.
fn start_cells(with: bool, d: &crate::config::Series) -> String {
    if !with {
        return String::new();
    }
    let (p0, initial) = d.source.start_columns();
    let p0 = p0.map(|p| p.to_string()).unwrap_or_default();
    match &d.source {
        crate::config::SeriesSource::MonteCarlo(_) => format!(",{p0},{}", initial.as_str()),
        crate::config::SeriesSource::Theory(_) => ",,".into(),
    }
}

/// The columns a panel with an open road has after all others: its entry and exit and the
/// bulk window the histograms were measured in.
pub const OPEN_COLUMNS: &str = ",alpha,beta,first_site,sites";

/// Whether `r`'s CSV has the [`OPEN_COLUMNS`]: only a panel with an open road.
fn has_open_columns(r: &PanelResult) -> bool {
    r.series.iter().any(|s| s.series.source.open().is_some())
}

/// The [`OPEN_COLUMNS`] cells of series `d` (with their leading comma), or nothing.
fn open_cells(with: bool, d: &crate::config::Series) -> String {
    if !with {
        return String::new();
    }
    match (&d.source, d.source.open()) {
        (crate::config::SeriesSource::MonteCarlo(m), Some((a, b))) => {
            let w = m.open.map_or((0, 0), |o| (o.first_site, o.sites));
            format!(",{a},{b},{},{}", w.0, w.1)
        }
        (_, Some((a, b))) => format!(",{a},{b},,"),
        (_, None) => ",,,,".into(),
    }
}

/// Series `d`'s density for a CSV cell: empty for an open road without an exact bulk density
/// (its measured one is in the JSON).
fn density_cell(d: &crate::config::Series) -> String {
    match (d.source.open(), d.density()) {
        (Some(_), 0.0) => String::new(),
        (_, x) => x.to_string(),
    }
}

/// A CSV header, with the [`START_COLUMNS`] if `with` and the [`OPEN_COLUMNS`] if `open`.
fn header(base: &str, with: bool, open: bool) -> String {
    let mut h = String::from(base);
    if with {
        h += START_COLUMNS;
    }
    if open {
        h += OPEN_COLUMNS;
    }
    h.push('\n');
    h
}

/// One row per (series, x) for every x in `0..=x_max`, zeros included.
pub fn csv(r: &PanelResult) -> String {
    let (with, open) = (has_start_columns(r), has_open_columns(r));
    let mut out = header(CSV_HEADER, with, open);
    let first_x = r.panel.first_x();
    for s in &r.series {
        let d = &s.series;
        let (model, vmax, p) = d.model_columns();
        let p = p.map(|p| p.to_string()).unwrap_or_default();
        let length = d.length().map(|l| l.to_string()).unwrap_or_default();
        let extra = start_cells(with, d) + &open_cells(open, d);
        for (i, e) in s.points.iter().enumerate() {
            let x = i as u64 + first_x;
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{},{},{},{}{extra}",
                csv_field(&d.label),
                d.source_name(),
                r.panel.observable.as_str(),
                model.as_str(),
                vmax,
                p,
                density_cell(d),
                length,
                x,
                e.mean,
                e.stderr
            );
        }
    }
    out
}

fn estimate(e: &nasch_core::Estimate) -> Value {
    json!({ "mean": e.mean, "stderr": e.stderr })
}

/// The commit of the checkout the command runs in, if git can tell.
pub fn git_commit() -> Option<String> {
    let out = std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stderr(std::process::Stdio::null())
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn series_json(i: usize, s: &crate::runner::SeriesResult) -> Value {
    let (model, vmax, p) = s.series.model_columns();
    let mut v = json!({
        "index": i,
        "label": s.series.label,
        "source": s.series.source_name(),
        "model": model.as_str(),
        "density": s.series.density(),
        "density_requested": s.series.density_requested,
        "length": s.series.length(),
        "vehicles": s.series.vehicles(),
        "vmax": vmax,
        "p": p,
    });
    let (p0, initial) = s.series.source.start_columns();
    if let Some(p0) = p0 {
        v["p0"] = json!(p0);
        v["effective_p0"] = json!(nasch_core::SlowStart::new(p.unwrap_or(0.0), p0).effective_p0());
    }
    if !initial.is_random() {
        v["initial"] = json!(initial.as_str());
    }
    if s.mc.is_none() {
        v["flux"] = json!(s.theory_flux);
        v["jammed_fraction"] = json!(s.theory_jammed_fraction);
    }
    if let Some(m) = &s.mc {
        v["stream"] = json!(format!("{i} << 32 | replica"));
        v["samples_per_replica"] = json!(m.samples_per_replica);
        v["observations"] = json!(m.observations);
        v["car_updates"] = json!(m.car_updates.to_string());
        v["flux"] = estimate(&m.flux);
        v["jammed_fraction"] = estimate(&m.jammed_fraction);
        v["mean_speed"] = estimate(&m.mean_speed);
        if let Some(w) = &m.window_density {
            v["window_density"] = estimate(w);
        }
        v["flux_drift_second_minus_first_half"] = estimate(&m.flux_drift);
        v["effective_p"] = json!(m.effective_p);
        v["max_rel_stderr_where_p_ge_1e-3"] =
            json!(m.max_rel_stderr.map(|(e, x)| json!({"value": e, "x": x})));
    }
    v
}

/// The CSV header of a space-time panel, in order.
pub const SPACE_TIME_CSV_HEADER: &str = "series,model,vmax,p,density,length,first_site,t,cells";

/// One row per series and step `t = 1..=steps` of the window: `cells` has one character per
/// site, `.` for an empty site, else the vehicle's speed in base 36 (`0`–`9`, `a`–`z`; `+` above
/// 35).
pub fn space_time_csv(r: &PanelResult) -> String {
    let with = has_start_columns(r);
    let mut out = header(SPACE_TIME_CSV_HEADER, with, false);
    for (s, d) in r.series.iter().zip(&r.diagrams) {
        let (model, vmax, p) = s.series.model_columns();
        let extra = start_cells(with, &s.series);
        let head = format!(
            "{},{},{vmax},{},{},{},{}",
            csv_field(&s.series.label),
            model.as_str(),
            p.map(|p| p.to_string()).unwrap_or_default(),
            s.series.density(),
            s.series.length().unwrap_or(0),
            d.first_site
        );
        for t in 0..d.steps {
            let cells: String = d
                .row(t)
                .iter()
                .map(|&v| match v {
                    nasch_core::SpaceTime::EMPTY => '.',
                    v => char::from_digit(v as u32, 36).unwrap_or('+'),
                })
                .collect();
            let _ = writeln!(out, "{head},{},{cells}{extra}", t + 1);
        }
    }
    out
}

/// A space-time panel's JSON: the config, each diagram's stream and occupancy, how it ran.
pub fn space_time_json(r: &PanelResult, commit: Option<&str>) -> String {
    let diagrams: Vec<Value> = r
        .series
        .iter()
        .zip(&r.diagrams)
        .enumerate()
        .map(|(i, (s, d))| {
            let occupied = d
                .cells
                .iter()
                .filter(|&&v| v != nasch_core::SpaceTime::EMPTY)
                .count();
            json!({
                "index": i,
                "label": s.series.label,
                "density": s.series.density(),
                "length": s.series.length(),
                "vehicles": s.series.vehicles(),
                "stream": format!("{i} << 32"),
                "mean_occupied_sites_per_row": occupied as f64 / d.steps as f64,
            })
        })
        .collect();
    let doc = json!({
        "config": r.panel,
        "config_file": r.panel.path.display().to_string(),
        "random_streams": "ChaCha8Rng::seed_from_u64(run.seed) with set_stream(series_index << 32): one stream per diagram (replica 0)",
        "frame": "sites counted from vehicle 0's site when the recording starts, after run.warmup steps",
        "diagrams": diagrams,
    });
    finish_json(doc, r, commit)
}

/// The CSV header of a sweep panel, in order.
pub const SWEEP_CSV_HEADER: &str =
    "source,n,model,vmax,p,density,length,vehicles,flux,flux_stderr,\
jammed_fraction,jammed_fraction_stderr,peaks,peak_positions,second_peak_x,\
second_peak_prominence,second_peak_prominence_stderr,flux_drift,flux_drift_stderr,\
exact_ring_flux";

/// One row per grid point (`source = mc`), in grid order, then one per theory-line point
/// (`source` the theory, `n` its cluster size; no errors, ring or drift: `peaks` counts every
/// local maximum of the theory's gap distribution). `peaks` counts the significant peaks of the gap
/// distribution in `0..=x_max`; `peak_positions` lists them (`;`-separated). The second peak is
/// the local maximum second in prominence, significant or not (empty if there is one maximum),
/// its prominence the height above the dip that separates it from the higher peak: a continuous
/// measure of how close the point is to having two peaks. `flux_drift` is the flux of the second
/// half of the measurement minus the first (consistent with 0 if the warm-up sufficed).
/// `exact_ring_flux` is the exact flux of the point's own ring for NaSch `vmax = 1`.
pub fn sweep_csv(r: &PanelResult, sw: &crate::sweep::SweepResult) -> String {
    let (with, open) = (has_start_columns(r), has_open_columns(r));
    let mut out = header(SWEEP_CSV_HEADER, with, open);
    for pt in &sw.points {
        let s = &r.series[pt.series].series;
        let extra = start_cells(with, s) + &open_cells(open, s);
        let opt = |x: Option<String>| x.unwrap_or_default();
        let second = pt.second.as_ref();
        let exact = match (pt.kind, pt.vmax, pt.p, s.vehicles()) {
            (crate::config::ModelKind::Nasch, 1, Some(p), Some(n)) => {
                nasch_theory::finite_ring::FiniteRing::new(pt.length, n, p)
                    .ok()
                    .map(|f| f.flux().to_string())
            }
            _ => None,
        };
        let positions: Vec<String> = pt.peaks.iter().map(|x| x.to_string()).collect();
        let _ = writeln!(
            out,
            "mc,,{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}{extra}",
            pt.kind.as_str(),
            pt.vmax,
            opt(pt.p.map(|p| p.to_string())),
            pt.density,
            pt.length,
            opt(s.vehicles().filter(|&n| n > 0).map(|n| n.to_string())),
            pt.flux.mean,
            pt.flux.stderr,
            pt.jammed_fraction.mean,
            pt.jammed_fraction.stderr,
            pt.peaks.len(),
            positions.join(";"),
            opt(second.map(|k| k.x.to_string())),
            opt(second.map(|k| k.prominence.to_string())),
            opt(second.map(|k| k.prominence_err.to_string())),
            pt.flux_drift.mean,
            pt.flux_drift.stderr,
            opt(exact),
        );
    }
    for line in &sw.lines {
        for pt in &line.points {
            let positions: Vec<String> = pt.peaks.iter().map(|x| x.to_string()).collect();
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},,,{},,{},,{},{},,,,,,{}",
                line.theory.as_str(),
                line.n.map(|n| n.to_string()).unwrap_or_default(),
                line.kind.as_str(),
                line.vmax,
                line.p.map(|p| p.to_string()).unwrap_or_default(),
                pt.density,
                pt.flux,
                pt.jammed_fraction,
                pt.peaks.len(),
                positions.join(";"),
                if with { ",," } else { "" },
            );
        }
    }
    out
}

/// A sweep panel's JSON: the config (its grid, not one entry per point), each curve's flux
/// maximum, and how the run went.
pub fn sweep_json(r: &PanelResult, sw: &crate::sweep::SweepResult, commit: Option<&str>) -> String {
    let mut config = serde_json::to_value(&r.panel).expect("the panel serialises");
    if let Some(c) = config.as_object_mut() {
        c.remove("series");
    }
    let curves: Vec<Value> = sw
        .curves
        .iter()
        .map(|c| {
            let mut v = json!({
                "label": c.label(),
                "model": c.kind.as_str(),
                "vmax": c.vmax,
                "p": c.p,
                "grid_points": c.points.len(),
            });
            if let Some(p0) = c.p0 {
                v["p0"] = json!(p0);
            }
            if !c.initial.is_random() {
                v["initial"] = json!(c.initial.as_str());
                v["length"] = json!(c.length);
                v["warmup"] = json!(c.warmup);
            }
            if let Some(e) = c.branch_end(&sw.points) {
                let counts: Vec<Value> = c
                    .points
                    .iter()
                    .map(|&i| {
                        let p = &sw.points[i];
                        json!([p.density, p.jammed_replicas, p.replicas])
                    })
                    .collect();
                v["branch_end"] = json!({
                    "rule": "the first density from which at least half the replicas have a jam at every point",
                    "jammed_replica_zero_gap_share": crate::sweep::JAMMED_FRACTION,
                    "free_up_to": e.free_up_to,
                    "jammed_from": e.jammed_from,
                    "density_jammed_replicas_replicas": counts,
                });
            }
            match &c.maximum {
                Ok(m) => {
                    v["c_m"] = estimate(&m.c_m);
                    v["j_max"] = estimate(&m.j_max);
                    v["fit_window"] = json!([m.window.0, m.window.1]);
                    v["fit_chi2_per_dof"] = json!(m.chi2_per_dof);
                }
                Err(why) => v["no_maximum"] = json!(why),
            }
            v["coexistence_densities"] = json!(c.coexistence_densities(&sw.points));
            v["two_peaks_off_zero_densities"] =
                json!(c.regime_densities(&sw.points, crate::config::Regime::TwoPeaksOffZero));
            v
        })
        .collect();
    let lines: Vec<Value> = sw.lines.iter().map(|l| theory_line_json(l, sw)).collect();
    let car_updates: u128 = r
        .series
        .iter()
        .filter_map(|s| s.mc.as_ref())
        .map(|m| m.car_updates)
        .sum();
    let doc = json!({
        "config": config,
        "config_file": r.panel.path.display().to_string(),
        "random_streams": "ChaCha8Rng::seed_from_u64(run.seed) with set_stream(grid_point << 32 | replica); grid points in the CSV's row order",
        "flux_maximum_estimator": "vertex of the weighted least-squares parabola through the largest flux and fit_half_width grid points either side; errors by the delta method from the fit covariance",
        "grid_points": sw.points.len(),
        "car_updates": car_updates.to_string(),
        "curves": curves,
        "theory_lines": lines,
        "refused_theory_points": r
            .series
            .iter()
            .filter_map(|s| Some(json!({"series": s.series.label, "reason": s.refused.as_ref()?})))
            .collect::<Vec<_>>(),
    });
    finish_json(doc, r, commit)
}

/// A theory line's summary: its largest flux on its grid, and how far it is from the Monte Carlo
/// at the densities both have.
fn theory_line_json(l: &crate::sweep::TheoryLine, sw: &crate::sweep::SweepResult) -> Value {
    let top = l.points.iter().max_by(|a, b| a.flux.total_cmp(&b.flux));
    let shared: Vec<(f64, f64)> = l
        .points
        .iter()
        .filter_map(|pt| {
            let mc = l.mc_at(sw, pt.density)?;
            Some((pt.density, pt.flux / mc.flux.mean - 1.0))
        })
        .collect();
    let worst = shared.iter().max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()));
    let mean_abs = shared.iter().map(|x| x.1.abs()).sum::<f64>() / shared.len().max(1) as f64;
    let zero = l
        .points
        .iter()
        .filter_map(|pt| {
            let mc = l.mc_at(sw, pt.density)?;
            (mc.gap_zero.mean >= crate::accuracy::GAP_ZERO_FLOOR)
                .then(|| (pt.density, pt.gap_zero / mc.gap_zero.mean - 1.0))
        })
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()));
    let tv = l
        .points
        .iter()
        .filter_map(|pt| Some((pt.density, pt.tv?)))
        .max_by(|a, b| a.1.mean.total_cmp(&b.1.mean));
    let agreement = l.regime_agreement(sw);
    json!({
        "label": l.label(),
        "source": l.theory.as_str(),
        "n": l.n,
        "model": l.kind.as_str(),
        "vmax": l.vmax,
        "p": l.p,
        "points": l.points.len(),
        "largest_flux": top.map(|t| json!({"c": t.density, "flux": t.flux})),
        "densities_shared_with_mc": shared.len(),
        "mean_abs_relative_flux_error": (!shared.is_empty()).then_some(mean_abs),
        "largest_relative_flux_error": worst.map(|w| json!({"c": w.0, "error": w.1})),
        "largest_relative_gap_zero_error": zero.map(|w| json!({"c": w.0, "error": w.1, "where": "Monte Carlo P(0) >= 0.01"})),
        "largest_gap_tv": tv.map(|w| json!({"c": w.0, "tv": estimate(&w.1)})),
        "jammed_and_free_densities": l.regime_densities(crate::config::Regime::JammedAndFree),
        "two_peaks_off_zero_densities": l.regime_densities(crate::config::Regime::TwoPeaksOffZero),
        "regime_as_monte_carlo": json!({"same": agreement.0, "of": agreement.1}),
    })
}

/// `doc` with the version and `run_info` added, pretty-printed: the end of every panel's JSON.
fn finish_json(mut doc: Value, r: &PanelResult, commit: Option<&str>) -> String {
    doc["nasch_version"] = json!(env!("CARGO_PKG_VERSION"));
    doc["run_info"] = json!({
        "git_commit": commit,
        "wall_time_s": r.wall_time_s,
        "threads": r.threads,
    });
    let mut s = serde_json::to_string_pretty(&doc).expect("JSON values serialise");
    s.push('\n');
    s
}

/// The JSON metadata. Everything except `run_info` is a function of the config and seed.
pub fn json(r: &PanelResult, commit: Option<&str>) -> String {
    let series: Vec<Value> = r
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| series_json(i, s))
        .collect();
    let doc = json!({
        "config": r.panel,
        "config_file": r.panel.path.display().to_string(),
        "random_streams": "ChaCha8Rng::seed_from_u64(run.seed) with set_stream(series_index << 32 | replica), one stream per series x replica",
        "series": series,
    });
    finish_json(doc, r, commit)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shards of a job array share one output directory: a shard starting while another
    /// writes must not remove the other's temporary file (it did, and failed that shard's
    /// rename once in CI), but a dead run's leftover goes.
    #[test]
    fn preparing_a_directory_removes_only_dead_runs_temporary_files() {
        let dir = std::env::temp_dir().join(format!("nasch-prepare-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let host = host_tag();
        let live = format!(".a.csv.{}.{host:x}.tmp", std::process::id());
        let dead = format!(".b.csv.{}.{host:x}.tmp", u32::MAX);
        let elsewhere = format!(".c.csv.{}.{:x}.tmp", u32::MAX, host ^ 1);
        for name in [&live, &dead, &elsewhere, &"d.csv".to_string()] {
            std::fs::write(dir.join(name), b"x").unwrap();
        }
        prepare_dir(&dir).unwrap();
        let left = |name: &str| dir.join(name).exists();
        assert!(left(&live), "a live writer's file was removed");
        assert!(!left(&dead), "a dead run's leftover stayed");
        assert!(left(&elsewhere), "another host's fresh file was removed");
        assert!(left("d.csv"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
