//! Planning on a compiled [`Mdp`]: value iteration, policy iteration, greedy
//! extraction and exact policy evaluation. Takes an `&Mdp` and a discount, gives
//! plain tables (flat `Vec<f64>`, no per-state allocation, so a 1000 x 1000 grid fits).
//!
//! Conventions shared with [`crate::learn`]:
//! - `Q` is flat, indexed `s * n_actions + a`. An action that is not allowed in a
//!   state (and every action of a terminal or wall state) has `Q = -inf`: never NaN.
//!   Renderers print it as "no action" (JSON `null`).
//! - `V(s) = max` over the allowed actions of `Q(s, a)`, and 0 on terminal and wall
//!   states and on any state without an allowed action. The optimum of value iteration
//!   at discount 1 has `V = +inf` where the optimal return is unbounded, and `Q = +inf`
//!   for the actions there whose return is unbounded too.
//! - A transition flagged `terminated` does not bootstrap: its value is its reward.
//! - Greedy extraction: over allowed actions only; values within [`tie_margin`] of the
//!   maximum are ties ([`TIE_TOLERANCE`] absolute for a maximum of magnitude 1 or more,
//!   relative below, so values of 1e-12 are still told apart), and the first of them in
//!   declared action order wins. Terminal and wall states get `None`.
//! - The planners' policy with discount 1 refines that rule: where the first tied
//!   action would let the policy loop forever (a zero-reward loop is worth as much as
//!   reaching the goal when nothing is discounted), a tied action that ends episodes
//!   surely is taken instead (see `proper`); elsewhere the first tied action stays.
//!
//! Value iteration makes synchronous sweeps from `V_0 = 0`,
//! `V_{k+1}(s) = max_a sum_o p_o (r_o + gamma V_k(s'_o))` (no bootstrap when `o`
//! terminates), so [`Sweeps::exactly`]`(k)` gives CS188's `V_k`. [`Method`] picks
//! CS188's in-place (cyclic) or prioritized updates instead (`asynchronous`).
//!
//! The stopping rule is relative below magnitude 1, as the tie rule is: a sweep
//! settles when no value changed by [`Sweeps::tolerance`] times its magnitude, at
//! most 1 (so absolute for values of 1 and more: the reference maps read the same).
//! An absolute rule stops too early where values are tiny: on a large lake the start
//! is worth 1e-20, and a sweep that changes it from 0 to 1e-300 changes nothing by
//! 1e-10. A value that moves off 0 has changed by all of itself, so a sweep settles
//! only once no value is still moving off 0. Values that underflow (a reward reachable
//! but worth less than `f64::MIN_POSITIVE` there) cannot settle that way: they are
//! stuck at 0 or subnormal, their greedy action is undetermined, and the solution is
//! reported not converged with [`Solution::underflow`] set.
//!
//! It stops once settled, or after `max_sweeps` ([`DEFAULT_MAX_SWEEPS`]); running out
//! is reported in [`Solution::converged`], never a panic or a hang.
//!
//! With discount 1, the states whose optimal return is unbounded are found before
//! sweeping, from the model's structure ([`Unbounded`]): they are valued `+inf` and
//! take the policy that keeps collecting, and the sweeps value the other states (whose
//! outcomes never lead to an unbounded one). The solution is then
//! [`Solution::diverged`]. With [`Sweeps::exactly`] the sweeps run on every state as
//! CS188 does, `V_k` stays finite, `diverged` still says that the values grow without
//! bound, and the greedy policy is CS188's exact argmax (see [`cs188_policy`]).

mod asynchronous;
mod backups;
mod chain;
mod end_components;
mod evaluate;
mod krylov;
mod proper;
mod queue;
mod settled;
mod sweeps;
mod unbounded;

pub use evaluate::{
    Evaluation, Horizon, Policy, evaluate, evaluate_within, success_in_episode,
    success_in_episode_from,
};
pub use unbounded::{Unbounded, endless_reward};

pub use asynchronous::CS188_THETA;
pub use sweeps::{Method, SweepProgress, Sweeps};

