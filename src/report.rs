//! The data a run produces, and the entry points that produce it: a [`Loaded`] scenario is
//! solved ([`Loaded::solve`]) and trained ([`Loaded::train`], which gives a [`Training`]:
//! the optimum and every trained learner with the exact evaluation of each run's greedy
//! policy and the spread of those figures over runs); [`expect::evaluate`] judges the
//! expectations against it; [`RunReport::new`] puts the two together, once. No formatting
//! happens here; [`crate::render`] turns a [`RunReport`] into text or JSON.
//!
//! ```text
//! load_str / load_path -> Loaded -> (overrides::apply) -> Loaded::train -> Training
//!     -> expect::evaluate -> RunReport { training, expectations } -> render
//! ```
//!
//! The calls a front end makes, in order (the command line makes the same ones):
//!
//! ```
//! use rlscript::{Parallelism, RunReport, SolveOptions, TrainOptions};
//!
//! let source = "grid {\n  S.G\n}\ntiles {\n  S start\n  . floor\n  G goal reward 1\n}\n\
//!               discount 0.9\nlearner q {\n  algorithm q-learning\n  episodes 20\n}\n\
//!               expect optimal value at (0, 0) == 0.9\n";
//! let loaded = rlscript::load_str(source, "corridor.rlgrid", rlscript::Limits::default())
//!     .map_err(|e| e.to_string())?;
//! let optimum = loaded.solve(&SolveOptions::default())?;
//! assert!(optimum.solution.converged);
//! let training = loaded.train(&TrainOptions::new(Parallelism::Serial));
//! let report = RunReport::new(&loaded, training);
//! assert!(report.passed());
//! let source = &loaded.warnings.source;
//! let text = rlscript::run_text(&loaded.scenario, &loaded.mdp, source, &report);
//! assert!(text.contains("1 passed, 0 failed"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! A learner's figures are those of its runs' own greedy policies, never of a policy
//! read from a table averaged over runs (which no run may follow).

use std::sync::atomic::{AtomicU64, AtomicUsize};

use crate::Loaded;
use crate::expect::{self, ExpectationResult};
use crate::learn::TrainResult;
use crate::plan::Evaluation;

mod merge;
mod optimal_action;
mod partial;
mod partition;
mod solve;
mod spread;
mod sweep;
mod train;

pub use merge::{Agreed, MergeError, agree};
pub use optimal_action::{optimal_action_curve, optimal_actions, run_optimal, took_optimal};
pub use partial::{
    PARTIAL_FORMAT, PARTIAL_VERSION, PartialLearner, PartialReport, RunOptions, source_sha256,
};
pub use partition::Partition;
pub use solve::{SolveError, SolveOptions, Solved};
pub use spread::{Figures, Spread, episode_length};
pub use sweep::{INTERIM_EPISODES, SweepLine, SweepTable, tables as sweep_tables};
pub use train::{TrainOptions, Training};

/// One learner after training.
#[derive(Debug, Clone)]
pub struct LearnerReport {
    /// The learner's name in the file.
    pub name: String,
    /// The name of its algorithm (`q-learning`, `sarsa`, ...).
    pub algorithm: &'static str,
    /// Its training: every run's tables, episodes and steps.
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
#[non_exhaustive]
pub enum RunWarning {
    /// Value iteration used its `sweeps` before converging; `by_work`: the state-sweep
    /// budget set the cap, not `--max-sweeps`.
    SweepBudget {
        /// The sweeps it used.
        sweeps: u64,
        /// The state-sweep budget set the cap.
        by_work: bool,
    },
    /// `runs` of the `of` runs of learner `learner` (its index in the report) stopped at
    /// their share of the work budget, `budget` steps for the learner.
    WorkBudget {
        /// The learner's index in the report.
        learner: usize,
        /// Runs that stopped at their share.
        runs: u32,
        /// Runs of the learner.
        of: u32,
        /// The learner's steps of the budget.
        budget: u64,
    },
    /// `hits` of the `episodes` recorded episodes of learner `learner` hit the step cap.
    StepCap {
        /// The learner's index in the report.
        learner: usize,
        /// Episodes that hit the cap.
        hits: u64,
        /// Recorded episodes of the learner.
        episodes: u64,
    },
    /// Value iteration's values underflowed (`plan::Solution::underflow`): a reward is
    /// reachable from some state but worth less than the smallest `f64` there, so its
    /// value is 0 or subnormal and its optimal action undetermined.
    Underflow,
    /// The exact evaluation of the optimum's policy (`None`) or of a learner's greedy
    /// policy did not converge within its work budget: its figures are approximate.
    Evaluation {
        /// The learner's index in the report; `None` for the optimum.
        learner: Option<usize>,
    },
}

/// Everything a run of a scenario file found: its training and the expectations judged
/// against it. Built once, by [`RunReport::new`].
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct RunReport {
    /// The optimum and every trained learner.
    pub training: Training,
    /// One result per expectation of the scenario, in file order.
    pub expectations: Vec<ExpectationResult>,
}

impl RunReport {
    /// Judge the expectations of `loaded` against its `training`.
    #[must_use]
    pub fn new(loaded: &Loaded, training: Training) -> RunReport {
        let expectations = expect::evaluate(loaded, &training);
        RunReport {
            training,
            expectations,
        }
    }

    /// True when every expectation holds.
    #[must_use]
    pub fn passed(&self) -> bool {
        self.expectations.iter().all(|e| e.passed)
    }
}

impl Loaded {
    /// Train every learner and judge the expectations: [`Loaded::train`], then
    /// [`RunReport::new`].
    #[must_use]
    pub fn run(&self, options: &TrainOptions) -> RunReport {
        RunReport::new(self, self.train(options))
    }
}

/// What a caller can watch from another thread while [`Loaded::train`] trains.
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
