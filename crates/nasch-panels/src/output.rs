//! The files behind a figure: tidy CSV, JSON metadata, the output directory, and the atomic
//! writer every output goes through.

use crate::config::ModelColumns;
use crate::rows::{
    Column, DistributionRow, KindCells, LaneCells, Line, OpenCells, SpaceTimeRow, StartCells,
    SweepRow, Table, ZoneCells,
};
use crate::runner::{PanelResult, Shown};
use crate::Error;
use serde_json::{json, Value};
use std::io::Write as _;
use std::path::{Path, PathBuf};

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

/// A panel's CSV and JSON texts, whatever its kind (distributions, sweep, space-time): what
/// `nasch-figs` writes and what the Python package hands back.
pub fn data(r: &PanelResult, commit: Option<&str>) -> (String, String) {
    match &r.shown {
        Shown::Sweep(sw) => (sweep_csv(r, sw), sweep_json(r, sw, commit)),
        Shown::SpaceTime(_) => (space_time_csv(r), space_time_json(r, commit)),
        Shown::Distributions => (csv(r), json(r, commit)),
    }
}

/// Whether `r`'s CSV has the start columns ([`StartCells`]): only if some series needs them,
/// so that every other panel's CSV keeps its columns.
fn has_start_columns(r: &PanelResult) -> bool {
    r.series.iter().any(|s| {
        let (p0, initial) = s.series.source.start_columns();
        p0.is_some() || !initial.is_random()
    })
}

/// Series `d`'s start cells: a Monte Carlo series' `p0` and start; none for a theory.
fn start_cells(d: &crate::config::Series) -> StartCells {
    let (p0, initial) = d.source.start_columns();
    match &d.source {
        crate::config::SeriesSource::MonteCarlo(_) => StartCells {
            p0,
            initial: Some(initial.as_str()),
        },
        crate::config::SeriesSource::Theory(_) => StartCells::default(),
    }
}

/// Whether `r`'s CSV has the open-road columns ([`OpenCells`]): only a panel with an open road.
fn has_open_columns(r: &PanelResult) -> bool {
    r.series.iter().any(|s| s.series.source.open().is_some())
}

/// Whether `r`'s CSV has the zone columns ([`ZoneCells`]): only if some series changes the
/// first zone or runs without the zones, so that every other panel's CSV keeps its columns.
fn has_zone_columns(r: &PanelResult) -> bool {
    r.series
        .iter()
        .filter_map(|s| s.series.mc())
        .any(|m| m.homogeneous || !m.zone.is_none())
}

/// Series `d`'s zone cells: the first zone its run drives on.
fn zone_cells(r: &PanelResult, d: &crate::config::Series) -> ZoneCells {
    let first = d
        .mc()
        .and_then(|m| m.zones(&r.panel.zones).first().copied());
    ZoneCells {
        zone_p: first.and_then(|z| z.p),
        zone_sites: first.map(|z| z.sites),
        zone_vmax: first.and_then(|z| z.vmax),
    }
}

/// Whether `r`'s CSV has the lane columns ([`LaneCells`]): only a panel with a road of
/// several lanes.
fn has_lane_columns(r: &PanelResult) -> bool {
    r.series
        .iter()
        .filter_map(|s| s.series.mc())
        .any(|m| !m.lanes.is_one())
}

/// Whether some Monte Carlo series of `r` has slow vehicles.
fn has_kind_columns(r: &PanelResult) -> bool {
    r.series
        .iter()
        .filter_map(|s| s.series.mc())
        .any(|m| m.slow.is_some())
}

/// Series `s`'s cells of two kinds of vehicles: its slow vehicles, the kind it shows, and
/// what each kind measured.
fn kind_cells(s: &crate::result::SeriesResult) -> KindCells {
    let Some((m, slow)) = s.series.mc().and_then(|m| Some((m, m.slow?))) else {
        return KindCells::default();
    };
    let k = s.mc.as_ref().and_then(|x| x.kinds.as_ref());
    // A kind the road has no vehicle of has no speed (and a share of the flux of 0).
    let n = slow.engine().count(m.vehicles);
    let has = [n < m.vehicles, n > 0];
    let speed = |i: usize, f: fn(&nasch_core::Estimate) -> f64| {
        k.filter(|_| has[i]).map(|k| f(&k.mean_speed[i]))
    };
    let at = |f: &dyn Fn(&crate::result::KindSummary) -> f64| k.map(f);
    KindCells {
        slow_fraction: Some(slow.fraction),
        slow_vmax: Some(slow.vmax),
        slow_p: slow.p,
        vehicles: m.kind_shown.map(|v| v.as_str()),
        speed_fast: speed(0, |e| e.mean),
        speed_fast_stderr: speed(0, |e| e.stderr),
        speed_slow: speed(1, |e| e.mean),
        speed_slow_stderr: speed(1, |e| e.stderr),
        flux_fast: at(&|k| k.flux[0].mean),
        flux_fast_stderr: at(&|k| k.flux[0].stderr),
        flux_slow: at(&|k| k.flux[1].mean),
        flux_slow_stderr: at(&|k| k.flux[1].stderr),
    }
}

