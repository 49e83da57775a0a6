//! Stepping a compiled [`Mdp`] one transition at a time, with uniforms the caller draws.
//!
//! For front ends that own their random generator, such as the Python package's
//! Gymnasium environment (which draws from its `np_random` so that `reset(seed=s)`
//! reproduces an episode). Takes a model, a state, an action and uniforms in [0, 1);
//! gives the transition. The rules are the training loop's (`learn::run`): the start
//! state and the outcome are each found by one uniform against the cumulative
//! probabilities, and a stochastic reward is drawn from its distribution (normal: two
//! more uniforms, Box–Muller as in [`crate::rng`]; choice: one).
//!
//! What training never asks and a Gymnasium user may: an action that is not allowed
//! where the agent is (a CS188 exit off an exit cell) is a no-op, the agent stays with
//! reward 0; in a state that allows no action at all (a goal, a hole, a dead end) it
//! reports the episode as over again.

use crate::model::{Mdp, Outcome};
use crate::scenario::Reward;

/// One sampled transition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition {
    pub next: usize,
    pub reward: f64,
    /// The probability of this outcome of `(s, a)` (outcomes to the same place merged).
    pub prob: f64,
    /// The episode is over: the outcome terminated, or `next` allows no action.
    pub terminated: bool,
    /// The transition reached a goal.
    pub success: bool,
}

/// The start state that the uniform `u` picks from `mdp.initial` (0 when it is empty).
#[must_use]
pub fn start(mdp: &Mdp, u: f64) -> usize {
    // The first start whose cumulative probability passes `u`, as the training loop
    // picks it; the last one when rounding leaves `u` past them all.
    let mut cum = 0.0;
    mdp.initial
        .iter()
        .find(|&&(_, p)| {
            cum += p;
            u < cum
        })
        .or(mdp.initial.last())
        .map_or(0, |&(s, _)| s)
}

/// The probability that an episode starts in each state.
#[must_use]
pub fn start_distribution(mdp: &Mdp) -> Vec<f64> {
    let mut probs = vec![0.0; mdp.n_states];
    for &(s, p) in &mdp.initial {
        probs[s] += p;
    }
    probs
}

/// Take action `a` in state `s`: the outcome that `u` picks, its reward drawn with
/// `draw` when it is stochastic (see the module doc for disallowed actions).
#[must_use]
pub fn step(mdp: &Mdp, s: usize, a: usize, u: f64, draw: impl FnMut() -> f64) -> Transition {
    let Some(o) = outcome(mdp, s, a, u) else {
        return Transition {
            next: s,
            reward: 0.0,
            prob: 1.0,
            terminated: mdp.allowed[s] == 0,
            success: false,
        };
    };
    let next = o.next as usize;
    Transition {
        next,
        reward: reward(mdp, &o, draw),
        prob: o.prob,
        terminated: o.terminated || mdp.allowed[next] == 0,
        success: o.success,
    }
}

/// The outcome of `(s, a)` that the uniform `u` picks: the first whose cumulative
/// probability `cum` passes `u`, as the training loop picks it; `None` when `a` is not
/// allowed in `s` (or is no action at all).
#[must_use]
pub fn outcome(mdp: &Mdp, s: usize, a: usize, u: f64) -> Option<Outcome> {
    if a >= mdp.n_actions {
        return None;
    }
    mdp.outcomes(s, a).pick(u)
}

/// The reward of outcome `o`: its constant, or a draw from its distribution.
fn reward(mdp: &Mdp, o: &Outcome, mut draw: impl FnMut() -> f64) -> f64 {
    match mdp.reward_dists.get(o.reward_dist as usize) {
        None | Some(Reward::Constant(_)) => o.reward,
        Some(Reward::Normal { mean, sd }) => {
            let (u1, u2) = (draw(), draw());
            crate::rng::box_muller(u1, u2, *mean, *sd)
        }
        Some(Reward::Choice(items)) => {
            let mut u = draw();
            for &(value, p) in items {
                u -= p;
                if u < 0.0 {
                    return value;
                }
            }
            items.last().map_or(o.reward, |&(value, _)| value)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Limits;

    fn model(source: &str) -> Mdp {
        crate::load_str(source, "t.rlgrid", Limits::default())
            .expect("a valid scenario")
            .mdp
    }

    const SLIPPERY: &str = "grid {\n  SFF\n  FHG\n}\nlegend frozen-lake\nactions left down right up\ndynamics slippery\n";

    #[test]
    fn the_uniform_picks_the_outcome_by_cumulative_probability() {
        let mdp = model(SLIPPERY);
        // From (0, 1) going down: the slips to (0, 0) and (0, 2), or the hole at (1, 1).
        let outcomes = mdp.outcomes(1, 1);
        assert_eq!(outcomes.len(), 3);
        let mut cum = 0.0;
        for o in outcomes {
            let t = step(&mdp, 1, 1, cum + o.prob / 2.0, || 0.5);
            assert_eq!(t.next, o.next as usize);
            assert_eq!(t.prob, o.prob);
            assert_eq!(t.terminated, o.terminated);
            cum += o.prob;
        }
        let next = |u| step(&mdp, 1, 1, u, || 0.5).next;
        assert_eq!([next(0.0), next(0.5), next(0.999_999)], [0, 2, 4]);
    }

    #[test]
    fn landing_on_a_terminal_ends_and_a_terminal_stays_over() {
        let mdp = model(SLIPPERY);
        let hole = step(&mdp, 1, 1, 0.9, || 0.5);
        assert_eq!((hole.next, hole.terminated, hole.success), (4, true, false));
        let again = step(&mdp, 4, 0, 0.5, || 0.5);
        assert_eq!((again.next, again.reward, again.terminated), (4, 0.0, true));
    }

    #[test]
    fn a_disallowed_action_is_a_no_op() {
        let mdp = model(
            "grid {\n  S1\n}\ntiles {\n  S start\n  1 exit reward 1\n}\nactions up right down left exit\n",
        );
        let t = step(&mdp, 0, 4, 0.5, || 0.5);
        assert_eq!((t.next, t.reward, t.terminated), (0, 0.0, false));
        let out_of_range = step(&mdp, 0, 9, 0.5, || 0.5);
        assert_eq!(out_of_range.next, 0);
        let exit = step(&mdp, 1, 4, 0.5, || 0.5);
        assert_eq!((exit.next, exit.reward, exit.terminated), (1, 1.0, true));
        assert!(exit.success);
    }

    #[test]
    fn the_start_is_picked_like_an_outcome() {
        let mdp = model("grid {\n  SS\n  FG\n}\nlegend frozen-lake\n");
        assert_eq!(start(&mdp, 0.25), 0);
        assert_eq!(start(&mdp, 0.75), 1);
        assert_eq!(start_distribution(&mdp), vec![0.5, 0.5, 0.0, 0.0]);
    }

    #[test]
    fn a_stochastic_reward_is_drawn_with_the_given_uniforms() {
        let mdp = model(
            "grid {\n  SFG\n}\nlegend frozen-lake\nstep reward choice(1 with 0.5, 2 with 0.5)\n",
        );
        let mut draws = [0.75].into_iter();
        let t = step(&mdp, 0, 2, 0.5, || draws.next().unwrap_or(0.0));
        assert_eq!(t.reward, 2.0);
    }
}
