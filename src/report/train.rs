//! Training every learner of a [`Loaded`] scenario: the optimum first ([`Loaded::solve`]),
//! then each learner in file order within its share of the step budget, and the exact
//! evaluation of each run's greedy policy. Gives a [`Training`]; the expectations are
//! judged afterwards ([`crate::expect::evaluate`]). Prints nothing.

use std::sync::atomic::Ordering;

use crate::Loaded;
use crate::learn::{self, Parallelism, TrainResult};
use crate::parallel::Runner;
use crate::plan::{self, Evaluation, Policy, Solution};

use super::{Figures, LearnerReport, Progress, RunEvaluation, RunWarning};

/// How to train: on which threads, and what to count for a watcher.
#[derive(Debug, Clone, Copy, Default)]
#[non_exhaustive]
pub struct TrainOptions<'a> {
    /// How replicates are spread over threads; the result is the same for all.
    pub parallelism: Parallelism,
    /// Counters to update as training goes, for a progress bar on another thread.
    pub progress: Option<&'a Progress>,
}

impl TrainOptions<'_> {
    /// Training on these threads, watched by no one.
    #[must_use]
    pub fn new(parallelism: Parallelism) -> Self {
        TrainOptions {
            parallelism,
            progress: None,
        }
    }
}

/// What training a scenario found: the optimum and every trained learner. No expectation
/// has been judged yet ([`super::RunReport::new`] does that).
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct Training {
    /// The scenario's name.
    pub scenario: String,
    /// The file as it was named when loaded (never made absolute).
    pub file: String,
    /// Value iteration on the model with the scenario's discount.
    pub optimal: Solution,
    /// The exact evaluation of the optimum's greedy policy from the start distribution.
    pub optimal_evaluation: Evaluation,
    /// Every learner, in file order.
    pub learners: Vec<LearnerReport>,
    /// In order: the solve's, then each learner's.
    pub warnings: Vec<RunWarning>,
}

impl Loaded {
    /// Solve the model, then train and evaluate every learner.
    #[must_use]
    pub fn train(&self, options: &TrainOptions) -> Training {
        let parallelism = options.parallelism;
        let unwatched = Progress::default();
        let progress = options.progress.unwrap_or(&unwatched);
        let optimum = self.optimum();
        let mut warnings = optimum.warnings;
        // The learners share the step budget in file order: each gets what the ones before it
        // left, which the seeds fix, so the split does not depend on the threads.
        let mut steps_left = self.limits.max_steps;
        let learners = (0..self.scenario.learners.len())
            .map(|index| {
                let budget = steps_left;
                let result = self.train_learner(index, parallelism, progress, budget);
                steps_left = steps_left.saturating_sub(result.total_steps);
                progress.learners_done.fetch_add(1, Ordering::Relaxed);
                let evaluation = &optimum.evaluation;
                self.learner_report(
                    index,
                    result,
                    budget,
                    evaluation,
                    parallelism,
                    &mut warnings,
                )
            })
            .collect();
        Training {
            scenario: self.scenario.name.clone(),
            file: self.warnings.file_name.clone(),
            optimal: optimum.solution,
            optimal_evaluation: optimum.evaluation,
            learners,
            warnings,
        }
    }

    /// Train learner `index` within `budget` steps (what the learners before it left),
    /// counting its episodes on in `progress` (one counter for the whole run, so that a
    /// watcher sees it rise to the total of every learner's).
    pub(super) fn train_learner(
        &self,
        index: usize,
        parallelism: Parallelism,
        progress: &Progress,
        budget: u64,
    ) -> TrainResult {
        let learner = &self.scenario.learners[index];
        learn::train_within(
            &self.mdp,
            learner,
            parallelism,
            &progress.episodes_done,
            budget,
        )
    }

    /// The report of learner `index` trained within `budget` steps: the exact evaluation
    /// of its runs' policies against the optimum's `optimal`, their figures; its warnings
    /// are added to `warnings`. `merge` builds a report from partial ones with it too, so
    /// that both give the same bits.
    pub(super) fn learner_report(
        &self,
        index: usize,
        result: TrainResult,
        budget: u64,
        optimal: &Evaluation,
        parallelism: Parallelism,
        warnings: &mut Vec<RunWarning>,
    ) -> LearnerReport {
        let learner = &self.scenario.learners[index];
        let step_cap_hits = step_cap_hits(&self.mdp, &result);
        warnings.extend(learner_warnings(index, &result, budget, step_cap_hits));
        let runs = if self.mdp.draws.is_empty() {
            evaluate_runs(self, &result, optimal, parallelism)
        } else {
            evaluate_in_own_problems(self, learner, &result, parallelism)
        };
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
    }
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

/// The evaluation of every run's greedy policy (a predicting learner's: its target
/// policy): each distinct policy is evaluated once (all runs step in the model itself).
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
    let mdp = &loaded.mdp;
    let work = loaded.limits.max_state_sweeps;
    let one = |&run: &usize| evaluate_run(mdp, result, run, optimal, work);
    let evaluated = Runner::new(parallelism).map(0..leaders.len(), |k| one(&leaders[k]));
    class
        .iter()
        .map(|&c| evaluated[c as usize].clone())
        .collect()
}

