//! The command line: clap definitions and the subcommands.
//!
//! Exit codes: 0 success (all expectations hold), 1 an expectation failed, 2 invalid input
//! or usage. Diagnostics go to stderr; results to stdout.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

mod fmt;
#[cfg(feature = "lsp")]
mod lsp;
mod output;
mod run;

pub(crate) use output::{err, errln, out, outln};

use crate::diagnostic::Style;
use crate::diagnostic::json::FileJson;
use crate::plan::{self, Policy, Sweeps};
use crate::render::text;
use crate::{Limits, LoadError, Loaded};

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
    #[arg(long, global = true, default_value_t = crate::check::DEFAULT_MAX_CELLS)]
    pub max_cells: usize,
    /// The most environment steps of all the learners together; training stops there.
    #[arg(long, global = true, default_value_t = crate::check::DEFAULT_MAX_STEPS)]
    pub max_steps: u64,
    /// The most episodes all the learners may record: runs x episodes, summed.
    #[arg(long, global = true, default_value_t = crate::check::DEFAULT_MAX_EPISODES)]
    pub max_episodes: u64,
    /// The most value-iteration sweeps of a solve (also caps `solve --iterations`).
    #[arg(long, global = true, default_value_t = crate::check::DEFAULT_MAX_SWEEPS)]
    pub max_sweeps: u64,
    /// The largest scenario file read, in bytes.
    #[arg(long, global = true, default_value_t = crate::check::DEFAULT_MAX_INPUT_BYTES)]
    pub max_input_bytes: u64,
    /// The most state updates (states x sweeps) of a solve (also caps `solve --iterations`).
    #[arg(long, global = true, default_value_t = crate::check::DEFAULT_MAX_STATE_SWEEPS)]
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

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ColorChoice {
    Auto,
    Always,
    Never,
}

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
        /// Exactly this many sweeps from V_0 = 0 (CS188's V_k) instead of solving to tolerance.
        #[arg(long)]
        iterations: Option<u64>,
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// Train every learner, report, and check the expectations (exit 1 if one fails).
    Run(RunArgs),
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
        /// `text` (a line per expectation), `json` (per file, per expectation; `docs/json.md`)
        /// or `junit` (JUnit XML for CI services).
        #[arg(long, value_enum, default_value_t = TestFormat::Text)]
        format: TestFormat,
        /// Test only partition K of N of the sorted files (`K/N` or `count:K/N`, as nextest).
        #[arg(long, value_name = "K/N")]
        partition: Option<crate::testing::Partition>,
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
}

/// The arguments of `rlscript run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    pub file: PathBuf,
    /// Run replicates one after the other on one thread (the result is the same).
    #[arg(long)]
    pub serial: bool,
    /// `text` (the report) or `json` (every table and curve; `docs/json.md`).
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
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
    /// Width of the text report in columns: learners are drawn side by side when they fit,
    /// values below the arrows (abbreviated) when they do not fit beside them.
    /// Default: the terminal's width (`COLUMNS`), or one after another when stdout is not a terminal.
    #[arg(long)]
    pub width: Option<usize>,
}

/// Run the command line; the exit code to return.
#[must_use]
pub fn main(cli: &Cli) -> ExitCode {
    let color = use_color(cli.color);
    let limits = Limits {
        max_cells: cli.max_cells,
        max_steps: cli.max_steps,
        max_episodes: cli.max_episodes,
        max_sweeps: cli.max_sweeps,
        max_input_bytes: cli.max_input_bytes,
        max_state_sweeps: cli.max_state_sweeps,
        max_memory: cli.max_memory,
    };
    let ctx = Ctx {
        color,
        limits,
        bar: false,
    };
    let code = match &cli.command {
        Command::Check {
            files,
            format: Format::Text,
        } => check(&ctx, files),
        Command::Check {
            files,
            format: Format::Json,
        } => check_json(&ctx, files),
        Command::Show { file } => with_loaded(&ctx, file, |l| {
            out(&crate::render::show::show(&l.scenario));
            ExitCode::SUCCESS
        }),
        Command::Export { file } => with_loaded(&ctx, file, |l| {
            out_json(crate::render::export::export_json(&l.scenario, &l.mdp));
            ExitCode::SUCCESS
        }),
        Command::Solve {
            file,
            discount,
            iterations,
            format,
        } => with_loaded(&ctx, file, |l| {
            solve(ctx.style(), l, file, *discount, *iterations, *format)
        }),
        Command::Run(args) => run::run(&ctx, cli.color, args),
        Command::Test {
            paths,
            update,
            format,
            partition,
            quiet,
        } => {
            let ctx = Ctx {
                bar: show_bar(*quiet),
                ..ctx
            };
            crate::testing::run(&ctx, paths, *update, *format, *partition)
        }
        Command::Fmt { paths, check } => fmt::fmt(&ctx, paths, *check),
        #[cfg(feature = "lsp")]
        Command::Lsp => lsp::lsp(),
        #[cfg(feature = "svg")]
        Command::Plot { file, out, quiet } => with_loaded(&ctx, file, |l| {
            if let Err(code) = plot_prepare(&ctx, out, l, file, None) {
                return code;
            }
            let report = crate::render::progress::run_report(
                show_bar(*quiet),
                l,
                &file.display().to_string(),
                crate::learn::Parallelism::Auto,
            );
            print_warnings(ctx.style(), l, &report.warnings);
            match plot_write(&ctx, out, l, &report) {
                Ok(()) => ExitCode::SUCCESS,
                Err(code) => code,
            }
        }),
    };
    output::exit_code(code)
}

