//! The `rlscript` binary: hand the arguments to the library's command line.

use std::process::ExitCode;

fn main() -> ExitCode {
    rlscript::internal::cli::main(std::env::args_os())
}
