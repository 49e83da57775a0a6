//! `rlscript run`: load, apply the command line's overrides, train (with a progress bar on
//! a terminal), print the report as text or JSON, write the curves CSV and the pictures;
//! an expectation that fails is [`CliError::Failed`].

use std::io::IsTerminal;

use super::context::{Ctx, color_on, show_bar};
use super::error::CliError;
use super::output::{out, out_json};
use super::{ColorChoice, Format, RunArgs};
use crate::files;
use crate::learn::Parallelism;
use crate::overrides::{self, Overrides};
use crate::render::{self, text};
use crate::report::RunReport;

pub(crate) fn run(ctx: &Ctx, color: ColorChoice, args: &RunArgs) -> Result<(), CliError> {
    let loaded = ctx.load(&args.file)?;
    let wanted = Overrides {
        seed: args.seed,
        episodes: args.episodes,
        runs: args.runs,
        set: args.set.clone(),
        learners: args.learners.clone(),
    };
    let applied = overrides::apply(loaded, &wanted, ctx.limits).map_err(CliError::Overrides)?;
    let l = &applied.loaded;
    // Fail before training rather than after it when an output cannot be written (the
    // pictures' directory first: it is created, and the CSV may go into it).
    #[cfg(feature = "svg")]
    if let Some(dir) = &args.plot {
        super::plot::prepare(dir, l, &args.file, args.curve_csv.as_deref())?;
    }
    if let Some(path) = &args.curve_csv {
        files::prepare(path, Some(&args.file))?;
    }
    if let Some(path) = &args.cumulative_csv {
        files::prepare(path, Some(&args.file))?;
    }
    let parallelism = if args.serial {
        Parallelism::Serial
    } else {
        Parallelism::Auto
    };
    let training = render::progress::train(show_bar(args.quiet), l, parallelism);
    let report = RunReport::new(l, training);
    ctx.print_run_warnings(l, &report.training.warnings);
    let source = &l.warnings.source;
    match args.format {
        Format::Text => {
            let stdout_terminal = std::io::stdout().is_terminal();
            let options = text::Options {
                width: args.width.or_else(|| stdout_terminal.then(terminal_width)),
                color: color_on(color, stdout_terminal),
            };
            out(&text::run_report_with(
                &l.scenario,
                &l.mdp,
                source,
                &report,
                &options,
            ));
        }
        Format::Json => out_json(render::json::run_json(&l.scenario, &l.mdp, source, &report)),
    }
    if let Some(path) = &args.curve_csv {
        let csv = render::csv::curves_csv_with(&report, args.per_run);
        files::write_atomically(path, csv.as_bytes(), None)?;
    }
    if let Some(path) = &args.cumulative_csv {
        let csv = render::csv::cumulative_csv(&report);
        files::write_atomically(path, csv.as_bytes(), None)?;
    }
    #[cfg(feature = "svg")]
    if let Some(dir) = &args.plot {
        super::plot::write(dir, l, &report)?;
    }
    if report.passed() {
        Ok(())
    } else {
        Err(CliError::Failed)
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
