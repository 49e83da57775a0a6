//! `rlscript show FILE`: the grid, its legend and the dynamics in words.

use std::path::Path;

use super::context::Ctx;
use super::error::CliError;
use super::output::out;

pub(crate) fn show(ctx: &Ctx, file: &Path) -> Result<(), CliError> {
    let loaded = ctx.load(file)?;
    out(&crate::render::show::show(&loaded.scenario));
    Ok(())
}