/// JSON on stdout, with a line end; its DEL and C1 characters escaped too.
pub(crate) fn out_json(json: String) {
    let mut text = crate::render::terminal::json_visible(json);
    text.push('\n');
    out(&text);
}

pub(crate) struct Ctx {
    pub color: bool,
    pub limits: Limits,
    /// Whether training may show the progress bar (see [`show_bar`]).
    pub bar: bool,
}

/// The progress bar is drawn on a terminal's stderr only, and never with `--quiet`.
pub(crate) fn show_bar(quiet: bool) -> bool {
    !quiet && std::io::stderr().is_terminal()
}

impl Ctx {
    pub fn style(&self) -> Style {
        if self.color {
            Style::Color
        } else {
            Style::Plain
        }
    }

    /// Load a file, printing its diagnostics (warnings too) to stderr.
    pub fn load(&self, path: &Path) -> Option<Loaded> {
        self.load_or_diagnostics(path).ok()
    }

    /// As [`Ctx::load`], and the diagnostics without colour and as data when the file
    /// cannot be loaded.
    pub fn load_or_diagnostics(&self, path: &Path) -> Result<Loaded, (String, FileJson)> {
        match crate::load_path(path, self.limits) {
            Ok(loaded) => {
                if !loaded.warnings.items.is_empty() {
                    err(&loaded.warnings.render(self.style()));
                }
                Ok(loaded)
            }
            Err(LoadError::Invalid(d)) => {
                err(&d.render(self.style()));
                Err((d.render(Style::Plain), FileJson::new(&d)))
            }
            Err(e @ LoadError::Io { .. }) => {
                let line = format!("error: {e}");
                errln(&line);
                let json = FileJson::unreadable(&path.display().to_string(), &e.to_string());
                Err((line, json))
            }
        }
    }
}

fn use_color(choice: ColorChoice) -> bool {
    color_on(choice, std::io::stderr().is_terminal())
}

/// Colour for a stream: `always`, `never`, or (auto) on a terminal unless `NO_COLOR` is set.
pub(crate) fn color_on(choice: ColorChoice, terminal: bool) -> bool {
    match choice {
        ColorChoice::Always => true,
        ColorChoice::Never => false,
        ColorChoice::Auto => std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty()) && terminal,
    }
}

pub(crate) const INVALID: u8 = 2;

fn check(ctx: &Ctx, files: &[PathBuf]) -> ExitCode {
    let mut ok = true;
    for file in files {
        if ctx.load(file).is_none() {
            ok = false;
        }
    }
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(INVALID)
    }
}

/// `check --format json`: the diagnostics of every file on stdout, none on stderr.
fn check_json(ctx: &Ctx, files: &[PathBuf]) -> ExitCode {
    use crate::diagnostic::json::CheckJson;
    let files: Vec<FileJson> = files
        .iter()
        .map(|file| match crate::load_path(file, ctx.limits) {
            Ok(loaded) => FileJson::new(&loaded.warnings),
            Err(LoadError::Invalid(d)) => FileJson::new(&d),
            Err(e @ LoadError::Io { .. }) => {
                FileJson::unreadable(&file.display().to_string(), &e.to_string())
            }
        })
        .collect();
    let valid = files.iter().all(|f| f.valid);
    out_json(CheckJson::new(files).to_json());
    if valid {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(INVALID)
    }
}

