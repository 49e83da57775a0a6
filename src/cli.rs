//! The command line: the clap definitions and the dispatch to the subcommands, one file
//! each under `cli/`. Each subcommand is a thin layer over the library's entry points
//! (load, [`crate::overrides::apply`], [`crate::Loaded::train`] or
//! [`crate::Loaded::solve`], [`crate::report::RunReport::new`], [`crate::render`]) and
//! returns a [`CliError`]; `error::exit` alone prints it and decides the exit code: 0
//! success (all expectations hold), 1 an expectation failed, 2 invalid input or usage.
//! Diagnostics go to stderr; results to stdout.

use std::ffi::OsString;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

mod check;
mod collect;
mod context;
mod error;
mod export;
mod fmt;
#[cfg(feature = "lsp")]
mod lsp;
mod merge;
mod output;
#[cfg(feature = "tui")]
mod play;
#[cfg(feature = "svg")]
mod plot;
mod run;
mod show;
mod solve;
mod test;
mod trace;
#[cfg(feature = "tui")]
mod watch;

pub use error::CliError;
pub use test::Partition;

use crate::Limits;
use crate::diagnostic::Style;
use crate::report::SolveOptions;
use context::{Ctx, show_bar, use_color};

#[derive(Debug, Parser)]
#[command(
    name = "rlscript",
    version,
    about = "Reproducible tabular reinforcement learning on declared gridworlds"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// When to use colour: on a terminal (auto), always, or never. `NO_COLOR` is respected.
    #[arg(long, global = true, value_enum, default_value_t = ColorChoice::Auto)]
    pub color: ColorChoice,
    /// The largest grid accepted, in cells.
    #[arg(long, global = true, default_value_t = crate::limits::DEFAULT_MAX_CELLS)]
    pub max_cells: usize,
    /// The most environment steps of all the learners together; training stops there.
    #[arg(long, global = true, default_value_t = crate::limits::DEFAULT_MAX_STEPS)]
    pub max_steps: u64,
    /// The most episodes all the learners may record: runs x episodes, summed.
    #[arg(long, global = true, default_value_t = crate::limits::DEFAULT_MAX_EPISODES)]
    pub max_episodes: u64,
    /// The most value-iteration sweeps of a solve (also caps `solve --iterations`).
    #[arg(long, global = true, default_value_t = crate::limits::DEFAULT_MAX_SWEEPS)]
    pub max_sweeps: u64,
    /// The largest scenario file read, in bytes.
    #[arg(long, global = true, default_value_t = crate::limits::DEFAULT_MAX_INPUT_BYTES)]
    pub max_input_bytes: u64,
    /// The most state updates (states x sweeps) of a solve (also caps `solve --iterations`).
    #[arg(long, global = true, default_value_t = crate::limits::DEFAULT_MAX_STATE_SWEEPS)]
    pub max_state_sweeps: u64,
    /// The most memory the model and the kept tables may take: bytes, or with a
    /// suffix K, M or G (powers of 1000), e.g. `8G`.
    #[arg(long, global = true, value_name = "BYTES", value_parser = parse_bytes,
          default_value = "4G")]
    pub max_memory: u64,
}

/// A byte count: digits, optionally followed by `K`, `M` or `G` (powers of 1000).
fn parse_bytes(text: &str) -> Result<u64, String> {
    let text = text.trim();
    let (digits, scale) = match text.char_indices().last() {
        Some((i, 'K' | 'k')) => (&text[..i], 1_000),
        Some((i, 'M' | 'm')) => (&text[..i], 1_000_000),
        Some((i, 'G' | 'g')) => (&text[..i], 1_000_000_000),
        _ => (text, 1),
    };
    digits
        .parse::<u64>()
        .ok()
        .and_then(|n| n.checked_mul(scale))
        .ok_or_else(|| format!("`{text}` is not a byte count such as `4000000000` or `4G`"))
}

