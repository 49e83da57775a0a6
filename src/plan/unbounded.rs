//! Returns that grow without bound with discount 1, found from the model's structure.
//!
//! A state's optimal return is unbounded (`+inf`) exactly when some policy reaches,
//! with positive probability, an end component whose best mean reward per step (gain)
//! is positive: staying there collects without end (see `end_components` for how the
//! components and the sign of their gain are found). The *paying* states are those of
//! the maximal end components with a positive gain; the unbounded states are every
//! state from which some action sequence reaches a paying state with positive
//! probability. No other state can reach one, so the bounded states' values never
//! depend on an unbounded state.
//!
//! The optimal actions there keep collecting forever where the dynamics allow it:
//! - on a paying state, the actions that stay in its end component and keep the best
//!   gain (they never risk an exit or a terminal that a safe action avoids); the policy
//!   takes the first of them in declared order;
//! - on another unbounded state, the actions that reach the paying states with the
//!   greatest probability (within [`REACH_TIE`]), found by value iteration on that
//!   probability, except actions that only stay in place; the policy takes, in rounds
//!   back from the paying states, the first of them that moves closer (as `proper`
//!   does for ending episodes), so it reaches them with that probability.
//!
//! The best gain is exact for the usual living rewards (every move of a component paying
//! the same); when relative value iteration runs out of work first, the conserving
//! actions come from its last relative values (they still never leave the component).

use super::end_components::{self, Preds, acts};
use super::mask_actions;
use crate::model::Mdp;

/// Reach probabilities this close to the best are ties.
const REACH_TIE: f64 = 1e-9;
/// Reach-probability sweeps stop when no value changes by this much.
const REACH_TOLERANCE: f64 = 1e-13;
/// Edge visits allowed for the reach-probability sweeps.
const REACH_WORK: u64 = 1_000_000_000;

/// Where the optimal return is unbounded, and how the optimum collects there.
#[derive(Debug, Clone, PartialEq)]
pub struct Unbounded {
    /// Per state: the optimal return is `+inf`.
    pub states: Vec<bool>,
    /// Per state: the optimal actions there (bit `a` for action `a`); 0 on bounded states.
    pub actions: Vec<u16>,
    /// The optimal action of each unbounded state; `None` on bounded states.
    pub policy: Vec<Option<usize>>,
}

impl Unbounded {
    /// Whether `a` is an optimal action of the unbounded state `s`.
    #[must_use]
    pub fn is_optimal(&self, s: usize, a: usize) -> bool {
        self.actions[s] & (1 << a) != 0
    }
}

/// The unbounded states of `mdp` at discount 1, or `None` when there are none.
#[must_use]
pub fn analyse(mdp: &Mdp) -> Option<Unbounded> {
    let preds = Preds::new(mdp);
    let (paying, mut actions) = paying_states(mdp, &preds, true)?;
    let n = mdp.n_states;
    let states = backwards(mdp, &preds, &paying);
    let reach = reach_probability(mdp, &states, &paying);
    let mut policy = vec![None; n];
    for s in (0..n).filter(|&s| paying[s]) {
        policy[s] = mask_actions(actions[s]).next();
    }
    for s in (0..n).filter(|&s| states[s] && !paying[s]) {
        actions[s] = best_reach_actions(mdp, s, &reach);
    }
    approach(mdp, &preds, &states, &paying, &actions, &mut policy);
    Some(Unbounded {
        states,
        actions,
        policy,
    })
}

/// A state reachable from the start whose optimal return is unbounded, if any (the
/// same states as `analyse`, without the optimal actions).
#[must_use]
pub fn endless_reward(mdp: &Mdp) -> Option<usize> {
    let preds = Preds::new(mdp);
    let (paying, _) = paying_states(mdp, &preds, false)?;
    let states = backwards(mdp, &preds, &paying);
    let reached = mdp.reachable(None);
    (0..mdp.n_states).find(|&s| states[s] && reached[s])
}

/// The paying states (module docs) and, with `conserving`, their optimal actions;
/// `None` when there are none.
fn paying_states(mdp: &Mdp, preds: &Preds, conserving: bool) -> Option<(Vec<bool>, Vec<u16>)> {
    if !pays_while_continuing(mdp) {
        return None;
    }
    let ecs = end_components::maximal(mdp, preds);
    let mut paying = vec![false; mdp.n_states];
    let mut actions = vec![0u16; mdp.n_states];
    for states in &ecs.states {
        let gain = end_components::gain(mdp, states, &ecs.actions, conserving);
        if gain.positive {
            for (&s, &m) in states.iter().zip(&gain.conserving) {
                paying[s as usize] = true;
                actions[s as usize] = m;
            }
        }
    }
    paying.contains(&true).then_some((paying, actions))
}