use crate::learn::Parallelism;
use crate::model::Mdp;
use crate::parallel::Runner;
use crate::scenario::Action;
use backups::Backups;
use settled::Segments;

/// Two values closer than this (absolute, relative below magnitude 1: see
/// [`tie_margin`]) are a tie for greedy extraction.
pub const TIE_TOLERANCE: f64 = 1e-9;
/// Default stopping tolerance of value iteration on the largest change of a sweep.
pub const DEFAULT_TOLERANCE: f64 = 1e-10;
/// Default cap on policy-iteration improvement steps.
pub const DEFAULT_MAX_IMPROVEMENTS: u64 = 100_000;

/// The result of value or policy iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// `V(s)`; 0 on terminal and wall states. For policy iteration with discount 1,
    /// a state from which every policy it tried loops forever has `-inf`.
    pub v: Vec<f64>,
    /// `Q(s, a) = sum_o p_o (r_o + gamma V(s'_o))` from the returned `V`; `-inf` where
    /// `a` is not allowed.
    pub q: Vec<f64>,
    /// The greedy policy of `q` (tie rule in the module docs; with discount 1, tied
    /// actions that loop forever give way to tied actions that end episodes).
    pub policy: Vec<Option<usize>>,
    /// Sweeps (value iteration) or evaluate-and-improve steps (policy iteration).
    pub iterations: u64,
    /// The Bellman residual of the returned `V`: `max_s |max_a Q(s, a) - V(s)|`.
    pub residual: f64,
    /// The finite values met the tolerance (with [`Sweeps::exactly`]: `V_k` is a fixpoint)
    /// and none underflowed.
    pub converged: bool,
    /// Some state's value underflowed: a reward is reachable from it, but worth less
    /// than `f64::MIN_POSITIVE` (module docs); `converged` is then false.
    pub underflow: bool,
    /// The order of the updates.
    pub method: Method,
    /// [`Solution::iterations`] counts single-state updates, not sweeps
    /// ([`Method::counts_updates`]).
    pub updates: bool,
    /// Discount 1 and some state's optimal return is unbounded: values grow without bound.
    pub diverged: bool,
    /// Where the optimal return is unbounded (`v` is `+inf` there), and the optimal
    /// actions that keep collecting; `None` when no state is, and with [`Sweeps::exactly`].
    pub unbounded: Option<Unbounded>,
}

/// The allowed actions in bit mask `mask`, in declared order.
#[inline]
pub(crate) fn mask_actions(mut mask: u16) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        if mask == 0 {
            None
        } else {
            let a = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            Some(a)
        }
    })
}

/// Models with at least this many states sweep in parallel ([`Runner`]). Each state's new
/// value depends only on the old table and the largest change is a maximum, so the
/// result is bit-identical to a serial sweep.
const PARALLEL_STATES: usize = 1 << 15;

/// The change from `old` to `new` as the stopping rule measures it: relative to the
/// larger magnitude of the two, at most 1 (module docs), so a value that moves off 0 or
/// to 0 has changed by 1. NaN for `inf - inf` (a pinned state, which `f64::max` then
/// ignores).
#[inline]
pub(crate) fn scaled_change(new: f64, old: f64) -> f64 {
    let change = (new - old).abs();
    if change == 0.0 {
        0.0
    } else {
        change / new.abs().max(old.abs()).min(1.0)
    }
}

/// `delta.max(scaled_change(new, old))`, bit for bit, dividing only when the change may
/// be the new largest: after the first states of a sweep it rarely is, and a division
/// a state cost a tenth of a sweep. The test multiplies with a margin of 1e-15, far
/// above the rounding of either side (2^-53 each), so no candidate is skipped; below
/// the normal range, where rounding is not relative, it always divides.
#[inline]
pub(crate) fn max_scaled_change(delta: f64, new: f64, old: f64) -> f64 {
    let change = (new - old).abs();
    // Values are never NaN (only a change may be), so plain comparisons give what
    // `f64::max` and `f64::min` would, without their NaN handling's instructions.
    let (a, b) = (new.abs(), old.abs());
    let larger = if a > b { a } else { b };
    let bound = delta * if larger < 1.0 { larger } else { 1.0 };
    if bound < f64::MIN_POSITIVE || change >= bound * (1.0 - 1e-15) {
        delta.max(scaled_change(new, old))
    } else {
        delta
    }
}

