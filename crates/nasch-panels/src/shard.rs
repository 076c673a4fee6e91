//! Runs split over many processes or machines: a panel's units are dealt to `N` shards, each
//! shard writes its units' exact integer results to a shard file, and [`merge`] puts the shards
//! of a panel back together into the same [`PanelResult`] a one-machine run gives.
//!
//! **Assignment.** Unit `k` of a panel (its units in [`runner::units`] order: series, then
//! replica) belongs to shard `k mod N`. Shards with no unit (`N` larger than the number of units)
//! are valid and write a file with no units.
//!
//! **Why the merge is bit-identical.** A unit's result is a pure function of the config, the
//! seed and the unit (its own ChaCha8 stream); it is stored as integers (histogram counts, sums)
//! and the braking probability's bits, so nothing is rounded on the way. The merge orders the
//! units as a one-machine run does and hands them to [`runner::assemble`], the function a
//! one-machine run uses, so the CSV, PNG and SVG are the same bytes whatever `N` and whatever
//! order the shard files come in.
//!
//! **The file** (`<id>.shard-<I>-of-<N>.json`) holds the format name and version, the nasch
//! version and git commit, the config text and file it came from, `--quick` and the seed, a
//! fingerprint of the validated panel (FNV-1a 64 of its canonical JSON, which includes the seed),
//! the shard index and count, the units it covers with their results, the shard's wall time and
//! threads, and the panel as parsed.

use crate::config::Panel;
use crate::runner::{self, PanelResult, Unit};
use crate::Error;
use nasch_core::{Histogram, RunResult};
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The format a shard file declares.
pub const FORMAT: &str = "nasch-shard";
/// The version of the shard format this build writes and reads.
/// Version 2 added the speed histogram, version 3 the time-headway histogram.
pub const FORMAT_VERSION: u64 = 3;

/// `I/N` of `--shard I/N`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShardSpec {
    /// This shard, `1..=count`.
    pub index: u64,
    /// Shards in all.
    pub count: u64,
}

impl ShardSpec {
    /// Parses `I/N` with `0 ≤ I < N`.
    pub fn parse(s: &str) -> Result<ShardSpec, Error> {
        let bad = || {
            Error::Usage(format!(
                "--shard needs I/N with 0 <= I < N (e.g. 0/4), got \"{s}\""
            ))
        };
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(ShardSpec { index, count })
    }

    /// The units of `panel` this shard runs.
    pub fn units(self, panel: &Panel) -> Vec<Unit> {
        runner::units(panel)
            .into_iter()
            .enumerate()
            .filter(|(k, _)| *k as u64 % self.count == self.index)
            .map(|(_, u)| u)
            .collect()
    }

    /// The shard file's name for panel `id`.
    pub fn file_name(self, id: &str) -> String {
        format!("{id}.shard-{}-of-{}.json", self.index, self.count)
    }
}

