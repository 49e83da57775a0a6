//! The data a run produces: the optimum, every trained learner with the exact evaluation
//! of each run's greedy policy and the spread of those figures over runs, and the
//! expectations' results. No formatting happens here; [`crate::render`] turns a
//! [`RunReport`] into text or JSON.
//!
//! A learner's figures are those of its runs' own greedy policies, never of a policy
//! read from a table averaged over runs (which no run may follow).

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use crate::Loaded;
use crate::expect::{self, ExpectationResult};
use crate::learn::{self, Parallelism, TrainResult};
use crate::parallel::Runner;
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
    /// Recorded episodes cut at the safety cap ([`crate::limits::SAFETY_CAP`] steps, only
    /// without an `episode limit`): episodes that may never have reached a terminal.
    pub step_cap_hits: u64,
}

/// The exact evaluation of one run's greedy policy on the model, with the scenario's
/// discount.
#[derive(Debug, Clone)]
pub struct RunEvaluation {
    /// Its figures from the start distribution; `values` (per state) is not kept.
    pub evaluation: Evaluation,
    /// The optimum's expected return minus the policy's (both as the model runs an
    /// episode, [`Evaluation::return_in_episode`]); `None` when either is undefined.
    pub gap: Option<f64>,
}

/// What the figures of a run must be read with: work that a limit cut short, or episodes
/// that never ended. Rendered as warnings ([`crate::render::warnings`]) on stderr and in
/// the JSON.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunWarning {
    /// Value iteration used its `sweeps` before converging; `by_work`: the state-sweep
    /// budget set the cap, not `--max-sweeps`.
    SweepBudget { sweeps: u64, by_work: bool },
    /// `runs` of the `of` runs of learner `learner` (its index in the report) stopped at
    /// their share of the work budget, `budget` steps for the learner.
    WorkBudget {
        learner: usize,
        runs: u32,
        of: u32,
        budget: u64,
    },
    /// `hits` of the `episodes` recorded episodes of learner `learner` hit the step cap.
    StepCap {
        learner: usize,
        hits: u64,
        episodes: u64,
    },
    /// The exact evaluation of the optimum's policy (`None`) or of a learner's greedy
    /// policy did not converge within its work budget: its figures are approximate.
    Evaluation { learner: Option<usize> },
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
    /// In order: the solve's, then each learner's.
    pub warnings: Vec<RunWarning>,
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
        max_sweeps: loaded.limits.sweep_cap(mdp.n_states),
        ..Sweeps::default()
    };
    let optimal = plan::value_iteration(mdp, mdp.discount, sweeps);
    let evaluation = evaluate(loaded, &optimal.policy);
    (optimal, evaluation)
}

/// The exact evaluation of a policy within the work budget of `loaded`'s limits.
fn evaluate(loaded: &Loaded, policy: &[Option<usize>]) -> Evaluation {
    let mdp = &loaded.mdp;
    let work = loaded.limits.max_state_sweeps;
    plan::evaluate_within(mdp, mdp.discount, Policy::Deterministic(policy), work)
}

/// The warning for a solve that ran out of sweeps before converging (not one that
/// diverged: more sweeps would not help it).
#[must_use]
pub fn sweep_warning(loaded: &Loaded, solution: &Solution) -> Option<RunWarning> {
    let n = loaded.mdp.n_states;
    let cap = loaded.limits.sweep_cap(n);
    (!solution.converged && !solution.diverged && solution.iterations >= cap).then_some(
        RunWarning::SweepBudget {
            sweeps: solution.iterations,
            by_work: loaded.limits.sweeps_capped_by_work(n),
        },
    )
}

/// The warnings about learner `index` after training: runs stopped by the work budget,
/// episodes that hit the step cap.
fn learner_warnings(index: usize, result: &TrainResult, budget: u64, hits: u64) -> Vec<RunWarning> {
    let mut out = Vec::new();
    let stopped = result
        .runs
        .iter()
        .filter(|r| r.stop == learn::StopReason::WorkBudget)
        .count();
    if stopped > 0 {
        out.push(RunWarning::WorkBudget {
            learner: index,
            runs: u32::try_from(stopped).unwrap_or(u32::MAX),
            of: u32::try_from(result.runs.len()).unwrap_or(u32::MAX),
            budget,
        });
    }
    if hits > 0 {
        let episodes = result.runs.iter().map(|r| r.episodes.len() as u64).sum();
        out.push(RunWarning::StepCap {
            learner: index,
            hits,
            episodes,
        });
    }
    out
}

/// Recorded episodes cut at the safety cap: only possible without an episode limit.
fn step_cap_hits(mdp: &crate::model::Mdp, result: &TrainResult) -> u64 {
    if mdp.episode_limit.is_some() {
        return 0;
    }
    let hits = result.runs.iter().flat_map(|r| &r.episodes);
    hits.filter(|e| e.truncated).count() as u64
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
    let mut warnings: Vec<RunWarning> = sweep_warning(loaded, &optimal).into_iter().collect();
    if !optimal_evaluation.converged {
        warnings.push(RunWarning::Evaluation { learner: None });
    }
    // The learners share the step budget in file order: each gets what the ones before it
    // left, which the seeds fix, so the split does not depend on the threads.
    let mut steps_left = loaded.limits.max_steps;
    let learners = loaded
        .scenario
        .learners
        .iter()
        .enumerate()
        .map(|(index, learner)| {
            let budget = steps_left;
            let result =
                learn::train_within(mdp, learner, parallelism, &progress.episodes_done, budget);
            steps_left = steps_left.saturating_sub(result.total_steps);
            let step_cap_hits = step_cap_hits(mdp, &result);
            warnings.extend(learner_warnings(index, &result, budget, step_cap_hits));
            progress.learners_done.fetch_add(1, Ordering::Relaxed);
            let runs = evaluate_runs(loaded, &result, &optimal_evaluation, parallelism);
            if runs.iter().any(|r| !r.evaluation.converged) {
                warnings.push(RunWarning::Evaluation {
                    learner: Some(index),
                });
            }
            LearnerReport {
                name: learner.name.clone(),
                algorithm: learner.algorithm.name(),
                figures: Figures::of(&runs),
                result,
                runs,
                step_cap_hits,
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
        warnings,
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
        let evaluation = evaluate(loaded, policy);
        let gap = match (optimal.return_in_episode(), evaluation.return_in_episode()) {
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
    let evaluated = Runner::new(parallelism).map(0..leaders.len(), |k| one(&leaders[k]));
    class
        .iter()
        .map(|&c| evaluated[c as usize].clone())
        .collect()
}
