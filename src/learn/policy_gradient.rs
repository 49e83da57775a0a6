//! Policy-gradient learners on a table of softmax preferences θ(s, a):
//! `π(a | s) = exp θ(s, a) / sum_b exp θ(s, b)` over the allowed actions, sampled
//! with one uniform draw. θ starts at 0 (the uniform policy); the learner's
//! exploration setting is not used. The state-value table `v` starts from the
//! learner's initial values and uses its step size α; the policy step size is β
//! (`policy_step_size`). For softmax, `∇ ln π(A | s) = 1[b = A] - π(b | s)` for each `b`.
//!
//! REINFORCE (Sutton & Barto §13.3-13.4), after each complete episode, for
//! `t = 0 .. T-1` with `G_t = sum_{k>t} γ^{k-t-1} R_k` and `δ = G_t - v(S_t)`:
//! `v(S_t) += α δ`, then `θ(S_t, b) += β γ^t (G_t - b(S_t)) (1[b = A_t] - π(b | S_t))`,
//! with the baseline `b(S_t) = v(S_t)` before its update when `baseline` is set and
//! 0 otherwise (then `v` is only tracked, as an every-visit Monte Carlo estimate
//! of the policy's value). An episode cut short by the step budget is discarded.
//!
//! One-step actor-critic (§13.5), after every step: `δ = R + γ v(S') - v(S)`
//! (`v(S') = 0` when the episode ended; bootstrapped when truncated), `v(S) += α δ`,
//! `θ(S, b) += β I δ (1[b = A] - π(b | S))`, `I <- γ I` (`I = 1` at the start).
//!
//! The reported table `q` is θ (`-inf` where not allowed), the greedy policy is
//! its argmax, and `v` is the critic (or baseline) table.

use super::Setup;
use super::explore::{MAX_ACTIONS, sample_weights, softmax_weights};
use super::run::{Agent, Next, Step};
use super::table::{Scheduled, StepSizes, Watch, initial_preferences, initial_v};
use super::trace::{Choice, Entry, NoTrace, Policy, Target, Tracer, Update, is_best};
use crate::model::Mdp;
use crate::rng::Rng;

/// The softmax actor and the state-value table both learners share.
struct Actor<'a, T> {
    mdp: &'a Mdp,
    theta: Vec<f64>,
    v: Vec<f64>,
    n_actions: usize,
    alpha: StepSizes,
    beta: Scheduled,
    gamma: f64,
    watch: Watch,
    trace: T,
}

impl<'a, T: Tracer> Actor<'a, T> {
    fn new(setup: &Setup<'a>, rng: &mut Rng, trace: T) -> Actor<'a, T> {
        let mdp = setup.mdp;
        Actor {
            mdp,
            theta: initial_preferences(mdp),
            v: initial_v(mdp, &setup.learner.initial, rng),
            n_actions: mdp.n_actions,
            alpha: StepSizes::new(&setup.learner.step_size, mdp.n_states),
            beta: Scheduled::new(&setup.learner.policy_step_size),
            gamma: setup.learner.discount,
            watch: Watch::new(setup.watch, mdp.n_states),
            trace,
        }
    }

    fn begin_episode(&mut self, episode: u64) {
        self.alpha.begin_episode(episode);
        self.beta.begin_episode(episode);
    }

    #[inline(always)]
    fn row(&self, s: usize) -> &[f64] {
        &self.theta[s * self.n_actions..(s + 1) * self.n_actions]
    }

    /// π(· | s) into `probs`.
    #[inline]
    fn policy(&self, s: usize, probs: &mut [f64; MAX_ACTIONS]) {
        let sum = softmax_weights(self.row(s), self.mdp.allowed[s], 1.0, probs);
        for p in probs.iter_mut() {
            *p /= sum;
        }
    }

    #[inline(always)]
    fn act(&self, s: usize, rng: &mut Rng) -> usize {
        let mut w = [0.0; MAX_ACTIONS];
        let sum = softmax_weights(self.row(s), self.mdp.allowed[s], 1.0, &mut w);
        let a = sample_weights(&w, sum, self.mdp.allowed[s], rng);
        if T::ON {
            self.trace.choice(Choice {
                greedy: is_best(self.row(s), self.mdp.allowed[s], a),
                policy: Policy::Preferences(w[a] / sum),
            });
        }
        a
    }

    /// `v(s) += α (target - v(s))`; returns `target - v(s)` before the update. `shown`
    /// is the target as the trace writes it.
    #[inline]
    fn learn_value(&mut self, s: usize, target: f64, shown: Target) -> f64 {
        let old = self.v[s];
        let delta = target - old;
        let alpha = self.alpha.next(s);
        self.v[s] += alpha * delta;
        if T::ON {
            self.trace.update(Update::Value {
                entry: Entry::V { state: s },
                old,
                alpha,
                target: shown,
                new: self.v[s],
            });
        }
        delta
    }

    /// `θ(s, ·) += β weight signal ∇ ln π(a | s)`.
    #[inline]
    fn push_policy(&mut self, s: usize, a: usize, beta: f64, weight: f64, signal: f64) {
        let scale = beta * weight * signal;
        let mut probs = [0.0; MAX_ACTIONS];
        self.policy(s, &mut probs);
        let old = self.theta[s * self.n_actions + a];
        let mut largest: f64 = 0.0;
        for b in crate::plan::mask_actions(self.mdp.allowed[s]) {
            let grad = if b == a { 1.0 - probs[b] } else { -probs[b] };
            let delta = scale * grad;
            self.theta[s * self.n_actions + b] += delta;
            largest = largest.max(delta.abs());
        }
        self.watch.touch(s, largest);
        if T::ON {
            self.trace.update(Update::Preference {
                state: s,
                action: a,
                old,
                beta,
                weight,
                signal,
                prob: probs[a],
                new: self.theta[s * self.n_actions + a],
            });
        }
    }
}

pub(crate) struct Reinforce<'a, T = NoTrace> {
    actor: Actor<'a, T>,
    baseline: bool,
    trajectory: Vec<(u32, u32, f64)>,
    returns: Vec<f64>,
}

