//! `rlscript merge FILE PART...`: read the parts `run --partition K/N` wrote, check that
//! they are the whole of one run of FILE ([`report::agree`]), load FILE with the parts'
//! options, rebuild the run's training ([`Loaded::merge`](crate::Loaded)) and write its
//! report as `run` does ([`super::run::write`]): the same bytes, the same exit code.

use std::path::Path;

use super::context::Ctx;
use super::error::CliError;
use super::{ColorChoice, MergeArgs};
use crate::Limits;
use crate::learn::Parallelism;
use crate::overrides;
use crate::report::{self, MergeError, PartialReport, RunReport};

pub(crate) fn merge(ctx: &Ctx, color: ColorChoice, args: &MergeArgs) -> Result<(), CliError> {
    let parts = args
        .parts
        .iter()
        .map(|p| read_part(p))
        .collect::<Result<Vec<_>, _>>()?;
    let agreed = report::agree(&parts)?;
    let limits = agreed.options.limits;
    // The parts say how they ran; a limit given here too must say the same.
    if ctx.limits != Limits::default() && ctx.limits != limits {
        return Err(MergeError::DifferentOptions {
            part: String::from("this command line"),
            first: parts[0].0.clone(),
            what: String::from("with other `--max-*` limits"),
            help: String::from(
                "`merge` takes the limits from the parts: leave the `--max-*` flags out.",
            ),
        }
        .into());
    }
    let ctx = Ctx { limits, ..*ctx };
    let loaded = ctx.load(&args.file)?;
    agreed.check_source(&loaded, &parts[0].0)?;
    let overrides = &agreed.options.overrides;
    let applied = overrides::apply(loaded, overrides, limits).map_err(CliError::Overrides)?;
    let l = &applied.loaded;
    super::run::prepare(l, &args.file, &args.output)?;
    let parallelism = if args.serial {
        Parallelism::Serial
    } else {
        Parallelism::Auto
    };
    let training = l.merge(parts, parallelism)?;
    let report = RunReport::new(l, training);
    super::run::write(&ctx, color, l, &report, &args.output)
}

/// A part and its name as given.
fn read_part(path: &Path) -> Result<(String, PartialReport), MergeError> {
    let part = crate::files::shown(path);
    let text = std::fs::read_to_string(path).map_err(|e| MergeError::Unreadable {
        part: part.clone(),
        why: crate::files::reason(&e),
    })?;
    match PartialReport::from_json(&text) {
        Ok(report) => Ok((part, report)),
        Err(why) => Err(MergeError::NotAPart { part, why }),
    }
}