/// Series `s`'s lane cells: its lanes, the lane it shows, and what they measured.
fn lane_cells(s: &crate::result::SeriesResult) -> LaneCells {
    let Some(m) = s.series.mc().filter(|m| !m.lanes.is_one()) else {
        return LaneCells::default();
    };
    let list = |xs: &[nasch_core::Estimate], f: fn(&nasch_core::Estimate) -> f64| {
        let text: Vec<String> = xs.iter().map(|e| f(e).to_string()).collect();
        text.join(";")
    };
    let summary = s.mc.as_ref().and_then(|x| x.lanes.as_ref());
    let (share, flux) = summary.map_or((&[][..], &[][..]), |l| (&l.share[..], &l.flux[..]));
    LaneCells {
        lanes: Some(m.lanes.count),
        lane: m.lane.map(|k| k + 1),
        lane_rule: Some(m.lanes.rule.as_str()),
        p_change: Some(m.lanes.p_change),
        pass_on_right: Some(if m.lanes.pass_on_right {
            "true"
        } else {
            "false"
        }),
        lane_change_rate: summary.map(|l| l.change_rate.mean),
        lane_change_rate_stderr: summary.map(|l| l.change_rate.stderr),
        lane_shares: list(share, |e| e.mean),
        lane_share_stderrs: list(share, |e| e.stderr),
        lane_fluxes: list(flux, |e| e.mean),
        lane_flux_stderrs: list(flux, |e| e.stderr),
    }
}

/// Series `d`'s open-road cells: its entry and exit, and a Monte Carlo road's bulk window.
fn open_cells(d: &crate::config::Series) -> OpenCells {
    let Some((alpha, beta)) = d.source.open() else {
        return OpenCells::default();
    };
    let window = match &d.source {
        crate::config::SeriesSource::MonteCarlo(m) => m.open.map(|o| (o.first_site, o.sites)),
        crate::config::SeriesSource::Theory(_) => None,
    };
    OpenCells {
        alpha: Some(alpha),
        beta: Some(beta),
        first_site: window.map(|w| w.0),
        sites: window.map(|w| w.1),
    }
}

/// Series `d`'s density for a CSV cell: none for an open road without an exact bulk density
/// (its measured one is in the JSON).
fn density_cell(d: &crate::config::Series) -> Option<f64> {
    match (d.source.open(), d.density()) {
        (Some(_), 0.0) => None,
        (_, x) => Some(x),
    }
}

/// One row per (series, x) for every x in `0..=x_max`, zeros included.
pub fn distribution_table(r: &PanelResult) -> Table<DistributionRow> {
    let (start, open) = (has_start_columns(r), has_open_columns(r));
    let first_x = r.panel.first_x();
    let mut lines = Vec::new();
    for s in &r.series {
        let d = &s.series;
        let ModelColumns {
            kind: model,
            vmax,
            p,
        } = d.model_columns();
        for (i, e) in s.points.iter().enumerate() {
            let row = DistributionRow {
                series: d.label.clone(),
                source: d.source_name(),
                observable: r.panel.observable.as_str(),
                model: model.as_str(),
                vmax,
                p,
                density: density_cell(d),
                length: d.length(),
                x: i as u64 + first_x,
                probability: e.mean,
                stderr: e.stderr,
            };
            lines.push(Line {
                row,
                start: start_cells(d),
                open: open_cells(d),
                zone: zone_cells(r, d),
                lanes: lane_cells(s),
                kinds: kind_cells(s),
            });
        }
    }
    Table {
        lines,
        start,
        open,
        zone: has_zone_columns(r),
        lanes: has_lane_columns(r),
        kinds: has_kind_columns(r),
    }
}

