//! n-step SARSA and n-step Expected SARSA (Sutton & Barto, §7.2 and its end), acting with
//! a behaviour policy ([`Explore`]) on their action values.
//!
//! With `n` the learner's `steps`, after the step that observes `R_{t+1}, S_{t+1}` the
//! next action `A_{t+1}` is chosen (when the episode goes on), then the pair of time
//! `τ = t + 1 − n` (when `τ ≥ 0`) is updated:
//! `Q(S_τ, A_τ) <- Q(S_τ, A_τ) + α [G − Q(S_τ, A_τ)]` with
//! `G = Σ_{i=τ+1}^{min(τ+n, T)} γ^{i−τ−1} R_i`, plus, when `τ + n < T`, `γ^n Q(S_{τ+n}, A_{τ+n})`
//! (SARSA) or `γ^n Σ_a π(a | S_{τ+n}) Q(S_{τ+n}, a)` under the behaviour policy (Expected
//! SARSA). When the episode ends at `T`, the pairs not yet updated are, with no bootstrap.
//! When it is truncated at `S_{t+1}` (time limit or step budget), they are too, each
//! bootstrapping from `S_{t+1}` as one-step SARSA does (SARSA draws `A_{t+1}` for it).
//!
//! The last `n + 1` states, actions and rewards are kept in a ring, so memory does not
//! grow with the episode. Each update is told to the tracer with its n-step return
//! (`trace::Target::NStep`).

use super::Setup;
use super::explore::Explore;
use super::run::{Agent, Next, Step};
use super::table::Watch;
use super::td::{AnyWidth, Core};
use super::trace::{NoTrace, Tail, Target, Tracer};
use crate::rng::Rng;

pub(crate) struct NStep<'a, E, T = NoTrace> {
    core: Core<'a, E, AnyWidth, T>,
    /// n, at least 1.
    n: usize,
    expected: bool,
    /// `S_t`, `A_t` and `R_t` at index `t % (n + 1)`.
    states: Vec<usize>,
    actions: Vec<usize>,
    rewards: Vec<f64>,
    /// The time of the step being taken (`S_t` is the state it leaves).
    t: usize,
}

impl<'a, E: Explore> NStep<'a, E> {
    /// n-step SARSA, or with `expected` n-step Expected SARSA, summing `steps` rewards.
    pub fn new(setup: &Setup<'a>, explore: E, steps: u32, expected: bool, rng: &mut Rng) -> Self {
        Self::traced(setup, explore, steps, expected, rng, NoTrace)
    }
}

impl<'a, E: Explore, T: Tracer> NStep<'a, E, T> {
    /// [`NStep::new`], telling `trace` of every update.
    pub fn traced(
        setup: &Setup<'a>,
        explore: E,
        steps: u32,
        expected: bool,
        rng: &mut Rng,
        trace: T,
    ) -> Self {
        let core = Core::new(setup, explore, AnyWidth(setup.mdp.n_actions), rng, trace);
        let n = (steps as usize).max(1);
        NStep {
            core,
            n,
            expected,
            states: vec![0; n + 1],
            actions: vec![0; n + 1],
            rewards: vec![0.0; n + 1],
            t: 0,
        }
    }

    /// The table, for a test to set or read.
    #[cfg(test)]
    pub fn core_q(&mut self) -> &mut Vec<f64> {
        &mut self.core.q
    }

    fn slot(&self, t: usize) -> usize {
        t % (self.n + 1)
    }

    /// The bootstrap from `S_end`: `Q(S_end, A_end)` or its expectation.
    fn bootstrap(&self, end: usize) -> f64 {
        let s = self.states[self.slot(end)];
        if self.expected {
            let mask = self.core.mdp.allowed[s];
            self.core.explore.expected_in(s, self.core.row(s), mask)
        } else {
            self.core.row(s)[self.actions[self.slot(end)]]
        }
    }

    /// Updates the pair of time `tau` from the rewards `R_{τ+1} .. R_end` and, when
    /// `bootstrap` is given, `γ^{end−τ}` times it.
    fn update(&mut self, tau: usize, end: usize, bootstrap: Option<f64>) {
        let gamma = self.core.gamma;
        let mut g = 0.0;
        let mut discount = 1.0;
        for i in tau + 1..=end {
            g += discount * self.rewards[self.slot(i)];
            discount *= gamma;
        }
        let sum = g;
        if let Some(b) = bootstrap {
            g += discount * b;
        }
        let (s, a) = (self.states[self.slot(tau)], self.actions[self.slot(tau)]);
        let change = self.core.update(s, a, g);
        if T::ON {
            let tail = bootstrap.map(|value| {
                let next = self.states[self.slot(end)];
                let action = (!self.expected).then(|| self.actions[self.slot(end)]);
                Tail {
                    next,
                    action,
                    value,
                    state_value: false,
                }
            });
            let target = Target::NStep {
                t: tau as u64 + 1,
                // at most n rewards, and n came from a u32
                rewards: (end - tau) as u32,
                sum,
                discount,
                tail,
            };
            self.core.record(s, a, change, target);
        }
    }
}

impl<E: Explore, T: Tracer> Agent for NStep<'_, E, T> {
    fn begin_episode(&mut self, episode: u64) {
        self.core.begin_episode(episode);
        self.t = 0;
    }

    fn first_action(&mut self, s: usize, rng: &mut Rng) -> usize {
        let a = self.core.act(s, rng);
        self.states[0] = s;
        self.actions[0] = a;
        a
    }

    fn step(&mut self, _s: usize, _a: usize, step: &Step, next: Next, rng: &mut Rng) -> usize {
        let end = self.t + 1;
        let slot = self.slot(end);
        self.rewards[slot] = step.reward;
        self.states[slot] = step.next;
        // The pairs from `first` to `end - 1` are still to be updated.
        let first = end.saturating_sub(self.n);
        if next == Next::Ended {
            for tau in first..end {
                self.update(tau, end, None);
            }
            return 0;
        }
        // SARSA bootstraps from the action it draws, at a truncation too (as one-step
        // SARSA does); Expected SARSA draws only when the episode goes on.
        let chosen = if next == Next::Continue || !self.expected {
            self.core.act(step.next, rng)
        } else {
            0
        };
        self.actions[slot] = chosen;
        let b = self.bootstrap(end);
        if next == Next::Truncated {
            for tau in first..end {
                self.update(tau, end, Some(b));
            }
        } else if let Some(tau) = end.checked_sub(self.n) {
            self.update(tau, end, Some(b));
        }
        self.t = end;
        chosen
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
