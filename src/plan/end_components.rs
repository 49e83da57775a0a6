//! Maximal end components of an [`Mdp`] and the best mean reward per step inside each,
//! for the unbounded-return analysis at discount 1 (see `unbounded`).
//!
//! An *end component* is a set of states with, for each, a non-empty set of actions
//! whose outcomes all continue (no `terminated`, no dead end) inside the set, such that
//! the set is strongly connected under those actions: a policy can stay in it forever
//! and visit all of it. The maximal ones are found as in de Alfaro's algorithm: start
//! with every continuing action; repeat { take the strongly connected components of
//! what is left; drop every action with an outcome outside its state's component, and
//! every state left without an action (which drops the actions into it) } until
//! nothing is dropped.
//!
//! Inside an end component the best long-run reward per step (the *gain*) is the same
//! from every state. Its sign is decided exactly where the expected rewards `R(s, a)`
//! allow it (no action pays more than 0: not positive; a sub-component where every
//! action pays more than 0: positive), otherwise by relative value iteration, which
//! brackets the gain between `min_s` and `max_s` of `(T h - h)(s)` at every step; a gain
//! within [`GAIN_ZERO`] (relative to the largest `|R(s, a)|`) of 0 counts as 0.

use super::chain::{Chain, Components, Edge};
use super::mask_actions;
use crate::model::Mdp;

/// A gain this close to 0, relative to the component's largest `|R(s, a)|`, is 0.
pub(crate) const GAIN_ZERO: f64 = 1e-12;
/// Actions whose `R(s, a) + sum p h(s')` is this close (relative) to the best are tied.
const CONSERVING_TIE: f64 = 1e-9;
/// Relative value iteration stops once the gain's bracket is this narrow (relative).
const SPAN_TOLERANCE: f64 = 1e-11;
/// Edge visits allowed for the relative value iteration of one component.
const GAIN_WORK: u64 = 100_000_000;
/// The aperiodicity transform's weight: `h <- h + TAU (T h - h)`.
const TAU: f64 = 0.5;

/// The maximal end components: `states[i]` with, per state, `actions[s]` (0 outside).
pub(crate) struct EndComponents {
    pub states: Vec<Vec<u32>>,
    pub actions: Vec<u16>,
}

/// A state may act: not terminal, not a wall, some action allowed.
pub(crate) fn acts(mdp: &Mdp, s: usize) -> bool {
    !(mdp.terminal[s] || mdp.wall[s]) && mdp.allowed[s] != 0
}

/// Each outcome of `(s, a)` with positive probability continues to a state that may act.
fn continues(mdp: &Mdp, s: usize, a: usize) -> bool {
    mdp.outcomes(s, a)
        .iter()
        .all(|o| o.prob == 0.0 || (!o.terminated && acts(mdp, o.next as usize)))
}

/// For each state, the `(s * n_actions + a)` pairs with a positive, continuing outcome
/// into it, over every allowed action.
pub(crate) struct Preds {
    start: Vec<usize>,
    list: Vec<u32>,
}

impl Preds {
    // pair indices fit u32, as `Mdp::offsets` do
    pub fn new(mdp: &Mdp) -> Preds {
        let n = mdp.n_states;
        let each = |f: &mut dyn FnMut(usize, usize)| {
            for s in (0..n).filter(|&s| acts(mdp, s)) {
                for a in mask_actions(mdp.allowed[s]) {
                    for o in mdp.outcomes(s, a) {
                        if o.prob > 0.0 && !o.terminated && acts(mdp, o.next as usize) {
                            f(o.next as usize, s * mdp.n_actions + a);
                        }
                    }
                }
            }
        };
        let mut start = vec![0usize; n + 1];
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
        Preds { start, list }
    }

    pub fn of(&self, x: usize) -> &[u32] {
        &self.list[self.start[x]..self.start[x + 1]]
    }
}

