//! The command line's grammar, parsed by clap (derive): per-command `--help`, "did you mean"
//! on a misspelt option or command, shell completions (`cargo xtask completions SHELL`). Its
//! refusals keep the project's wording (which option, what is allowed) and exit code 2; the
//! value checks are the ones the modules that own the values define.

use crate::slurm::{check_partition, check_time};
use clap::error::{ContextKind, ContextValue, ErrorKind};
use clap::{Args, CommandFactory, Parser, Subcommand};
use nasch_panels::shard::ShardSpec;
use nasch_panels::Error;
use std::path::PathBuf;

/// Shown under a usage error.
pub const USAGE: &str = "usage: cargo xtask <command> [options]   (`cargo xtask --help` lists \
     the commands, `cargo xtask <command> --help` its options)";

#[derive(Parser, Debug)]
#[command(
    name = "xtask",
    bin_name = "cargo xtask",
    about = "Figures of Chowdhury et al. (1997): run, check, benchmark, shard and merge the panels \
             of configs/*.toml",
    subcommand_required = true
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run every panel and write figures/<id>.{png,svg,csv,json}
    Figures(FiguresArgs),
    /// Evaluate the [[expect]] claims of every panel on fresh data
    Check(CheckArgs),
    /// Engine throughput in car-updates per second
    Bench(BenchArgs),
    /// Merge shard files (or directories of them) into the panels' four files
    Merge(MergeArgs),
    /// Write (and with --submit, submit) a Slurm job array of shards and a merge job
    Slurm(SlurmArgs),
    /// Draw every figures/*.svg in headless Chromium and compare it with its PNG
    /// (NASCH_BROWSER: another browser)
    #[command(name = "svg-check")]
    SvgCheck(SvgCheckArgs),
    /// Print a completion script for the `xtask` binary (target/release/xtask) to stdout
    Completions {
        /// bash, elvish, fish, powershell or zsh
        shell: clap_complete::Shell,
    },
}

/// Which panels: `--only` and `--config` select, `--quick` reduces the statistics.
#[derive(Args, Debug)]
struct Selection {
    /// Only the panel with this figure.id (repeatable)
    #[arg(long = "only", value_name = "ID")]
    only: Vec<String>,
    /// Use this config file instead of configs/*.toml (repeatable)
    #[arg(long = "config", value_name = "FILE")]
    configs: Vec<PathBuf>,
    /// Statistics reduced: run.steps divided by 10
    #[arg(long)]
    quick: bool,
}

#[derive(Args, Debug)]
struct FiguresArgs {
    #[command(flatten)]
    selection: Selection,
    /// Output directory (default: figures/)
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Worker threads (default: all cores)
    #[arg(long, value_name = "N", value_parser = at_least_one("--threads"))]
    threads: Option<u64>,
    /// Rewrite the generated blocks this command owns (timing, accuracy, theory lines)
    #[arg(long)]
    update_readme: bool,
    /// Run only shard I of N (unit k goes to shard k mod N) and write <id>.shard-I-of-N.json
    /// to --out (required); no plots
    #[arg(long, value_name = "I/N", value_parser = ShardSpec::parse)]
    shard: Option<ShardSpec>,
}

#[derive(Args, Debug)]
struct CheckArgs {
    #[command(flatten)]
    selection: Selection,
    /// Output directory for --render (default: figures/)
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Worker threads (default: all cores)
    #[arg(long, value_name = "N", value_parser = at_least_one("--threads"))]
    threads: Option<u64>,
    /// Write the claims tables to docs/claims.md and a summary line to the README
    #[arg(long)]
    update_readme: bool,
    /// Use seed N instead of each config's run.seed
    #[arg(long, value_name = "N", value_parser = number("--seed"))]
    seed: Option<u64>,
    /// Repeat with K seeds (seed, seed+1, ...); every claim must hold for all
    #[arg(long, value_name = "K", value_parser = at_least_one("--seeds"))]
    seeds: Option<u64>,
    /// Also write the figures
    #[arg(long)]
    render: bool,
}

