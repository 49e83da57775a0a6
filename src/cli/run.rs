//! `rlscript run`: load, apply the command line's overrides, train (with a progress bar on
//! a terminal), print the report as text or JSON, write the curves CSV and the pictures;
//! an expectation that fails is [`CliError::Failed`]. With `--partition K/N`, train that
//! share of the learners and print the part as JSON instead. `merge` writes its report
//! with [`prepare`] and [`write`] too.

use std::io::IsTerminal;
use std::path::Path;

use super::context::{Ctx, color_on, show_bar};
use super::error::CliError;
use super::output::{out, out_json};
use super::{ColorChoice, Format, ReportArgs, RunArgs};
use crate::Loaded;
use crate::files;
use crate::learn::Parallelism;
use crate::overrides::{self, Overrides};
use crate::render::{self, text};
use crate::report::RunReport;

pub(crate) fn run(ctx: &Ctx, color: ColorChoice, args: &RunArgs) -> Result<(), CliError> {
    if args.partition.is_some() {
        refuse_with_partition(&args.output)?;
    }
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
    let parallelism = if args.serial {
        Parallelism::Serial
    } else {
        Parallelism::Auto
    };
    if let Some(partition) = args.partition {
        let bar = show_bar(args.quiet);
        let part = render::progress::train_partition(bar, l, parallelism, partition, wanted);
        out_json(render::json::partial_json(&part));
        return Ok(());
    }
    prepare(l, &args.file, &args.output)?;
    let training = render::progress::train(show_bar(args.quiet), l, parallelism);
    let report = RunReport::new(l, training);
    write(ctx, color, l, &report, &args.output)
}

/// A part is JSON for `merge`, which writes the report (laid out to `--width`), its CSV
/// files and pictures.
fn refuse_with_partition(output: &ReportArgs) -> Result<(), CliError> {
    #[cfg(feature = "svg")]
    let plot = output.plot.is_some();
    #[cfg(not(feature = "svg"))]
    let plot = false;
    let flag = if output.format == Some(Format::Text) {
        "--format text"
    } else if plot {
        "--plot"
    } else if output.curve_csv.is_some() {
        "--curve-csv"
    } else if output.cumulative_csv.is_some() {
        "--cumulative-csv"
    } else if output.width.is_some() {
        // The width of the text report: a part has none to lay out.
        "--width"
    } else {
        return Ok(());
    };
    Err(CliError::Usage(clap::Error::raw(
        clap::error::ErrorKind::ArgumentConflict,
        format!(
            "`--partition` writes a part as JSON for `rlscript merge`, and `{flag}` is for the whole run\n\n\
             help: give `{flag}` to `rlscript merge FILE PART...`, which writes the report of the whole run.\n"
        ),
    )))
}

/// Fail before training (or merging) rather than after it when an output cannot be
/// written (the pictures' directory first: it is created, and the CSV may go into it).
pub(crate) fn prepare(l: &Loaded, file: &Path, output: &ReportArgs) -> Result<(), CliError> {
    #[cfg(feature = "svg")]
    if let Some(dir) = &output.plot {
        super::plot::prepare(dir, l, file, output.curve_csv.as_deref())?;
    }
    #[cfg(not(feature = "svg"))]
    let _ = l;
    if let Some(path) = &output.curve_csv {
        files::prepare(path, Some(file))?;
    }
    if let Some(path) = &output.cumulative_csv {
        files::prepare(path, Some(file))?;
    }
    Ok(())
}

/// The run's warnings on stderr, its report on stdout as text or JSON, then its CSV files
/// and pictures; an expectation that fails is [`CliError::Failed`].
pub(crate) fn write(
    ctx: &Ctx,
    color: ColorChoice,
    l: &Loaded,
    report: &RunReport,
    output: &ReportArgs,
) -> Result<(), CliError> {
    ctx.print_run_warnings(l, &report.training.warnings);
    let source = &l.warnings.source;
    match output.format.unwrap_or(Format::Text) {
        Format::Text => {
            let stdout_terminal = std::io::stdout().is_terminal();
            let options = text::Options {
                width: output
                    .width
                    .or_else(|| stdout_terminal.then(terminal_width)),
                color: color_on(color, stdout_terminal),
            };
            out(&text::run_report_with(
                &l.scenario,
                &l.mdp,
                source,
                report,
                &options,
            ));
        }
        Format::Json => out_json(render::json::run_json(&l.scenario, &l.mdp, source, report)),
    }
    if let Some(path) = &output.curve_csv {
        let csv = render::csv::curves_csv_with(report, output.per_run);
        files::write_atomically(path, csv.as_bytes(), None)?;
    }
    if let Some(path) = &output.cumulative_csv {
        let csv = render::csv::cumulative_csv(report);
        files::write_atomically(path, csv.as_bytes(), None)?;
    }
    #[cfg(feature = "svg")]
    if let Some(dir) = &output.plot {
        super::plot::write(dir, l, report)?;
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