/// The chain of every action in `mask` (edges only, for strongly connected components).
fn chain_of(mdp: &Mdp, mask: &[u16]) -> Chain {
    let mut start = Vec::with_capacity(mdp.n_states + 1);
    let mut edges = Vec::new();
    start.push(0);
    for (s, &m) in mask.iter().enumerate() {
        for a in mask_actions(m) {
            for o in mdp.outcomes(s, a).iter().filter(|o| o.prob > 0.0) {
                edges.push(Edge {
                    prob: o.prob,
                    reward: o.reward,
                    next: o.next,
                    ends: false,
                    success: false,
                });
            }
        }
        start.push(edges.len());
    }
    Chain { start, edges }
}

/// The maximal end components of `mdp` (module docs).
pub(crate) fn maximal(mdp: &Mdp, preds: &Preds) -> EndComponents {
    let n = mdp.n_states;
    let na = mdp.n_actions;
    let mut mask: Vec<u16> = (0..n)
        .map(|s| {
            if !acts(mdp, s) {
                return 0;
            }
            mask_actions(mdp.allowed[s])
                .filter(|&a| continues(mdp, s, a))
                .fold(0, |m, a| m | 1 << a)
        })
        .collect();
    loop {
        let comps = Components::of(&chain_of(mdp, &mask));
        let mut emptied = Vec::new();
        let mut changed = false;
        for s in 0..n {
            if mask[s] == 0 {
                continue;
            }
            let own = comps.of_state[s];
            for a in mask_actions(mask[s]) {
                let leaves = mdp.outcomes(s, a).iter().any(|o| {
                    o.prob > 0.0 && {
                        let next = o.next as usize;
                        mask[next] == 0 || comps.of_state[next] != own
                    }
                });
                if leaves {
                    mask[s] &= !(1 << a);
                    changed = true;
                }
            }
            if mask[s] == 0 {
                emptied.push(s);
            }
        }
        while let Some(x) = emptied.pop() {
            for &sa in preds.of(x) {
                let (p, a) = (sa as usize / na, sa as usize % na);
                if mask[p] & (1 << a) != 0 {
                    mask[p] &= !(1 << a);
                    if mask[p] == 0 {
                        emptied.push(p);
                    }
                }
            }
        }
        if !changed {
            let states = comps
                .iter()
                .filter(|c| mask[c[0] as usize] != 0)
                .map(|c| {
                    let mut c = c.to_vec();
                    c.sort_unstable();
                    c
                })
                .collect();
            return EndComponents {
                states,
                actions: mask,
            };
        }
    }
}

/// The best gain of one end component: its sign, and for a positive gain the actions
/// that keep it (the *conserving* ones, each state's best of `R(s, a) + sum p h(s')`).
pub(crate) struct Gain {
    pub positive: bool,
    /// Per state of the component, in its order: the conserving actions (0 unless positive).
    pub conserving: Vec<u16>,
}

/// The expected reward `R(s, a)`.
fn expected_reward(mdp: &Mdp, s: usize, a: usize) -> f64 {
    mdp.outcomes(s, a).iter().map(|o| o.prob * o.reward).sum()
}

/// The gain of the end component `states` with actions `mask` (module docs); the
/// conserving actions only when `conserving` is asked for (the sign alone is cheaper).
pub(crate) fn gain(mdp: &Mdp, states: &[u32], mask: &[u16], conserving: bool) -> Gain {
    let pairs = || {
        states
            .iter()
            .flat_map(|&s| mask_actions(mask[s as usize]).map(move |a| (s as usize, a)))
    };
    let scale = pairs()
        .map(|(s, a)| expected_reward(mdp, s, a).abs())
        .fold(0.0, f64::max);
    let not_positive = Gain {
        positive: false,
        conserving: vec![0; states.len()],
    };
    if pairs().all(|(s, a)| expected_reward(mdp, s, a) <= 0.0) {
        return not_positive;
    }
    let surely = pays_on_every_step(mdp, states, mask);
    if surely && !conserving {
        return Gain {
            positive: true,
            conserving: vec![0; states.len()],
        };
    }
    let (lo, h) = relative_values(mdp, states, mask, scale);
    if !surely && lo <= GAIN_ZERO * scale {
        return not_positive;
    }
    let conserving = states
        .iter()
        .map(|&s| {
            let s = s as usize;
            let q = |a: usize| backup(mdp, s, a, &h);
            let best = mask_actions(mask[s])
                .map(q)
                .fold(f64::NEG_INFINITY, f64::max);
            mask_actions(mask[s])
                .filter(|&a| q(a) >= best - CONSERVING_TIE * scale)
                .fold(0, |m, a| m | 1 << a)
        })
        .collect();
    Gain {
        positive: true,
        conserving,
    }
}

