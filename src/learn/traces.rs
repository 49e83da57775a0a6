//! SARSA(λ) and Watkins's Q(λ) (Sutton & Barto, §12.7 and §12.10, tabular): one-step
//! TD errors spread over every state-action by an eligibility trace `z`.
//!
//! On each step `(S, A, R, S')`: the trace of `(S, A)` grows, `z(S, A) <- z(S, A) + 1`
//! (`traces accumulating`) or `z(S, A) <- 1` (`traces replacing`); then the TD error is
//! - SARSA(λ): `δ = R + γ Q(S', A') − Q(S, A)`, `A'` chosen by the behaviour policy and
//!   then taken;
//! - Watkins's Q(λ): `δ = R + γ max_a Q(S', a) − Q(S, A)`, `A'` chosen the same way;
//!
//! and `δ = R − Q(S, A)` when the episode ended at `S'`. Every pair moves,
//! `Q(s, a) <- Q(s, a) + α δ z(s, a)`, with α the step size of `(S, A)`'s update; then the
//! traces decay, `z <- γ λ z`, except that Watkins's Q(λ) cuts them all to 0 when `A'` is
//! not greedy (its value is below the maximum of `Q(S', ·)`: an exploratory action). Traces
//! start each episode at 0.
//!
//! Only the pairs with a trace are visited: they are listed in the order they were first
//! visited, and a trace that decays to exactly 0 leaves the list, so a step costs the
//! number of pairs with a trace, not the size of the table.
//!
//! The tracer is told the TD error with the trace of `(S, A)` (`trace::Update::TdError`),
//! each pair it moves (`Eligible`), then how the traces decayed or were cut (`Traces`).

use super::Setup;
use super::explore::{Explore, row_max};
use super::run::{Agent, Next, Step};
use super::table::Watch;
use super::td::{AnyWidth, Core};
use super::trace::{Entry, NoTrace, Target, Tracer, Update, argmax};
use crate::rng::Rng;
use crate::scenario::Traces;

pub(crate) struct Eligibility<'a, E, T = NoTrace> {
    core: Core<'a, E, AnyWidth, T>,
    lambda: f64,
    traces: Traces,
    /// Watkins's Q(λ); SARSA(λ) when false.
    watkins: bool,
    /// Per entry `s * n_actions + a`.
    z: Vec<f64>,
    /// The entries whose trace is not 0, in the order they were first visited.
    active: Vec<usize>,
}

impl<'a, E: Explore> Eligibility<'a, E> {
    pub fn new(
        setup: &Setup<'a>,
        explore: E,
        params: (f64, Traces),
        watkins: bool,
        rng: &mut Rng,
    ) -> Self {
        Self::traced(setup, explore, params, watkins, rng, NoTrace)
    }
}

impl<'a, E: Explore, T: Tracer> Eligibility<'a, E, T> {
    /// [`Eligibility::new`], telling `trace` of every update.
    pub fn traced(
        setup: &Setup<'a>,
        explore: E,
        (lambda, traces): (f64, Traces),
        watkins: bool,
        rng: &mut Rng,
        trace: T,
    ) -> Self {
        let core = Core::new(setup, explore, AnyWidth(setup.mdp.n_actions), rng, trace);
        let len = core.q.len();
        Eligibility {
            core,
            lambda,
            traces,
            watkins,
            z: vec![0.0; len],
            active: Vec::new(),
        }
    }

    /// Learns from `(s, a, r)` with `next` the pair taken next, `None` when the episode
    /// ended. Separate from the choice of `A'` so that a test can give it.
    pub fn learn(&mut self, s: usize, a: usize, r: f64, next: Option<(usize, usize)>) {
        let n = self.core.mdp.n_actions;
        let i = s * n + a;
        if self.z[i] == 0.0 {
            self.active.push(i);
        }
        self.z[i] = match self.traces {
            Traces::Accumulating => self.z[i] + 1.0,
            Traces::Replacing => 1.0,
        };
        let gamma = self.core.gamma;
        let (target, greedy, shown) = match next {
            None => (r, true, Target::Reward { reward: r }),
            Some((s2, a2)) => {
                let row = self.core.row(s2);
                let best = row_max(row);
                if self.watkins {
                    let shown = Target::Max {
                        reward: r,
                        gamma,
                        next: s2,
                        action: if T::ON {
                            argmax(row, self.core.mdp.allowed[s2])
                        } else {
                            0
                        },
                        value: best,
                    };
                    (r + gamma * best, row[a2] >= best, shown)
                } else {
                    let shown = Target::Next {
                        reward: r,
                        gamma,
                        next: s2,
                        action: a2,
                        value: row[a2],
                    };
                    (r + gamma * row[a2], true, shown)
                }
            }
        };
        let alpha = self.core.alpha.next(i);
        let delta = target - self.core.q[i];
        let step = alpha * delta;
        let trace = self.core.trace;
        if T::ON {
            trace.update(Update::TdError {
                entry: entry(i, n),
                old: self.core.q[i],
                target: shown,
                delta,
                alpha,
                trace: self.z[i],
            });
        }
        for &j in &self.active {
            let old = self.core.q[j];
            let change = step * self.z[j];
            self.core.q[j] += change;
            self.core.watch.touch(j / n, change);
            if T::ON {
                trace.update(Update::Eligible {
                    entry: entry(j, n),
                    old,
                    alpha,
                    delta,
                    trace: self.z[j],
                    new: self.core.q[j],
                });
            }
        }
        let decay = gamma * self.lambda;
        let cut = next.is_none() || !greedy;
        if cut {
            self.clear();
        } else {
            let z = &mut self.z;
            self.active.retain(|&j| {
                z[j] *= decay;
                z[j] != 0.0
            });
        }
        if T::ON {
            trace.update(Update::Traces {
                decay,
                cut,
                // pairs with a trace are at most the table's entries, which fit u32
                pairs: self.active.len() as u32,
            });
        }
    }

    /// The table, for a test to set or read.
    #[cfg(test)]
    pub fn core_q(&mut self) -> &mut Vec<f64> {
        &mut self.core.q
    }

    fn clear(&mut self) {
        for &j in &self.active {
            self.z[j] = 0.0;
        }
        self.active.clear();
    }
}

/// The table entry of index `i` of rows of `n` actions.
fn entry(i: usize, n: usize) -> Entry {
    Entry::Q {
        state: i / n,
        action: i % n,
    }
}

impl<E: Explore, T: Tracer> Agent for Eligibility<'_, E, T> {
    fn begin_episode(&mut self, episode: u64) {
        self.core.begin_episode(episode);
        self.clear();
    }

    fn first_action(&mut self, s: usize, rng: &mut Rng) -> usize {
        self.core.act(s, rng)
    }

    fn step(&mut self, s: usize, a: usize, step: &Step, next: Next, rng: &mut Rng) -> usize {
        if next == Next::Ended {
            self.learn(s, a, step.reward, None);
            return 0;
        }
        let chosen = self.core.act(step.next, rng);
        self.learn(s, a, step.reward, Some((step.next, chosen)));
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