/// FNV-1a 64 of the panel's canonical JSON: equal for panels that run identically.
pub fn fingerprint(panel: &Panel) -> String {
    let text = serde_json::to_string(panel).expect("a panel serialises");
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

fn histogram_json(h: &Histogram) -> Value {
    Value::Array(h.iter().map(|(x, c)| json!([x, c])).collect())
}

fn result_json(r: &RunResult) -> Value {
    let mut v = json!({
        "length": r.length,
        "vehicles": r.vehicles,
        "samples": r.samples,
        "gap": histogram_json(&r.gap),
        "jam": histogram_json(&r.jam),
        "speed": histogram_json(&r.speed),
        "time_headway": histogram_json(&r.time_headway),
        "displacement": r.displacement.to_string(),
        "jammed": r.jammed.to_string(),
        "displacement_first_half": r.displacement_first_half.to_string(),
        "effective_p_bits": r.effective_p.to_bits(),
    });
    if let Some(o) = &r.open {
        v["open"] = json!({
            "steps": o.steps,
            "exits": o.exits,
            "exits_first_half": o.exits_first_half,
            "window_vehicles": o.window_vehicles.to_string(),
            "occupied": o.occupied,
            "speed_sum": o.speed_sum,
            "car_updates": o.car_updates.to_string(),
        });
    }
    if let Some(m) = &r.sites {
        v["sites"] = sites_json(m);
    }
    if let Some(m) = &r.lanes {
        v["lanes"] = lanes_json(m);
    }
    v
}

/// A road of several lanes (or with slow vehicles): each lane's counts, the lane changes and
/// each kind's counts ([`result_json`]'s `lanes`).
fn lanes_json(m: &nasch_core::LanesMeasure) -> Value {
    let lanes: Vec<Value> = m
        .lanes
        .iter()
        .map(|l| {
            json!({
                "gap": histogram_json(&l.gap),
                "jam": histogram_json(&l.jam),
                "speed": histogram_json(&l.speed),
                "time_headway": histogram_json(&l.time_headway),
                "displacement": l.displacement.to_string(),
                "jammed": l.jammed.to_string(),
                "vehicles": l.vehicles.to_string(),
                "vehicle_steps": l.vehicle_steps.to_string(),
                "changes_out": l.changes_out,
                "exits": l.exits,
            })
        })
        .collect();
    let kinds: Vec<Value> = m
        .kinds
        .iter()
        .map(|k| {
            let lane_vehicles: Vec<String> = k.lane_vehicles.iter().map(u128::to_string).collect();
            json!({
                "gap": histogram_json(&k.gap),
                "jam": histogram_json(&k.jam),
                "speed": histogram_json(&k.speed),
                "time_headway": histogram_json(&k.time_headway),
                "displacement": k.displacement.to_string(),
                "jammed": k.jammed.to_string(),
                "vehicles": k.vehicles.to_string(),
                "lane_vehicles": lane_vehicles,
                "vehicle_steps": k.vehicle_steps.to_string(),
                "changes": k.changes,
            })
        })
        .collect();
    let mut v = json!({ "steps": m.steps, "changes": m.changes, "lanes": lanes });
    if !kinds.is_empty() {
        v["kinds"] = Value::Array(kinds);
    }
    if m.open {
        v["open"] = Value::Bool(true);
    }
    v
}

/// The counts of [`lanes_json`].
fn lanes_from(v: &Value) -> Result<nasch_core::LanesMeasure, Corrupt> {
    let f = Fields { v };
    let lanes = f
        .list("lanes")?
        .iter()
        .map(|l| {
            let f = Fields { v: l };
            Ok(nasch_core::LaneMeasure {
                gap: f.histogram("gap")?,
                jam: f.histogram("jam")?,
                speed: f.histogram("speed")?,
                time_headway: f.histogram("time_headway")?,
                displacement: f.u128("displacement")?,
                jammed: f.u128("jammed")?,
                vehicles: f.u128("vehicles")?,
                vehicle_steps: f.u128("vehicle_steps")?,
                changes_out: f.u64("changes_out")?,
                exits: f.u64("exits")?,
            })
        })
        .collect::<Result<_, Corrupt>>()?;
    // A road of one kind of vehicle has no `kinds`.
    let kinds = match v.get("kinds") {
        None => Vec::new(),
        Some(_) => f
            .list("kinds")?
            .iter()
            .map(|k| {
                let f = Fields { v: k };
                let lane_vehicles = f
                    .list("lane_vehicles")?
                    .iter()
                    .map(|n| {
                        n.as_str()
                            .and_then(|t| t.parse().ok())
                            .ok_or(Corrupt::Mistyped("lane_vehicles".into(), "whole numbers"))
                    })
                    .collect::<Result<_, _>>()?;
                Ok(nasch_core::KindMeasure {
                    gap: f.histogram("gap")?,
                    jam: f.histogram("jam")?,
                    speed: f.histogram("speed")?,
                    time_headway: f.histogram("time_headway")?,
                    displacement: f.u128("displacement")?,
                    jammed: f.u128("jammed")?,
                    vehicles: f.u128("vehicles")?,
                    lane_vehicles,
                    vehicle_steps: f.u128("vehicle_steps")?,
                    changes: f.u64("changes")?,
                })
            })
            .collect::<Result<_, Corrupt>>()?,
    };
    Ok(nasch_core::LanesMeasure {
        steps: f.u64("steps")?,
        changes: f.u64("changes")?,
        lanes,
        kinds,
        open: v.get("open").and_then(Value::as_bool).unwrap_or(false),
    })
}

/// A ring's windows, detector sites and profile ([`result_json`]'s `sites`).
fn sites_json(m: &nasch_core::SiteMeasure) -> Value {
    let windows: Vec<Value> = m
        .windows
        .iter()
        .map(|w| {
            json!({
                "gap": histogram_json(&w.gap),
                "jam": histogram_json(&w.jam),
                "speed": histogram_json(&w.speed),
                "vehicles": w.vehicles.to_string(),
                "displacement": w.displacement.to_string(),
                "jammed": w.jammed.to_string(),
            })
        })
        .collect();
    json!({
        "windows": windows,
        "detectors": m.detectors.iter().map(histogram_json).collect::<Vec<_>>(),
        "occupied": m.occupied,
        "speed_sum": m.speed_sum,
    })
}

/// The counts of [`sites_json`].
fn sites_from(v: &Value) -> Result<nasch_core::SiteMeasure, Corrupt> {
    let f = Fields { v };
    let windows = f
        .list("windows")?
        .iter()
        .map(|w| {
            let f = Fields { v: w };
            Ok(nasch_core::WindowMeasure {
                gap: f.histogram("gap")?,
                jam: f.histogram("jam")?,
                speed: f.histogram("speed")?,
                vehicles: f.u128("vehicles")?,
                displacement: f.u128("displacement")?,
                jammed: f.u128("jammed")?,
            })
        })
        .collect::<Result<_, Corrupt>>()?;
    let detectors = f
        .list("detectors")?
        .iter()
        .map(|d| Fields { v: d }.histogram_of(d, "detectors"))
        .collect::<Result<_, Corrupt>>()?;
    Ok(nasch_core::SiteMeasure {
        windows,
        detectors,
        occupied: f.counts("occupied")?,
        speed_sum: f.counts("speed_sum")?,
    })
}

/// An open road's counts ([`result_json`]'s `open`).
fn open_from(v: &Value) -> Result<nasch_core::open::OpenMeasure, Corrupt> {
    let f = Fields { v };
    Ok(nasch_core::open::OpenMeasure {
        steps: f.u64("steps")?,
        exits: f.u64("exits")?,
        exits_first_half: f.u64("exits_first_half")?,
        window_vehicles: f.u128("window_vehicles")?,
        occupied: f.counts("occupied")?,
        speed_sum: f.counts("speed_sum")?,
        car_updates: f.u128("car_updates")?,
    })
}

/// The shard file for `units` of `panel` and their `results` (same order).
pub fn shard_file(
    panel: &Panel,
    spec: ShardSpec,
    units: &[Unit],
    results: &[RunResult],
    run: (f64, usize),
    commit: Option<&str>,
) -> String {
    let covered: Vec<Value> = units
        .iter()
        .zip(results)
        .map(|(u, r)| json!({"series": u.series, "replica": u.replica, "result": result_json(r)}))
        .collect();
    let doc = json!({
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "nasch_version": env!("CARGO_PKG_VERSION"),
        "git_commit": commit,
        "panel": panel.id,
        "config_file": panel.path.display().to_string(),
        "config_text": panel.text,
        "quick": panel.quick,
        "seed": panel.run.seed,
        "fingerprint": fingerprint(panel),
        "shard_index": spec.index,
        "shard_count": spec.count,
        "assignment": "unit k (series order, then replica) belongs to shard k mod shard_count",
        "units_total": runner::units(panel).len(),
        "units": covered,
        "wall_time_s": run.0,
        "threads": run.1,
        "config": panel,
    });
    let mut s = serde_json::to_string(&doc).expect("JSON values serialise");
    s.push('\n');
    s
}

/// A shard file, read and checked to be complete.
struct ShardFile {
    path: PathBuf,
    panel: String,
    nasch_version: String,
    config_file: String,
    config_text: String,
    quick: bool,
    seed: u64,
    fingerprint: String,
    spec: ShardSpec,
    units: Vec<(Unit, RunResult)>,
    wall_time_s: f64,
}

/// What is wrong with a shard file whose JSON parsed.
#[derive(Debug)]
enum Corrupt {
    /// A field is missing.
    Missing(String),
    /// A field (its name) is not what it should be (the second).
    Mistyped(String, &'static str),
    /// The shard index and count are not `0 <= index < count`.
    Spec(ShardSpec),
}

impl std::fmt::Display for Corrupt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Corrupt::Missing(key) => write!(f, "no field \"{key}\""),
            Corrupt::Mistyped(key, wanted) => write!(f, "field \"{key}\" is not {wanted}"),
            Corrupt::Spec(s) => write!(
                f,
                "shard {}/{} is not a shard index and count",
                s.index, s.count
            ),
        }
    }
}