/// Sweeps states `first..first + new.len()` into `new`, one segment of `segments` (all
/// states as one row) a [`settled::Status`] of `status`, from `old` and the statuses of
/// its segments (`status_before`). A segment is skipped when nothing it reads moved: its
/// values are the same bits again, and `new` still holds them from the sweep before. A
/// segment of one shape that reads only one value is backed up once (`settled`).
/// Returns the largest scaled change.
fn sweep_range(
    backups: &Backups,
    segments: &Segments,
    (old, status_before): (&[f64], &[settled::Status]),
    first: usize,
    new: &mut [f64],
    status: &mut [settled::Status],
) -> f64 {
    let mut delta: f64 = 0.0;
    for (k, status) in status.iter_mut().enumerate() {
        let g = first / settled::SEGMENT + k;
        if !segments.reads_a_change(g, status_before) {
            *status = status_before[g] & settled::LEVEL;
            continue;
        }
        let states = segments.states(g);
        let local = states.start - first..states.end - first;
        if segments.reads_one_value(g, status_before, old) {
            let value = backups.backup(states.start, old);
            delta = max_scaled_change(delta, value, old[states.start]);
            new[local].fill(value);
            let moved = settled::moved(value, old[states.start]);
            *status = settled::LEVEL | if moved { settled::MOVED } else { 0 };
            continue;
        }
        let (mut moved, mut level) = (false, true);
        for s in states {
            let value = backups.backup(s, old);
            moved |= settled::moved(value, old[s]);
            delta = max_scaled_change(delta, value, old[s]);
            new[s - first] = value;
            level &= value.to_bits() == new[local.start].to_bits();
        }
        *status = if moved { settled::MOVED } else { 0 } | if level { settled::LEVEL } else { 0 };
    }
    delta
}

/// Some state's value underflowed: it is 0 or subnormal, and one of its backups
/// multiplies a non-zero value into less than `f64::MIN_POSITIVE`. (A value that is 0
/// because no reward is reachable, or because rewards cancel, has no such term.)
pub(crate) fn underflowed(backups: &Backups, v: &[f64]) -> bool {
    v.iter().enumerate().any(|(s, &x)| {
        x.abs() < f64::MIN_POSITIVE
            && backups.pairs(s).any(|(p, _)| {
                backups
                    .terms(p)
                    .any(|(w, next)| v[next] != 0.0 && (w * v[next]).abs() < f64::MIN_POSITIVE)
            })
    })
}

/// One synchronous sweep `new = T(old)`. `old` comes with its segments' statuses from
/// the sweep that made it, and `new` holds the sweep before that (or `old` itself).
/// Writes this sweep's statuses to `status`; returns the largest scaled change.
fn sweep(
    backups: &Backups,
    segments: &Segments,
    old: (&[f64], &[settled::Status]),
    new: &mut [f64],
    status: &mut [settled::Status],
) -> f64 {
    // A whole number of segments, so that a chunk's flags are its own.
    const CHUNK: usize = 64 * settled::SEGMENT;
    let runner = if new.len() < PARALLEL_STATES {
        Runner::new(Parallelism::Serial)
    } else {
        Runner::new(Parallelism::Auto)
    };
    runner.max_over_chunks(
        (new, CHUNK),
        (status, CHUNK / settled::SEGMENT),
        |first, new, status| sweep_range(backups, segments, old, first, new, status),
    )
}

/// Value iteration from `V_0 = 0` by `sweeps.method`.
#[must_use]
pub fn value_iteration(mdp: &Mdp, discount: f64, sweeps: Sweeps) -> Solution {
    value_iteration_with(mdp, discount, sweeps, None)
}

