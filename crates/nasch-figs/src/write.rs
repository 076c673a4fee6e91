//! A panel's four files written together: its CSV and JSON from `nasch-panels`, its PNG and SVG
//! from `nasch-plot`, each through the atomic writer.

use nasch_panels::output::{data, write_atomic};
use nasch_panels::runner::PanelResult;
use nasch_panels::Error;
use std::path::{Path, PathBuf};

/// Renders and writes one panel's four files; nothing is renamed into place unless all four
/// were produced.
pub fn write_panel(r: &PanelResult, dir: &Path) -> Result<Vec<PathBuf>, Error> {
    let (png, svg) = nasch_plot::render_panel(r)?;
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