/// Field access that turns a missing or mistyped field into a [`Corrupt`].
struct Fields<'a> {
    v: &'a Value,
}

impl Fields<'_> {
    fn get(&self, key: &str) -> Result<&Value, Corrupt> {
        self.v.get(key).ok_or_else(|| Corrupt::Missing(key.into()))
    }
    fn u64(&self, key: &str) -> Result<u64, Corrupt> {
        self.get(key)?
            .as_u64()
            .ok_or_else(|| Corrupt::Mistyped(key.into(), "a whole number"))
    }
    fn str(&self, key: &str) -> Result<String, Corrupt> {
        let v = self.get(key)?.as_str();
        v.map(str::to_string)
            .ok_or_else(|| Corrupt::Mistyped(key.into(), "text"))
    }
    fn u128(&self, key: &str) -> Result<u128, Corrupt> {
        self.str(key)?
            .parse()
            .map_err(|_| Corrupt::Mistyped(key.into(), "a whole number"))
    }
    fn bool(&self, key: &str) -> Result<bool, Corrupt> {
        self.get(key)?
            .as_bool()
            .ok_or_else(|| Corrupt::Mistyped(key.into(), "true or false"))
    }
    fn f64(&self, key: &str) -> Result<f64, Corrupt> {
        self.get(key)?
            .as_f64()
            .ok_or_else(|| Corrupt::Mistyped(key.into(), "a number"))
    }
    fn list(&self, key: &str) -> Result<&Vec<Value>, Corrupt> {
        self.get(key)?
            .as_array()
            .ok_or_else(|| Corrupt::Mistyped(key.into(), "a list"))
    }
    fn counts(&self, key: &str) -> Result<Vec<u64>, Corrupt> {
        let bad = || Corrupt::Mistyped(key.into(), "a list of whole numbers");
        let list = self.get(key)?.as_array().ok_or_else(bad)?;
        list.iter().map(|k| k.as_u64().ok_or_else(bad)).collect()
    }
    fn histogram(&self, key: &str) -> Result<Histogram, Corrupt> {
        self.histogram_of(self.get(key)?, key)
    }
    /// The histogram `v` (found under `key`).
    fn histogram_of(&self, v: &Value, key: &str) -> Result<Histogram, Corrupt> {
        let bad = || Corrupt::Mistyped(key.into(), "a list of [x, count] pairs");
        let mut h = Histogram::new();
        for pair in v.as_array().ok_or_else(bad)? {
            match pair.as_array().map(|p| p.as_slice()) {
                Some([x, c]) => {
                    h.add_count(x.as_u64().ok_or_else(bad)?, c.as_u64().ok_or_else(bad)?)
                }
                _ => return Err(bad()),
            }
        }
        Ok(h)
    }
}

