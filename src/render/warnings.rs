//! The warnings of a run ([`RunWarning`]) in words: what happened, with the flag or
//! setting that changes it. Shared by the diagnostics on stderr and the JSON.

use crate::Loaded;
use crate::diagnostic::{Diagnostic, Diagnostics};
use crate::report::RunWarning;

/// One warning in words.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Words {
    pub code: &'static str,
    pub message: String,
    pub help: String,
    /// The learner it is about, by name; `None` for the solve.
    pub learner: Option<String>,
}

/// The warning in words; `names` are the report's learners in order.
#[must_use]
pub fn words(warning: &RunWarning, names: &[&str]) -> Words {
    let name = |i: usize| names.get(i).copied().unwrap_or("?").to_owned();
    match *warning {
        RunWarning::SweepBudget { sweeps, by_work } => Words {
            code: "rlgrid::run::sweep_budget",
            message: format!("value iteration stopped after {sweeps} sweeps, before converging"),
            help: if by_work {
                "the optimum is approximate; raise the state-sweep budget with `--max-state-sweeps`.".to_owned()
            } else {
                "the optimum is approximate; raise the sweep limit with `--max-sweeps`.".to_owned()
            },
            learner: None,
        },
        RunWarning::Underflow => Words {
            code: "rlgrid::run::underflow",
            message: "value iteration's values underflow: some states reach a reward worth less than the smallest `f64` (2.2e-308)".to_owned(),
            help: "their values are 0 or subnormal and their optimal actions undetermined; a discount closer to 1 or a smaller grid keeps the values in range.".to_owned(),
            learner: None,
        },
        RunWarning::WorkBudget {
            learner,
            runs,
            of,
            budget,
        } => Words {
            code: "rlgrid::run::work_budget",
            message: format!(
                "learner `{}` ran out of its work budget of {budget} steps ({} a run): {runs} of its {of} runs stopped early",
                name(learner),
                budget / u64::from(of.max(1))
            ),
            help: "the report shows what was done so far; raise the budget with `--max-steps`, or set an `episode limit` or fewer episodes.".to_owned(),
            learner: Some(name(learner)),
        },
        RunWarning::StepCap {
            learner,
            hits,
            episodes,
        } => Words {
            code: "rlgrid::run::step_cap",
            message: format!(
                "{hits} of {episodes} episodes of learner `{}` hit the step cap: the greedy policy may never reach a terminal",
                name(learner)
            ),
            help: format!(
                "episodes are cut at {} steps when the scenario has no `episode limit`; explore (e.g. `exploration epsilon-greedy 0.1`) or set an `episode limit`.",
                crate::limits::SAFETY_CAP
            ),
            learner: Some(name(learner)),
        },
        RunWarning::Evaluation { learner } => Words {
            code: "rlgrid::run::evaluation_budget",
            message: match learner {
                Some(i) => format!(
                    "the exact evaluation of learner `{}`'s greedy policy did not converge",
                    name(i)
                ),
                None => "the exact evaluation of the optimal policy did not converge".to_owned(),
            },
            help: "its success probability, return and length are where the evaluation stopped, and may be far from the exact figures; raise the work budget with `--max-state-sweeps`.".to_owned(),
            learner: learner.map(name),
        },
    }
}

/// The warnings as diagnostics of `loaded`'s file, at the learner's name or the grid.
#[must_use]
pub fn diagnostics(loaded: &Loaded, warnings: &[RunWarning]) -> Diagnostics {
    let learners = &loaded.scenario.learners;
    let names: Vec<&str> = learners.iter().map(|l| l.name.as_str()).collect();
    let items = warnings
        .iter()
        .map(|w| {
            let words = words(w, &names);
            let learner = match *w {
                RunWarning::SweepBudget { .. }
                | RunWarning::Underflow
                | RunWarning::Evaluation { learner: None } => None,
                RunWarning::WorkBudget { learner, .. }
                | RunWarning::StepCap { learner, .. }
                | RunWarning::Evaluation {
                    learner: Some(learner),
                } => Some(learner),
            };
            let (span, label) = match learner.and_then(|i| learners.get(i)) {
                Some(l) => (l.name_span, "this learner"),
                None => (crate::grid_keyword(&loaded.scenario), "solved on this grid"),
            };
            Diagnostic::warning(words.code, words.message, span)
                .with_label(label)
                .with_help(words.help)
        })
        .collect();
    Diagnostics {
        file_name: loaded.warnings.file_name.clone(),
        source: loaded.warnings.source.clone(),
        items,
    }
}