/// Some continuing outcome pays more than 0: without one no loop can pay.
fn pays_while_continuing(mdp: &Mdp) -> bool {
    (0..mdp.n_states).filter(|&s| acts(mdp, s)).any(|s| {
        mask_actions(mdp.allowed[s]).any(|a| {
            mdp.outcomes(s, a)
                .iter()
                .any(|o| o.prob > 0.0 && !o.terminated && o.reward > 0.0)
        })
    })
}

/// The states with a positive-probability path into `target` (`target` included).
fn backwards(mdp: &Mdp, preds: &Preds, target: &[bool]) -> Vec<bool> {
    let mut seen = target.to_vec();
    let mut stack: Vec<usize> = (0..mdp.n_states).filter(|&s| target[s]).collect();
    while let Some(x) = stack.pop() {
        for &sa in preds.of(x) {
            let p = sa as usize / mdp.n_actions;
            if !std::mem::replace(&mut seen[p], true) {
                stack.push(p);
            }
        }
    }
    seen
}

/// `sum_o p_o x(s'_o)` over the continuing outcomes of `(s, a)`.
fn reach_q(mdp: &Mdp, s: usize, a: usize, x: &[f64]) -> f64 {
    mdp.outcomes(s, a)
        .iter()
        .filter(|o| !o.terminated)
        .map(|o| o.prob * x[o.next as usize])
        .sum()
}

/// The greatest probability of reaching a paying state, per state (1 on paying states,
/// 0 off `states`): Gauss-Seidel value iteration from 0 (forwards then backwards through
/// the states), which rises to it.
fn reach_probability(mdp: &Mdp, states: &[bool], paying: &[bool]) -> Vec<f64> {
    let n = mdp.n_states;
    let mut x: Vec<f64> = paying.iter().map(|&p| f64::from(u8::from(p))).collect();
    let others: Vec<usize> = (0..n).filter(|&s| states[s] && !paying[s]).collect();
    let edges: usize = others
        .iter()
        .flat_map(|&s| mask_actions(mdp.allowed[s]).map(move |a| mdp.outcomes(s, a).len()))
        .sum();
    let cap = (REACH_WORK / edges.max(1) as u64).clamp(10, 1_000_000);
    for _ in 0..cap {
        let mut change: f64 = 0.0;
        for &s in others.iter().chain(others.iter().rev()) {
            let best = mask_actions(mdp.allowed[s])
                .map(|a| reach_q(mdp, s, a, &x))
                .fold(0.0, f64::max);
            change = change.max(best - x[s]);
            x[s] = best;
        }
        if change < REACH_TOLERANCE {
            break;
        }
    }
    x
}

/// The actions of `s` tied for the best reach probability, except pure self-loops.
fn best_reach_actions(mdp: &Mdp, s: usize, x: &[f64]) -> u16 {
    let best = mask_actions(mdp.allowed[s])
        .map(|a| reach_q(mdp, s, a, x))
        .fold(0.0, f64::max);
    mask_actions(mdp.allowed[s])
        .filter(|&a| {
            reach_q(mdp, s, a, x) >= best - REACH_TIE
                && mdp
                    .outcomes(s, a)
                    .iter()
                    .any(|o| o.prob > 0.0 && o.next as usize != s)
        })
        .fold(0, |m, a| m | 1 << a)
}

/// The policy on the unbounded states that are not paying: in rounds back from the
/// paying states, a state takes its first optimal action with an outcome into a state
/// placed before the round. A state never placed keeps its first optimal action.
fn approach(
    mdp: &Mdp,
    preds: &Preds,
    states: &[bool],
    paying: &[bool],
    actions: &[u16],
    policy: &mut [Option<usize>],
) {
    let n = mdp.n_states;
    let mut placed = paying.to_vec();
    let mut frontier: Vec<usize> = (0..n).filter(|&s| paying[s]).collect();
    let mut stamp = vec![0u64; n];
    let mut round = 0;
    while !frontier.is_empty() {
        round += 1;
        let mut candidates = Vec::new();
        for &x in &frontier {
            for &sa in preds.of(x) {
                let s = sa as usize / mdp.n_actions;
                if states[s] && !placed[s] && stamp[s] != round {
                    stamp[s] = round;
                    candidates.push(s);
                }
            }
        }
        let chosen: Vec<(usize, usize)> = candidates
            .into_iter()
            .filter_map(|s| {
                mask_actions(actions[s])
                    .find(|&a| {
                        mdp.outcomes(s, a)
                            .iter()
                            .any(|o| o.prob > 0.0 && !o.terminated && placed[o.next as usize])
                    })
                    .map(|a| (s, a))
            })
            .collect();
        frontier.clear();
        for (s, a) in chosen {
            placed[s] = true;
            policy[s] = Some(a);
            frontier.push(s);
        }
    }
    for s in (0..n).filter(|&s| states[s] && !placed[s]) {
        policy[s] = mask_actions(actions[s])
            .next()
            .or_else(|| mask_actions(mdp.allowed[s]).next());
    }
}

#[cfg(test)]
mod tests;