/// A planning method by its name ([`crate::plan::Method::name`]).
fn parse_method(text: &str) -> Result<crate::plan::Method, String> {
    crate::plan::Method::from_name(text).ok_or_else(|| {
        let names: Vec<String> = crate::plan::Method::ALL
            .iter()
            .map(|m| format!("`{}`", m.name()))
            .collect();
        format!("`{text}` is not a method; use {}", names.join(", "))
    })
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ColorChoice {
    Auto,
    Always,
    Never,
}

/// What `check`, `solve` and `run` write on stdout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    Text,
    Json,
}

/// What `rlscript test` writes on stdout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TestFormat {
    Text,
    Json,
    Junit,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Check files: exit 0 when valid, 2 with diagnostics when not.
    Check {
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// `text` (diagnostics on stderr) or `json` (every file's diagnostics as one JSON
        /// document on stdout, nothing on stderr; `docs/json.md`).
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Print the grid, its legend and the dynamics in words.
    Show { file: PathBuf },
    /// Print the compiled model as JSON in Gymnasium's `P` layout.
    Export { file: PathBuf },
    /// Solve the model exactly with value iteration.
    Solve {
        file: PathBuf,
        /// Use this discount instead of the scenario's.
        #[arg(long)]
        discount: Option<f64>,
        /// Exactly this many sweeps from V_0 = 0 (CS188's V_k) instead of solving to
        /// tolerance; with `in-place` or `prioritized`, single-state updates (CS188's count).
        #[arg(long)]
        iterations: Option<u64>,
        /// The order of the updates: `synchronous` (CS188's V_k), `in-place` (CS188 q4's
        /// cyclic updates) or `prioritized` (CS188 q5's prioritized sweeping).
        #[arg(long, value_parser = parse_method, default_value = "synchronous")]
        method: crate::plan::Method,
        /// Stop once no value changes by this much times its magnitude, at most 1
        /// (default 1e-10); with `--iterations`, prioritized sweeping's θ (default 1e-5).
        #[arg(long)]
        tolerance: Option<f64>,
        /// In a changing environment, solve the K-th map (1: the first `grid`) as if it
        /// never changed; the default is the final map.
        #[arg(long, value_name = "K")]
        map: Option<usize>,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Train every learner, report, and check the expectations (exit 1 if one fails).
    Run(RunArgs),
    /// Join the parts that `run --partition K/N` wrote into the report of the whole run:
    /// the same report as `run`, and the same exit code (1 if an expectation fails).
    Merge(MergeArgs),
    /// Train every learner and write SVG pictures of the run, without the text report.
    #[cfg(feature = "svg")]
    Plot {
        file: PathBuf,
        /// The directory to write into (created when missing).
        #[arg(long, value_name = "DIR", default_value = "plots")]
        out: PathBuf,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Run scenario files (directories are searched for `*.rlgrid`) and check their
    /// expectations: exit 0 when all hold, 1 when one fails, 2 when a file is invalid.
    Test {
        /// Files or directories; the current directory when none is given.
        paths: Vec<PathBuf>,
        /// Rewrite failing `policy snapshot { }` bodies with the learned policy (refused when `CI` is set).
        #[arg(long)]
        update: bool,
        /// Show each failing or empty snapshot, old beside new, and ask: `a` accept, `r`
        /// reject, `s` skip, `A`/`R` all left, `q` quit; then write the accepted ones
        /// (needs a terminal; refused when `CI` is set).
        #[arg(long, conflicts_with = "update")]
        review: bool,
        /// Run, then re-run the files each save changes, printing only what changed.
        #[cfg(feature = "test-watch")]
        #[arg(long, conflicts_with_all = ["update", "review", "format", "partition"])]
        watch: bool,
        /// `text` (a line per expectation), `json` (per file, per expectation; `docs/json.md`)
        /// or `junit` (JUnit XML for CI services).
        #[arg(long, value_enum, default_value_t = TestFormat::Text)]
        format: TestFormat,
        /// Test only partition K of N of the sorted files (`K/N` or `count:K/N`, as nextest).
        #[arg(long, value_name = "K/N")]
        partition: Option<Partition>,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Lay scenario files out canonically, in place (directories are searched for
    /// `*.rlgrid`; `-` formats stdin to stdout).
    Fmt {
        /// Files or directories; the current directory when none is given.
        paths: Vec<PathBuf>,
        /// Write nothing: print a unified diff of each file that is not formatted, exit 1.
        #[arg(long)]
        check: bool,
    },
    /// The language server, over stdin and stdout (for editors; `docs/editors.md`).
    #[cfg(feature = "lsp")]
    Lsp,
    /// Watch a learner learn: its values, greedy arrows and return curve every K
    /// episodes, and the agent walking its greedy path (`docs/teaching.md`).
    #[cfg(feature = "tui")]
    Watch(watch::WatchArgs),
    /// Play the scenario yourself in the terminal: you are the agent (`docs/teaching.md`).
    #[cfg(feature = "tui")]
    Play(play::PlayArgs),
    /// Print every step of one run of each learner with its update written out, as the
    /// lecture writes it (`docs/teaching.md`).
    Trace(TraceArgs),
}

/// The arguments of `rlscript trace`.
#[derive(Debug, clap::Args)]
pub struct TraceArgs {
    pub file: PathBuf,
    /// Trace only this learner. Repeatable.
    #[arg(long = "learner", value_name = "NAME")]
    pub learners: Vec<String>,
    /// The run (replicate) to trace, from 0.
    #[arg(long, default_value_t = 0)]
    pub run: u32,
    /// Train this many episodes (default: the first; a learner fed experiences, all of them).
    #[arg(long)]
    pub episodes: Option<u64>,
    /// Show at most this many steps of each learner (default 1000, at most 100000).
    #[arg(long)]
    pub steps: Option<u64>,
    /// Use this seed for every learner (or the `--learner` ones).
    #[arg(long)]
    pub seed: Option<u64>,
    /// `text` (a line per step) or `json` (the same trace as data; `docs/json.md`).
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// The arguments of `rlscript run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    pub file: PathBuf,
    /// Run replicates one after the other on one thread (the result is the same).
    #[arg(long)]
    pub serial: bool,
    /// Train only partition K of N of the learners (learner i, in file order with every
    /// point of a sweep, when i mod N = K - 1) and write that part as JSON for
    /// `rlscript merge`.
    #[arg(long, value_name = "K/N")]
    pub partition: Option<Partition>,
    #[command(flatten)]
    pub output: ReportArgs,
    /// Use this seed for every learner (or the `--learner` ones).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Train every learner (or the `--learner` ones) for this many episodes.
    #[arg(long)]
    pub episodes: Option<u64>,
    /// Use this many runs (replicates) for every learner (or the `--learner` ones).
    #[arg(long)]
    pub runs: Option<u64>,
    /// Override a setting, checked like the file: `--set "sarsa.step size=0.3"`. Repeatable.
    #[arg(long = "set", value_name = "LEARNER.SETTING=VALUE")]
    pub set: Vec<String>,
    /// Run only this learner, and the expectations about it or `optimal` (the others are
    /// reported as skipped). Repeatable.
    #[arg(long = "learner", value_name = "NAME")]
    pub learners: Vec<String>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// The arguments of `rlscript merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The scenario the parts ran, unchanged since.
    pub file: PathBuf,
    /// The parts, one per partition, in any order.
    #[arg(required = true, value_name = "PART")]
    pub parts: Vec<PathBuf>,
    /// Evaluate the runs' policies on one thread (the result is the same).
    #[arg(long)]
    pub serial: bool,
    #[command(flatten)]
    pub output: ReportArgs,
    /// No progress bar: `merge` draws none (it trains nothing), and takes `--quiet` so that
    /// a script can give it the flags it gave `run`.
    #[arg(long, short)]
    pub quiet: bool,
}

/// What `run` and `merge` write: the report, its CSV files and its pictures.
#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// `text` (the report) or `json` (every table and curve; `docs/json.md`). A part of
    /// `run --partition` is JSON of its own, and `text` is refused there.
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// Also write SVG pictures (learning curves, value maps with policy arrows) into DIR.
    #[cfg(feature = "svg")]
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    /// Also write the averaged learning curves to FILE as CSV, `-` for stdout (`docs/json.md`).
    #[arg(long, value_name = "FILE")]
    pub curve_csv: Option<PathBuf>,
    /// With `--curve-csv`: also write each run's return per episode, a column per run.
    #[arg(long, requires = "curve_csv")]
    pub per_run: bool,
    /// Also write the cumulative reward over steps of the learners stopped `until N steps`
    /// to FILE as CSV, `-` for stdout (`docs/json.md`).
    #[arg(long, value_name = "FILE")]
    pub cumulative_csv: Option<PathBuf>,
    /// Width of the text report in columns: learners are drawn side by side when they fit,
    /// values below the arrows (abbreviated) when they do not fit beside them.
    /// Default: the terminal's width (`COLUMNS`), or one after another when stdout is not a terminal.
    #[arg(long)]
    pub width: Option<usize>,
}

/// Parse the arguments and run the command; the exit code to return.
#[must_use]
pub fn main(args: impl IntoIterator<Item = impl Into<OsString> + Clone>) -> ExitCode {
    match Cli::try_parse_from(args) {
        Ok(cli) => {
            let ctx = Ctx {
                color: use_color(cli.color),
                limits: limits(&cli),
                bar: false,
            };
            error::exit(execute(&cli, &ctx), ctx.style())
        }
        Err(e) => error::exit(Err(CliError::Usage(e)), Style::Plain),
    }
}

/// The limits the global flags set.
fn limits(cli: &Cli) -> Limits {
    Limits {
        max_cells: cli.max_cells,
        max_steps: cli.max_steps,
        max_episodes: cli.max_episodes,
        max_sweeps: cli.max_sweeps,
        max_input_bytes: cli.max_input_bytes,
        max_state_sweeps: cli.max_state_sweeps,
        max_memory: cli.max_memory,
    }
}

/// Run the parsed command line.
fn execute(cli: &Cli, ctx: &Ctx) -> Result<(), CliError> {
    match &cli.command {
        Command::Check { files, format } => check::check(ctx, files, *format),
        Command::Show { file } => show::show(ctx, file),
        Command::Export { file } => export::export(ctx, file),
        Command::Solve {
            file,
            discount,
            iterations,
            method,
            tolerance,
            map,
            format,
            quiet,
        } => {
            let options = SolveOptions {
                discount: *discount,
                iterations: *iterations,
                method: *method,
                tolerance: *tolerance,
            };
            let ctx = Ctx {
                bar: show_bar(*quiet),
                ..*ctx
            };
            solve::solve(&ctx, file, &options, *map, *format)
        }
        Command::Run(args) => run::run(ctx, cli.color, args),
        Command::Merge(args) => merge::merge(ctx, cli.color, args),
        Command::Test {
            paths,
            update,
            review,
            #[cfg(feature = "test-watch")]
            watch,
            format,
            partition,
            quiet,
        } => {
            let ctx = Ctx {
                bar: show_bar(*quiet),
                ..*ctx
            };
            #[cfg(feature = "test-watch")]
            if *watch {
                return test::watch(&ctx, paths);
            }
            let snapshots = match (*update, *review) {
                (true, _) => test::Snapshots::Update,
                (false, true) => test::Snapshots::Review,
                (false, false) => test::Snapshots::Check,
            };
            test::test(&ctx, paths, snapshots, *format, *partition)
        }
        Command::Fmt { paths, check } => fmt::fmt(ctx, paths, *check),
        Command::Trace(args) => trace::trace(ctx, args),
        #[cfg(feature = "lsp")]
        Command::Lsp => lsp::lsp(),
        #[cfg(feature = "svg")]
        Command::Plot { file, out, quiet } => plot::plot(ctx, file, out, *quiet),
        #[cfg(feature = "tui")]
        Command::Watch(args) => watch::watch(ctx, args),
        #[cfg(feature = "tui")]
        Command::Play(args) => play::play(ctx, args),
    }
}