impl<'a> Reinforce<'a> {
    pub fn new(setup: &Setup<'a>, baseline: bool, rng: &mut Rng) -> Self {
        Self::traced(setup, baseline, rng, NoTrace)
    }
}

impl<'a, T: Tracer> Reinforce<'a, T> {
    pub fn traced(setup: &Setup<'a>, baseline: bool, rng: &mut Rng, trace: T) -> Self {
        Reinforce {
            actor: Actor::new(setup, rng, trace),
            baseline,
            trajectory: Vec::new(),
            returns: Vec::new(),
        }
    }

    fn learn(&mut self) {
        let gamma = self.actor.gamma;
        self.returns.clear();
        self.returns.resize(self.trajectory.len(), 0.0);
        let mut g = 0.0;
        for (t, &(_, _, r)) in self.trajectory.iter().enumerate().rev() {
            g = r + gamma * g;
            self.returns[t] = g;
        }
        let beta = self.actor.beta.value;
        let mut discount = 1.0;
        for (t, &(s, a, _)) in self.trajectory.iter().enumerate() {
            let (s, g) = (s as usize, self.returns[t]);
            let shown = Target::Return { t: t as u64 + 1, g };
            let delta = self.actor.learn_value(s, g, shown);
            let advantage = if self.baseline { delta } else { g };
            self.actor
                .push_policy(s, a as usize, beta, discount, advantage);
            discount *= gamma;
        }
    }
}

impl<T: Tracer> Agent for Reinforce<'_, T> {
    fn begin_episode(&mut self, episode: u64) {
        self.actor.begin_episode(episode);
        self.trajectory.clear();
    }

    fn first_action(&mut self, s: usize, rng: &mut Rng) -> usize {
        self.actor.act(s, rng)
    }

    #[inline]
    // states and actions fit u32
    fn step(&mut self, s: usize, a: usize, step: &Step, next: Next, rng: &mut Rng) -> usize {
        self.trajectory.push((s as u32, a as u32, step.reward));
        if next == Next::Continue {
            self.actor.act(step.next, rng)
        } else {
            0
        }
    }

    fn end_episode(&mut self, complete: bool) {
        if complete {
            self.learn();
        }
        self.trajectory.clear();
    }

    fn watch(&mut self) -> &mut Watch {
        &mut self.actor.watch
    }

    fn row(&self, s: usize, out: &mut [f64]) {
        out.copy_from_slice(self.actor.row(s));
    }

    fn finish(self) -> (Vec<f64>, Option<Vec<f64>>) {
        (self.actor.theta, Some(self.actor.v))
    }
}

pub(crate) struct ActorCritic<'a, T = NoTrace> {
    actor: Actor<'a, T>,
    /// `I = γ^t`.
    weight: f64,
}

impl<'a> ActorCritic<'a> {
    pub fn new(setup: &Setup<'a>, rng: &mut Rng) -> Self {
        Self::traced(setup, rng, NoTrace)
    }
}

impl<'a, T: Tracer> ActorCritic<'a, T> {
    pub fn traced(setup: &Setup<'a>, rng: &mut Rng, trace: T) -> Self {
        ActorCritic {
            actor: Actor::new(setup, rng, trace),
            weight: 1.0,
        }
    }
}

impl<T: Tracer> Agent for ActorCritic<'_, T> {
    fn begin_episode(&mut self, episode: u64) {
        self.actor.begin_episode(episode);
        self.weight = 1.0;
    }

    fn first_action(&mut self, s: usize, rng: &mut Rng) -> usize {
        self.actor.act(s, rng)
    }

    #[inline(always)]
    fn step(&mut self, s: usize, a: usize, step: &Step, next: Next, rng: &mut Rng) -> usize {
        let gamma = self.actor.gamma;
        let (future, shown) = if next == Next::Ended {
            (
                0.0,
                Target::Reward {
                    reward: step.reward,
                },
            )
        } else {
            let value = self.actor.v[step.next];
            let shown = Target::Bootstrap {
                reward: step.reward,
                gamma,
                next: step.next,
                value,
            };
            (gamma * value, shown)
        };
        let delta = self.actor.learn_value(s, step.reward + future, shown);
        let beta = self.actor.beta.value;
        self.actor.push_policy(s, a, beta, self.weight, delta);
        self.weight *= gamma;
        if next == Next::Continue {
            self.actor.act(step.next, rng)
        } else {
            0
        }
    }

    fn end_episode(&mut self, _complete: bool) {}

    fn watch(&mut self) -> &mut Watch {
        &mut self.actor.watch
    }

    fn row(&self, s: usize, out: &mut [f64]) {
        out.copy_from_slice(self.actor.row(s));
    }

    fn finish(self) -> (Vec<f64>, Option<Vec<f64>>) {
        (self.actor.theta, Some(self.actor.v))
    }
}
