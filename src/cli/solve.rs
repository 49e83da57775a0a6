//! `rlscript solve FILE`: value iteration ([`crate::Loaded::solve`]) with the scenario's
//! discount or `--discount`, by `--method`, to `--tolerance` or `--iterations`, as text or
//! JSON; with a progress bar on a terminal when it lasts over a second
//! ([`crate::render::solve_bar`]).

use std::path::Path;

use super::Format;
use super::context::Ctx;
use super::error::CliError;
use super::output::{out, out_with};
use crate::render::{json, solve_bar, text};
use crate::report::SolveOptions;

pub(crate) fn solve(
    ctx: &Ctx,
    file: &Path,
    options: &SolveOptions,
    format: Format,
) -> Result<(), CliError> {
    let l = ctx.load(file)?;
    let solved = solve_bar::solve(ctx.bar, &l, options)?;
    ctx.print_run_warnings(&l, &solved.warnings);
    match format {
        Format::Text => out(&text::solve_report(
            &l.scenario,
            &l.mdp,
            &file.display().to_string(),
            &solved.solution,
            &solved.evaluation,
        )),
        Format::Json => out_with(|stdout| {
            json::write_solve_json(&mut *stdout, &l.mdp, &solved.solution)?;
            stdout.write_all(b"\n")
        }),
    }
    Ok(())
}
