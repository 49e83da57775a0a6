//! Rewards whose mean each run draws once: the ten-armed testbed's q*(a) ~ N(0, 1), a new
//! problem per run (Sutton & Barto, section 2.3).
//!
//! The compiled model is the average problem: a drawn reward `normal(drawn R, sd)` pays
//! `R`'s mean, in a distribution of its own. Run `i` of a learner with seed `s` steps in
//! [`Mdp::problem`]`(s, i)`, the model with every drawn mean replaced by a draw from its
//! `R`, in the order of [`Mdp::draws`] (outcome order), from [`Rng::problem`]: a stream of
//! its own, apart from the run's learning stream, so a model without draws trains exactly
//! as before and learners with the same seed see the same problems.

use super::Mdp;
use crate::rng::Rng;
use crate::scenario::Reward;

/// A reward whose mean each run draws.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    /// The outcome paying it: its index in [`Mdp::outcomes`].
    pub outcome: usize,
    /// Its normal in [`Mdp::reward_dists`], used by no other outcome.
    pub dist: u32,
    /// The normal's standard deviation.
    pub sd: f64,
    /// What its mean is drawn from.
    pub from: Reward,
}

impl Mdp {
    /// Run `replicate`'s problem for a learner of seed `seed`: this model with its drawn
    /// means drawn (and no draws left); `None` when it draws nothing, so the run steps in
    /// this model itself without a copy.
    #[must_use]
    pub fn problem(&self, seed: u64, replicate: u32) -> Option<Mdp> {
        if self.draws.is_empty() {
            return None;
        }
        let mut rng = Rng::problem(seed, replicate);
        let mut mdp = self.clone();
        mdp.draws = Vec::new();
        for d in &self.draws {
            let mean = draw(&d.from, &mut rng);
            if let Some(slot) = mdp.reward_dists.get_mut(d.dist as usize) {
                *slot = Reward::Normal { mean, sd: d.sd };
            }
            let outcome = mdp.outcomes.list(d.outcome..d.outcome + 1).first();
            if let Some(mut o) = outcome {
                o.reward = mean;
                mdp.outcomes.set(d.outcome, o);
            }
        }
        Some(mdp)
    }
}

