//! `rlscript trace FILE`: every step of one run of each learner (or the `--learner` ones),
//! with its update written out (`docs/teaching.md`). The run is the same, bit for bit, as
//! that replicate of `rlscript run` with the same seed; `--episodes` and `--steps` bound
//! what is shown.

use super::context::Ctx;
use super::error::CliError;
use super::output::{out, out_json};
use super::{Format, TraceArgs};
use crate::overrides::{self, Overrides};
use crate::render::trace::{TraceHeader, trace_json, trace_text};

/// The steps shown when `--steps` is not given.
pub const DEFAULT_TRACE_STEPS: u64 = 1000;
/// The most steps a trace shows: more is not read by a person (use `run` for numbers).
pub const MAX_TRACE_STEPS: u64 = 100_000;

pub(crate) fn trace(ctx: &Ctx, args: &TraceArgs) -> Result<(), CliError> {
    let steps = args.steps.unwrap_or(DEFAULT_TRACE_STEPS);
    if steps > MAX_TRACE_STEPS {
        return Err(CliError::Stopped(format!(
            "`--steps {steps}` is more than a trace shows ({MAX_TRACE_STEPS}); use `rlscript run` for long runs"
        )));
    }
    let loaded = ctx.load(&args.file)?;
    let wanted = Overrides {
        seed: args.seed,
        episodes: args.episodes,
        runs: None,
        set: Vec::new(),
        learners: args.learners.clone(),
    };
    let mut l = overrides::apply(loaded, &wanted, ctx.limits)
        .map_err(CliError::Overrides)?
        .loaded;
    ctx.print_warnings(&l);
    if args.episodes.is_none() {
        // An acting learner shows its first episode; a fed one its whole list.
        for learner in &mut l.scenario.learners {
            if learner.experiences.is_empty() {
                learner.max_episodes = learner.max_episodes.min(1);
            }
        }
    }
    let mut traces = Vec::new();
    for learner in &l.scenario.learners {
        if args.run >= learner.runs {
            return Err(CliError::Stopped(format!(
                "learner `{}` has {} runs: `--run` is 0 to {}",
                learner.name,
                learner.runs,
                learner.runs - 1
            )));
        }
        let Some(trace) = crate::learn::trace(&l.mdp, learner, args.run, steps, l.limits.max_steps)
        else {
            return Err(CliError::Stopped(format!(
                "learner `{}` cannot be traced: `{}` cannot be fed experiences",
                learner.name,
                learner.algorithm.name()
            )));
        };
        let header = TraceHeader {
            learner,
            run: args.run,
        };
        traces.push((header, trace));
    }
    match args.format {
        Format::Text => {
            let text: Vec<String> = traces
                .iter()
                .map(|(h, t)| trace_text(&l.scenario, *h, t))
                .collect();
            out(&text.join("\n"));
        }
        Format::Json => out_json(trace_json(&l.scenario, &traces)),
    }
    Ok(())
}
