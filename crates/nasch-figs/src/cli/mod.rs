//! The command line behind `cargo xtask`: one file per command ([`figures`], [`check`],
//! [`bench`], [`merge`], [`slurm`], [`svg_check`]), the arguments parsed by clap in [`args`], and
//! what they share here (selecting and loading panels, the summary line, [`Status`]). All
//! printing in the project happens in this module; errors are rendered once, by
//! [`Status::fail`].
//!
//! Exit codes: 0 success; 1 a run, a write or a check failed; 2 bad input (usage, configs,
//! `--out`), with nothing written for the panels concerned.

mod args;
mod bench;
mod check;
mod figures;
mod merge;
mod slurm;
mod svg_check;

pub use args::Options;

use args::Parsed;
use nasch_panels::config::{Panel, PanelKind};
use nasch_panels::output::prepare_dir;
use nasch_panels::runner::PanelResult;
use nasch_panels::Error;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Errors met so far and the exit code they call for.
#[derive(Default)]
struct Status {
    code: u8,
}

impl Status {
    /// Renders `e` (the one place errors are printed) and remembers its exit code.
    fn fail(&mut self, e: Error) {
        eprintln!("error: {e}");
        if matches!(e, Error::Usage(_)) {
            eprintln!("\n{}", args::USAGE);
        }
        self.code = self.code.max(e.exit_code());
    }

    /// Something failed that was already reported (a claim that does not hold).
    fn failed(&mut self) {
        self.code = self.code.max(1);
    }

    fn exit(self) -> ExitCode {
        ExitCode::from(self.code)
    }
}

/// Entry point: `args` are the words after `cargo xtask`, `root` the repository root.
pub fn main(args: &[String], root: &Path) -> ExitCode {
    let mut status = Status::default();
    let (command, opts) = match args::parse(args) {
        Parsed::Run(command, opts) => (command, opts),
        Parsed::Print(text) => {
            print!("{text}");
            return ExitCode::SUCCESS;
        }
        Parsed::Refused(why) => {
            status.fail(Error::Usage(why));
            return status.exit();
        }
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build();
    match pool {
        Ok(pool) => pool.install(|| match command.as_str() {
            "figures" => figures::figures(&opts, root, &mut status),
            "check" => check::check(&opts, root, &mut status),
            "bench" => bench::bench(&opts, root, &mut status),
            "merge" => merge::merge(&opts, root, &mut status),
            "slurm" => slurm::slurm(&opts, root, &mut status),
            "svg-check" => svg_check::svg_check(&opts, root, &mut status),
            _ => unreachable!("args::parse knows the commands"),
        }),
        Err(e) => status.fail(Error::Run(format!("cannot start the worker threads: {e}"))),
    }
    status.exit()
}

/// The config files to use: `--config` ones, else `configs/*.toml` in name order.
fn config_paths(opts: &Options, root: &Path) -> Result<Vec<PathBuf>, Error> {
    if !opts.configs.is_empty() {
        return Ok(opts.configs.clone());
    }
    let dir = root.join("configs");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| Error::Input(format!("cannot list {}: {e}", dir.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    Ok(paths)
}

/// The selected panels, `--quick` and `--seed` applied. Config errors are reported (and the
/// other panels still run); an unusable selection is an error.
fn load_panels(opts: &Options, root: &Path, status: &mut Status) -> Result<Vec<Panel>, Error> {
    let stem = |p: &Path| {
        p.file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default()
    };
    let mut panels = Vec::new();
    let mut bad: Vec<(PathBuf, Error)> = Vec::new();
    for p in config_paths(opts, root)? {
        // Files inside the repository are named relative to it, in messages and in the JSON.
        let shown = p.strip_prefix(root).unwrap_or(&p).to_path_buf();
        match Panel::load(&p) {
            Ok(panel) => panels.push(Panel {
                path: shown,
                ..panel
            }),
            Err(mut e) => {
                e.file = shown;
                bad.push((p, e.into()));
            }
        }
    }
    if !opts.only.is_empty() {
        bad.retain(|(p, _)| opts.only.contains(&stem(p)));
        for id in &opts.only {
            if !panels.iter().any(|p| &p.id == id) && !bad.iter().any(|(p, _)| &stem(p) == id) {
                let ids: Vec<&str> = panels.iter().map(|p| p.id.as_str()).collect();
                return Err(Error::Input(format!(
                    "--only {id}: no panel has this figure.id; the panels are: {}",
                    ids.join(", ")
                )));
            }
        }
        panels.retain(|p| opts.only.contains(&p.id));
    }
    for (_, e) in bad {
        status.fail(e);
    }
    let mut seen = std::collections::BTreeMap::new();
    for p in &panels {
        if let Some(first) = seen.insert(p.id.clone(), p.path.clone()) {
            return Err(Error::Input(format!(
                "{}: figure.id \"{}\" is also used by {}; outputs would overwrite each other",
                p.path.display(),
                p.id,
                first.display()
            )));
        }
    }
    Ok(panels
        .into_iter()
        .map(|p| if opts.quick { p.quick() } else { p })
        .map(|p| match opts.seed {
            Some(s) => p.with_seed(s),
            None => p,
        })
        .collect())
}

/// `--out`, or `figures/`, ready for writing.
fn out_dir(opts: &Options, root: &Path) -> Result<PathBuf, Error> {
    let dir = opts.out.clone().unwrap_or_else(|| root.join("figures"));
    prepare_dir(&dir)?;
    Ok(dir)
}

fn summary_line(r: &PanelResult, dir: &Path) -> String {
    if let (PanelKind::SpaceTime(w), Some(d)) = (&r.panel.kind, r.diagrams().first()) {
        return format!(
            "{}: {} space-time diagram(s) of {} sites × {} steps after {} steps of warm-up, {:.1} s \
             -> {}/{}.{{png,svg,csv,json}}",
            r.panel.id,
            r.diagrams().len(),
            d.sites,
            w.steps,
            r.panel.run.warmup,
            r.wall_time_s,
            dir.display(),
            r.panel.id
        );
    }
    let mc: Vec<_> = r.series.iter().filter_map(|s| s.mc.as_ref()).collect();
    let updates: u128 = mc.iter().map(|m| m.car_updates).sum();
    let samples: u64 = mc
        .iter()
        .map(|m| m.samples_per_replica * r.panel.run.replicas)
        .sum();
    let worst = mc
        .iter()
        .filter_map(|m| m.max_rel_stderr)
        .map(|(e, _)| e)
        .fold(0.0, f64::max);
    let mut line = format!(
        "{}: {} series, {:.2e} car-updates, {} samples, {:.1} s -> {}/{}.{{png,svg,csv,json}}",
        r.panel.id,
        r.series.len(),
        updates as f64,
        samples,
        r.wall_time_s,
        dir.display(),
        r.panel.id
    );
    if !mc.is_empty() {
        line += &format!(
            "; largest relative stderr {:.2} % (bins with P >= 1e-3)",
            100.0 * worst
        );
    }
    let refused: Vec<&str> = r
        .series
        .iter()
        .filter(|s| s.refused.is_some())
        .map(|s| s.series.label.as_str())
        .collect();
    if let Some(first) = refused.first() {
        line += &format!(
            "\n  warning: {} theory point(s) refused, not drawn (e.g. \"{first}\"; the \
             reasons are under refused_theory_points in the JSON)",
            refused.len()
        );
    }
    line
}
