//! What every subcommand is given: whether stderr is coloured, the limits of the command
//! line, whether training may draw a progress bar; and loading a file with its warnings
//! shown.

use std::io::IsTerminal;
use std::path::Path;

use super::ColorChoice;
use super::error::CliError;
use super::output::err;
use crate::diagnostic::Style;
use crate::{Limits, Loaded};

#[derive(Debug, Clone, Copy)]
pub(crate) struct Ctx {
    pub color: bool,
    pub limits: Limits,
    /// Whether training may show the progress bar (see [`show_bar`]).
    pub bar: bool,
}

impl Ctx {
    pub fn style(&self) -> Style {
        if self.color {
            Style::Color
        } else {
            Style::Plain
        }
    }

    /// Load a file, printing its warnings to stderr.
    pub fn load(&self, path: &Path) -> Result<Loaded, CliError> {
        let loaded = crate::load_path(path, self.limits)?;
        self.print_warnings(&loaded);
        Ok(loaded)
    }

    /// Print the warnings of a loaded file.
    pub fn print_warnings(&self, loaded: &Loaded) {
        if !loaded.warnings.items.is_empty() {
            err(&loaded.warnings.render(self.style()));
        }
    }

    /// A run's warnings on stderr, as diagnostics of the file.
    pub fn print_run_warnings(&self, l: &Loaded, warnings: &[crate::report::RunWarning]) {
        if !warnings.is_empty() {
            err(&crate::render::warnings::diagnostics(l, warnings).render(self.style()));
        }
    }
}

/// The progress bar is drawn on a terminal's stderr only, and never with `--quiet`.
pub(crate) fn show_bar(quiet: bool) -> bool {
    !quiet && std::io::stderr().is_terminal()
}

/// Colour on stderr.
pub(crate) fn use_color(choice: ColorChoice) -> bool {
    color_on(choice, std::io::stderr().is_terminal())
}

/// Colour for a stream: `always`, `never`, or (auto) on a terminal unless `NO_COLOR` is set.
pub(crate) fn color_on(choice: ColorChoice, terminal: bool) -> bool {
    match choice {
        ColorChoice::Always => true,
        ColorChoice::Never => false,
        ColorChoice::Auto => std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty()) && terminal,
    }
}
