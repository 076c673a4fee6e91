//! Helpers shared by the command-line tests: the real `xtask` binary, scratch directories,
//! a small panel.
#![allow(dead_code)] // each test crate uses its own subset

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn xtask(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .output()
        .expect("xtask runs")
}

/// A scratch directory, removed again when the test passes.
pub struct Scratch(pub PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

pub fn scratch(name: &str) -> Scratch {
    let d = std::env::temp_dir().join(format!("nasch-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    Scratch(d)
}

/// `xtask figures --config cfg --out out`.
pub fn figures(cfg: &Path, out: &Path) -> Output {
    xtask(&[
        "figures",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
}

/// `xtask figures --config cfg --out out`, which must succeed.
pub fn figures_ok(cfg: &Path, out: &Path) {
    let o = figures(cfg, out);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// The bytes of panel `id`'s four files in `dir`.
pub fn snapshot(dir: &Path, id: &str) -> Vec<Vec<u8>> {
    ["csv", "json", "png", "svg"]
        .iter()
        .map(|e| std::fs::read(dir.join(format!("{id}.{e}"))).unwrap())
        .collect()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// A small panel: two Monte Carlo series and a theory curve, well under a second.
pub const GOOD: &str = r#"[figure]
id = "small"
title = "small test panel"
observable = "gap"
x_max = 15

[model]
vmax = 1
p = 0.5

[run]
length = 500
warmup = 200
steps = 2000
sample_every = 10
replicas = 4
seed = 7

[[series]]
density = 0.2
[[series]]
density = 0.5
[[series]]
density = 0.2
source = "two_cluster"
"#;

/// A small sweep panel (id "small"): 2 vmax x 2 p x 4 densities.
pub const SWEEP: &str = r#"[figure]
id = "small"
observable = "gap"
x_max = 20
plot = "coexistence"

[run]
length = 400
warmup = 200
steps = 1000
sample_every = 10
replicas = 3
seed = 11

[sweep]
vmax = [2, 5]
p = [0.25, 0.5]
density = { from = 0.05, to = 0.2, step = 0.05 }
"#;

pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

pub fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|r| {
            r.flatten()
                .map(|e| e.file_name().to_string_lossy().to_string())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// A config like `GOOD` but of ~10^11 car-updates, at `dir/name`: still running seconds later.
pub fn long_config(dir: &Path, name: &str) -> PathBuf {
    write(
        dir,
        name,
        &GOOD
            .replace("length = 500", "length = 1000000")
            .replace("steps = 2000", "steps = 1000000"),
    )
}

/// Starts `xtask args`, lets it run 1.5 s, checks it is still running, and kills it (SIGKILL:
/// no chance to clean up).
pub fn start_and_kill(args: &[&str]) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the run ended too early to test"
    );
    child.kill().unwrap();
    child.wait().unwrap();
}
