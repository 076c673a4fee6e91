//! The command line behind `cargo xtask`: argument parsing, panel selection, progress, the
//! summary lines, exit codes. All printing in the project happens here.
//!
//! Exit codes: 0 success; 1 a run, a write or a check failed; 2 bad input (usage, configs,
//! `--out`), with nothing written for the panels concerned.

use crate::checks::{evaluate_panel, report_line};
use crate::config::{ConfigError, Panel};
use crate::output::{csv, git_commit, json, write_atomic};
use crate::runner::{run_panel, PanelResult};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const USAGE: &str = "\
usage: cargo xtask <command> [options]

commands:
  figures   run every panel and write figures/<id>.{png,svg,csv,json}
  check     evaluate the [[expect]] claims of every panel on fresh data
  bench     engine throughput in car-updates per second

options (figures, check):
  --only ID         only the panel with this figure.id (repeatable)
  --config FILE     use this config file instead of configs/*.toml (repeatable)
  --out DIR         output directory (default: figures/)
  --quick           statistics reduced: run.steps divided by 10
  --threads N       worker threads (default: all cores)
  --update-readme   rewrite the README's generated table for this command
options (check):
  --seed N          use seed N instead of each config's run.seed
  --seeds K         repeat with K seeds (seed, seed+1, ...); every claim must hold for all
  --render          also write the figures
options (bench):
  --length L        ring length (default 1000000)
  --steps T         steps per ring (default 10000)
  --threads N       threads for the all-threads rows (default: all cores)";

/// Parsed options.
#[derive(Debug, Default, Clone)]
pub struct Options {
    pub only: Vec<String>,
    pub configs: Vec<PathBuf>,
    pub out: Option<PathBuf>,
    pub quick: bool,
    pub threads: Option<usize>,
    pub seed: Option<u64>,
    pub seeds: u64,
    pub render: bool,
    pub update_readme: bool,
    pub length: Option<u64>,
    pub steps: Option<u64>,
}

fn usage_error(msg: &str) -> ExitCode {
    eprintln!("error: {msg}\n\n{USAGE}");
    ExitCode::from(2)
}

fn parse_number<T: std::str::FromStr>(flag: &str, v: Option<String>) -> Result<T, String> {
    let v = v.ok_or_else(|| format!("{flag} needs a value"))?;
    v.parse()
        .map_err(|_| format!("{flag} needs a whole number, got \"{v}\""))
}

/// Parses the options after the command name.
pub fn parse_options(command: &str, args: &[String]) -> Result<Options, String> {
    let mut o = Options {
        seeds: 1,
        ..Options::default()
    };
    let mut it = args.iter().cloned();
    const SHARED: [&str; 6] = [
        "--only",
        "--config",
        "--out",
        "--quick",
        "--threads",
        "--update-readme",
    ];
    let allowed: Vec<&str> = match command {
        "figures" => SHARED.to_vec(),
        "check" => [&SHARED[..], &["--seed", "--seeds", "--render"]].concat(),
        "bench" => vec!["--length", "--steps", "--threads", "--update-readme"],
        _ => return Err(format!("unknown command \"{command}\"")),
    };
    while let Some(a) = it.next() {
        let (flag, inline) = match a.split_once('=') {
            Some((f, v)) if f.starts_with("--") => (f.to_string(), Some(v.to_string())),
            _ => (a.clone(), None),
        };
        if !allowed.contains(&flag.as_str()) {
            return Err(if flag.starts_with('-') {
                format!("unknown option \"{flag}\" for `{command}`")
            } else {
                format!("unexpected argument \"{a}\"")
            });
        }
        let mut value = || inline.clone().or_else(|| it.next());
        match flag.as_str() {
            "--only" => o.only.push(value().ok_or("--only needs a figure id")?),
            "--config" => o
                .configs
                .push(value().ok_or("--config needs a file")?.into()),
            "--out" => o.out = Some(value().ok_or("--out needs a directory")?.into()),
            "--quick" => o.quick = true,
            "--render" => o.render = true,
            "--update-readme" => o.update_readme = true,
            "--threads" => {
                let n: usize = parse_number("--threads", value())?;
                if n == 0 {
                    return Err("--threads must be at least 1".into());
                }
                o.threads = Some(n);
            }
            "--seed" => o.seed = Some(parse_number("--seed", value())?),
            "--seeds" => {
                o.seeds = parse_number("--seeds", value())?;
                if o.seeds == 0 {
                    return Err("--seeds must be at least 1".into());
                }
            }
            "--length" => o.length = Some(parse_number("--length", value())?),
            "--steps" => o.steps = Some(parse_number("--steps", value())?),
            _ => unreachable!("filtered above"),
        }
    }
    if o.update_readme && (!o.only.is_empty() || !o.configs.is_empty()) {
        return Err(
            "--update-readme rewrites the README's table for all panels: drop --only and --config"
                .into(),
        );
    }
    Ok(o)
}

/// Entry point: `args` are the words after `cargo xtask`, `root` the repository root.
pub fn main(args: &[String], root: &Path) -> ExitCode {
    let Some(command) = args.first() else {
        return usage_error("no command given");
    };
    if command == "--help" || command == "-h" || command == "help" {
        println!("{USAGE}");
        return ExitCode::SUCCESS;
    }
    let opts = match parse_options(command, &args[1..]) {
        Ok(o) => o,
        Err(e) => return usage_error(&e),
    };
    let pool = match rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()
    {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: cannot start the worker threads: {e}");
            return ExitCode::from(1);
        }
    };
    pool.install(|| match command.as_str() {
        "figures" => figures(&opts, root),
        "check" => check(&opts, root),
        "bench" => bench(&opts, root),
        _ => unreachable!("parse_options knows the commands"),
    })
}

/// The config files to use: `--config` ones, else `configs/*.toml` in name order.
fn config_paths(opts: &Options, root: &Path) -> Result<Vec<PathBuf>, String> {
    if !opts.configs.is_empty() {
        return Ok(opts.configs.clone());
    }
    let dir = root.join("configs");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| format!("cannot list {}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    Ok(paths)
}

/// Loads the selected panels. Returns the panels and the config errors (already printed).
fn load_panels(opts: &Options, root: &Path) -> Result<(Vec<Panel>, usize), ExitCode> {
    let paths = match config_paths(opts, root) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return Err(ExitCode::from(2));
        }
    };
    let mut panels = Vec::new();
    let mut errors: Vec<(PathBuf, ConfigError)> = Vec::new();
    for p in &paths {
        // Files inside the repository are named relative to it, in messages and in the JSON.
        let shown = p.strip_prefix(root).unwrap_or(p);
        match Panel::load(p) {
            Ok(panel) => panels.push(Panel {
                path: shown.to_path_buf(),
                ..panel
            }),
            Err(e) => errors.push((
                p.clone(),
                ConfigError {
                    file: shown.to_path_buf(),
                    ..e
                },
            )),
        }
    }
    let stem = |p: &Path| {
        p.file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_default()
    };
    if !opts.only.is_empty() {
        errors.retain(|(p, _)| opts.only.contains(&stem(p)));
        for id in &opts.only {
            let known =
                panels.iter().any(|p| &p.id == id) || errors.iter().any(|(p, _)| &stem(p) == id);
            if !known {
                let ids: Vec<&str> = panels.iter().map(|p| p.id.as_str()).collect();
                eprintln!(
                    "error: --only {id}: no panel has this figure.id; the panels are: {}",
                    ids.join(", ")
                );
                return Err(ExitCode::from(2));
            }
        }
        panels.retain(|p| opts.only.contains(&p.id));
    }
    for (_, e) in &errors {
        eprintln!("error: {e}");
    }
    let mut seen = std::collections::BTreeMap::new();
    for p in &panels {
        if let Some(first) = seen.insert(p.id.clone(), p.path.clone()) {
            eprintln!(
                "error: {}: figure.id \"{}\" is also used by {}; outputs would overwrite each other",
                p.path.display(),
                p.id,
                first.display()
            );
            return Err(ExitCode::from(2));
        }
    }
    let panels = panels
        .into_iter()
        .map(|p| {
            let p = if opts.quick { p.quick() } else { p };
            match opts.seed {
                Some(s) => Panel {
                    run: crate::config::RunConfig {
                        seed: s,
                        ..p.run.clone()
                    },
                    ..p
                },
                None => p,
            }
        })
        .collect();
    Ok((panels, errors.len()))
}

/// Creates `--out` (or `figures/`) and proves it writable.
fn out_dir(opts: &Options, root: &Path) -> Result<PathBuf, String> {
    let dir = opts.out.clone().unwrap_or_else(|| root.join("figures"));
    std::fs::create_dir_all(&dir)
        .map_err(|e| format!("--out {}: cannot create the directory: {e}", dir.display()))?;
    let probe = dir.join(format!(".write-probe.{}", std::process::id()));
    std::fs::write(&probe, b"")
        .map_err(|e| format!("--out {}: cannot write there: {e}", dir.display()))?;
    let _ = std::fs::remove_file(&probe);
    // Temporary files left by an interrupted earlier run.
    if let Ok(entries) = std::fs::read_dir(&dir) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().to_string();
            if name.starts_with('.') && name.ends_with(".tmp") {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    Ok(dir)
}

/// Renders and writes one panel's four files; nothing is renamed into place unless all four
/// were produced.
pub fn write_panel(r: &PanelResult, dir: &Path) -> Result<Vec<PathBuf>, String> {
    let (png, svg) =
        crate::plot::render(r).map_err(|e| format!("{}: plotting failed: {e}", r.panel.id))?;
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

fn summary_line(r: &PanelResult, dir: &Path) -> String {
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
    line
}

fn figures(opts: &Options, root: &Path) -> ExitCode {
    let (panels, config_errors) = match load_panels(opts, root) {
        Ok(p) => p,
        Err(code) => return code,
    };
    let dir = match out_dir(opts, root) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let start = std::time::Instant::now();
    let mut failures = 0;
    let mut rows = Vec::new();
    for panel in &panels {
        match run_panel(panel, true).and_then(|r| write_panel(&r, &dir).map(|_| r)) {
            Ok(r) => {
                println!("{}", summary_line(&r, &dir));
                rows.push((r.panel.id.clone(), r.wall_time_s));
            }
            Err(e) => {
                eprintln!("error: {}: {e}", panel.id);
                failures += 1;
            }
        }
    }
    let total = start.elapsed().as_secs_f64();
    println!(
        "{} panel(s) in {total:.1} s on {} thread(s){}",
        rows.len(),
        rayon::current_num_threads(),
        if opts.quick { " (--quick)" } else { "" }
    );
    if opts.update_readme && failures == 0 && config_errors == 0 {
        let mut table = format!(
            "Measured by `cargo xtask figures{}` on {} thread(s): {total:.1} s in all.\n\n| panel | wall time (s) |\n|---|---|\n",
            if opts.quick { " --quick" } else { "" },
            rayon::current_num_threads()
        );
        for (id, t) in &rows {
            table += &format!("| {id} | {t:.2} |\n");
        }
        let marker = if opts.quick { "timing-quick" } else { "timing" };
        if let Err(e) = update_readme(root, marker, &table) {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    }
    exit_code(config_errors, failures)
}

fn check(opts: &Options, root: &Path) -> ExitCode {
    let (panels, config_errors) = match load_panels(opts, root) {
        Ok(p) => p,
        Err(code) => return code,
    };
    let dir = if opts.render {
        match out_dir(opts, root) {
            Ok(d) => Some(d),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        }
    } else {
        None
    };
    let mut failed = 0usize;
    let mut total = 0usize;
    let mut table = String::from("| panel | claim | status |\n|---|---|---|\n");
    for panel in &panels {
        // outcomes[k] collects expectation k over all seeds; `first` is the first seed's data.
        let mut outcomes: Vec<Vec<(u64, crate::checks::Outcome)>> =
            vec![Vec::new(); panel.expect.len()];
        let mut first: Option<PanelResult> = None;
        for k in 0..opts.seeds {
            let seed = panel.run.seed + k;
            let p = Panel {
                run: crate::config::RunConfig {
                    seed,
                    ..panel.run.clone()
                },
                ..panel.clone()
            };
            let r = match run_panel(&p, true) {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("error: {}: {e}", panel.id);
                    failed += 1;
                    continue;
                }
            };
            if let (Some(d), 0) = (&dir, k) {
                if let Err(e) = write_panel(&r, d) {
                    eprintln!("error: {e}");
                    failed += 1;
                }
            }
            for (i, (_, o)) in evaluate_panel(&r).into_iter().enumerate() {
                outcomes[i].push((seed, o));
            }
            first.get_or_insert(r);
        }
        let Some(r) = &first else { continue };
        for (e, outcomes) in panel.expect.iter().zip(&outcomes) {
            total += 1;
            let bad: Vec<&(u64, crate::checks::Outcome)> =
                outcomes.iter().filter(|(_, o)| !o.passed).collect();
            let first = &outcomes[0].1;
            if opts.seeds == 1 {
                println!("{}", report_line(r, e, first));
            } else if bad.is_empty() {
                println!(
                    "{} [{}/{} seeds]",
                    report_line(r, e, first),
                    outcomes.len(),
                    outcomes.len()
                );
            } else {
                for (seed, o) in &bad {
                    println!("{} [seed {seed}]", report_line(r, e, o));
                }
                println!("    failed for {} of {} seeds", bad.len(), outcomes.len());
            }
            if !bad.is_empty() {
                failed += 1;
            }
            let status = match (bad.len(), outcomes.len()) {
                (0, 1) => "holds".to_string(),
                (0, n) => format!("holds ({n}/{n} seeds)"),
                (b, n) => format!("FAILS ({b}/{n} seeds)"),
            };
            table += &format!(
                "| {} | {} | {status} |\n",
                panel.id,
                first.summary.replace('|', "\\|")
            );
        }
    }
    println!(
        "{} of {total} expectations hold{}{}",
        total - failed.min(total),
        if opts.quick { " (--quick)" } else { "" },
        if opts.seeds > 1 {
            format!(", {} seeds each", opts.seeds)
        } else {
            String::new()
        }
    );
    if opts.update_readme && config_errors == 0 {
        let header = format!(
            "Generated by `cargo xtask check{}{} --update-readme`.\n\n",
            if opts.quick { " --quick" } else { "" },
            if opts.seeds > 1 {
                format!(" --seeds {}", opts.seeds)
            } else {
                String::new()
            }
        );
        let block = if opts.seeds > 1 {
            "claims-seeds"
        } else {
            "claims"
        };
        table += &format!(
            "\n{} of {total} expectations hold.\n",
            total - failed.min(total)
        );
        if let Err(e) = update_readme(root, block, &(header + &table)) {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    }
    exit_code(config_errors, failed)
}

fn bench(opts: &Options, root: &Path) -> ExitCode {
    let length = opts.length.unwrap_or(1_000_000);
    let steps = opts.steps.unwrap_or(10_000);
    let threads = rayon::current_num_threads();
    match crate::bench::run_bench(length, steps, threads) {
        Ok(rows) => {
            let table = crate::bench::markdown(&rows);
            print!("{table}");
            if opts.update_readme {
                let text = format!(
                    "Measured by `cargo xtask bench --update-readme` ({} steps per ring, sample every 10 steps, portable release build):\n\n{table}",
                    steps
                );
                if let Err(e) = update_readme(root, "bench", &text) {
                    eprintln!("error: {e}");
                    return ExitCode::from(1);
                }
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// 2 if any config was bad, else 1 if anything else failed, else 0.
fn exit_code(config_errors: usize, failures: usize) -> ExitCode {
    if config_errors > 0 {
        ExitCode::from(2)
    } else if failures > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// Replaces the text between `<!-- NAME:start -->` and `<!-- NAME:end -->` in README.md.
fn update_readme(root: &Path, name: &str, body: &str) -> Result<(), String> {
    let path = root.join("README.md");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let (start, end) = (
        format!("<!-- {name}:start -->"),
        format!("<!-- {name}:end -->"),
    );
    let (Some(a), Some(b)) = (text.find(&start), text.find(&end)) else {
        return Err(format!(
            "{}: no {start} … {end} block to update",
            path.display()
        ));
    };
    let new = format!("{}{start}\n{body}{}", &text[..a], &text[b..]);
    write_atomic(&path, new.as_bytes())
}
