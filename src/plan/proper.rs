//! A proper starting policy for policy iteration with discount 1: one that ends
//! the episode with probability 1 from every state where some policy can.
//!
//! This is the almost-sure reachability fixpoint (de Alfaro): start with `Y` = all
//! states that may act; repeat { an action is *safe* when none of its continuing
//! outcomes leaves `Y`; `X` = the states that reach the end through safe actions,
//! found backwards from the states with a safe action that may end the episode,
//! each state remembering the safe action by which it joined; `Y = X` } until `Y`
//! no longer shrinks. Every remembered action stays in `Y` and moves closer to the
//! end with positive probability, so the policy ends episodes almost surely on `Y`.
//! Outside `Y` no policy can; those states get their first allowed action.
//! Reaching a state without an allowed action counts as ending, as in `chain`.

use super::mask_actions;
use crate::model::Mdp;

pub(crate) fn proper_policy(mdp: &Mdp) -> Vec<Option<usize>> {
    let n = mdp.n_states;
    let na = mdp.n_actions;
    let acts = |s: usize| !(mdp.terminal[s] || mdp.wall[s]) && mdp.allowed[s] != 0;
    let ends = |o: &crate::model::Outcome| o.terminated || !acts(o.next as usize);
    let preds = predecessors(mdp);
    let mut in_y: Vec<bool> = (0..n).map(acts).collect();
    let mut choice: Vec<Option<usize>> = vec![None; n];
    let mut queue: Vec<usize> = Vec::new();
    loop {
        let safe = |s: usize, a: usize, in_y: &[bool]| {
            mdp.outcomes(s, a)
                .iter()
                .all(|o| o.prob == 0.0 || ends(o) || in_y[o.next as usize])
        };
        let mut in_x = vec![false; n];
        choice.iter_mut().for_each(|c| *c = None);
        queue.clear();
        for s in (0..n).filter(|&s| in_y[s]) {
            let seed = mask_actions(mdp.allowed[s]).find(|&a| {
                safe(s, a, &in_y) && mdp.outcomes(s, a).iter().any(|o| o.prob > 0.0 && ends(o))
            });
            if let Some(a) = seed {
                in_x[s] = true;
                choice[s] = Some(a);
                queue.push(s);
            }
        }
        let mut head = 0;
        while head < queue.len() {
            let x = queue[head];
            head += 1;
            for &sa in &preds.list[preds.start[x]..preds.start[x + 1]] {
                let (s, a) = (sa as usize / na, sa as usize % na);
                if in_y[s] && !in_x[s] && safe(s, a, &in_y) {
                    in_x[s] = true;
                    choice[s] = Some(a);
                    queue.push(s);
                }
            }
        }
        if in_x == in_y {
            break;
        }
        in_y = in_x;
    }
    (0..n)
        .map(|s| {
            if acts(s) {
                choice[s].or_else(|| mask_actions(mdp.allowed[s]).next())
            } else {
                None
            }
        })
        .collect()
}

/// For each state, the `(s * n_actions + a)` pairs with a continuing outcome into it.
struct Predecessors {
    start: Vec<usize>,
    list: Vec<u32>,
}

#[allow(clippy::cast_possible_truncation)] // pair indices fit u32, as `Mdp::offsets` do
fn predecessors(mdp: &Mdp) -> Predecessors {
    let n = mdp.n_states;
    let mut start = vec![0usize; n + 1];
    let each = |f: &mut dyn FnMut(usize, usize)| {
        for s in 0..n {
            for a in mask_actions(mdp.allowed[s]) {
                for o in mdp.outcomes(s, a) {
                    if o.prob > 0.0 && !o.terminated {
                        f(o.next as usize, s * mdp.n_actions + a);
                    }
                }
            }
        }
    };
    each(&mut |next, _| start[next + 1] += 1);
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut list = vec![0u32; start[n]];
    each(&mut |next, sa| {
        list[fill[next]] = sa as u32;
        fill[next] += 1;
    });
    Predecessors { start, list }
}