/// Run `run`'s greedy policy (a predicting learner's: its target policy, whatever its
/// values say) evaluated in `mdp`, and its gap to `optimal`.
fn evaluate_run(
    mdp: &crate::model::Mdp,
    result: &TrainResult,
    run: usize,
    optimal: &Evaluation,
    work: u64,
) -> RunEvaluation {
    let policy = match &result.prediction {
        Some(p) => Policy::Stochastic(&p.policy),
        None => Policy::Deterministic(&result.runs[run].policy),
    };
    let evaluation = plan::evaluate_within(mdp, mdp.discount, policy, work);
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
}

/// With a new problem per run ([`crate::model::Mdp::problem`]): every run's greedy
/// policy (or target policy) evaluated in its own problem, its gap against that problem's
/// optimum. A drawn model is a `states` block, small: each run's problem is solved.
fn evaluate_in_own_problems(
    loaded: &Loaded,
    learner: &crate::scenario::Learner,
    result: &TrainResult,
    parallelism: Parallelism,
) -> Vec<RunEvaluation> {
    let work = loaded.limits.max_state_sweeps;
    let sweeps = plan::Sweeps {
        max_sweeps: loaded.limits.sweep_cap(loaded.mdp.n_states),
        ..plan::Sweeps::default()
    };
    let one = |run: usize| {
        // Run indices are replicate indices, which are `u32`.
        let replicate = u32::try_from(run).unwrap_or(u32::MAX);
        let problem = loaded.mdp.problem(learner.seed, replicate);
        let mdp = problem.as_ref().unwrap_or(&loaded.mdp);
        let best = plan::value_iteration(mdp, mdp.discount, sweeps);
        let optimal =
            plan::evaluate_within(mdp, mdp.discount, Policy::Deterministic(&best.policy), work);
        evaluate_run(mdp, result, run, &optimal, work)
    };
    Runner::new(parallelism).map(0..result.runs.len(), one)
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::Ordering;

    use super::{Progress, TrainOptions};
    use crate::learn::Parallelism;

    /// One counter for the run: it ends at every learner's episodes, not at the last one's
    /// (the playground's progress bar and the CLI's read it).
    #[test]
    fn the_progress_counts_every_learner_s_episodes_in_one_counter() {
        let source = "grid {\n  S.G\n}\ntiles {\n  S start\n  . floor\n  G goal\n}\nlearner a {\n  algorithm q-learning\n  episodes 7\n  runs 2\n}\nlearner b {\n  algorithm sarsa\n  episodes 5\n  runs 3\n}\n";
        let loaded = crate::load_str(source, "two.rlgrid", crate::Limits::default())
            .unwrap_or_else(|e| panic!("{e:?}"));
        let progress = Progress::default();
        let options = TrainOptions {
            parallelism: Parallelism::Serial,
            progress: Some(&progress),
        };
        let _ = loaded.train(&options);
        assert_eq!(Progress::total_episodes(&loaded), 7 * 2 + 5 * 3);
        assert_eq!(progress.episodes_done.load(Ordering::Relaxed), 29);
        assert_eq!(progress.learners_done.load(Ordering::Relaxed), 2);
    }

    /// With a new problem per run, a run's greedy policy is worth, in its own problem, the
    /// mean of the arm it pulls, and its gap is to that problem's best arm: not the
    /// average problem's 0 (every arm's mean is drawn about 0).
    #[test]
    fn each_run_s_greedy_policy_is_evaluated_in_its_own_problem() {
        let source = "states {\n  bandit start\n  bandit a -> done reward normal(drawn normal(0, 1), 1)\n  bandit b -> done reward normal(drawn normal(0, 1), 1)\n  bandit c -> done reward normal(drawn normal(0, 1), 1)\n  done terminal\n}\nlearner q {\n  algorithm q-learning\n  exploration epsilon-greedy 0.1\n  step size 1/N\n  episodes 30\n  runs 6\n  seed 4\n}\n";
        let loaded = crate::load_str(source, "bandit.rlgrid", crate::Limits::default())
            .unwrap_or_else(|e| panic!("{e:?}"));
        let training = loaded.train(&TrainOptions::new(Parallelism::Serial));
        let report = &training.learners[0];
        assert_eq!(report.runs.len(), 6);
        let mut gaps = 0.0;
        for (i, (run, evaluated)) in report.result.runs.iter().zip(&report.runs).enumerate() {
            let problem = loaded.mdp.problem(4, i as u32).expect("the file draws");
            let mean = |a: usize| problem.outcomes(0, a).first().map(|o| o.reward);
            let arm = run.policy[0].expect("the bandit state has a greedy arm");
            let best = (0..3).filter_map(mean).fold(f64::NEG_INFINITY, f64::max);
            let got = evaluated.evaluation.expected_return.expect("a bandit ends");
            assert_eq!(Some(got), mean(arm), "run {i}");
            let gap = evaluated.gap.expect("defined");
            assert!((gap - (best - got)).abs() < 1e-12, "run {i}: {gap}");
            gaps += gap;
        }
        // The average problem's arms all pay 0: there every gap would be 0.
        assert!(gaps > 0.0, "no run pulls a worse arm than its best: {gaps}");
    }
}