/// As [`value_iteration`], recording what it has done in `progress` as it goes.
#[must_use]
pub fn value_iteration_with(
    mdp: &Mdp,
    discount: f64,
    sweeps: Sweeps,
    progress: Option<&SweepProgress>,
) -> Solution {
    let backups = Backups::new(mdp, discount);
    let unbounded = if discount >= 1.0 {
        unbounded::analyse(mdp)
    } else {
        None
    };
    // `Sweeps::exactly` asks for CS188's `V_k`, even where values grow without bound.
    let v_k = sweeps.tolerance <= 0.0;
    let diverged = unbounded.is_some();
    let pinned = unbounded.filter(|_| !v_k);
    let mut v = vec![0.0; mdp.n_states];
    if let Some(u) = &pinned {
        // A pinned state backs up to `+inf` again (one of its actions leads back into
        // the unbounded states, with weight > 0 at discount 1): its change `inf - inf`
        // is NaN, which `f64::max` in the sweep ignores.
        for (x, _) in v.iter_mut().zip(&u.states).filter(|(_, u)| **u) {
            *x = f64::INFINITY;
        }
    }
    let (iterations, settled) = match sweeps.method {
        Method::Synchronous => synchronous(&backups, &mut v, sweeps, progress),
        Method::InPlace => {
            asynchronous::in_place(mdp, &backups, &mut v, discount, sweeps, progress)
        }
        Method::Prioritized => asynchronous::prioritized(mdp, &backups, &mut v, sweeps, progress),
    };
    let underflow = !v_k && underflowed(&backups, &v);
    let mut solution = finish(mdp, &backups, discount, v, iterations, settled, v_k);
    solution.method = sweeps.method;
    solution.updates = sweeps.method.counts_updates(v_k);
    solution.underflow = underflow;
    solution.converged &= !underflow;
    solution.diverged = diverged;
    if let Some(u) = pinned {
        for (slot, a) in solution.policy.iter_mut().zip(&u.policy) {
            if a.is_some() {
                *slot = *a;
            }
        }
        solution.unbounded = Some(u);
    }
    solution
}

/// Synchronous sweeps of `v` until settled or `max_sweeps`; returns the sweeps made and
/// whether they settled.
fn synchronous(
    backups: &Backups,
    v: &mut Vec<f64>,
    sweeps: Sweeps,
    progress: Option<&SweepProgress>,
) -> (u64, bool) {
    let segments = Segments::new(backups, v.len(), v.len());
    let mut next = v.clone();
    // Before the first sweep every segment counts as moved (and none as level): all are
    // swept.
    let mut status_before = vec![settled::MOVED; segments.count()];
    let mut status = vec![0; segments.count()];
    let mut iterations = 0;
    while iterations < sweeps.max_sweeps {
        let delta = sweep(
            backups,
            &segments,
            (v, &status_before),
            &mut next,
            &mut status,
        );
        std::mem::swap(v, &mut next);
        std::mem::swap(&mut status_before, &mut status);
        iterations += 1;
        SweepProgress::record(progress, iterations, delta);
        if delta < sweeps.tolerance {
            return (iterations, true);
        }
        if !delta.is_finite() {
            break;
        }
    }
    (iterations, false)
}

/// The Q table of `v` (one step of lookahead,
/// `Q(s, a) = sum_o p_o r_o + sum_o gamma p_o V(s'_o)` over continuing outcomes),
/// `-inf` where not allowed.
#[must_use]
pub fn q_from_v(mdp: &Mdp, discount: f64, v: &[f64]) -> Vec<f64> {
    q_of(mdp, &Backups::new(mdp, discount), v)
}

fn q_of(mdp: &Mdp, backups: &Backups, v: &[f64]) -> Vec<f64> {
    let n_actions = mdp.n_actions;
    let mut q = vec![f64::NEG_INFINITY; mdp.n_states * n_actions];
    for s in 0..mdp.n_states {
        for (p, a) in backups.pairs(s) {
            q[s * n_actions + a] = backups.q(p, v);
        }
    }
    q
}