#[derive(Args, Debug)]
struct BenchArgs {
    /// Ring length (default 1000000)
    #[arg(long, value_name = "L", value_parser = number("--length"))]
    length: Option<u64>,
    /// Steps per ring (default 10000)
    #[arg(long, value_name = "T", value_parser = number("--steps"))]
    steps: Option<u64>,
    /// Threads for the all-threads rows (default: all cores)
    #[arg(long, value_name = "N", value_parser = at_least_one("--threads"))]
    threads: Option<u64>,
    /// Rewrite the README's bench table and docs/speed.md's scaling table
    #[arg(long)]
    update_readme: bool,
}

#[derive(Args, Debug)]
struct MergeArgs {
    /// Shard files, or directories of them
    #[arg(value_name = "PATH")]
    paths: Vec<PathBuf>,
    /// Where the merged panels go (default: figures/)
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Worker threads (default: all cores)
    #[arg(long, value_name = "N", value_parser = at_least_one("--threads"))]
    threads: Option<u64>,
    /// Also evaluate the merged panels' [[expect]] claims (exit 1 if one fails)
    #[arg(long)]
    check: bool,
}

#[derive(Args, Debug)]
struct SlurmArgs {
    #[command(flatten)]
    selection: Selection,
    /// Number of array tasks (shards)
    #[arg(long, value_name = "N", value_parser = number("--shards"))]
    shards: Option<u64>,
    /// Directory for the scripts, shards, logs and merged figures
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Slurm partition
    #[arg(long, value_name = "P", value_parser = checked(check_partition))]
    partition: Option<String>,
    /// Time limit per task (HH:MM:SS)
    #[arg(long, value_name = "T", value_parser = checked(check_time))]
    time: Option<String>,
    /// Threads per task (default 1)
    #[arg(long, value_name = "K", value_parser = number("--cpus-per-task"))]
    cpus_per_task: Option<u64>,
    /// Submit the array and the merge job (default: only write the scripts)
    #[arg(long)]
    submit: bool,
    /// With --submit: block until the merge ends; non-zero if anything failed
    #[arg(long)]
    wait: bool,
    /// Put the scripts in docs/cluster.md's sample block instead of writing them
    #[arg(long)]
    update_readme: bool,
}