/// One draw from `r`: a normal by Box–Muller from two uniforms, a choice by one uniform,
/// as a run samples its rewards.
fn draw(r: &Reward, rng: &mut Rng) -> f64 {
    match r {
        Reward::Constant(v) => *v,
        Reward::Normal { mean, sd } => rng.normal(*mean, *sd),
        Reward::Choice(items) => {
            let mut u = rng.uniform();
            for &(value, p) in items {
                u -= p;
                if u < 0.0 {
                    return value;
                }
            }
            items.last().map_or(0.0, |&(value, _)| value)
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::learn::{Parallelism, RunResult, train_with};
    use crate::rng::Rng;
    use crate::scenario::Learner;
    use crate::{Limits, Loaded};

    /// A two-armed bandit, its arms' rewards written as `left` and `right`.
    fn bandit(left: &str, right: &str) -> Loaded {
        let source = format!(
            "states {{
  bandit start
  bandit left -> done reward {left}
  bandit right -> done reward {right}
  done terminal
}}
learner q {{
  algorithm q-learning
  exploration epsilon-greedy 0.1
  step size 1/N
  episodes 50
  runs 8
}}
"
        );
        crate::load_str(&source, "bandit.rlgrid", Limits::default())
            .unwrap_or_else(|e| panic!("{e:?}"))
    }

    /// The rewards of the outcomes of a model, in order.
    fn rewards(mdp: &super::Mdp) -> Vec<f64> {
        mdp.outcomes.iter().map(|o| o.reward).collect()
    }

    #[test]
    fn a_run_draws_its_problem_from_its_own_stream_in_outcome_order() {
        let loaded = bandit(
            "normal(drawn normal(0, 1), 1)",
            "normal(drawn normal(5, 2), 1)",
        );
        let mdp = &loaded.mdp;
        // The model is the average problem; its two draws are in outcome order.
        assert_eq!(rewards(mdp), vec![0.0, 5.0]);
        assert_eq!(mdp.draws.len(), 2);
        let problem = mdp.problem(7, 3).expect("the model draws");
        let mut rng = Rng::problem(7, 3);
        let expected = vec![rng.normal(0.0, 1.0), rng.normal(5.0, 2.0)];
        assert_eq!(rewards(&problem), expected);
        assert!(problem.draws.is_empty());
        // The normal a run samples its pulls from is about the drawn mean.
        let dist = &problem.reward_dists[mdp.draws[1].dist as usize];
        assert_eq!(
            *dist,
            crate::scenario::Reward::Normal {
                mean: expected[1],
                sd: 1.0
            }
        );
        // Deterministic, and another run or seed is another problem.
        assert_eq!(mdp.problem(7, 3), Some(problem.clone()));
        assert_ne!(rewards(&mdp.problem(7, 4).unwrap()), expected);
        assert_ne!(rewards(&mdp.problem(8, 3).unwrap()), expected);
        // Not the learning stream of that run.
        let mut learning = Rng::replicate(7, 3);
        assert_ne!(learning.normal(0.0, 1.0), expected[0]);
    }

    #[test]
    fn a_model_without_draws_is_not_copied() {
        let loaded = bandit("normal(0, 1)", "1");
        assert!(loaded.mdp.draws.is_empty());
        assert_eq!(loaded.mdp.problem(0, 0), None);
    }

    #[test]
    fn drawing_a_problem_leaves_the_learning_stream_as_it_was() {
        let drawn = bandit(
            "normal(drawn choice(0.5 with 1), 1)",
            "normal(drawn normal(0.5, 0.5), 1)",
        );
        let learner = &drawn.scenario.learners[0];
        let result = train_with(&drawn.mdp, learner, Parallelism::Serial);
        let mut bests = Vec::new();
        for (i, run) in result.runs.iter().enumerate() {
            let replicate = u32::try_from(i).expect("8 runs");
            // The run's problem has no draws: trained as a file that writes its means, its
            // replicate `i` steps with the learning stream alone.
            let problem = drawn.mdp.problem(learner.seed, replicate).expect("draws");
            let alone = run_alone(&problem, learner, replicate);
            assert_eq!(run.episodes, alone.episodes, "run {i}");
            assert!(alone.optimal.is_empty());
            // Its optimal action is its own problem's best arm.
            let right = rewards(&problem)[1];
            let best = if right > 0.5 { 0b10 } else { 0b01 };
            assert_eq!(run.optimal, vec![best, 0], "run {i}");
            bests.push(best);
        }
        // Both arms are some run's best: the runs were scored against their own problems.
        assert!(bests.contains(&0b01) && bests.contains(&0b10), "{bests:?}");
    }

    #[test]
    fn the_problems_do_not_depend_on_the_threads() {
        let loaded = bandit(
            "normal(drawn normal(0, 1), 1)",
            "normal(drawn choice(-1 with 0.5, 1 with 0.5), 1)",
        );
        let learner = &loaded.scenario.learners[0];
        let serial = train_with(&loaded.mdp, learner, Parallelism::Serial);
        let threads = train_with(&loaded.mdp, learner, Parallelism::Threads(3));
        assert_eq!(serial.runs, threads.runs);
        assert!(serial.runs.iter().all(|r| r.optimal.len() == 2));
    }

    #[test]
    fn a_predicting_run_is_scored_against_its_own_problem() {
        let source = "states {
  A start
  A go -> end reward normal(drawn normal(0, 3), 0.001)
  end terminal
}
learner td {
  algorithm td
  predict random
  step size 1
  episodes 3
  runs 4
}
";
        let loaded = crate::load_str(source, "p.rlgrid", Limits::default())
            .unwrap_or_else(|e| panic!("{e:?}"));
        let learner = &loaded.scenario.learners[0];
        let result = train_with(&loaded.mdp, learner, Parallelism::Serial);
        let prediction = result.prediction.expect("a predicting learner");
        // TD(0) with step size 1 learns V(A) = its one pull's reward after the first
        // episode: its own problem's mean to within the pull's sd 0.001, nowhere near the
        // average problem's 0 (its means are drawn with sd 3).
        for (i, (run, errors)) in result.runs.iter().zip(&prediction.run_errors).enumerate() {
            let replicate = u32::try_from(i).expect("4 runs");
            let problem = loaded.mdp.problem(learner.seed, replicate).expect("draws");
            let own = rewards(&problem)[0];
            assert!(own.abs() > 0.01, "{own}");
            assert!(
                (run.v[0] - own).abs() < 0.01,
                "run {i}: {} for {own}",
                run.v[0]
            );
            assert!(errors.iter().all(|&e| e < 0.01), "{errors:?}");
        }
        assert_eq!(prediction.truth[0], Some(0.0));
    }

    /// Replicate `replicate` of `learner` on `mdp`.
    fn run_alone(mdp: &super::Mdp, learner: &Learner, replicate: u32) -> RunResult {
        let runs = Learner {
            runs: replicate + 1,
            ..learner.clone()
        };
        let result = train_with(mdp, &runs, Parallelism::Serial);
        result.runs[replicate as usize].clone()
    }
}
