//! CS188's asynchronous planners (project 3, q4 and q5) on an [`Mdp`]'s backups: in-place
//! (cyclic) value iteration and prioritized sweeping. Each takes `V` (all zeros, or the
//! pinned `+inf` of unbounded states) and updates it in place; the caller finishes the
//! [`super::Solution`].
//!
//! Both follow CS188's state order: `mdp.getStates()` lists the absorbing
//! `TERMINAL_STATE` first (rlscript has no such state: that slot is an idle update),
//! then every non-wall cell column by column from the left, bottom to top.
//!
//! - **In-place** with [`Sweeps::exactly`]`(k)`: `k` single-state updates, update `i`
//!   on slot `i mod (cells + 1)` of that cycle, `V(s) = max_a Q(s, a)` from the current
//!   `V`; an update of the idle slot or a terminal cell changes nothing but counts.
//!   To tolerance, whole passes over the grid take the fast sweeping method's four
//!   orders in turn (`sweeping_pass`), from a lower bound of `V*` (below 1 discount;
//!   see `start_from_below`) until a pass settles by the stopping rule of [`super`].
//! - **Prioritized**: every state with an action is queued with priority its Bellman
//!   error `|max_a Q(s, a) - V(s)|`, in CS188's order; then each update pops the state
//!   of the largest error (the earliest queued among equal ones, as CS188's heap of
//!   `(priority, count)`), updates it, and queues each predecessor (a state with a
//!   non-zero probability of moving into it) whose error is above θ, or raises its
//!   priority if it is queued lower. With [`Sweeps::exactly`]`(k)` it stops after `k`
//!   updates with CS188's absolute θ ([`Sweeps::theta`]); to tolerance, θ is the
//!   tolerance, the error is measured as the stopping rule measures a change, and it
//!   settles when the queue is empty.

use super::backups::Backups;
use super::queue::Queue;
use super::settled::{self, Segments, Stamps};
use super::{SweepProgress, Sweeps, max_scaled_change, scaled_change};
use crate::model::Mdp;

/// CS188's default θ of prioritized sweeping.
pub const CS188_THETA: f64 = 1e-5;

/// CS188's state order: `None` for its `TERMINAL_STATE`, then the non-wall cells column
/// by column from the left, bottom to top.
fn cs188_cycle(mdp: &Mdp) -> Vec<Option<usize>> {
    let mut cycle = Vec::with_capacity(mdp.n_states + 1);
    cycle.push(None);
    for x in 0..mdp.cols {
        for y in 0..mdp.rows {
            let s = (mdp.rows - 1 - y) * mdp.cols + x;
            if !mdp.wall[s] {
                cycle.push(Some(s));
            }
        }
    }
    cycle
}

/// In-place value iteration (module docs); returns the iterations made (updates with
/// [`Sweeps::exactly`], passes otherwise) and whether it settled.
pub(super) fn in_place(
    mdp: &Mdp,
    backups: &Backups,
    v: &mut [f64],
    discount: f64,
    sweeps: Sweeps,
    progress: Option<&SweepProgress>,
) -> (u64, bool) {
    let update = |v: &mut [f64], slot: Option<usize>| -> f64 {
        match slot {
            Some(s) if backups.has_pairs(s) => {
                let value = backups.backup(s, v);
                let change = scaled_change(value, v[s]);
                v[s] = value;
                change
            }
            _ => 0.0,
        }
    };
    if sweeps.tolerance <= 0.0 {
        let cycle = cs188_cycle(mdp);
        let len = cycle.len() as u64;
        for i in 0..sweeps.max_sweeps {
            // `i % len` < `len`, a `usize` length.
            #[allow(clippy::cast_possible_truncation)]
            let change = update(v, cycle[(i % len) as usize]);
            if (i + 1) % len == 0 {
                SweepProgress::record(progress, i + 1, change);
            }
        }
        return (sweeps.max_sweeps, false);
    }
    start_from_below(backups, v, discount);
    let segments = Segments::new(backups, v.len(), mdp.cols);
    let mut stamps = Stamps::new(segments.count());
    for pass in 0..sweeps.max_sweeps {
        let delta = sweeping_pass(backups, (&segments, &mut stamps), v, mdp.rows, pass);
        SweepProgress::record(progress, pass + 1, delta);
        if delta < sweeps.tolerance {
            return (pass + 1, true);
        }
        if !delta.is_finite() {
            return (pass + 1, false);
        }
    }
    (sweeps.max_sweeps, false)
}

