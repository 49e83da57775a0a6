//! The one error type of the subcommands, and the one place that prints it and maps it to
//! the exit code ([`exit`]): 0 success, 1 an expectation failed (or `fmt --check` found a
//! file not formatted), 2 invalid input or usage,
//! or an output that cannot be written (stdout included, [`super::output`]).

use std::process::ExitCode;

use crate::LoadError;
use crate::diagnostic::{Diagnostics, Style};
use crate::files::FileError;
use crate::report::{MergeError, SolveError};

use super::output::{err, errln, stdout_failed};

/// Why a subcommand did not succeed.
#[derive(Debug)]
pub enum CliError {
    /// The arguments do not parse (clap's own error; help and version are not failures).
    Usage(clap::Error),
    /// A scenario file that cannot be read or has errors.
    Load(LoadError),
    /// Diagnostics of the command line's overrides or of the file they edit.
    Overrides(Vec<Diagnostics>),
    /// `solve`'s `--discount` or `--iterations` cannot be solved with.
    Solve(SolveError),
    /// An output file that cannot be written.
    Write(FileError),
    /// `merge`'s parts that are not the whole of one run, or cannot be merged exactly.
    Merge(MergeError),
    /// The pictures of `--plot` or `plot` that cannot be written.
    #[cfg(feature = "svg")]
    Plot(crate::plot::PlotError),
    /// Input of several files was invalid; each file's diagnostics are printed already.
    Invalid,
    /// An expectation failed; the report says which and why.
    Failed,
    /// `fmt --check` found a file that is not formatted; its diff is printed already.
    NotFormatted,
    /// A long-running command (the language server) stopped on an error it describes.
    Stopped(String),
}

impl CliError {
    /// The exit code: 1 for a failed expectation, 2 for everything that is not usable.
    fn code(&self) -> u8 {
        match self {
            CliError::Usage(e) => match e.kind() {
                clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion => 0,
                _ => 2,
            },
            CliError::Failed | CliError::NotFormatted => 1,
            CliError::Load(_)
            | CliError::Overrides(_)
            | CliError::Solve(_)
            | CliError::Write(_)
            | CliError::Merge(_)
            | CliError::Stopped(_)
            | CliError::Invalid => 2,
            #[cfg(feature = "svg")]
            CliError::Plot(_) => 2,
        }
    }

    /// Print the error on stderr (clap's help and version on stdout): what a command that
    /// goes on past it (`check` and `test` over several files) prints too.
    pub(crate) fn print(&self, style: Style) {
        match self {
            CliError::Usage(e) => {
                let _ = e.print();
            }
            CliError::Load(LoadError::Invalid(d)) => err(&d.render(style)),
            CliError::Load(e @ LoadError::Io { .. }) => errln(&format!("error: {e}")),
            CliError::Overrides(diagnostics) => {
                for d in diagnostics {
                    err(&d.render(style));
                }
            }
            CliError::Solve(e) => errln(&format!("error: {e}")),
            CliError::Stopped(why) => errln(&format!("error: {why}")),
            CliError::Write(e) => err(&e.render(style)),
            CliError::Merge(e) => err(&e.render(style)),
            #[cfg(feature = "svg")]
            CliError::Plot(e) => err(&e.render(style)),
            CliError::Invalid | CliError::Failed | CliError::NotFormatted => {}
        }
    }
}

impl From<LoadError> for CliError {
    fn from(e: LoadError) -> Self {
        CliError::Load(e)
    }
}

impl From<FileError> for CliError {
    fn from(e: FileError) -> Self {
        CliError::Write(e)
    }
}

impl From<MergeError> for CliError {
    fn from(e: MergeError) -> Self {
        CliError::Merge(e)
    }
}

impl From<SolveError> for CliError {
    fn from(e: SolveError) -> Self {
        CliError::Solve(e)
    }
}

#[cfg(feature = "svg")]
impl From<crate::plot::PlotError> for CliError {
    fn from(e: crate::plot::PlotError) -> Self {
        CliError::Plot(e)
    }
}

/// Print the outcome of a command and give its exit code: the error's, or 2 when stdout
/// could not be written.
#[must_use]
pub fn exit(outcome: Result<(), CliError>, style: Style) -> ExitCode {
    let code = match outcome {
        Ok(()) => 0,
        Err(e) => {
            e.print(style);
            e.code()
        }
    };
    if stdout_failed() {
        ExitCode::from(2)
    } else {
        ExitCode::from(code)
    }
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::CliError;
    use crate::cli::Cli;
    use crate::report::SolveError;

    fn usage(args: &[&str]) -> CliError {
        match Cli::try_parse_from(args) {
            Ok(cli) => panic!("{args:?} parsed: {cli:?}"),
            Err(e) => CliError::Usage(e),
        }
    }

    #[test]
    fn each_error_has_its_documented_exit_code() {
        let io = crate::LoadError::Io {
            path: "a.rlgrid".into(),
            error: std::io::ErrorKind::NotFound.into(),
        };
        let cases = [
            (usage(&["rlscript", "--help"]), 0),
            (usage(&["rlscript", "--version"]), 0),
            (usage(&["rlscript", "frobnicate"]), 2),
            (CliError::Failed, 1),
            (CliError::NotFormatted, 1),
            (CliError::Stopped("eof".into()), 2),
            (CliError::Invalid, 2),
            (CliError::Load(io), 2),
            (CliError::Overrides(Vec::new()), 2),
            (CliError::Solve(SolveError::Discount(1.5)), 2),
        ];
        for (error, code) in cases {
            assert_eq!(error.code(), code, "{error:?}");
        }
    }
}
