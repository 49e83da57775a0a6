//! Policies that end episodes with probability 1 wherever that is possible, for the
//! planners at discount 1: policy iteration's start, and the optimal policy, whose
//! tied actions must not loop forever when another tied action would end the episode
//! (with zero-reward loops, as on an undiscounted FrozenLake, the first tied action
//! often does).
//!
//! Given candidate actions per state, the region `Y` where they can end episodes
//! almost surely is the fixpoint of de Alfaro's algorithm: start with `Y` = all states
//! that may act; repeat { an action is *safe* when none of its continuing outcomes
//! leaves `Y`; `X` = the states that reach the end through safe actions, found
//! backwards from the states with a safe action that may end the episode; `Y = X` }
//! until `Y` no longer shrinks.
//!
//! The policy keeps a base policy on the states from which the base already ends
//! episodes surely, then grows that set in rounds: a state joins with its first
//! declared candidate action that is safe and *progresses* (may end the episode, or
//! may reach a state that had joined before the round). Every chosen action stays in
//! `Y` and moves closer to the end with positive probability, so the result ends
//! episodes almost surely on `Y`. Elsewhere the base action (or the first allowed one)
//! stays. Reaching a state without an allowed action counts as ending, as in `chain`.

use super::chain::{Chain, Components};
use super::{Policy, mask_actions};
use crate::model::{Mdp, Outcome};

/// Actions a caller allows the policy to use: `candidate(s, a)`.
pub(crate) type Candidate<'a> = &'a dyn Fn(usize, usize) -> bool;

pub(crate) fn proper_policy(
    mdp: &Mdp,
    candidate: Candidate<'_>,
    base: Option<&[Option<usize>]>,
) -> Vec<Option<usize>> {
    let n = mdp.n_states;
    let g = Graph::new(mdp, candidate);
    let in_y = g.almost_sure_region();
    let mut joined = vec![false; n];
    let mut choice: Vec<Option<usize>> = vec![None; n];
    if let Some(base) = base {
        let chain = Chain::build(mdp, Policy::Deterministic(base));
        let forever = Components::of(&chain).may_run_forever(&chain);
        for s in (0..n).filter(|&s| g.acts(s) && base[s].is_some() && !forever[s]) {
            joined[s] = true;
            choice[s] = base[s];
        }
    }
    let mut candidates: Vec<usize> = (0..n).filter(|&s| in_y[s] && !joined[s]).collect();
    let mut stamp = vec![0u64; n];
    let mut round = 0u64;
    while !candidates.is_empty() {
        round += 1;
        let added: Vec<(usize, usize)> = candidates
            .iter()
            .filter_map(|&s| g.progress_action(s, &in_y, &joined).map(|a| (s, a)))
            .collect();
        for &(s, a) in &added {
            joined[s] = true;
            choice[s] = Some(a);
        }
        candidates.clear();
        for &(x, _) in &added {
            for &sa in g.preds_of(x) {
                let s = sa as usize / mdp.n_actions;
                if in_y[s] && !joined[s] && stamp[s] != round {
                    stamp[s] = round;
                    candidates.push(s);
                }
            }
        }
    }
    (0..n)
        .map(|s| {
            if !g.acts(s) {
                None
            } else if joined[s] {
                choice[s]
            } else {
                base.and_then(|b| b[s])
                    .or_else(|| mask_actions(mdp.allowed[s]).next())
            }
        })
        .collect()
}

/// The candidate actions of an MDP and their reverse edges.
struct Graph<'a> {
    mdp: &'a Mdp,
    candidate: Candidate<'a>,
    /// For each state, the candidate `(s * n_actions + a)` pairs with a continuing
    /// outcome into it.
    start: Vec<usize>,
    list: Vec<u32>,
}

impl<'a> Graph<'a> {
    // pair indices fit u32, as `Mdp::offsets` do
    fn new(mdp: &'a Mdp, candidate: Candidate<'a>) -> Graph<'a> {
        let n = mdp.n_states;
        let mut g = Graph {
            mdp,
            candidate,
            start: vec![0usize; n + 1],
            list: Vec::new(),
        };
        let each = |g: &Graph<'_>, f: &mut dyn FnMut(usize, usize)| {
            for s in (0..n).filter(|&s| g.acts(s)) {
                for a in g.actions(s) {
                    for o in mdp.outcomes(s, a) {
                        if o.prob > 0.0 && !g.ends(&o) {
                            f(o.next as usize, s * mdp.n_actions + a);
                        }
                    }
                }
            }
        };
        let mut start = std::mem::take(&mut g.start);
        each(&g, &mut |next, _| start[next + 1] += 1);
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut list = vec![0u32; start[n]];
        each(&g, &mut |next, sa| {
            list[fill[next]] = sa as u32;
            fill[next] += 1;
        });
        g.start = start;
        g.list = list;
        g
    }

    fn acts(&self, s: usize) -> bool {
        !(self.mdp.terminal[s] || self.mdp.wall[s]) && self.mdp.allowed[s] != 0
    }

    fn ends(&self, o: &Outcome) -> bool {
        o.terminated || !self.acts(o.next as usize)
    }

    fn actions(&self, s: usize) -> impl Iterator<Item = usize> + '_ {
        mask_actions(self.mdp.allowed[s]).filter(move |&a| (self.candidate)(s, a))
    }

    fn preds_of(&self, x: usize) -> &[u32] {
        &self.list[self.start[x]..self.start[x + 1]]
    }

    fn safe(&self, s: usize, a: usize, in_y: &[bool]) -> bool {
        self.mdp
            .outcomes(s, a)
            .iter()
            .all(|o| o.prob == 0.0 || self.ends(&o) || in_y[o.next as usize])
    }

    /// The first candidate action of `s` that is safe and may end the episode or
    /// reach a state in `joined`.
    fn progress_action(&self, s: usize, in_y: &[bool], joined: &[bool]) -> Option<usize> {
        self.actions(s).find(|&a| {
            self.safe(s, a, in_y)
                && self
                    .mdp
                    .outcomes(s, a)
                    .iter()
                    .any(|o| o.prob > 0.0 && (self.ends(&o) || joined[o.next as usize]))
        })
    }

    /// The fixpoint `Y` of the module docs.
    fn almost_sure_region(&self) -> Vec<bool> {
        let n = self.mdp.n_states;
        let na = self.mdp.n_actions;
        let mut in_y: Vec<bool> = (0..n).map(|s| self.acts(s)).collect();
        let mut queue: Vec<usize> = Vec::new();
        loop {
            let mut in_x = vec![false; n];
            queue.clear();
            for s in (0..n).filter(|&s| in_y[s]) {
                let seed = self.actions(s).any(|a| {
                    self.safe(s, a, &in_y)
                        && self
                            .mdp
                            .outcomes(s, a)
                            .iter()
                            .any(|o| o.prob > 0.0 && self.ends(&o))
                });
                if seed {
                    in_x[s] = true;
                    queue.push(s);
                }
            }
            let mut head = 0;
            while head < queue.len() {
                let x = queue[head];
                head += 1;
                for &sa in self.preds_of(x) {
                    let (s, a) = (sa as usize / na, sa as usize % na);
                    if in_y[s] && !in_x[s] && self.safe(s, a, &in_y) {
                        in_x[s] = true;
                        queue.push(s);
                    }
                }
            }
            if in_x == in_y {
                return in_y;
            }
            in_y = in_x;
        }
    }
}