/// Pass `pass` to tolerance, in place; returns the largest scaled change. The order is
/// free there (the fixpoint is the same): the four orders of the fast sweeping method
/// (Zhao, 2005) in turn, rows top down or bottom up, each row left to right or right
/// to left. On a grid whose optimal paths go one way a pass in that direction carries
/// a value across the whole grid, whatever the corner of the goal. Each row is read as
/// it lies in memory: CS188's column order strides a row a step, a cache miss a state
/// on a large grid (174 ns a state at 1000 x 1000).
fn sweeping_pass(
    backups: &Backups,
    (segments, stamps): (&Segments, &mut Stamps),
    v: &mut [f64],
    rows: usize,
    pass: u64,
) -> f64 {
    const ORDERS: [(bool, bool); 4] = [(true, true), (false, false), (true, false), (false, true)];
    let (down, right) = ORDERS[(pass % 4) as usize];
    let per_row = segments.per_row();
    let mut delta: f64 = 0.0;
    for i in 0..rows {
        let row = if down { i } else { rows - 1 - i };
        for j in 0..per_row {
            let g = row * per_row + if right { j } else { per_row - 1 - j };
            // A segment whose reads are as they were when it last backed up to the same
            // bits would do so again (`settled`): skipping it changes no value.
            if !stamps.reads_a_change(segments, g) {
                continue;
            }
            let mut moved = false;
            let states = segments.states(g);
            for k in 0..states.len() {
                let s = if right {
                    states.start + k
                } else {
                    states.end - 1 - k
                };
                if backups.has_pairs(s) {
                    let value = backups.backup(s, v);
                    moved |= settled::moved(value, v[s]);
                    delta = max_scaled_change(delta, value, v[s]);
                    v[s] = value;
                }
            }
            stamps.record(g, moved);
        }
    }
    delta
}

/// To tolerance with discount below 1, in-place passes start every state with an
/// action from `L = min(0, min R(s, a)) / (1 - gamma)`, a lower bound of `V*`
/// (`T(V) >= min R + gamma L >= L` when `V >= L`), instead of 0: the values then rise
/// to `V*` and a pass carries the goal's news as far as its order allows. From 0, with
/// negative rewards, two states that point at each other look better than the goal
/// and fall only by a factor gamma a pass, so passes did no better than sweeps (746
/// against 841 on a 300 x 300 grid with reward -1 a step). The fixpoint is the same.
pub(super) fn start_from_below(backups: &Backups, v: &mut [f64], discount: f64) {
    if discount >= 1.0 {
        return;
    }
    let low = backups.min_reward() / (1.0 - discount);
    for (s, x) in v.iter_mut().enumerate() {
        if backups.has_pairs(s) {
            *x = low;
        }
    }
}

/// Each state's predecessors, in state order, as compressed rows.
struct Predecessors {
    start: Vec<usize>,
    states: Vec<u32>,
}

impl Predecessors {
    fn of(backups: &Backups, n_states: usize) -> Predecessors {
        let mut edges: Vec<(u32, u32)> = Vec::new();
        for s in 0..n_states {
            // State indices fit u32, as the backups' own do.
            #[allow(clippy::cast_possible_truncation)]
            edges.extend(backups.successors(s).iter().map(|&next| (next, s as u32)));
        }
        edges.sort_unstable();
        edges.dedup();
        let mut start = vec![0; n_states + 1];
        for &(next, _) in &edges {
            start[next as usize + 1] += 1;
        }
        for s in 0..n_states {
            start[s + 1] += start[s];
        }
        let states = edges.into_iter().map(|(_, s)| s).collect();
        Predecessors { start, states }
    }

    fn of_state(&self, s: usize) -> impl Iterator<Item = usize> + '_ {
        self.states[self.start[s]..self.start[s + 1]]
            .iter()
            .map(|&p| p as usize)
    }
}

/// Prioritized sweeping (module docs); returns the updates made and whether the queue
/// emptied.
pub(super) fn prioritized(
    mdp: &Mdp,
    backups: &Backups,
    v: &mut [f64],
    sweeps: Sweeps,
    progress: Option<&SweepProgress>,
) -> (u64, bool) {
    let exactly = sweeps.tolerance <= 0.0;
    let (theta, max_updates) = if exactly {
        (sweeps.theta, sweeps.max_sweeps)
    } else {
        let n = mdp.n_states.max(1) as u64;
        (sweeps.tolerance, sweeps.max_sweeps.saturating_mul(n))
    };
    // CS188 compares absolute errors; to tolerance, errors are measured as changes are.
    let error = |v: &[f64], s: usize| {
        let best = backups.backup(s, v);
        if exactly {
            (v[s] - best).abs()
        } else {
            scaled_change(best, v[s])
        }
    };
    // A pinned `+inf` state (unbounded return) is never queued: its error is NaN.
    let plannable = |v: &[f64], s: usize| backups.has_pairs(s) && v[s].is_finite();
    let predecessors = Predecessors::of(backups, mdp.n_states);
    let mut queue = Queue::new(mdp.n_states);
    for s in cs188_cycle(mdp).into_iter().flatten() {
        if plannable(v, s) {
            queue.update(s, error(v, s));
        }
    }
    let every = mdp.n_states.max(1) as u64;
    let mut updates = 0;
    while updates < max_updates {
        let Some(s) = queue.pop() else {
            // With `exactly`, only a fixpoint counts as converged (`finish` checks it).
            return (updates, !exactly);
        };
        let value = backups.backup(s, v);
        let change = scaled_change(value, v[s]);
        v[s] = value;
        updates += 1;
        if updates % every == 0 {
            SweepProgress::record(progress, updates, change);
        }
        for p in predecessors.of_state(s) {
            if plannable(v, p) {
                let e = error(v, p);
                if e > theta {
                    queue.update(p, e);
                }
            }
        }
    }
    (updates, !exactly && queue.is_empty())
}
