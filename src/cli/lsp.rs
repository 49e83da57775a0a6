//! `rlscript lsp`: the language server on stdin and stdout ([`crate::lsp`], `docs/editors.md`).

use super::error::CliError;

pub(crate) fn lsp() -> Result<(), CliError> {
    crate::lsp::run_stdio()
        .map_err(|e| CliError::Stopped(format!("the language server stopped: {e}")))
}