/// The CSV of a panel of distributions ([`distribution_table`]).
pub fn csv(r: &PanelResult) -> String {
    distribution_table(r).csv()
}

fn estimate(e: &nasch_core::Estimate) -> Value {
    json!({ "mean": e.mean, "stderr": e.stderr })
}

fn series_json(i: usize, s: &crate::result::SeriesResult) -> Value {
    let ModelColumns {
        kind: model,
        vmax,
        p,
    } = s.series.model_columns();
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
        if let Some(k) = &m.kinds {
            let each = |e: &[nasch_core::Estimate; 2]| json!({ "fast": estimate(&e[0]), "slow": estimate(&e[1]) });
            let share = |kind: usize| {
                k.share
                    .iter()
                    .map(|s| estimate(&s[kind]))
                    .collect::<Vec<_>>()
            };
            v["kinds"] = json!({
                "mean_speed": each(&k.mean_speed),
                "flux": each(&k.flux),
                "change_rate": each(&k.change_rate),
                "lane_share": { "fast": share(0), "slow": share(1) },
            });
        }
        if let Some(l) = &m.lanes {
            v["lanes"] = json!({
                "change_rate": estimate(&l.change_rate),
                "share": l.share.iter().map(estimate).collect::<Vec<_>>(),
                "flux": l.flux.iter().map(estimate).collect::<Vec<_>>(),
            });
        }
        v["flux_drift_second_minus_first_half"] = estimate(&m.flux_drift);
        v["effective_p"] = json!(m.effective_p);
        v["max_rel_stderr_where_p_ge_1e-3"] =
            json!(m.max_rel_stderr.map(|(e, x)| json!({"value": e, "x": x})));
    }
    v
}

/// One row per series and step `t = 1..=steps` of the window: `cells` has one character per
/// site, `.` for an empty site, else the vehicle's speed in base 36 (`0`–`9`, `a`–`z`; `+` above
/// 35).
pub fn space_time_table(r: &PanelResult) -> Table<SpaceTimeRow> {
    let mut lines = Vec::new();
    for (s, d) in r.series.iter().zip(r.diagrams()) {
        let ModelColumns {
            kind: model,
            vmax,
            p,
        } = s.series.model_columns();
        for t in 0..d.steps {
            let cells: String = d
                .row(t)
                .iter()
                .map(|&v| match v {
                    nasch_core::SpaceTime::EMPTY => '.',
                    v => char::from_digit(v as u32, 36).unwrap_or('+'),
                })
                .collect();
            let row = SpaceTimeRow {
                series: s.series.label.clone(),
                model: model.as_str(),
                vmax,
                p,
                density: s.series.density(),
                length: s.series.length().unwrap_or(0),
                first_site: d.first_site,
                t: t + 1,
                cells,
            };
            lines.push(Line {
                row,
                start: start_cells(&s.series),
                open: OpenCells::default(),
                zone: ZoneCells::default(),
                lanes: LaneCells::default(),
                kinds: KindCells::default(),
            });
        }
    }
    Table {
        lines,
        start: has_start_columns(r),
        open: false,
        zone: false,
        lanes: false,
        kinds: false,
    }
}

/// The CSV of a space-time panel ([`space_time_table`]).
pub fn space_time_csv(r: &PanelResult) -> String {
    space_time_table(r).csv()
}