fn result_from(v: &Value) -> Result<RunResult, Corrupt> {
    let f = Fields { v };
    Ok(RunResult {
        length: f.u64("length")?,
        vehicles: f.u64("vehicles")?,
        samples: f.u64("samples")?,
        gap: f.histogram("gap")?,
        jam: f.histogram("jam")?,
        speed: f.histogram("speed")?,
        time_headway: f.histogram("time_headway")?,
        displacement: f.u128("displacement")?,
        jammed: f.u128("jammed")?,
        displacement_first_half: f.u128("displacement_first_half")?,
        effective_p: f64::from_bits(f.u64("effective_p_bits")?),
        open: match v.get("open") {
            Some(o) => Some(Box::new(open_from(o)?)),
            None => None,
        },
        sites: match v.get("sites") {
            Some(m) => Some(Box::new(sites_from(m)?)),
            None => None,
        },
        lanes: match v.get("lanes") {
            Some(m) => Some(Box::new(lanes_from(m)?)),
            None => None,
        },
    })
}

fn unit_from(v: &Value) -> Result<(Unit, RunResult), Corrupt> {
    let f = Fields { v };
    let unit = Unit {
        series: f.u64("series")? as usize,
        replica: f.u64("replica")?,
    };
    Ok((unit, result_from(f.get("result")?)?))
}

