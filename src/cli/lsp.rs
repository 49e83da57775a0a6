//! `rlscript lsp`: the language server on stdin and stdout ([`crate::lsp`], `docs/editors.md`).

use std::process::ExitCode;

use super::{INVALID, errln};

pub(crate) fn lsp() -> ExitCode {
    match crate::lsp::run_stdio() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            errln(&format!("error: the language server stopped: {e}"));
            ExitCode::from(INVALID)
        }
    }
}
