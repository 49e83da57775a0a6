//! `rlscript merge`: the parts of `run --partition` ([`super::partial`]) joined into the
//! [`Training`] of the whole run, the same bits as [`Loaded::train`] gives. The parts must
//! agree ([`agree`]: one scenario text, one set of options, one N, and K = 1 to N each
//! once); the optimum and every run's evaluation are recomputed with the code `train`
//! uses; the step budget is re-derived in file order from the merged results, and a merge
//! whose single run could have differed is refused.

use crate::Loaded;
use crate::learn::{Parallelism, TrainResult};
use crate::scenario::{Learner, StopRule};

use super::partial::{PartialLearner, PartialReport, RunOptions, source_sha256};
use super::{Partition, Training};

/// Why parts cannot be merged. Each names the part it is about.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum MergeError {
    /// A part that cannot be read.
    #[error("cannot read the part `{part}`: {why}")]
    #[diagnostic(
        code(rlgrid::merge::unreadable),
        help("give the JSON files that `rlscript run --partition K/N` wrote.")
    )]
    Unreadable {
        /// The part as named.
        part: String,
        /// The system's words.
        why: String,
    },
    /// A file that is not a part, or a part that does not fit the scenario.
    #[error("`{part}` is not a part of this run: {why}")]
    #[diagnostic(
        code(rlgrid::merge::not_a_part),
        help("give the JSON files that `rlscript run FILE --partition K/N` wrote.")
    )]
    NotAPart {
        /// The part as named.
        part: String,
        /// What is wrong with it.
        why: String,
    },
    /// A part of another scenario text than the file, or than the first part.
    #[error("`{part}` is a part of another scenario than `{other}`")]
    #[diagnostic(
        code(rlgrid::merge::other_scenario),
        help(
            "its SHA-256 of the scenario's text differs: merge the parts of one file, unchanged since they were run."
        )
    )]
    OtherScenario {
        /// The part as named.
        part: String,
        /// The scenario file or the first part.
        other: String,
    },
    /// Parts run with other options, or split into another number of partitions.
    #[error("`{part}` was run {what} than `{first}`")]
    #[diagnostic(code(rlgrid::merge::different_options))]
    DifferentOptions {
        /// The part as named.
        part: String,
        /// The first part.
        first: String,
        /// What differs, e.g. "with other overrides".
        what: String,
        /// What to do.
        #[help]
        help: String,
    },
    /// Two parts of one partition.
    #[error("`{part}` and `{first}` are both partition {partition}")]
    #[diagnostic(code(rlgrid::merge::duplicate_part), help("give each partition once."))]
    DuplicatePart {
        /// The second part.
        part: String,
        /// The first part of the partition.
        first: String,
        /// `K/N`.
        partition: String,
    },
    /// Partitions no part holds.
    #[error("no part holds partition {missing} of the run in `{first}`")]
    #[diagnostic(code(rlgrid::merge::missing_part))]
    MissingPart {
        /// The first part.
        first: String,
        /// `K/N`, or several of them.
        missing: String,
        /// The command that writes them.
        #[help]
        help: String,
    },
    /// A learner whose budget in its part was larger than in the single run, and used.
    #[error(
        "learner `{learner}` had {had} steps of the budget in `{part}` but has {budget} in the whole run, and its runs used more than their share of those"
    )]
    #[diagnostic(
        code(rlgrid::merge::step_budget),
        help(
            "the single run would have stopped it sooner (`--max-steps` is shared by the learners in file order): run the scenario unpartitioned, or raise `--max-steps`."
        )
    )]
    StepBudget {
        /// Its name.
        learner: String,
        /// Its part.
        part: String,
        /// Its steps in the part.
        had: u64,
        /// Its steps in the whole run.
        budget: u64,
    },
}

impl MergeError {
    /// Rendered like the other diagnostics without a place in a source file.
    #[must_use]
    pub fn render(&self, style: crate::Style) -> String {
        crate::files::render_unplaced(self, style)
    }
}

/// What every part agrees on: checked before the scenario is loaded, since it says how.
#[derive(Debug, Clone)]
pub struct Agreed {
    /// The SHA-256 of the scenario's text.
    pub source_sha256: String,
    /// The options to load and train with.
    pub options: RunOptions,
}

