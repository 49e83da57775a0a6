//! Prioritized sweeping for a deterministic environment (Sutton & Barto, §8.4 box).
//!
//! On each real step `(S, A, R, S')`:
//! 1. `Model(S, A) <- R, S'` (and whether it ended), as Dyna-Q's model;
//! 2. `P = |R + γ max_a Q(S', a) − Q(S, A)|` (no bootstrap when it ended); if `P > θ`,
//!    `(S, A)` enters the queue with priority `P`;
//! 3. up to `planning steps` times, while the queue is not empty: its first pair
//!    `(S, A)` is taken out and updated from the model,
//!    `Q(S, A) <- Q(S, A) + α [R + γ max_a Q(S', a) − Q(S, A)]`; then every pair `(S̄, Ā)`
//!    the model predicts to lead to `S` is queued with priority
//!    `P = |R̄ + γ max_a Q(S, a) − Q(S̄, Ā)|` when `P > θ`.
//!
//! Q changes only through the queue, as in the box. A pair already in the queue keeps
//! the higher of its two priorities; equal priorities leave in the order they entered.
//! The predecessors of a state are listed in the order the model first predicted them
//! (and checked against the model when read), so no hash-map order reaches the result.
//!
//! The tracer is told of each pair queued (`trace::Update::Queued`) and each update
//! from the model (`Planned`).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::Setup;
use super::dyna::{Model, model_shown, model_target, planned};
use super::explore::Explore;
use super::run::{Agent, Next, Step};
use super::table::Watch;
use super::td::{AnyWidth, Core};
use super::trace::{Entry, NoTrace, Target, Tracer, Update};
use crate::rng::Rng;

/// A queued pair: the highest priority first, then the earliest.
struct Queued {
    priority: f64,
    order: u64,
    entry: usize,
}

impl PartialEq for Queued {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Queued {}

impl PartialOrd for Queued {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Queued {
    fn cmp(&self, other: &Self) -> Ordering {
        self.priority
            .total_cmp(&other.priority)
            .then_with(|| other.order.cmp(&self.order))
    }
}

pub(crate) struct PrioritizedSweeping<'a, E, T = NoTrace> {
    core: Core<'a, E, AnyWidth, T>,
    model: Model,
    planning: u32,
    theta: f64,
    queue: BinaryHeap<Queued>,
    /// Per entry, its priority in the queue; 0 when it is not queued (priorities
    /// exceed θ ≥ 0). A heap item with another priority is stale and skipped.
    queued: Vec<f64>,
    order: u64,
    /// Per state, the entries predicted to lead to it.
    predecessors: Vec<Vec<u32>>,
}

impl<'a, E: Explore> PrioritizedSweeping<'a, E> {
    pub fn new(setup: &Setup<'a>, explore: E, planning: u32, theta: f64, rng: &mut Rng) -> Self {
        Self::traced(setup, explore, (planning, theta), rng, NoTrace)
    }
}

impl<'a, E: Explore, T: Tracer> PrioritizedSweeping<'a, E, T> {
    /// [`PrioritizedSweeping::new`] with its `(planning steps, θ)`, telling `trace` of
    /// every update.
    pub fn traced(
        setup: &Setup<'a>,
        explore: E,
        (planning, theta): (u32, f64),
        rng: &mut Rng,
        trace: T,
    ) -> Self {
        let mdp = setup.mdp;
        let core = Core::new(setup, explore, AnyWidth(mdp.n_actions), rng, trace);
        let len = core.q.len();
        PrioritizedSweeping {
            core,
            model: Model::new(mdp.n_states, mdp.n_actions),
            planning,
            theta,
            queue: BinaryHeap::new(),
            queued: vec![0.0; len],
            order: 0,
            predecessors: vec![Vec::new(); mdp.n_states],
        }
    }

    /// Queues entry `i` when its model's TD error exceeds θ.
    fn consider(&mut self, i: usize) {
        let p = (model_target(&self.core, &self.model, i, 0.0) - self.core.q[i]).abs();
        if p > self.theta && p > self.queued[i] {
            self.queued[i] = p;
            self.queue.push(Queued {
                priority: p,
                order: self.order,
                entry: i,
            });
            self.order += 1;
            if T::ON {
                let n = self.core.mdp.n_actions;
                self.core.trace.update(Update::Queued {
                    entry: Entry::Q {
                        state: i / n,
                        action: i % n,
                    },
                    priority: p,
                });
            }
            if self.queue.len() > 2 * self.queued.len() + 64 {
                self.compact();
            }
        }
    }

    /// Drops the stale items, so the heap stays within twice the table's size.
    fn compact(&mut self) {
        let queued = &self.queued;
        let live: Vec<Queued> = std::mem::take(&mut self.queue)
            .into_vec()
            .into_iter()
            .filter(|q| queued[q.entry] == q.priority)
            .collect();
        self.queue = BinaryHeap::from(live);
    }

    /// The first pair of the queue, skipping stale items.
    fn pop(&mut self) -> Option<usize> {
        while let Some(q) = self.queue.pop() {
            if self.queued[q.entry] == q.priority {
                self.queued[q.entry] = 0.0;
                return Some(q.entry);
            }
        }
        None
    }

    fn learn(&mut self, s: usize, a: usize, step: &Step, ended: bool) {
        let n = self.core.mdp.n_actions;
        let i = s * n + a;
        let before = self.model.record(i, step, ended, None);
        if before != Some(self.model.next[i]) {
            let list = &mut self.predecessors[step.next];
            // entries fit u32 (states and actions do)
            if !list.contains(&(i as u32)) {
                list.push(i as u32);
            }
        }
        self.consider(i);
        for _ in 0..self.planning {
            let Some(j) = self.pop() else { break };
            let shown = if T::ON {
                model_shown(&self.core, &self.model, j)
            } else {
                Target::Reward { reward: 0.0 }
            };
            let target = model_target(&self.core, &self.model, j, 0.0);
            let state = j / n;
            let change = self.core.update(state, j % n, target);
            if T::ON {
                self.core.trace.update(planned(j, n, change, shown, 0.0));
            }
            for k in 0..self.predecessors[state].len() {
                let p = self.predecessors[state][k] as usize;
                if !self.model.ended[p] && self.model.next[p] as usize == state {
                    self.consider(p);
                }
            }
        }
    }
}

impl<E: Explore, T: Tracer> Agent for PrioritizedSweeping<'_, E, T> {
    fn begin_episode(&mut self, episode: u64) {
        self.core.begin_episode(episode);
    }

    fn first_action(&mut self, s: usize, rng: &mut Rng) -> usize {
        self.core.act(s, rng)
    }

    fn step(&mut self, s: usize, a: usize, step: &Step, next: Next, rng: &mut Rng) -> usize {
        self.learn(s, a, step, next == Next::Ended);
        if next == Next::Continue {
            self.core.act(step.next, rng)
        } else {
            0
        }
    }

    fn end_episode(&mut self, _complete: bool) {}

    fn watch(&mut self) -> &mut Watch {
        &mut self.core.watch
    }

    fn row(&self, s: usize, out: &mut [f64]) {
        out.copy_from_slice(self.core.row(s));
    }

    fn finish(self) -> (Vec<f64>, Option<Vec<f64>>) {
        (self.core.q, None)
    }
}
