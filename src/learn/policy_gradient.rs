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
use crate::model::Mdp;
use crate::rng::Rng;

/// The softmax actor and the state-value table both learners share.
struct Actor<'a> {
    mdp: &'a Mdp,
    theta: Vec<f64>,
    v: Vec<f64>,
    n_actions: usize,
    alpha: StepSizes,
    beta: Scheduled,
    gamma: f64,
    watch: Watch,
}

impl<'a> Actor<'a> {
    fn new(setup: &Setup<'a>, rng: &mut Rng) -> Actor<'a> {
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
        sample_weights(&w, sum, self.mdp.allowed[s], rng)
    }

    /// `v(s) += α (target - v(s))`; returns `target - v(s)` before the update.
    #[inline]
    fn learn_value(&mut self, s: usize, target: f64) -> f64 {
        let delta = target - self.v[s];
        self.v[s] += self.alpha.next(s) * delta;
        delta
    }

    /// `θ(s, ·) += scale ∇ ln π(a | s)`.
    #[inline]
    fn push_policy(&mut self, s: usize, a: usize, scale: f64) {
        let mut probs = [0.0; MAX_ACTIONS];
        self.policy(s, &mut probs);
        let mut largest: f64 = 0.0;
        for b in crate::plan::mask_actions(self.mdp.allowed[s]) {
            let grad = if b == a { 1.0 - probs[b] } else { -probs[b] };
            let delta = scale * grad;
            self.theta[s * self.n_actions + b] += delta;
            largest = largest.max(delta.abs());
        }
        self.watch.touch(s, largest);
    }
}

pub(crate) struct Reinforce<'a> {
    actor: Actor<'a>,
    baseline: bool,
    trajectory: Vec<(u32, u32, f64)>,
    returns: Vec<f64>,
}

impl<'a> Reinforce<'a> {
    pub fn new(setup: &Setup<'a>, baseline: bool, rng: &mut Rng) -> Self {
        Reinforce {
            actor: Actor::new(setup, rng),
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
            let delta = self.actor.learn_value(s, g);
            let advantage = if self.baseline { delta } else { g };
            self.actor
                .push_policy(s, a as usize, beta * discount * advantage);
            discount *= gamma;
        }
    }
}

impl Agent for Reinforce<'_> {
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

pub(crate) struct ActorCritic<'a> {
    actor: Actor<'a>,
    /// `I = γ^t`.
    weight: f64,
}

impl<'a> ActorCritic<'a> {
    pub fn new(setup: &Setup<'a>, rng: &mut Rng) -> Self {
        ActorCritic {
            actor: Actor::new(setup, rng),
            weight: 1.0,
        }
    }
}

impl Agent for ActorCritic<'_> {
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
        let future = if next == Next::Ended {
            0.0
        } else {
            gamma * self.actor.v[step.next]
        };
        let delta = self.actor.learn_value(s, step.reward + future);
        let scale = self.actor.beta.value * self.weight * delta;
        self.actor.push_policy(s, a, scale);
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
