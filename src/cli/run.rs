//! `rlscript run`: load, apply the command line's overrides, train (with a progress bar on
//! a terminal), print the report as text or JSON, write the curves CSV, and exit 0 when
//! every expectation holds, 1 when one fails, 2 on invalid input.

use std::io::IsTerminal;
use std::process::ExitCode;

use super::{ColorChoice, Ctx, Format, INVALID, RunArgs, color_on};
use crate::files;
use crate::learn::Parallelism;
use crate::overrides::{self, Overrides};
use crate::render::{self, text};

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
                super::err(&d.render(ctx.style()));
            }
            return ExitCode::from(INVALID);
        }
    };
    let l = &applied.loaded;
    // Fail before training rather than after it when an output cannot be written (the
    // pictures' directory first: it is created, and the CSV may go into it).
    #[cfg(feature = "svg")]
    if let Err(code) = args.plot.as_deref().map_or(Ok(()), |dir| {
        super::plot_prepare(ctx, dir, l, &args.file, args.curve_csv.as_deref())
    }) {
        return code;
    }
    if let Some(path) = &args.curve_csv {
        if let Err(e) = files::prepare(path, Some(&args.file)) {
            super::err(&e.render(ctx.style()));
            return ExitCode::from(INVALID);
        }
    }
    let parallelism = if args.serial {
        Parallelism::Serial
    } else {
        Parallelism::Auto
    };
    let name = args.file.display().to_string();
    let report = render::progress::run_report(super::show_bar(args.quiet), l, &name, parallelism);
    super::print_warnings(ctx.style(), l, &report.warnings);
    let source = &l.warnings.source;
    match args.format {
        Format::Text => {
            let stdout_terminal = std::io::stdout().is_terminal();
            let options = text::Options {
                width: args.width.or_else(|| stdout_terminal.then(terminal_width)),
                color: color_on(color, stdout_terminal),
            };
            super::out(&text::run_report_with(
                &l.scenario,
                &l.mdp,
                source,
                &report,
                &options,
            ));
        }
        Format::Json => {
            super::out_json(render::json::run_json(&l.scenario, &l.mdp, source, &report))
        }
    }
    if let Some(path) = &args.curve_csv {
        let csv = render::csv::curves_csv_with(&report, args.per_run);
        if let Err(e) = files::write_atomically(path, csv.as_bytes(), None) {
            super::err(&e.render(ctx.style()));
            return ExitCode::from(INVALID);
        }
    }
    #[cfg(feature = "svg")]
    if let Err(code) = args
        .plot
        .as_deref()
        .map_or(Ok(()), |dir| super::plot_write(ctx, dir, l, &report))
    {
        return code;
    }
    if report.passed() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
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
