//! The memory a panel's run needs, estimated before it starts, so that a config asking for more
//! than the machine has is refused with the estimate instead of growing until the system kills
//! the process.
//!
//! What a run holds at once: every unit's result until the panel is assembled (its histograms:
//! gap and jam distance up to the ring length, speeds, time headways; an open road's per-site
//! counts), each replica's normalised histogram over `0..=x_max`, the list of units, one ring
//! per thread (5 bytes per vehicle) and a space-time panel's diagrams (a byte per cell).

use super::span::ConfigText;
use super::{ConfigError, McRun, Panel, PanelKind};

/// Bytes of a unit's result besides its histogram bins (the structs, the vectors' headers).
const RESULT_BYTES: u64 = 512;

/// Bins a histogram keeps in its dense array at most (larger values are rare and sparse).
const DENSE_BINS: u64 = 1 << 16;

/// Bytes one unit of Monte Carlo series `mc` holds until its panel is assembled.
fn unit_bytes(mc: &McRun, x_max: u64) -> u64 {
    let bins = (mc.length + 1).min(DENSE_BINS);
    // Gap, jam distance and time headway up to the ring length; speeds up to vmax.
    let histograms = 8 * (3 * bins + mc.model.vmax() as u64 + 2);
    let profile = mc.open.map_or(0, |_| 8 * mc.length);
    let normalised = 8 * (x_max + 1);
    // The unit itself in the list of units.
    let unit = 16;
    RESULT_BYTES + histograms + profile + normalised + unit
}

/// Bytes `panel`'s run needs at its peak, on `threads` threads.
pub fn estimate(panel: &Panel, threads: usize) -> u128 {
    let mcs = || panel.series.iter().filter_map(|s| s.mc());
    let units: u128 = mcs()
        .map(|mc| unit_bytes(mc, panel.x_max) as u128 * panel.run.replicas as u128)
        .sum();
    let ring = mcs().map(|mc| 5 * mc.length as u128).max().unwrap_or(0);
    let diagrams = match panel.kind {
        PanelKind::SpaceTime(w) => (w.sites * w.steps) as u128 * panel.series.len() as u128,
        PanelKind::Distributions | PanelKind::Sweep(_) => 0,
    };
    units + ring * threads.max(1) as u128 + diagrams
}

/// This machine's physical memory in bytes, where the system tells it (Linux).
fn physical_memory() -> Option<u128> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u128 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Gigabytes, for messages.
fn gb(bytes: u128) -> String {
    format!("{:.1} GB", bytes as f64 / 1e9)
}

/// Refuses a panel whose run needs more memory than this machine has (on the current rayon
/// pool's threads), naming `run.replicas`, the usual cause.
pub(super) fn check(
    src: &ConfigText,
    panel: &Panel,
    replicas_at: Option<usize>,
) -> Result<(), ConfigError> {
    let Some(have) = physical_memory() else {
        return Ok(());
    };
    let threads = rayon::current_num_threads();
    let need = estimate(panel, threads);
    if need <= have {
        return Ok(());
    }
    let per_replica: u128 = panel
        .series
        .iter()
        .filter_map(|s| s.mc())
        .map(|mc| unit_bytes(mc, panel.x_max) as u128)
        .sum();
    Err(src.error(
        replicas_at,
        "run.replicas",
        format!(
            "this run needs about {} of memory ({} replicas of {} series, {} per replica for \
             all series, each replica's histograms kept until the panel is assembled; rings \
             and diagrams besides), more than this machine's {}: use fewer replicas, a \
             shorter ring or fewer series",
            gb(need),
            panel.run.replicas,
            panel.series.iter().filter(|s| s.is_mc()).count(),
            kb(per_replica),
            gb(have),
        ),
    ))
}

/// Kilobytes, for messages.
fn kb(bytes: u128) -> String {
    format!("{:.1} kB", bytes as f64 / 1e3)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    const RING: &str = "[figure]\nid = \"m\"\nobservable = \"gap\"\nx_max = 20\n\
                        [model]\nvmax = 2\np = 0.5\n[run]\nlength = 100\nwarmup = 10\n\
                        steps = 100\nreplicas = REPLICAS\n[[series]]\ndensity = 0.2\n";

    fn panel(replicas: u64) -> Result<Panel, ConfigError> {
        let text = RING.replace("REPLICAS", &replicas.to_string());
        Panel::from_toml(Path::new("m.toml"), &text)
    }

    #[test]
    fn the_estimate_grows_with_the_replicas_and_counts_every_histogram() {
        let small = estimate(&panel(8).unwrap(), 1);
        let large = estimate(&panel(800).unwrap(), 1);
        // 3 histograms of 101 bins and the normalised one of 21, per replica.
        let per = RESULT_BYTES + 8 * (3 * 101 + 4) + 8 * 21 + 16;
        assert_eq!(large - small, 792 * per as u128);
    }

    #[test]
    fn a_run_larger_than_the_machine_is_refused_naming_replicas_and_the_estimate() {
        let Some(have) = physical_memory() else {
            return;
        };
        let e = panel(u32::MAX as u64).unwrap_err().to_string();
        assert!(e.starts_with("m.toml:12"), "{e}");
        assert!(e.contains("run.replicas"), "{e}");
        assert!(e.contains(&gb(have)), "{e}");
        assert!(e.contains("GB of memory"), "{e}");
        assert!(panel(8).is_ok());
    }
}
