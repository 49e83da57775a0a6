//! The data a run produces: the optimum, every trained learner with the exact evaluation
//! of its greedy policy, and the expectations' results. No formatting happens here;
//! [`crate::render`] turns a [`RunReport`] into text or JSON.

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use crate::Loaded;
use crate::expect::{self, ExpectationResult};
use crate::learn::{self, Parallelism, TrainResult};
use crate::plan::{self, Evaluation, Policy, Solution, Sweeps};

/// One learner after training.
#[derive(Debug, Clone)]
pub struct LearnerReport {
    pub name: String,
    pub algorithm: &'static str,
    pub result: TrainResult,
    /// The exact evaluation of the greedy policy on the model, with the scenario's discount.
    pub evaluation: Evaluation,
    /// The optimum's expected return minus the greedy policy's, from the start
    /// distribution; `None` when either is undefined.
    pub gap: Option<f64>,
}

/// Everything a run of a scenario file found.
#[derive(Debug, Clone)]
pub struct RunReport {
    pub scenario: String,
    /// The file as it was named on the command line (never made absolute).
    pub file: String,
    /// Value iteration on the model with the scenario's discount.
    pub optimal: Solution,
    pub optimal_evaluation: Evaluation,
    pub learners: Vec<LearnerReport>,
    pub expectations: Vec<ExpectationResult>,
}

impl RunReport {
    /// True when every expectation holds.
    #[must_use]
    pub fn passed(&self) -> bool {
        self.expectations.iter().all(|e| e.passed)
    }
}

/// Solve the model exactly: value iteration to the default tolerance.
#[must_use]
pub fn solve(loaded: &Loaded) -> (Solution, Evaluation) {
    let mdp = &loaded.mdp;
    let sweeps = Sweeps {
        max_sweeps: loaded.limits.max_sweeps,
        ..Sweeps::default()
    };
    let optimal = plan::value_iteration(mdp, mdp.discount, sweeps);
    let evaluation = plan::evaluate(mdp, mdp.discount, Policy::Deterministic(&optimal.policy));
    (optimal, evaluation)
}

/// What a caller can watch from another thread while [`run_observed`] trains.
#[derive(Debug, Default)]
pub struct Progress {
    /// Learners whose training is over.
    pub learners_done: AtomicUsize,
    /// Episodes finished, over every run of every learner so far.
    pub episodes_done: AtomicU64,
}

impl Progress {
    /// The most episodes a run of `loaded` can train: what `episodes_done` counts up to
    /// when no stop rule ends a run early.
    #[must_use]
    pub fn total_episodes(loaded: &Loaded) -> u64 {
        loaded
            .scenario
            .learners
            .iter()
            .map(|l| l.max_episodes.saturating_mul(u64::from(l.runs.max(1))))
            .fold(0, u64::saturating_add)
    }
}

/// Train every learner, evaluate them and the expectations.
#[must_use]
pub fn run(loaded: &Loaded, file: &str, parallelism: Parallelism) -> RunReport {
    run_observed(loaded, file, parallelism, &Progress::default())
}

/// As [`run`], counting finished episodes and learners in `progress`.
#[must_use]
pub fn run_observed(
    loaded: &Loaded,
    file: &str,
    parallelism: Parallelism,
    progress: &Progress,
) -> RunReport {
    let mdp = &loaded.mdp;
    let (optimal, optimal_evaluation) = solve(loaded);
    let learners = loaded
        .scenario
        .learners
        .iter()
        .map(|learner| {
            let result = learn::train_observed(mdp, learner, parallelism, &progress.episodes_done);
            progress.learners_done.fetch_add(1, Ordering::Relaxed);
            let evaluation =
                plan::evaluate(mdp, mdp.discount, Policy::Deterministic(&result.policy));
            let gap = match (
                optimal_evaluation.expected_return,
                evaluation.expected_return,
            ) {
                (Some(best), Some(got)) => Some(best - got),
                _ => None,
            };
            LearnerReport {
                name: learner.name.clone(),
                algorithm: learner.algorithm.name(),
                result,
                evaluation,
                gap,
            }
        })
        .collect();
    let mut report = RunReport {
        scenario: loaded.scenario.name.clone(),
        file: file.to_owned(),
        optimal,
        optimal_evaluation,
        learners,
        expectations: Vec::new(),
    };
    report.expectations = expect::evaluate_all(loaded, &report);
    report
}