/// Check that the `parts` (each with its name) are of one run and hold every partition
/// once.
///
/// # Errors
/// The first disagreement found, naming the part.
pub fn agree(parts: &[(String, PartialReport)]) -> Result<Agreed, MergeError> {
    let Some((first_name, first)) = parts.first() else {
        return Err(MergeError::NotAPart {
            part: String::from("(none)"),
            why: String::from("no part was given"),
        });
    };
    let mut holders: Vec<Option<&str>> = vec![None; first.count];
    for (name, part) in parts {
        if part.source_sha256 != first.source_sha256 {
            return Err(MergeError::OtherScenario {
                part: name.clone(),
                other: first_name.clone(),
            });
        }
        let differs = |what: &str, help: &str| MergeError::DifferentOptions {
            part: name.clone(),
            first: first_name.clone(),
            what: what.to_owned(),
            help: help.to_owned(),
        };
        if part.count != first.count {
            return Err(differs(
                &format!("in {} partitions, not {},", part.count, first.count),
                "give the parts of one split: the same N in every `--partition K/N`.",
            ));
        }
        if part.options != first.options {
            return Err(differs(
                "with other options (`--seed`, `--episodes`, `--runs`, `--set`, `--learner` or a `--max-*` limit)",
                "run every partition with the same options.",
            ));
        }
        let slot = &mut holders[part.index - 1];
        if let Some(earlier) = slot {
            return Err(MergeError::DuplicatePart {
                part: name.clone(),
                first: (*earlier).to_owned(),
                partition: format!("{}/{}", part.index, part.count),
            });
        }
        *slot = Some(name);
    }
    let missing: Vec<String> = (1..=first.count)
        .filter(|&k| holders[k - 1].is_none())
        .map(|k| format!("{k}/{}", first.count))
        .collect();
    if let Some(one) = missing.first() {
        return Err(MergeError::MissingPart {
            first: first_name.clone(),
            missing: missing.join(", "),
            help: format!(
                "run `rlscript run {} --partition {one}{}` and give its output too.",
                first.file,
                first.options.flags()
            ),
        });
    }
    Ok(Agreed {
        source_sha256: first.source_sha256.clone(),
        options: first.options.clone(),
    })
}

impl Agreed {
    /// Check that `loaded` (as read, before the overrides) is the scenario the parts ran.
    ///
    /// # Errors
    /// [`MergeError::OtherScenario`], naming the first part.
    pub fn check_source(&self, loaded: &Loaded, first_part: &str) -> Result<(), MergeError> {
        if source_sha256(&loaded.warnings.source) == self.source_sha256 {
            Ok(())
        } else {
            Err(MergeError::OtherScenario {
                part: first_part.to_owned(),
                other: loaded.warnings.file_name.clone(),
            })
        }
    }
}

impl Loaded {
    /// The training of the whole run from its `parts` (which [`agree`] accepted, on this
    /// scenario with their overrides applied): the optimum, then each learner's report
    /// in file order, as [`Loaded::train`] makes them.
    ///
    /// # Errors
    /// A part whose learners are not those of its partition, or a learner whose larger
    /// step budget in its part could have changed its runs ([`MergeError::StepBudget`]).
    pub fn merge(
        &self,
        parts: Vec<(String, PartialReport)>,
        parallelism: Parallelism,
    ) -> Result<Training, MergeError> {
        let n = self.scenario.learners.len();
        let mut slots: Vec<Option<(String, PartialLearner)>> = vec![None; n];
        for (name, part) in parts {
            let partition = Partition::new(part.index, part.count);
            for learner in part.learners {
                let i = learner.index;
                let fits = i < n
                    && partition.is_some_and(|p| p.holds(i))
                    && self.scenario.learners[i].name == learner.name
                    && slots[i].is_none();
                if !fits {
                    return Err(MergeError::NotAPart {
                        part: name,
                        why: format!(
                            "its learner {i} (`{}`) is not learner {i} of its partition",
                            learner.name
                        ),
                    });
                }
                slots[i] = Some((name.clone(), learner));
            }
        }
        let optimum = self.optimum();
        let mut warnings = optimum.warnings;
        let mut steps_left = self.limits.max_steps;
        let mut learners = Vec::with_capacity(n);
        for (index, slot) in slots.into_iter().enumerate() {
            let learner = &self.scenario.learners[index];
            let Some((part, trained)) = slot else {
                return Err(MergeError::NotAPart {
                    part: String::from("the parts"),
                    why: format!("none has learner `{}`", learner.name),
                });
            };
            let budget = steps_left;
            if !same_run(learner, &trained.result, trained.budget, budget) {
                return Err(MergeError::StepBudget {
                    learner: learner.name.clone(),
                    part,
                    had: trained.budget,
                    budget,
                });
            }
            steps_left = steps_left.saturating_sub(trained.result.total_steps);
            let evaluation = &optimum.evaluation;
            let report = self.learner_report(
                index,
                trained.result,
                budget,
                evaluation,
                parallelism,
                &mut warnings,
            );
            learners.push(report);
        }
        Ok(Training {
            scenario: self.scenario.name.clone(),
            file: self.warnings.file_name.clone(),
            optimal: optimum.solution,
            optimal_evaluation: optimum.evaluation,
            learners,
            warnings,
        })
    }
}