impl ShardFile {
    fn read(path: &Path) -> Result<ShardFile, Error> {
        let bad = |m: String| Error::Input(format!("{}: {m}", path.display()));
        let text = std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read: {e}")))?;
        let v: Value = serde_json::from_str(&text)
            .map_err(|e| bad(format!("truncated or corrupt shard file ({e})")))?;
        let f = Fields { v: &v };
        if f.str("format").ok().as_deref() != Some(FORMAT) {
            return Err(bad(
                "not a nasch shard file (no \"format\": \"nasch-shard\")".into(),
            ));
        }
        let version = f
            .u64("format_version")
            .map_err(|e| bad(format!("corrupt shard file: {e}")))?;
        if version != FORMAT_VERSION {
            return Err(bad(format!(
                "unknown shard format version {version}; this nasch reads version {FORMAT_VERSION}"
            )));
        }
        Self::fields(path, &f).map_err(|e| bad(format!("corrupt shard file: {e}")))
    }

    fn fields(path: &Path, f: &Fields) -> Result<ShardFile, Corrupt> {
        let units = f.list("units")?;
        let spec = ShardSpec {
            index: f.u64("shard_index")?,
            count: f.u64("shard_count")?,
        };
        if spec.count == 0 || spec.index >= spec.count {
            return Err(Corrupt::Spec(spec));
        }
        Ok(ShardFile {
            path: path.to_path_buf(),
            panel: f.str("panel")?,
            nasch_version: f.str("nasch_version")?,
            config_file: f.str("config_file")?,
            config_text: f.str("config_text")?,
            quick: f.bool("quick")?,
            seed: f.u64("seed")?,
            fingerprint: f.str("fingerprint")?,
            spec,
            units: units.iter().map(unit_from).collect::<Result<_, _>>()?,
            wall_time_s: f.f64("wall_time_s")?,
        })
    }
}

/// The shard files named by `paths`: files as they are, directories for their `*.shard-*.json`.
fn shard_paths(paths: &[PathBuf]) -> Result<Vec<PathBuf>, Error> {
    let mut out = Vec::new();
    for p in paths {
        if !p.is_dir() {
            out.push(p.clone());
            continue;
        }
        let entries =
            std::fs::read_dir(p).map_err(|e| Error::Input(format!("{}: {e}", p.display())))?;
        let mut found: Vec<PathBuf> = entries
            .flatten()
            .map(|e| e.path())
            .filter(|f| {
                f.file_name().is_some_and(|n| {
                    let n = n.to_string_lossy();
                    n.contains(".shard-") && n.ends_with(".json") && !n.starts_with('.')
                })
            })
            .collect();
        if found.is_empty() {
            return Err(Error::Input(format!(
                "{}: no shard files (*.shard-*.json) in this directory",
                p.display()
            )));
        }
        found.sort();
        out.extend(found);
    }
    if out.is_empty() {
        return Err(Error::Usage(
            "merge needs shard files or directories of them".into(),
        ));
    }
    Ok(out)
}

