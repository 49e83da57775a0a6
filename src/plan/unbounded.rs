//! Returns that grow without bound with discount 1: a state from which some policy can
//! stay forever on transitions that all pay more than 0.
//!
//! The greatest fixpoint: start with every state that may act; drop a state unless one
//! of its allowed actions has only outcomes that continue (not `terminated`), pay more
//! than 0 and lead back into the set; repeat until nothing is dropped. What is left can
//! be held forever, earning at least its smallest positive reward each step, so value
//! iteration with discount 1 would grow without bound there. This is a sufficient
//! condition (a loop that pays on average but not on every step is not found); the
//! sweep limit and the magnitude guard of value iteration cover the rest.

use super::mask_actions;
use crate::model::Mdp;

/// A state reachable from the start in which returns can grow without bound, if any.
#[must_use]
pub fn endless_reward(mdp: &Mdp) -> Option<usize> {
    let n = mdp.n_states;
    let mut keep: Vec<bool> = (0..n)
        .map(|s| !(mdp.terminal[s] || mdp.wall[s]) && mdp.allowed[s] != 0)
        .collect();
    loop {
        let mut changed = false;
        for s in 0..n {
            if !keep[s] {
                continue;
            }
            let holds = mask_actions(mdp.allowed[s]).any(|a| {
                let outcomes = mdp.outcomes(s, a);
                !outcomes.is_empty()
                    && outcomes.iter().all(|o| {
                        o.prob == 0.0 || (!o.terminated && o.reward > 0.0 && keep[o.next as usize])
                    })
            });
            if !holds {
                keep[s] = false;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    let reached = reachable(mdp);
    (0..n).find(|&s| keep[s] && reached[s])
}

/// States reachable from the start distribution.
fn reachable(mdp: &Mdp) -> Vec<bool> {
    let mut seen = vec![false; mdp.n_states];
    let mut stack: Vec<usize> = mdp.initial.iter().map(|&(s, _)| s).collect();
    while let Some(s) = stack.pop() {
        if std::mem::replace(&mut seen[s], true) {
            continue;
        }
        for a in mask_actions(mdp.allowed[s]) {
            for o in mdp.outcomes(s, a) {
                if o.prob > 0.0 && !o.terminated && !seen[o.next as usize] {
                    stack.push(o.next as usize);
                }
            }
        }
    }
    seen
}