/// `R(s, a) + sum_o p_o h(s'_o)`.
fn backup(mdp: &Mdp, s: usize, a: usize, h: &[f64]) -> f64 {
    mdp.outcomes(s, a)
        .iter()
        .map(|o| o.prob * (o.reward + h[o.next as usize]))
        .sum()
}

/// Relative value iteration with the aperiodicity transform: a lower estimate of the
/// gain (certified while the bracket is open, its midpoint once it has closed) and the
/// relative values `h` (indexed by state; 0 outside the component).
///
/// Synchronous (Jacobi) steps `h <- h + TAU (T h - h)`, renormalised at the first state:
/// their fixpoint solves `T h = g + h`. (In-place Gauss-Seidel steps would travel faster
/// but settle on an `h` whose `T h - h` is not constant.) Values travel one cell a step,
/// so on a large component whose bracket stays open the work cap ends the search.
fn relative_values(mdp: &Mdp, states: &[u32], mask: &[u16], scale: f64) -> (f64, Vec<f64>) {
    let mut h = vec![0.0; mdp.n_states];
    let mut d = vec![0.0; states.len()];
    let edges: usize = states
        .iter()
        .flat_map(|&s| mask_actions(mask[s as usize]).map(move |a| (s as usize, a)))
        .map(|(s, a)| mdp.outcomes(s, a).len())
        .sum();
    let cap = (GAIN_WORK / edges.max(1) as u64).clamp(10, 1_000_000);
    let mut gain = 0.0;
    for _ in 0..cap {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (i, &s) in states.iter().enumerate() {
            let s = s as usize;
            let t = mask_actions(mask[s])
                .map(|a| backup(mdp, s, a, &h))
                .fold(f64::NEG_INFINITY, f64::max);
            d[i] = t - h[s];
            lo = lo.min(d[i]);
            hi = hi.max(d[i]);
        }
        let reference = h[states[0] as usize] + TAU * d[0];
        for (i, &s) in states.iter().enumerate() {
            h[s as usize] += TAU * d[i] - reference;
        }
        gain = lo;
        if hi - lo <= SPAN_TOLERANCE * scale {
            gain = 0.5 * (lo + hi);
            break;
        }
        if hi <= GAIN_ZERO * scale {
            break;
        }
    }
    (gain, h)
}

/// Some sub-component can be held forever on actions that each pay more than 0 in
/// expectation: the greatest such set is not empty.
fn pays_on_every_step(mdp: &Mdp, states: &[u32], mask: &[u16]) -> bool {
    let mut keep = vec![false; mdp.n_states];
    for &s in states {
        keep[s as usize] = true;
    }
    loop {
        let mut changed = false;
        for &s in states {
            let s = s as usize;
            if keep[s]
                && !mask_actions(mask[s]).any(|a| {
                    expected_reward(mdp, s, a) > 0.0
                        && mdp
                            .outcomes(s, a)
                            .iter()
                            .all(|o| o.prob == 0.0 || keep[o.next as usize])
                })
            {
                keep[s] = false;
                changed = true;
            }
        }
        if !changed {
            return states.iter().any(|&s| keep[s as usize]);
        }
    }
}
