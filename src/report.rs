//! The data a run produces: the optimum, every trained learner with the exact evaluation
//! of each run's greedy policy and the spread of those figures over runs, and the
//! expectations' results. No formatting happens here; [`crate::render`] turns a
//! [`RunReport`] into text or JSON.
//!
//! A learner's figures are those of its runs' own greedy policies, never of a policy
//! read from a table averaged over runs (which no run may follow).

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::Loaded;
use crate::expect::{self, ExpectationResult, episode_return};
use crate::learn::{self, Parallelism, TrainResult};
use crate::plan::{self, Evaluation, Policy, Solution, Sweeps};

mod spread;

pub use spread::{Figures, Spread, episode_length};

/// One learner after training.
#[derive(Debug, Clone)]
pub struct LearnerReport {
    pub name: String,
    pub algorithm: &'static str,
    pub result: TrainResult,
    /// Per run, in run order: the exact evaluation of its greedy policy.
    pub runs: Vec<RunEvaluation>,
    /// The runs' figures: mean, spread and extremes.
    pub figures: Figures,
}

/// The exact evaluation of one run's greedy policy on the model, with the scenario's
/// discount.
#[derive(Debug, Clone)]
pub struct RunEvaluation {
    /// Its figures from the start distribution; `values` (per state) is not kept.
    pub evaluation: Evaluation,
    /// The optimum's expected return minus the policy's (both as the model runs an
    /// episode, [`episode_return`]); `None` when either is undefined.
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
            let runs = evaluate_runs(loaded, &result, &optimal_evaluation, parallelism);
            LearnerReport {
                name: learner.name.clone(),
                algorithm: learner.algorithm.name(),
                figures: Figures::of(&runs),
                result,
                runs,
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

/// The evaluation of every run's greedy policy: each distinct policy is evaluated once.
fn evaluate_runs(
    loaded: &Loaded,
    result: &TrainResult,
    optimal: &Evaluation,
    parallelism: Parallelism,
) -> Vec<RunEvaluation> {
    let mdp = &loaded.mdp;
    let class = &result.majority.class;
    // The first run of each policy class, in class order.
    let mut leaders = Vec::new();
    for (run, &c) in class.iter().enumerate() {
        if c as usize == leaders.len() {
            leaders.push(run);
        }
    }
    let one = |&run: &usize| {
        let policy = &result.runs[run].policy;
        let evaluation = plan::evaluate(mdp, mdp.discount, Policy::Deterministic(policy));
        let gap = match (episode_return(optimal), episode_return(&evaluation)) {
            (Some(best), Some(got)) => Some(best - got),
            _ => None,
        };
        RunEvaluation {
            evaluation: Evaluation {
                values: Vec::new(),
                ..evaluation
            },
            gap,
        }
    };
    let evaluated: Vec<RunEvaluation> = match parallelism {
        Parallelism::Serial => leaders.iter().map(one).collect(),
        _ => leaders.par_iter().map(one).collect(),
    };
    class
        .iter()
        .map(|&c| evaluated[c as usize].clone())
        .collect()
}