/// A space-time panel's JSON: the config, each diagram's stream and occupancy, how it ran.
pub fn space_time_json(r: &PanelResult, commit: Option<&str>) -> String {
    let runs = crate::runner::space_time_runs(&r.panel);
    let diagrams: Vec<Value> = r
        .series
        .iter()
        .zip(r.diagrams())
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
                "stream": format!("{} << 32", runs[i]),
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

/// One row per grid point (`source = mc`), in grid order, then one per theory-line point
/// (`source` the theory, `n` its cluster size; no errors, ring or drift: `peaks` counts every
/// local maximum of the theory's gap distribution). `peaks` counts the significant peaks of the gap
/// distribution in `0..=x_max`; `peak_positions` lists them (`;`-separated). The second peak is
/// the local maximum second in prominence, significant or not (empty if there is one maximum),
/// its prominence the height above the dip that separates it from the higher peak: a continuous
/// measure of how close the point is to having two peaks. `flux_drift` is the flux of the second
/// half of the measurement minus the first (consistent with 0 if the warm-up sufficed).
/// `exact_ring_flux` is the exact flux of the point's own ring for NaSch `vmax = 1`.
/// `mass_in_range` is the share of the gap distribution in `0..=x_max`; where it is below
/// [`crate::sweep::MIN_MASS_IN_RANGE`] one peak or none does not decide the point's regime.
pub fn sweep_table(r: &PanelResult, sw: &crate::sweep::SweepResult) -> Table<SweepRow> {
    let (start, open) = (has_start_columns(r), has_open_columns(r));
    let mut lines = Vec::new();
    for pt in &sw.points {
        let s = &r.series[pt.series].series;
        let second = pt.second.as_ref();
        let exact = match (pt.kind, pt.vmax, pt.p, s.vehicles()) {
            (crate::config::ModelKind::Nasch, 1, Some(p), Some(n)) => {
                nasch_theory::finite_ring::FiniteRing::new(pt.length, n, p)
                    .ok()
                    .map(|f| f.flux())
            }
            _ => None,
        };
        let row = SweepRow {
            source: "mc",
            n: None,
            model: pt.kind.as_str(),
            vmax: pt.vmax,
            p: pt.p,
            density: pt.density,
            length: Some(pt.length),
            vehicles: s.vehicles().filter(|&n| n > 0),
            flux: pt.flux.mean,
            flux_stderr: Some(pt.flux.stderr),
            jammed_fraction: pt.jammed_fraction.mean,
            jammed_fraction_stderr: Some(pt.jammed_fraction.stderr),
            peaks: pt.peaks.len(),
            peak_positions: positions(&pt.peaks),
            second_peak_x: second.map(|k| k.x),
            second_peak_prominence: second.map(|k| k.prominence),
            second_peak_prominence_stderr: second.map(|k| k.prominence_err),
            flux_drift: Some(pt.flux_drift.mean),
            flux_drift_stderr: Some(pt.flux_drift.stderr),
            exact_ring_flux: exact,
            mass_in_range: Some(pt.mass_in_range),
        };
        lines.push(Line {
            row,
            start: start_cells(s),
            open: open_cells(s),
            zone: zone_cells(r, s),
            lanes: lane_cells(&r.series[pt.series]),
            kinds: kind_cells(&r.series[pt.series]),
        });
    }
    for line in &sw.lines {
        for pt in &line.points {
            let row = SweepRow {
                source: line.theory.as_str(),
                n: line.n,
                model: line.kind.as_str(),
                vmax: line.vmax,
                p: line.p,
                density: pt.density,
                flux: pt.flux,
                jammed_fraction: pt.jammed_fraction,
                peaks: pt.peaks.len(),
                peak_positions: positions(&pt.peaks),
                ..SweepRow::default()
            };
            lines.push(Line {
                row,
                start: StartCells::default(),
                open: OpenCells::default(),
                zone: ZoneCells::default(),
                lanes: LaneCells::default(),
                kinds: KindCells::default(),
            });
        }
    }
    Table {
        lines,
        start,
        open,
        zone: has_zone_columns(r),
        lanes: has_lane_columns(r),
        kinds: has_kind_columns(r),
    }
}

/// Peak positions, `;`-separated.
fn positions(peaks: &[u64]) -> String {
    let text: Vec<String> = peaks.iter().map(|x| x.to_string()).collect();
    text.join(";")
}

/// The CSV of a sweep panel ([`sweep_table`]).
pub fn sweep_csv(r: &PanelResult, sw: &crate::sweep::SweepResult) -> String {
    sweep_table(r, sw).csv()
}

/// A panel's CSV by columns, whatever its kind: what the Python package hands to NumPy.
pub fn columns(r: &PanelResult) -> Vec<(&'static str, Column)> {
    match &r.shown {
        Shown::Sweep(sw) => sweep_table(r, sw).columns(),
        Shown::SpaceTime(_) => space_time_table(r).columns(),
        Shown::Distributions => distribution_table(r).columns(),
    }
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
                Err(why) => v["no_maximum"] = json!(why.to_string()),
            }
            v["coexistence_densities"] = json!(c.coexistence_densities(&sw.points));
            v["two_peaks_off_zero_densities"] =
                json!(c.regime_densities(&sw.points, crate::config::Regime::TwoPeaksOffZero));
            v["undecided_densities"] = json!(c.verdict_densities(&sw.points, None));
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