/// How far below `best` a value still ties with it: [`TIE_TOLERANCE`] times the
/// magnitude of `best`, at most 1. Absolute for values of 1 or more (the rule CS188's
/// and Gymnasium's references are read with), relative below: on a large grid the
/// optimal values far from the goal are `gamma^k` for long paths, 1e-20 and less, and
/// an absolute margin would make every action there a tie. Equal values always tie.
#[inline]
#[must_use]
pub fn tie_margin(best: f64) -> f64 {
    TIE_TOLERANCE * best.abs().min(1.0)
}

/// `value` ties with (or beats) `best` by the rule of [`tie_margin`].
#[inline]
#[must_use]
pub fn ties(value: f64, best: f64) -> bool {
    value >= best - tie_margin(best)
}

/// The greedy action of one Q row over the actions in `mask` (tie rule in the
/// module docs); `None` when `mask` is empty. NaN entries are never chosen.
#[inline]
#[must_use]
pub fn greedy_action(q_row: &[f64], mask: u16) -> Option<usize> {
    greedy_of(mask, best_of_row(q_row, mask).1)
}

/// The best value of one Q row over the actions in `mask` (NaN entries never count;
/// `-inf` when none does) and the mask of the actions that tie with it ([`ties`]).
#[inline]
#[must_use]
pub fn best_of_row(q_row: &[f64], mask: u16) -> (f64, u16) {
    let best = mask_actions(mask)
        .map(|a| q_row[a])
        .filter(|x| !x.is_nan())
        .fold(f64::NEG_INFINITY, f64::max);
    let tied = mask_actions(mask)
        .filter(|&a| ties(q_row[a], best))
        .fold(0, |m, a| m | (1 << a));
    (best, tied)
}

/// The greedy action among the actions `tied` with the best of `mask`: the first in
/// declared order, or the first of `mask` when none ties (every entry NaN).
#[inline]
#[must_use]
pub fn greedy_of(mask: u16, tied: u16) -> Option<usize> {
    mask_actions(tied)
        .next()
        .or_else(|| mask_actions(mask).next())
}

/// The greedy policy of a Q table: `None` on terminal and wall states.
#[must_use]
pub fn greedy_policy(mdp: &Mdp, q: &[f64]) -> Vec<Option<usize>> {
    let n_actions = mdp.n_actions;
    (0..mdp.n_states)
        .map(|s| {
            if mdp.terminal[s] || mdp.wall[s] {
                None
            } else {
                greedy_action(&q[s * n_actions..(s + 1) * n_actions], mdp.allowed[s])
            }
        })
        .collect()
}

/// `V(s) = max_a Q(s, a)`, 0 where no action is allowed.
#[must_use]
pub fn v_from_q(mdp: &Mdp, q: &[f64]) -> Vec<f64> {
    let n_actions = mdp.n_actions;
    (0..mdp.n_states)
        .map(|s| {
            let mask = mdp.allowed[s];
            if mask == 0 || mdp.terminal[s] || mdp.wall[s] {
                0.0
            } else {
                // The best that NaN entries do not count in: `f64::max` ignores them.
                best_of_row(&q[s * n_actions..(s + 1) * n_actions], mask).0
            }
        })
        .collect()
}

fn finish(
    mdp: &Mdp,
    backups: &Backups,
    discount: f64,
    v: Vec<f64>,
    iterations: u64,
    settled: bool,
    v_k: bool,
) -> Solution {
    let q = q_of(mdp, backups, &v);
    let backed_up = v_from_q(mdp, &q);
    let residual = v
        .iter()
        .zip(&backed_up)
        .map(|(a, b)| if a == b { 0.0 } else { (a - b).abs() })
        .fold(0.0, f64::max);
    let policy = if v_k {
        cs188_policy(mdp, &q)
    } else if discount >= 1.0 {
        let n_actions = mdp.n_actions;
        let tied = |s: usize, a: usize| ties(q[s * n_actions + a], backed_up[s]);
        proper::proper_policy(mdp, &tied, Some(&greedy_policy(mdp, &q)))
    } else {
        greedy_policy(mdp, &q)
    };
    Solution {
        v,
        q,
        policy,
        iterations,
        converged: settled || residual == 0.0,
        residual,
        underflow: false,
        method: Method::Synchronous,
        updates: false,
        diverged: false,
        unbounded: None,
    }
}