/// The first field in which two shard files of one panel differ, if any.
fn mismatch(a: &ShardFile, b: &ShardFile) -> Option<String> {
    let checks: [(&str, String, String); 5] = [
        (
            "nasch version",
            a.nasch_version.clone(),
            b.nasch_version.clone(),
        ),
        ("seed", a.seed.to_string(), b.seed.to_string()),
        (
            "config fingerprint",
            a.fingerprint.clone(),
            b.fingerprint.clone(),
        ),
        ("--quick", a.quick.to_string(), b.quick.to_string()),
        (
            "shard count",
            a.spec.count.to_string(),
            b.spec.count.to_string(),
        ),
    ];
    checks
        .into_iter()
        .find(|(_, x, y)| x != y)
        .map(|(what, x, y)| {
            format!(
                "{} and {} are shards of different runs of panel \"{}\": {what} {x} against {y}",
                a.path.display(),
                b.path.display(),
                a.panel
            )
        })
}

/// The panel the shards were run from, rebuilt from the config text they carry.
fn rebuild_panel(first: &ShardFile) -> Result<Panel, Error> {
    let bad = |m: String| Error::Input(format!("{}: {m}", first.path.display()));
    let panel = Panel::from_toml(Path::new(&first.config_file), &first.config_text)
        .map_err(|e| bad(format!("its config no longer validates: {e}")))?;
    let panel = if first.quick { panel.quick() } else { panel };
    let panel = panel.with_seed(first.seed);
    if fingerprint(&panel) != first.fingerprint {
        return Err(bad(format!(
            "its config fingerprint {} is not that of its config as this nasch reads it ({}): \
             it was written by a different version",
            first.fingerprint,
            fingerprint(&panel)
        )));
    }
    Ok(panel)
}

/// Checks that `shards` (one panel, one run) cover every unit exactly once; the results in unit
/// order.
fn collect_units(panel: &Panel, shards: Vec<ShardFile>) -> Result<Vec<RunResult>, Error> {
    let all = runner::units(panel);
    let count = shards[0].spec.count;
    let mut found: BTreeMap<Unit, (PathBuf, RunResult)> = BTreeMap::new();
    for s in shards {
        for (u, r) in s.units {
            if !all.contains(&u) {
                return Err(Error::Input(format!(
                    "{}: unit (series {}, replica {}) is not a unit of panel \"{}\"",
                    s.path.display(),
                    u.series,
                    u.replica,
                    panel.id
                )));
            }
            if let Some((other, _)) = found.get(&u) {
                return Err(Error::Input(format!(
                    "unit (series {}, replica {}) of panel \"{}\" is in two shard files: {} and {}",
                    u.series,
                    u.replica,
                    panel.id,
                    other.display(),
                    s.path.display()
                )));
            }
            found.insert(u, (s.path.clone(), r));
        }
    }
    let absent: std::collections::BTreeSet<u64> = all
        .iter()
        .enumerate()
        .filter(|(_, u)| !found.contains_key(u))
        .map(|(k, _)| k as u64 % count)
        .collect();
    if !absent.is_empty() {
        let list: Vec<String> = absent.iter().map(|i| format!("{i}/{count}")).collect();
        return Err(Error::Input(format!(
            "panel \"{}\": units are missing; the shards {} are absent",
            panel.id,
            list.join(", ")
        )));
    }
    Ok(all
        .iter()
        .map(|u| found.remove(u).expect("checked above").1)
        .collect())
}

/// Reads the shard files named by `paths` (files, or directories of them), checks that they
/// belong together and cover every unit exactly once, and returns each panel's data, in panel-id
/// order. Nothing is written: a refusal leaves no file behind.
pub fn merge(paths: &[PathBuf]) -> Result<Vec<PanelResult>, Error> {
    let mut by_panel: BTreeMap<String, Vec<ShardFile>> = BTreeMap::new();
    for p in shard_paths(paths)? {
        let s = ShardFile::read(&p)?;
        by_panel.entry(s.panel.clone()).or_default().push(s);
    }
    let mut out = Vec::new();
    for (_, shards) in by_panel {
        if let Some(m) = shards.iter().find_map(|s| mismatch(&shards[0], s)) {
            return Err(Error::Input(m));
        }
        let panel = rebuild_panel(&shards[0])?;
        // The merged panel's wall time is that of its shards, added up.
        let wall: f64 = shards.iter().map(|s| s.wall_time_s).sum();
        let results = collect_units(&panel, shards)?;
        let mut r = runner::assemble(&panel, results)?;
        r.wall_time_s = wall;
        out.push(r);
    }
    Ok(out)
}
