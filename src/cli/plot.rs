//! `rlscript plot FILE --out DIR`: train every learner and write the SVG pictures of the
//! run ([`crate::plot`]), without the text report; and the checks and writes that
//! `run --plot DIR` shares with it.

use std::path::Path;

use super::context::{Ctx, show_bar};
use super::error::CliError;
use super::output::errln;
use crate::Loaded;
use crate::learn::Parallelism;
use crate::report::RunReport;

pub(crate) fn plot(ctx: &Ctx, file: &Path, dir: &Path, quiet: bool) -> Result<(), CliError> {
    let l = ctx.load(file)?;
    prepare(dir, &l, file, None)?;
    let training = crate::render::progress::train(show_bar(quiet), &l, Parallelism::Auto);
    let report = RunReport::new(&l, training);
    ctx.print_run_warnings(&l, &report.training.warnings);
    write(dir, &l, &report)
}

/// Before training: DIR must be a directory where every picture can be written, and the
/// curves CSV (when one is written) must not be one of the pictures.
pub(crate) fn prepare(
    dir: &Path,
    l: &Loaded,
    scenario: &Path,
    csv: Option<&Path>,
) -> Result<(), CliError> {
    crate::plot::prepare(dir, l, scenario)?;
    if let Some(csv) = csv {
        crate::plot::refuse_overlap(dir, l, csv, "the curves CSV")?;
    }
    Ok(())
}

/// Write the pictures and name them on stderr.
pub(crate) fn write(dir: &Path, l: &Loaded, report: &RunReport) -> Result<(), CliError> {
    for p in crate::plot::write(dir, l, report)? {
        errln(&format!("wrote {}", p.display()));
    }
    Ok(())
}
