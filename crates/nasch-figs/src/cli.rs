//! The command line behind `cargo xtask`: argument parsing, panel selection, and one function
//! per command. All printing in the project happens here; errors are rendered once, by
//! [`Status::fail`].
//!
//! Exit codes: 0 success; 1 a run, a write or a check failed; 2 bad input (usage, configs,
//! `--out`), with nothing written for the panels concerned.

use crate::checks::evaluate_panel;
use crate::checks::report::{self, Checked};
use crate::config::Panel;
use crate::output::{prepare_dir, write_panel};
use crate::readme::update_block;
use crate::runner::{run_panel_with, PanelResult, Solves};
use crate::shard::ShardSpec;
use crate::slurm::{check_partition, check_time, SlurmJob};
use crate::Error;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

const USAGE: &str = "\
usage: cargo xtask <command> [options]

commands:
  figures   run every panel and write figures/<id>.{png,svg,csv,json}
  check     evaluate the [[expect]] claims of every panel on fresh data
  bench     engine throughput in car-updates per second
  merge     merge shard files (or directories of them) into the panels' four files
  slurm     write (and with --submit, submit) a Slurm job array of shards and a merge job
  svg-check draw every figures/*.svg in headless Chromium and compare it with its PNG

options (figures, check):
  --only ID         only the panel with this figure.id (repeatable)
  --config FILE     use this config file instead of configs/*.toml (repeatable)
  --out DIR         output directory (default: figures/)
  --quick           statistics reduced: run.steps divided by 10
  --threads N       worker threads (default: all cores)
  --update-readme   rewrite the README's generated block for this command
                    (check: the tables go to docs/claims.md, a summary line to the README)
options (figures):
  --shard I/N       run only shard I of N (unit k goes to shard k mod N) and write
                    <id>.shard-I-of-N.json to --out (required); no plots
options (merge):  cargo xtask merge [--out DIR] [--check] PATH...
  --out DIR         where the merged panels go (default: figures/)
  --check           also evaluate the merged panels' [[expect]] claims (exit 1 if one fails)
options (slurm):  --shards N --out DIR [--config FILE | --only ID] [--quick]
  --shards N        number of array tasks (shards)
  --partition P     Slurm partition
  --time T          time limit per task (HH:MM:SS)
  --cpus-per-task K threads per task (default 1)
  --submit          submit the array and the merge job (default: only write the scripts)
  --wait            with --submit: block until the merge ends; non-zero if anything failed
  --update-readme   put the scripts in the README's sample block instead of writing them
options (svg-check):  cargo xtask svg-check [--out DIR]   (NASCH_BROWSER: another browser)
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
    pub shard: Option<ShardSpec>,
    /// `merge`'s shard files and directories.
    pub paths: Vec<PathBuf>,
    pub shards: Option<u64>,
    pub partition: Option<String>,
    pub time: Option<String>,
    pub cpus_per_task: Option<u64>,
    pub submit: bool,
    pub wait: bool,
    /// `merge --check`: evaluate the merged panels' claims.
    pub check: bool,
    /// The words after the command name, for generated text that names its command.
    pub words: Vec<String>,
}

fn parse_number<T: std::str::FromStr>(flag: &str, v: Option<String>) -> Result<T, String> {
    let v = v.ok_or_else(|| format!("{flag} needs a value"))?;
    v.parse()
        .map_err(|_| format!("{flag} needs a whole number, got \"{v}\""))
}

/// The flags each command takes.
fn flags(command: &str) -> Result<Vec<&'static str>, String> {
    const SHARED: [&str; 6] = [
        "--only",
        "--config",
        "--out",
        "--quick",
        "--threads",
        "--update-readme",
    ];
    Ok(match command {
        "figures" => [&SHARED[..], &["--shard"]].concat(),
        "check" => [&SHARED[..], &["--seed", "--seeds", "--render"]].concat(),
        "bench" => vec!["--length", "--steps", "--threads", "--update-readme"],
        "merge" => vec!["--out", "--threads", "--check"],
        "svg-check" => vec!["--out"],
        "slurm" => vec![
            "--shards",
            "--out",
            "--config",
            "--only",
            "--quick",
            "--partition",
            "--time",
            "--cpus-per-task",
            "--submit",
            "--wait",
            "--update-readme",
        ],
        _ => return Err(format!("unknown command \"{command}\"")),
    })
}

/// Parses the options after the command name.
pub fn parse_options(command: &str, args: &[String]) -> Result<Options, String> {
    let allowed = flags(command)?;
    let mut o = Options {
        seeds: 1,
        words: args.to_vec(),
        ..Options::default()
    };
    let mut it = args.iter().cloned();
    while let Some(a) = it.next() {
        let (flag, inline) = match a.split_once('=') {
            Some((f, v)) if f.starts_with("--") => (f.to_string(), Some(v.to_string())),
            _ => (a.clone(), None),
        };
        if command == "merge" && !flag.starts_with('-') {
            o.paths.push(a.into());
            continue;
        }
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
            "--shard" => o.shard = Some(ShardSpec::parse(&value().unwrap_or_default())?),
            "--shards" => o.shards = Some(parse_number("--shards", value())?),
            "--cpus-per-task" => o.cpus_per_task = Some(parse_number("--cpus-per-task", value())?),
            "--partition" => {
                let p = value().unwrap_or_default();
                check_partition(&p)?;
                o.partition = Some(p);
            }
            "--time" => {
                let t = value().unwrap_or_default();
                check_time(&t)?;
                o.time = Some(t);
            }
            "--submit" => o.submit = true,
            "--check" => o.check = true,
            "--wait" => o.wait = true,
            _ => unreachable!("filtered above"),
        }
    }
    check_combinations(command, &o)?;
    Ok(o)
}

/// Options that only make sense together, or not at all together.
fn check_combinations(command: &str, o: &Options) -> Result<(), String> {
    if command == "slurm" && o.update_readme && o.submit {
        return Err(
            "--update-readme only renders the scripts into the README: drop --submit".into(),
        );
    }
    // `check --only SWEEP --seeds K --update-readme` rewrites that sweep's own block only
    // (checked once the panels are loaded).
    let sweep_edges = command == "check" && o.seeds > 1 && o.configs.is_empty();
    if command != "slurm"
        && o.update_readme
        && !sweep_edges
        && (!o.only.is_empty() || !o.configs.is_empty())
    {
        return Err(
            "--update-readme rewrites the README's table for all panels: drop --only and --config"
                .into(),
        );
    }
    if o.shard.is_some() && o.out.is_none() {
        return Err("--shard needs --out DIR: shard files do not belong in figures/".into());
    }
    if o.shard.is_some() && o.update_readme {
        return Err("--shard writes shard files only: drop --update-readme".into());
    }
    if command == "merge" && o.paths.is_empty() {
        return Err("merge needs shard files or directories of them".into());
    }
    if command == "slurm" {
        if o.shards.is_none_or(|n| n == 0) {
            return Err("slurm needs --shards N with N >= 1".into());
        }
        if o.out.is_none() {
            return Err("slurm needs --out DIR for the scripts, shards, logs and figures".into());
        }
        if o.cpus_per_task == Some(0) {
            return Err("--cpus-per-task must be at least 1".into());
        }
        if o.wait && !o.submit {
            return Err("--wait waits for submitted jobs: add --submit".into());
        }
    }
    Ok(())
}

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
            eprintln!("\n{USAGE}");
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
    let Some(command) = args.first() else {
        status.fail(Error::Usage("no command given".into()));
        return status.exit();
    };
    if command == "--help" || command == "-h" || command == "help" {
        println!("{USAGE}");
        return ExitCode::SUCCESS;
    }
    let opts = match parse_options(command, &args[1..]) {
        Ok(o) => o,
        Err(e) => {
            status.fail(Error::Usage(e));
            return status.exit();
        }
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build();
    match pool {
        Ok(pool) => pool.install(|| match command.as_str() {
            "figures" => figures(&opts, root, &mut status),
            "check" => check(&opts, root, &mut status),
            "bench" => bench(&opts, root, &mut status),
            "merge" => merge(&opts, root, &mut status),
            "slurm" => slurm(&opts, root, &mut status),
            "svg-check" => svg_check(&opts, root, &mut status),
            _ => unreachable!("parse_options knows the commands"),
        }),
        Err(e) => status.fail(Error::Run(format!("cannot start the worker threads: {e}"))),
    }
    status.exit()
}

/// `svg-check`: every SVG of the figures directory (`--out`, default `figures/`) drawn by
/// headless Chromium (`NASCH_BROWSER` names another) and compared with its PNG.
fn svg_check(opts: &Options, root: &Path, status: &mut Status) {
    let dir = opts.out.clone().unwrap_or_else(|| root.join("figures"));
    let browser = std::env::var("NASCH_BROWSER").unwrap_or_else(|_| "chromium".into());
    match crate::svgcheck::check_dir(&dir, &browser) {
        Ok(all) => {
            for c in &all {
                println!(
                    "{} {}: block luminance off by {:.4} on average, {:.3} at most \
                     (a blank page: {:.4}, {:.3})",
                    if c.passed() { "PASS" } else { "FAIL" },
                    c.svg.display(),
                    c.mean,
                    c.largest,
                    c.blank.0,
                    c.blank.1
                );
            }
            let failed = all.iter().filter(|c| !c.passed()).count();
            println!(
                "{} of {} SVGs drawn by {browser} as their PNGs (limit: {} of a blank page's \
                 difference, on blocks of {} pixels)",
                all.len() - failed,
                all.len(),
                crate::svgcheck::RELATIVE_LIMIT,
                crate::svgcheck::BLOCK
            );
            if failed > 0 {
                status.fail(Error::Run(format!(
                    "{failed} SVG(s) differ from their PNGs"
                )));
            }
        }
        Err(e) => status.fail(e),
    }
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
    if let (Some(w), Some(d)) = (r.panel.space_time, r.diagrams.first()) {
        return format!(
            "{}: {} space-time diagram(s) of {} sites × {} steps after {} steps of warm-up, {:.1} s \
             -> {}/{}.{{png,svg,csv,json}}",
            r.panel.id,
            r.diagrams.len(),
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

/// `figures`: run, write and summarise every selected panel.
fn figures(opts: &Options, root: &Path, status: &mut Status) {
    let setup = load_panels(opts, root, status).and_then(|p| Ok((p, out_dir(opts, root)?)));
    let (panels, dir) = match setup {
        Ok(x) => x,
        Err(e) => return status.fail(e),
    };
    if let Some(spec) = opts.shard {
        return run_shards(&panels, spec, &dir, status);
    }
    let start = std::time::Instant::now();
    let mut rows = Vec::new();
    let mut accuracy = Vec::new();
    let mut lines = Vec::new();
    let solves = Arc::default();
    for panel in &panels {
        match run_panel_with(panel, true, &solves).and_then(|r| write_panel(&r, &dir).map(|_| r)) {
            Ok(r) => {
                println!("{}", summary_line(&r, &dir));
                rows.push((r.panel.id.clone(), r.wall_time_s));
                accuracy.extend(crate::accuracy::rows(&r));
                if let Some(sw) = crate::sweep::analyse(&r) {
                    lines.extend(crate::accuracy::line_rows(&r.panel.id, &sw));
                }
            }
            Err(e) => status.fail(e.in_panel(&panel.id)),
        }
    }
    let total = start.elapsed().as_secs_f64();
    let threads = rayon::current_num_threads();
    let quick = if opts.quick { " --quick" } else { "" };
    println!(
        "{} panel(s) in {total:.1} s on {threads} thread(s){}",
        rows.len(),
        if opts.quick { " (--quick)" } else { "" }
    );
    if opts.update_readme && status.code == 0 {
        let mut table = format!(
            "Measured by `cargo xtask figures{quick}` on {threads} thread(s): {total:.1} s in all.\n\n| panel | wall time (s) |\n|---|---|\n"
        );
        for (id, t) in &rows {
            table += &format!("| {id} | {t:.2} |\n");
        }
        let block = if opts.quick { "timing-quick" } else { "timing" };
        if let Err(e) = update_block(root, block, &table) {
            status.fail(e);
        }
        if !opts.quick {
            let text = format!(
                "Generated by `cargo xtask figures --update-readme` from the panels' data.\n\n{}",
                crate::accuracy::markdown(&accuracy)
            );
            if let Err(e) = update_block(root, "accuracy", &text) {
                status.fail(e);
            }
            let text = format!(
                "Generated by `cargo xtask figures --update-readme` from the sweeps' data.\n\n{}",
                crate::accuracy::lines_markdown(&lines)
            );
            if let Err(e) = update_block(root, "theory-lines", &text) {
                status.fail(e);
            }
        }
    }
}

/// Runs `panel` once per seed and evaluates its claims on each run.
fn check_panel(
    opts: &Options,
    panel: &Panel,
    solves: &Arc<Solves>,
    dir: Option<&Path>,
    status: &mut Status,
) -> (Vec<Checked>, Vec<(u64, crate::sweep::SweepResult)>) {
    let mut sweeps = Vec::new();
    let mut checked: Vec<Checked> = panel
        .expect
        .iter()
        .map(|e| Checked {
            panel: panel.id.clone(),
            expectation: e.clone(),
            outcomes: Vec::new(),
        })
        .collect();
    for k in 0..opts.seeds {
        let seed = panel.run.seed + k;
        let r = match run_panel_with(&panel.clone().with_seed(seed), true, solves) {
            Ok(r) => r,
            Err(e) => {
                status.fail(e.in_panel(&panel.id));
                continue;
            }
        };
        if let (Some(d), 0) = (dir, k) {
            if let Err(e) = write_panel(&r, d) {
                status.fail(e.in_panel(&panel.id));
            }
        }
        for (c, (_, o)) in checked.iter_mut().zip(evaluate_panel(&r)) {
            c.outcomes.push((seed, o));
        }
        sweeps.extend(crate::sweep::analyse(&r).map(|sw| (seed, sw)));
    }
    checked.retain(|c| !c.outcomes.is_empty());
    (checked, sweeps)
}

/// `check`: every selected panel's claims, for one or more seeds.
fn check(opts: &Options, root: &Path, status: &mut Status) {
    let panels = match load_panels(opts, root, status) {
        Ok(p) => p,
        Err(e) => return status.fail(e),
    };
    let dir = match opts.render.then(|| out_dir(opts, root)).transpose() {
        Ok(d) => d,
        Err(e) => return status.fail(e),
    };
    let partial = !opts.only.is_empty();
    if opts.update_readme && partial {
        if let Some(p) = panels.iter().find(|p| p.sweep.is_none()) {
            return status.fail(Error::Usage(format!(
                "--update-readme with --only rewrites a sweep's coexistence-edge block, and {} \
                 is not a sweep; drop --only to update the claims tables",
                p.id
            )));
        }
    }
    let mut all = Vec::new();
    let solves = Arc::default();
    for panel in &panels {
        let (checked, sweeps) = check_panel(opts, panel, &solves, dir.as_deref(), status);
        for c in checked {
            println!("{}", c.report(&panel.path));
            if !c.holds() {
                status.failed();
            }
            all.push(c);
        }
        if sweeps.len() > 1 {
            let table = crate::sweep::edges_table(&sweeps);
            println!(
                "{}: edges of the coexistence region for each seed\n{table}",
                panel.id
            );
            if opts.update_readme && partial {
                let text = format!(
                    "Generated by `cargo xtask check --only {}{} --seeds {} --update-readme`.\n\n{table}",
                    panel.id,
                    if opts.quick { " --quick" } else { "" },
                    opts.seeds
                );
                if let Err(e) = update_block(root, &format!("edges-{}", panel.id), &text) {
                    status.fail(e);
                }
            }
        }
    }
    let summary = report::summary(&all, opts.quick, opts.seeds);
    println!("{summary}");
    if opts.update_readme && !partial && status.code <= 1 {
        let seeds = (opts.seeds > 1).then(|| format!(" --seeds {}", opts.seeds));
        let command = format!(
            "cargo xtask check{}{} --update-readme",
            if opts.quick { " --quick" } else { "" },
            seeds.as_deref().unwrap_or("")
        );
        let block = if opts.seeds > 1 {
            "claims-seeds"
        } else {
            "claims"
        };
        let line =
            format!("{summary} (`{command}`; every claim: [docs/claims.md](docs/claims.md)).\n");
        let written = update_block(root, block, &report::table(&all, &command))
            .and_then(|_| update_block(root, &format!("{block}-summary"), &line));
        if let Err(e) = written {
            status.fail(e);
        }
    }
}

/// `bench`: engine throughput.
fn bench(opts: &Options, root: &Path, status: &mut Status) {
    let length = opts.length.unwrap_or(1_000_000);
    let steps = opts.steps.unwrap_or(10_000);
    let threads = rayon::current_num_threads();
    let mut progress = |row: &str| eprintln!("bench: timing {row}");
    let rows = match crate::bench::run_bench(length, steps, threads, &mut progress) {
        Ok(rows) => rows,
        Err(e) => return status.fail(e),
    };
    let table = format!(
        "{}\n{}",
        crate::bench::markdown(&rows),
        crate::bench::summary_markdown(&rows)
    );
    print!("{table}");
    let scaling = crate::bench::run_scaling(9, 500_000_000).and_then(|rows| {
        let bandwidth = crate::bench::copy_bandwidth(512 << 20);
        let observe = crate::bench::observation_cost(steps / 10)?;
        Ok(crate::bench::scaling_markdown(&rows, bandwidth, &observe))
    });
    let scaling = match scaling {
        Ok(s) => s,
        Err(e) => return status.fail(e),
    };
    println!("\n{scaling}");
    if opts.update_readme {
        let text = format!(
            "Measured by `cargo xtask bench --update-readme` ({steps} steps per ring, sample every 10 steps, each row the best of {} rounds that time every engine in turn; portable release build, kernels chosen at run time: this CPU's best is `{}`):\n\n{table}",
            crate::bench::ROUNDS,
            nasch_core::Isa::detect().name()
        );
        let scale = format!(
            "Measured by `cargo xtask bench --update-readme`: NaSch `vmax = 5`, `p = 0.5`, `c = 0.1`, about 5×10^8 car-updates per ring length, one thread, the step alone (no samples, not the initial state), best of 3.\n\n{scaling}"
        );
        let written = update_block(root, "bench", &text)
            .and_then(|_| update_block(root, "bench-scaling", &scale));
        if let Err(e) = written {
            status.fail(e);
        }
    }
}

/// `figures --shard I/N`: this shard's units of every selected panel, one shard file each.
fn run_shards(panels: &[Panel], spec: ShardSpec, dir: &Path, status: &mut Status) {
    let commit = crate::output::git_commit();
    for panel in panels {
        if panel.space_time.is_some() {
            // Seconds of work, one stream per diagram: nothing to spread over a cluster.
            println!(
                "{}: a space-time panel is not sharded; draw it with `cargo xtask figures --only {}`",
                panel.id, panel.id
            );
            continue;
        }
        let units = spec.units(panel);
        let bar = crate::runner::Progress::new(panel, &units, true);
        let start = std::time::Instant::now();
        let written = crate::runner::run_units(panel, &units, &bar).and_then(|results| {
            let run = (start.elapsed().as_secs_f64(), rayon::current_num_threads());
            let text =
                crate::shard::shard_file(panel, spec, &units, &results, run, commit.as_deref());
            let path = dir.join(spec.file_name(&panel.id));
            crate::output::write_atomic(&path, text.as_bytes()).map(|_| path)
        });
        match written {
            Ok(path) => println!(
                "{}: shard {}/{}: {} of {} units -> {}",
                panel.id,
                spec.index,
                spec.count,
                units.len(),
                crate::runner::units(panel).len(),
                path.display()
            ),
            Err(e) => status.fail(e.in_panel(&panel.id)),
        }
    }
}

/// `merge`: shard files back into panels, written like a one-machine run.
fn merge(opts: &Options, root: &Path, status: &mut Status) {
    let merged = crate::shard::merge(&opts.paths).and_then(|r| Ok((r, out_dir(opts, root)?)));
    let (results, dir) = match merged {
        Ok(x) => x,
        Err(e) => return status.fail(e),
    };
    for r in &results {
        match write_panel(r, &dir) {
            Ok(_) => println!("{} (merged)", summary_line(r, &dir)),
            Err(e) => status.fail(e.in_panel(&r.panel.id)),
        }
        if opts.check {
            let outcomes = evaluate_panel(r);
            for (e, o) in &outcomes {
                println!("{}", crate::checks::report_line(r, e, o));
                if !o.passed {
                    status.failed();
                }
            }
            let holds = outcomes.iter().filter(|(_, o)| o.passed).count();
            println!("{holds} of {} expectations hold", outcomes.len());
        }
    }
}

fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

/// The job `slurm` describes: the selection as absolute paths, this binary as the task command.
fn slurm_job(opts: &Options) -> SlurmJob {
    let mut selection: Vec<String> = Vec::new();
    for c in &opts.configs {
        selection.extend(["--config".to_string(), absolute(c).display().to_string()]);
    }
    for id in &opts.only {
        selection.extend(["--only".to_string(), id.clone()]);
    }
    if opts.quick {
        selection.push("--quick".into());
    }
    SlurmJob {
        shards: opts.shards.unwrap_or(1),
        out: absolute(opts.out.as_deref().unwrap_or(Path::new("."))),
        selection,
        partition: opts.partition.clone(),
        time: opts.time.clone(),
        cpus_per_task: opts.cpus_per_task.unwrap_or(1),
        exe: std::env::current_exe().unwrap_or_else(|_| PathBuf::from("xtask")),
    }
}

/// `slurm`: the job-array and merge scripts; submitted (and waited for) on request.
fn slurm(opts: &Options, root: &Path, status: &mut Status) {
    // The selection must name panels that exist and validate before anything is submitted.
    if let Err(e) = load_panels(opts, root, status) {
        return status.fail(e);
    }
    if status.code != 0 {
        return;
    }
    let job = slurm_job(opts);
    if opts.update_readme {
        let text = format!(
            "Generated by `cargo xtask slurm {}`:\n\n```bash\n# shards.sbatch\n{}\n# merge.sbatch\n{}```\n",
            opts.words.join(" "),
            job.shards_script(),
            job.merge_script()
        );
        if let Err(e) = update_block(root, "slurm-sample", &text) {
            status.fail(e);
        }
        return;
    }
    let (shards, merge) = match job.write() {
        Ok(p) => p,
        Err(e) => return status.fail(e),
    };
    println!(
        "# {}
{}",
        shards.display(),
        job.shards_script()
    );
    println!(
        "# {}
{}",
        merge.display(),
        job.merge_script()
    );
    if !opts.submit {
        println!(
            "# dry run; submit with:
{}",
            SlurmJob::submit_commands(&shards, &merge)
        );
        return;
    }
    let (array, merge_id) = match crate::slurm::submit(&shards, &merge) {
        Ok(ids) => ids,
        Err(e) => return status.fail(e),
    };
    println!("submitted: shards array job {array}, merge job {merge_id} (afterok:{array})");
    if opts.wait {
        match crate::slurm::wait(&array, &merge_id, &job.out.join("logs")) {
            Ok(()) => println!(
                "merge job {merge_id} completed: {}",
                job.out.join("figures").display()
            ),
            Err(e) => status.fail(e),
        }
    }
}
