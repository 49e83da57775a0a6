//! `rlscript export FILE`: the compiled model as JSON in Gymnasium's `P` layout.

use std::path::Path;

use super::context::Ctx;
use super::error::CliError;
use super::output::out_json;

pub(crate) fn export(ctx: &Ctx, file: &Path) -> Result<(), CliError> {
    let loaded = ctx.load(file)?;
    out_json(crate::render::export::export_json(
        &loaded.scenario,
        &loaded.mdp,
    ));
    Ok(())
}
