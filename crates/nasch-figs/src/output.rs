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
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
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

/// Creates `dir` if needed, proves it writable, and removes temporary files an interrupted
/// earlier run left there.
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
            if name.starts_with('.') && name.ends_with(".tmp") {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    Ok(())
}

/// Renders and writes one panel's four files; nothing is renamed into place unless all four
/// were produced.
pub fn write_panel(r: &PanelResult, dir: &Path) -> Result<Vec<PathBuf>, Error> {
    let (png, svg) = crate::plot::render(r)?;
    let commit = git_commit();
    let files = [
        ("csv", csv(r).into_bytes()),
        ("json", json(r, commit.as_deref()).into_bytes()),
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

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One row per (series, x) for every x in `0..=x_max`, zeros included.
pub fn csv(r: &PanelResult) -> String {
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    for s in &r.series {
        let d = &s.series;
        let (model, vmax, p) = d.model_columns();
        let p = p.map(|p| p.to_string()).unwrap_or_default();
        let length = d.length().map(|l| l.to_string()).unwrap_or_default();
        for (x, e) in s.points.iter().enumerate() {
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{},{},{},{}",
                csv_field(&d.label),
                d.source_name(),
                r.panel.observable.as_str(),
                model.as_str(),
                vmax,
                p,
                d.density(),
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
        v["flux_drift_second_minus_first_half"] = estimate(&m.flux_drift);
        v["effective_p"] = json!(m.effective_p);
        v["max_rel_stderr_where_p_ge_1e-3"] =
            json!(m.max_rel_stderr.map(|(e, x)| json!({"value": e, "x": x})));
    }
    v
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
        "nasch_version": env!("CARGO_PKG_VERSION"),
        "run_info": {
            "git_commit": commit,
            "wall_time_s": r.wall_time_s,
            "threads": r.threads,
        },
    });
    let mut s = serde_json::to_string_pretty(&doc).expect("JSON values serialise");
    s.push('\n');
    s
}
