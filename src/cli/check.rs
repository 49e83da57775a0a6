//! `rlscript check FILE...`: load every file; silent (warnings aside) when all are valid,
//! each file's diagnostics on stderr when not, or all of them as one JSON document on
//! stdout with `--format json` (`docs/json.md`).

use std::path::PathBuf;

use super::Format;
use super::context::Ctx;
use super::error::CliError;
use super::output::out_json;
use crate::LoadError;
use crate::diagnostic::json::{CheckJson, FileJson};

pub(crate) fn check(ctx: &Ctx, files: &[PathBuf], format: Format) -> Result<(), CliError> {
    let valid = match format {
        Format::Text => check_text(ctx, files),
        Format::Json => check_json(ctx, files),
    };
    if valid {
        Ok(())
    } else {
        Err(CliError::Invalid)
    }
}

/// Every file's diagnostics on stderr, as found; whether all the files are valid.
fn check_text(ctx: &Ctx, files: &[PathBuf]) -> bool {
    let mut valid = true;
    for file in files {
        if let Err(e) = ctx.load(file) {
            e.print(ctx.style());
            valid = false;
        }
    }
    valid
}

/// The diagnostics of every file on stdout, none on stderr; whether all are valid.
fn check_json(ctx: &Ctx, files: &[PathBuf]) -> bool {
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
    valid
}
