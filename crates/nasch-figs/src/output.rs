//! The files behind a figure: tidy CSV, JSON metadata, and the atomic writer all outputs use.

use crate::runner::PanelResult;
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The CSV header, in order.
pub const CSV_HEADER: &str =
    "series,source,observable,model,vmax,p,density,length,x,probability,stderr";

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, flushed to disk,
/// then renamed over `path`. An interrupted or failed write leaves the old `path` untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| format!("{}: not a file name", path.display()))?;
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
        format!("cannot write {}: {e}", path.display())
    })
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
        let p = d.p.map(|p| p.to_string()).unwrap_or_default();
        let length = d.length.map(|l| l.to_string()).unwrap_or_default();
        let model = match d.kind {
            crate::config::Kind::Nasch => "nasch",
            crate::config::Kind::Asep => "asep",
        };
        for (x, e) in s.points.iter().enumerate() {
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{},{},{},{}",
                csv_field(&d.label),
                d.source.as_str(),
                r.panel.observable.as_str(),
                model,
                d.vmax,
                p,
                d.density,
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

/// The JSON metadata. Everything except `run_info` is a function of the config and seed.
pub fn json(r: &PanelResult, commit: Option<&str>) -> String {
    let series: Vec<Value> = r
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let mut v = json!({
                "index": i,
                "label": s.series.label,
                "source": s.series.source.as_str(),
                "density": s.series.density,
                "density_requested": s.series.density_requested,
                "length": s.series.length,
                "vehicles": s.series.vehicles,
                "vmax": s.series.vmax,
                "p": s.series.p,
            });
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
        })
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