#[derive(Args, Debug)]
struct SvgCheckArgs {
    /// The figures directory (default: figures/)
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// A whole number for `flag`, in the project's words.
fn number(flag: &'static str) -> impl Fn(&str) -> Result<u64, Error> + Clone {
    move |v| {
        v.parse()
            .map_err(|_| Error::Usage(format!("{flag} needs a whole number, got \"{v}\"")))
    }
}

/// A whole number of at least 1 for `flag`.
fn at_least_one(flag: &'static str) -> impl Fn(&str) -> Result<u64, Error> + Clone {
    move |v| match number(flag)(v)? {
        0 => Err(Error::Usage(format!("{flag} must be at least 1"))),
        n => Ok(n),
    }
}

/// A string its owner's check accepts.
fn checked(check: fn(&str) -> Result<(), Error>) -> impl Fn(&str) -> Result<String, Error> + Clone {
    move |v| check(v).map(|_| v.to_string())
}

/// Parsed options.
#[derive(Debug, Default, Clone)]
pub struct Options {
    /// `--only`: panel ids to run.
    pub only: Vec<String>,
    /// Config files given on the command line.
    pub configs: Vec<PathBuf>,
    /// `--out`: the output directory.
    pub out: Option<PathBuf>,
    /// `--quick`: reduced statistics.
    pub quick: bool,
    /// `--threads`.
    pub threads: Option<usize>,
    /// `--seed`: another seed for every panel.
    pub seed: Option<u64>,
    /// `--seeds`: seeds a check runs.
    pub seeds: u64,
    /// `--render`: a check writes its panels too.
    pub render: bool,
    /// `--update-readme`: rewrite the generated blocks.
    pub update_readme: bool,
    /// `--length`: the bench's ring length.
    pub length: Option<u64>,
    /// `--steps`: the bench's steps.
    pub steps: Option<u64>,
    /// `--shard I/N`: run one shard.
    pub shard: Option<ShardSpec>,
    /// `merge`'s shard files and directories.
    pub paths: Vec<PathBuf>,
    /// `--shards`: a Slurm array's size.
    pub shards: Option<u64>,
    /// `--partition` of the Slurm jobs.
    pub partition: Option<String>,
    /// `--time` limit of the Slurm jobs.
    pub time: Option<String>,
    /// `--cpus-per-task` of the Slurm jobs.
    pub cpus_per_task: Option<u64>,
    /// `--submit`: hand the scripts to sbatch.
    pub submit: bool,
    /// `--wait`: wait for the jobs.
    pub wait: bool,
    /// `merge --check`: evaluate the merged panels' claims.
    pub check: bool,
    /// The words after the command name, for generated text that names its command.
    pub words: Vec<String>,
}

/// Options that only make sense together, or not at all together.
fn check_combinations(command: &str, o: &Options) -> Result<(), Error> {
    if command == "slurm" && o.update_readme && o.submit {
        return Err(Error::Usage(
            "--update-readme only renders the scripts into the README: drop --submit".into(),
        ));
    }
    // `check --only SWEEP --seeds K --update-readme` rewrites that sweep's own block only
    // (checked once the panels are loaded).
    let sweep_edges = command == "check" && o.seeds > 1 && o.configs.is_empty();
    if command != "slurm"
        && o.update_readme
        && !sweep_edges
        && (!o.only.is_empty() || !o.configs.is_empty())
    {
        return Err(Error::Usage(
            "--update-readme rewrites the README's table for all panels: drop --only and --config"
                .into(),
        ));
    }
    if o.shard.is_some() && o.out.is_none() {
        return Err(Error::Usage(
            "--shard needs --out DIR: shard files do not belong in figures/".into(),
        ));
    }
    if o.shard.is_some() && o.update_readme {
        return Err(Error::Usage(
            "--shard writes shard files only: drop --update-readme".into(),
        ));
    }
    if command == "merge" && o.paths.is_empty() {
        return Err(Error::Usage(
            "merge needs shard files or directories of them".into(),
        ));
    }
    if command == "slurm" {
        if o.shards.is_none_or(|n| n == 0) {
            return Err(Error::Usage("slurm needs --shards N with N >= 1".into()));
        }
        if o.out.is_none() {
            return Err(Error::Usage(
                "slurm needs --out DIR for the scripts, shards, logs and figures".into(),
            ));
        }
        if o.cpus_per_task == Some(0) {
            return Err(Error::Usage("--cpus-per-task must be at least 1".into()));
        }
        if o.wait && !o.submit {
            return Err(Error::Usage(
                "--wait waits for submitted jobs: add --submit".into(),
            ));
        }
    }
    Ok(())
}

/// What the command line asks for.
pub enum Parsed {
    /// A command to run, with its options.
    Run(String, Box<Options>),
    /// Text to print to stdout and exit 0 (help, a completion script).
    Print(String),
    /// A usage error, in the project's words.
    Refused(String),
}

/// Parses the words after `cargo xtask`.
pub fn parse(args: &[String]) -> Parsed {
    let words = std::iter::once("cargo xtask".to_string()).chain(args.iter().cloned());
    let cli = match Cli::try_parse_from(words) {
        Ok(cli) => cli,
        Err(e) => return refusal(&e, args),
    };
    let mut o = Options {
        seeds: 1,
        words: args.get(1..).unwrap_or_default().to_vec(),
        ..Options::default()
    };
    let select = |o: &mut Options, s: Selection| {
        o.only = s.only;
        o.configs = s.configs;
        o.quick = s.quick;
    };
    let name = match cli.command {
        Command::Figures(a) => {
            select(&mut o, a.selection);
            (o.out, o.update_readme, o.shard) = (a.out, a.update_readme, a.shard);
            o.threads = a.threads.map(|n| n as usize);
            "figures"
        }
        Command::Check(a) => {
            select(&mut o, a.selection);
            (o.out, o.update_readme) = (a.out, a.update_readme);
            o.threads = a.threads.map(|n| n as usize);
            (o.seed, o.seeds, o.render) = (a.seed, a.seeds.unwrap_or(1), a.render);
            "check"
        }
        Command::Bench(a) => {
            (o.length, o.steps, o.update_readme) = (a.length, a.steps, a.update_readme);
            o.threads = a.threads.map(|n| n as usize);
            "bench"
        }
        Command::Merge(a) => {
            (o.paths, o.out, o.check) = (a.paths, a.out, a.check);
            o.threads = a.threads.map(|n| n as usize);
            "merge"
        }
        Command::Slurm(a) => {
            select(&mut o, a.selection);
            (o.shards, o.out, o.partition, o.time) = (a.shards, a.out, a.partition, a.time);
            (o.cpus_per_task, o.submit, o.wait, o.update_readme) =
                (a.cpus_per_task, a.submit, a.wait, a.update_readme);
            "slurm"
        }
        Command::SvgCheck(a) => {
            o.out = a.out;
            "svg-check"
        }
        Command::Completions { shell } => {
            let mut script = Vec::new();
            clap_complete::generate(shell, &mut Cli::command(), "xtask", &mut script);
            return Parsed::Print(String::from_utf8_lossy(&script).into_owned());
        }
    };
    match check_combinations(name, &o) {
        Ok(()) => Parsed::Run(name.to_string(), Box::new(o)),
        Err(why) => Parsed::Refused(why.to_string()),
    }
}

/// A clap error in the project's words (help and version requests are printed as clap writes
/// them).
fn refusal(e: &clap::Error, args: &[String]) -> Parsed {
    let context = |kind| match e.get(kind) {
        Some(ContextValue::String(s)) => Some(s.clone()),
        Some(ContextValue::Strings(v)) => v.first().cloned(),
        _ => None,
    };
    let hint = |kind| {
        context(kind)
            .map(|s| format!(" (did you mean \"{s}\"?)"))
            .unwrap_or_default()
    };
    let command = args.first().map(String::as_str).unwrap_or("");
    Parsed::Refused(match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            return Parsed::Print(e.render().to_string())
        }
        ErrorKind::MissingSubcommand | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            "no command given".to_string()
        }
        ErrorKind::InvalidSubcommand => format!(
            "unknown command \"{}\"{}",
            context(ContextKind::InvalidSubcommand).unwrap_or_default(),
            hint(ContextKind::SuggestedSubcommand)
        ),
        ErrorKind::UnknownArgument => {
            let arg = context(ContextKind::InvalidArg).unwrap_or_default();
            if arg.starts_with('-') {
                format!(
                    "unknown option \"{arg}\" for `{command}`{}",
                    hint(ContextKind::SuggestedArg)
                )
            } else {
                format!("unexpected argument \"{arg}\"")
            }
        }
        // The value checks above say what is wrong in their own words.
        ErrorKind::ValueValidation => match std::error::Error::source(e) {
            Some(why) => why.to_string(),
            None => first_line(e),
        },
        ErrorKind::InvalidValue | ErrorKind::NoEquals => {
            let arg = context(ContextKind::InvalidArg).unwrap_or_default();
            match arg.split_once(' ') {
                Some((flag, value)) => format!("{flag} needs a value ({value})"),
                None => first_line(e),
            }
        }
        _ => first_line(e),
    })
}

/// Clap's own message, its first line without the `error: ` it starts with.
fn first_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let line = text.lines().next().unwrap_or("");
    line.strip_prefix("error: ").unwrap_or(line).to_string()
}