/// CS188's order of its actions: `computeActionFromValues` takes, with exact
/// comparison, the first maximal action of `('north', 'west', 'south', 'east')`.
const CS188_ORDER: [Action; 4] = [Action::Up, Action::Left, Action::Down, Action::Right];

/// The greedy policy of `V_k` as CS188's grader takes it: the first action with the
/// exact maximum of `Q`, in CS188's order (up, left, down, right), then any other
/// action in declared order. No tolerance: CS188 compares nearly converged values
/// exactly, and a tolerance would pick another action where they differ by 1e-12.
#[must_use]
pub fn cs188_policy(mdp: &Mdp, q: &[f64]) -> Vec<Option<usize>> {
    let n_actions = mdp.n_actions;
    let position = |a: usize| {
        CS188_ORDER
            .iter()
            .position(|&x| x == mdp.actions[a])
            .unwrap_or(CS188_ORDER.len() + a)
    };
    let mut order: Vec<usize> = (0..n_actions).collect();
    order.sort_by_key(|&a| position(a));
    (0..mdp.n_states)
        .map(|s| {
            if mdp.terminal[s] || mdp.wall[s] {
                return None;
            }
            let row = &q[s * n_actions..(s + 1) * n_actions];
            let mut best: Option<usize> = None;
            for &a in order.iter().filter(|&&a| mdp.is_allowed(s, a)) {
                if best.is_none_or(|b| row[a] > row[b]) {
                    best = Some(a);
                }
            }
            best
        })
        .collect()
}

/// Policy iteration: exact evaluation ([`evaluate`]'s solver) and greedy
/// improvement, starting from the greedy policy of `V = 0` or, with discount 1, from
/// a policy that ends episodes with probability 1 wherever that is possible (an
/// improper start can leave every action looking equally infinite).
///
/// An action is replaced only by one strictly better by more than
/// [`tie_margin`], so ties cannot make it cycle. With discount 1, a state whose
/// policy may loop forever is valued `-inf` while improving (assuming, as in
/// stochastic shortest-path problems, that looping forever is worst); the result is
/// `converged` only when the policy is stable and every such value is finite.
/// The returned policy is re-extracted from the final `Q` with the usual tie rule.
#[must_use]
pub fn policy_iteration(mdp: &Mdp, discount: f64, max_improvements: u64) -> Solution {
    let n_actions = mdp.n_actions;
    let backups = Backups::new(mdp, discount);
    let mut policy = if discount >= 1.0 {
        proper::proper_policy(mdp, &|_, _| true, None)
    } else {
        greedy_policy(mdp, &q_of(mdp, &backups, &vec![0.0; mdp.n_states]))
    };
    let mut iterations = 0;
    loop {
        let (values, _) = evaluate::state_values(mdp, discount, Policy::Deterministic(&policy));
        let all_finite = values.iter().all(Option::is_some);
        let v: Vec<f64> = values
            .into_iter()
            .map(|x| x.unwrap_or(f64::NEG_INFINITY))
            .collect();
        let q = q_of(mdp, &backups, &v);
        iterations += 1;
        let mut changed = false;
        for (s, slot) in policy.iter_mut().enumerate() {
            let Some(current) = *slot else { continue };
            let row = &q[s * n_actions..(s + 1) * n_actions];
            if let Some(best) = greedy_action(row, mdp.allowed[s]) {
                if !ties(row[current], row[best]) {
                    *slot = Some(best);
                    changed = true;
                }
            }
        }
        if !changed || iterations >= max_improvements {
            let mut solution = finish(mdp, &backups, discount, v, iterations, false, false);
            solution.converged = !changed && all_finite;
            return solution;
        }
    }
}

#[cfg(test)]
mod tests;
