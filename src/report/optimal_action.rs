//! How often a learner's first action of an episode was an optimal one: Sutton & Barto's
//! "% optimal action" (Figure 2.2, lower plot). The optimal actions are the optimum's, per
//! state, or, when the model draws its rewards' means per run (the ten-armed testbed), each
//! run's own problem's ([`crate::learn::RunResult::optimal`]): [`run_optimal`] chooses. The
//! expectation `optimal action rate over WINDOW` and the chart `optimal-action.svg` both
//! read them from here.

use super::Training;
use crate::learn::{Episode, RunResult, TrainResult, best_actions};
use crate::model::Mdp;

/// Per state, a mask of the optimum's best actions (bit `a` for action `a`).
#[must_use]
pub fn optimal_actions(mdp: &Mdp, training: &Training) -> Vec<u16> {
    let n = mdp.n_actions;
    let unbounded = training.optimal.unbounded.as_ref();
    (0..mdp.n_states)
        .map(|s| match unbounded.filter(|u| u.states[s]) {
            // Where the return is unbounded, the optimal actions are those that keep
            // collecting, not the (infinite) maxima of Q.
            Some(u) => (0..n)
                .filter(|&a| mdp.is_allowed(s, a) && u.is_optimal(s, a))
                .fold(0u16, |mask, a| mask | (1 << a)),
            None => best_actions(&training.optimal.q[s * n..(s + 1) * n], mdp.allowed[s]),
        })
        .collect()
}

/// The optimal actions a run's episodes are scored against: its own problem's when it had
/// one, else `best`, the optimum's ([`optimal_actions`]).
#[must_use]
pub fn run_optimal<'a>(best: &'a [u16], run: &'a RunResult) -> &'a [u16] {
    if run.optimal.is_empty() {
        best
    } else {
        &run.optimal
    }
}

/// Whether the episode's first action was one of the optimal actions of its start state
/// (`false` when it took none of its own).
#[must_use]
pub fn took_optimal(best: &[u16], e: &Episode) -> bool {
    let mask = best.get(e.start as usize).copied().unwrap_or(0);
    e.first != Episode::NO_ACTION && u32::from(e.first) < 16 && mask & (1 << e.first) != 0
}

/// Per episode, the fraction of the runs that have it whose first action was optimal (for
/// its run: [`run_optimal`]);
/// `None` when the learner chose no action of its own (a predicting learner follows its
/// policy) or ran no episode.
#[must_use]
pub fn optimal_action_curve(best: &[u16], result: &TrainResult) -> Option<Vec<f64>> {
    let runs = &result.runs;
    let chose = runs
        .iter()
        .flat_map(|r| &r.episodes)
        .any(|e| e.first != Episode::NO_ACTION);
    if !chose {
        return None;
    }
    let longest = runs.iter().map(|r| r.episodes.len()).max().unwrap_or(0);
    let curve = (0..longest)
        .map(|i| {
            let (mut n, mut optimal) = (0u32, 0u32);
            for r in runs {
                if let Some(e) = r.episodes.get(i) {
                    n += 1;
                    optimal += u32::from(took_optimal(run_optimal(best, r), e));
                }
            }
            // Every index below the longest run's length is some run's episode: n ≥ 1.
            f64::from(optimal) / f64::from(n.max(1))
        })
        .collect();
    Some(curve)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expect::Observed;
    use crate::learn::Parallelism;
    use crate::report::TrainOptions;

    /// Three arms, the best `high`; `explore` pulls at random, `greedy` only at first.
    const BANDIT: &str = "states {
  bandit start
  bandit low -> done reward 0
  bandit mid -> done reward 0.5
  bandit high -> done reward 1
  done terminal
}
learner explore {
  algorithm q-learning
  exploration epsilon-greedy 1
  step size 1/N
  episodes 40
  runs 400
}
learner greedy {
  algorithm q-learning
  exploration epsilon-greedy 0.2
  step size 1/N
  episodes 40
  runs 25
}
expect explore optimal action rate over episodes 1..40 > 0
expect greedy optimal action rate over episodes 11..30 > 0
";

    fn mean(xs: &[f64]) -> f64 {
        xs.iter().sum::<f64>() / xs.len() as f64
    }

    #[test]
    fn the_curve_counts_runs_whose_first_action_was_optimal_as_the_expectation_does() {
        let loaded = crate::load_str(BANDIT, "bandit.rlgrid", crate::Limits::default())
            .unwrap_or_else(|e| panic!("{e:?}"));
        let report = loaded.run(&TrainOptions::new(Parallelism::Serial));
        let best = optimal_actions(&loaded.mdp, &report.training);
        // Actions in file order: `high` is the third.
        assert_eq!(best[0], 0b100);
        let curves: Vec<Vec<f64>> = report
            .training
            .learners
            .iter()
            .map(|l| optimal_action_curve(&best, &l.result).expect("both learners choose"))
            .collect();
        assert_eq!((curves[0].len(), curves[1].len()), (40, 40));
        // Each point is a count of runs over the runs: k / 400 and k / 25.
        for (curve, runs) in curves.iter().zip([400.0, 25.0]) {
            for &p in curve {
                assert!((p * runs - (p * runs).round()).abs() < 1e-9, "{p}");
            }
        }
        // Uniform pulls find the best of three arms a third of the time (400 x 40 pulls:
        // sd 0.0037, so 0.30..0.37 fails by chance with probability below 1e-12).
        let explore = mean(&curves[0]);
        assert!((0.30..0.37).contains(&explore), "{explore}");
        // The expectations average each run's rate over the window: with every run
        // having every episode, that is the curve's mean over the window.
        let observed = |i: usize| match report.expectations[i].observed {
            Observed::Number(x) => x,
            ref other => panic!("{other:?}"),
        };
        assert!((observed(0) - explore).abs() < 1e-12);
        assert!((observed(1) - mean(&curves[1][10..30])).abs() < 1e-12);
        // Learning shows: ε 0.2 with sample averages ends mostly on `high`.
        assert!(mean(&curves[1][30..]) > 0.7, "{:?}", &curves[1][30..]);
    }
}
