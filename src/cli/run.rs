//! `rlscript run`: load, apply the command line's overrides, train (with a progress bar on
//! a terminal), print the report as text or JSON, write the curves CSV, and exit 0 when
//! every expectation holds, 1 when one fails, 2 on invalid input.

use std::io::IsTerminal;
use std::path::Path;
use std::process::ExitCode;

use super::{ColorChoice, Ctx, Format, INVALID, RunArgs, color_on};
use crate::learn::Parallelism;
use crate::overrides::{self, Overrides};
use crate::render::{self, text};
use crate::report::{self, Progress};

pub(crate) fn run(ctx: &Ctx, color: ColorChoice, args: &RunArgs) -> ExitCode {
    let Some(loaded) = ctx.load(&args.file) else {
        return ExitCode::from(INVALID);
    };
    let wanted = Overrides {
        seed: args.seed,
        episodes: args.episodes,
        runs: args.runs,
        set: args.set.clone(),
        learners: args.learners.clone(),
    };
    let applied = match overrides::apply(loaded, &wanted, ctx.limits) {
        Ok(applied) => applied,
        Err(diagnostics) => {
            for d in diagnostics {
                eprint!("{}", d.render(ctx.style()));
            }
            return ExitCode::from(INVALID);
        }
    };
    if applied.skipped > 0 {
        eprintln!(
            "note: {} expectation{} skipped: about learners not selected with `--learner`",
            applied.skipped,
            if applied.skipped == 1 { " is" } else { "s are" }
        );
    }
    let l = &applied.loaded;
    // Fail before training rather than after it when the CSV cannot be written there.
    if let Some(path) = &args.curve_csv {
        if let Err(why) = writable(path) {
            eprintln!("error: cannot write `{}`: {why}", path.display());
            return ExitCode::from(INVALID);
        }
    }
    if let Err(code) = args.plot.as_deref().map_or(Ok(()), super::plot_prepare) {
        return code;
    }
    let parallelism = if args.serial {
        Parallelism::Serial
    } else {
        Parallelism::Auto
    };
    let name = args.file.display().to_string();
    let progress = Progress::default();
    let names: Vec<String> = l.scenario.learners.iter().map(|x| x.name.clone()).collect();
    let show_bar = !args.quiet && std::io::stderr().is_terminal();
    let report = render::progress::with_bar(
        show_bar,
        Progress::total_episodes(l),
        &names,
        &progress,
        || report::run_observed(l, &name, parallelism, &progress),
    );
    super::print_warnings(ctx.style(), l, &report.warnings);
    let source = &l.warnings.source;
    match args.format {
        Format::Text => {
            let stdout_terminal = std::io::stdout().is_terminal();
            let options = text::Options {
                width: args.width.or_else(|| stdout_terminal.then(terminal_width)),
                color: color_on(color, stdout_terminal),
            };
            print!(
                "{}",
                text::run_report_with(&l.scenario, &l.mdp, source, &report, &options)
            );
        }
        Format::Json => println!(
            "{}",
            render::json::run_json(&l.scenario, &l.mdp, source, &report)
        ),
    }
    if let Some(path) = &args.curve_csv {
        let csv = render::csv::curves_csv(&report);
        if let Err(e) = crate::update::write_atomically(path, csv.as_bytes()) {
            eprintln!("error: cannot write `{}`: {e}", path.display());
            return ExitCode::from(INVALID);
        }
    }
    if let Err(code) = args
        .plot
        .as_deref()
        .map_or(Ok(()), |dir| super::plot_write(dir, l, &report))
    {
        return code;
    }
    if report.passed() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

/// Why a file cannot be created at `path`, if it clearly cannot.
fn writable(path: &Path) -> Result<(), String> {
    if path.is_dir() {
        return Err(String::from("it is a directory"));
    }
    let parent = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !parent.is_dir() {
        return Err(format!("no directory `{}`", parent.display()));
    }
    Ok(())
}

/// `COLUMNS` when set, else the terminal's width, else 80.
fn terminal_width() -> usize {
    std::env::var("COLUMNS")
        .ok()
        .and_then(|c| c.trim().parse().ok())
        .filter(|&c: &usize| c > 0)
        .or_else(|| {
            console::Term::stdout()
                .size_checked()
                .map(|(_, w)| usize::from(w))
        })
        .unwrap_or(80)
}