/// Load a file and run `f` on it; exit 2 when it cannot be loaded.
fn with_loaded(ctx: &Ctx, file: &Path, f: impl FnOnce(&Loaded) -> ExitCode) -> ExitCode {
    match ctx.load(file) {
        Some(loaded) => f(&loaded),
        None => ExitCode::from(INVALID),
    }
}

/// The cap that stopped value iteration's sweeps on `n_states` states, by its flag.
fn sweep_flag(limits: &Limits, n_states: usize) -> &'static str {
    if limits.sweeps_capped_by_work(n_states) {
        "--max-state-sweeps"
    } else {
        "--max-sweeps"
    }
}

/// `--plot DIR` before training: exit 2 when DIR cannot be a directory, a picture could not
/// be written there, or the curves CSV would be one of the pictures.
#[cfg(feature = "svg")]
pub(crate) fn plot_prepare(
    ctx: &Ctx,
    dir: &Path,
    l: &Loaded,
    scenario: &Path,
    csv: Option<&Path>,
) -> Result<(), ExitCode> {
    crate::plot::prepare(dir, l, scenario)
        .and_then(|()| {
            csv.map_or(Ok(()), |csv| {
                crate::plot::refuse_overlap(dir, l, csv, "the curves CSV")
            })
        })
        .map_err(|e| {
            err(&e.render(ctx.style()));
            ExitCode::from(INVALID)
        })
}

/// Write the pictures and name them on stderr; exit 2 when they cannot be written.
#[cfg(feature = "svg")]
pub(crate) fn plot_write(
    ctx: &Ctx,
    dir: &Path,
    l: &Loaded,
    report: &crate::report::RunReport,
) -> Result<(), ExitCode> {
    match crate::plot::write(dir, l, report) {
        Ok(paths) => {
            for p in paths {
                errln(&format!("wrote {}", p.display()));
            }
            Ok(())
        }
        Err(e) => {
            err(&e.render(ctx.style()));
            Err(ExitCode::from(INVALID))
        }
    }
}

/// A run's warnings on stderr, as diagnostics of the file.
pub(crate) fn print_warnings(style: Style, l: &Loaded, warnings: &[crate::report::RunWarning]) {
    if !warnings.is_empty() {
        err(&crate::render::warnings::diagnostics(l, warnings).render(style));
    }
}

fn solve(
    style: Style,
    l: &Loaded,
    file: &Path,
    discount: Option<f64>,
    iterations: Option<u64>,
    format: Format,
) -> ExitCode {
    let discount = discount.unwrap_or(l.mdp.discount);
    if !(0.0..=1.0).contains(&discount) {
        errln(&format!(
            "error: `--discount` must be between 0 and 1, not {discount}"
        ));
        return ExitCode::from(INVALID);
    }
    let cap = l.limits.sweep_cap(l.mdp.n_states);
    if let Some(k) = iterations.filter(|&k| k > cap) {
        let flag = sweep_flag(&l.limits, l.mdp.n_states);
        errln(&format!(
            "error: `--iterations {k}` is more than the limit of {cap} sweeps on {} states; raise it with `{flag}`",
            l.mdp.n_states
        ));
        return ExitCode::from(INVALID);
    }
    let sweeps = iterations.map_or_else(
        || Sweeps {
            max_sweeps: cap,
            ..Sweeps::default()
        },
        Sweeps::exactly,
    );
    let solution = plan::value_iteration(&l.mdp, discount, sweeps);
    let policy = Policy::Deterministic(&solution.policy);
    let evaluation = plan::evaluate_within(&l.mdp, discount, policy, l.limits.max_state_sweeps);
    let mut warnings = Vec::new();
    if iterations.is_none() {
        warnings.extend(crate::report::sweep_warning(l, &solution));
    }
    if !evaluation.converged {
        warnings.push(crate::report::RunWarning::Evaluation { learner: None });
    }
    print_warnings(style, l, &warnings);
    match format {
        Format::Text => out(&text::solve_report(
            &l.scenario,
            &l.mdp,
            &file.display().to_string(),
            &solution,
            &evaluation,
        )),
        Format::Json => out_json(crate::render::json::solve_json(&l.mdp, &solution)),
    }
    ExitCode::SUCCESS
}