/// Whether `learner`, trained within `had` steps into `result`, is what it would have
/// been within `budget` (at most `had`). Training sees the budget only as each run's share
/// of it (`learn::train_within`); a run whose steps stayed below its smaller share never
/// met either, and a control learner stopped `until N steps` with N within both shares
/// stops at N in both.
fn same_run(learner: &Learner, result: &TrainResult, had: u64, budget: u64) -> bool {
    if had < budget {
        // Only a part not written by `run --partition` gives a learner less.
        return false;
    }
    let runs = u64::from(learner.runs.max(1));
    let (had_share, share) = (had / runs, budget / runs);
    if had_share == share {
        return true;
    }
    let own_budget = match learner.stop {
        StopRule::Steps(n) => learner.prediction.is_none() && n <= share,
        _ => false,
    };
    own_budget || result.runs.iter().all(|r| r.steps < share)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Limits;
    use crate::overrides::Overrides;
    use crate::report::{RunWarning, TrainOptions};

    /// Exploring a corridor takes far more steps than the checker's lower bound, so small
    /// budgets pass the check and still stop learners; the third learner has its own
    /// `until N steps` and two runs, which share the budget.
    const CORRIDOR: &str = "grid {\n  S........G\n}\ntiles {\n  S start\n  . floor\n  \
        G goal reward 1\n}\ndiscount 0.9\n\
        learner a {\n  algorithm q-learning\n  exploration epsilon-greedy 0.5\n  episodes 20\n}\n\
        learner b {\n  algorithm sarsa\n  exploration epsilon-greedy 0.5\n  episodes 20\n}\n\
        learner c {\n  algorithm q-learning\n  exploration epsilon-greedy 0.5\n  \
        episodes 40\n  runs 2\n  until 150 steps\n}\n\
        learner d {\n  algorithm sarsa\n  exploration epsilon-greedy 0.3\n  episodes 10\n}\n";

    /// What must be equal: each learner's training (without its wall-clock time) and the
    /// warnings.
    fn essence(training: &Training) -> (Vec<TrainResult>, Vec<RunWarning>) {
        let results = training
            .learners
            .iter()
            .map(|l| TrainResult {
                wall_time: 0.0,
                ..l.result.clone()
            })
            .collect();
        (results, training.warnings.clone())
    }

    #[test]
    fn a_merge_is_the_single_run_or_refused_whatever_the_budget() {
        let options = TrainOptions::new(Parallelism::Serial);
        let (mut merged, mut refused, mut differing) = (0, 0, 0);
        for max_steps in (800..4000).step_by(97).chain([u64::MAX]) {
            let limits = Limits {
                max_steps,
                ..Limits::default()
            };
            let loaded = crate::load_str(CORRIDOR, "corridor.rlgrid", limits).expect("valid");
            let single = essence(&loaded.train(&options));
            // What each learner gets in the single run: what the ones before it left.
            let true_budgets: Vec<u64> = (0..single.0.len())
                .map(|i| {
                    let used: u64 = single.0[..i].iter().map(|r| r.total_steps).sum();
                    max_steps.saturating_sub(used)
                })
                .collect();
            for count in 1..=4 {
                let parts: Vec<(String, PartialReport)> = (1..=count)
                    .map(|k| {
                        let p = Partition::new(k, count).expect("1 <= k <= count");
                        let part = loaded.train_partition(p, &options, Overrides::default());
                        (format!("{k}"), part)
                    })
                    .collect();
                agree(&parts).expect("the parts of one run agree");
                let budgets_differ = parts
                    .iter()
                    .flat_map(|(_, p)| &p.learners)
                    .any(|l| l.budget != true_budgets[l.index]);
                match loaded.merge(parts, Parallelism::Serial) {
                    Ok(training) => {
                        assert_eq!(essence(&training), single, "{max_steps} in {count}");
                        merged += 1;
                        differing += usize::from(budgets_differ);
                    }
                    Err(MergeError::StepBudget { .. }) => {
                        assert_ne!(max_steps, u64::MAX, "no run comes near an unbounded budget");
                        refused += 1;
                    }
                    Err(e) => panic!("{max_steps} in {count}: {e}"),
                }
            }
        }
        // Both outcomes happen, and merges with a part's budget above the true one too.
        assert!(
            merged > 20 && refused > 5,
            "{merged} merged, {refused} refused"
        );
        assert!(differing > 10, "{differing}");
    }
}
