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
    map: Option<usize>,
    format: Format,
) -> Result<(), CliError> {
    let loaded = ctx.load(file)?;
    let mut shown = file.display().to_string();
    let l = match map {
        None => loaded,
        Some(k) => {
            let maps = loaded.maps();
            if maps > 1 {
                shown.push_str(&format!(", map {k} of {maps}"));
            }
            loaded.map(k).ok_or_else(|| no_such_map(k, maps))?
        }
    };
    let solved = solve_bar::solve(ctx.bar, &l, options)?;
    ctx.print_run_warnings(&l, &solved.warnings);
    match format {
        Format::Text => out(&text::solve_report(
            &l.scenario,
            &l.mdp,
            &shown,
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

/// `--map K` past the file's maps.
fn no_such_map(k: usize, maps: usize) -> CliError {
    let has = if maps == 1 {
        String::from("one map (it does not change)")
    } else {
        format!("{maps} maps")
    };
    CliError::Usage(clap::Error::raw(
        clap::error::ErrorKind::ValueValidation,
        format!("`--map {k}`: the file has {has}; give a map from 1 to {maps}\n"),
    ))
}
