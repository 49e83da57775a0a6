//! The compiled model: `Scenario` -> `Mdp`, the single source of the dynamics.
//!
//! States are numbered row-major, `row * cols + col`, row 0 at the top; a wall is a
//! state that is never entered. For every state and action the outcomes are stored in
//! flat arrays (compressed rows indexed by `state * n_actions + action`) with their
//! cumulative probabilities, so learners sample a step with one uniform draw and a
//! short scan: no allocation, hashing or dispatch per step.

use crate::scenario::{Action, Reward};

/// One possible result of taking an action in a state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    pub prob: f64,
    /// Cumulative probability up to and including this outcome (the last one is exactly 1).
    pub cum: f64,
    /// The expected reward (the mean of `reward_dist` when that is stochastic).
    pub reward: f64,
    pub next: u32,
    /// Index into `Mdp::reward_dists`; `u32::MAX` when the reward is the constant `reward`.
    pub reward_dist: u32,
    pub terminated: bool,
    /// The transition reaches a goal (a goal tile, or a CS188 exit with a positive reward).
    pub success: bool,
}

impl Outcome {
    pub const CONSTANT_REWARD: u32 = u32::MAX;
}

/// The exact MDP of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Mdp {
    pub rows: usize,
    pub cols: usize,
    pub n_states: usize,
    pub n_actions: usize,
    /// Declared action order: action index `a` is `actions[a]`.
    pub actions: Vec<Action>,
    /// `(state, probability)` sorted by state; probabilities sum to 1.
    pub initial: Vec<(usize, f64)>,
    /// Per state: the episode ends on entering it; it has no outcomes.
    pub terminal: Vec<bool>,
    /// Per state: a wall, never entered, never started in; it has no outcomes.
    pub wall: Vec<bool>,
    /// Per state: bit `a` set when action `a` may be taken there. Terminal and wall
    /// states allow nothing; a CS188 exit cell allows only `exit`.
    pub allowed: Vec<u16>,
    /// `offsets[s * n_actions + a] .. offsets[s * n_actions + a + 1]` indexes `outcomes`.
    pub offsets: Vec<u32>,
    pub outcomes: Vec<Outcome>,
    /// Distributions of stochastic rewards, sampled by learners.
    pub reward_dists: Vec<Reward>,
    pub discount: f64,
    pub episode_limit: Option<u64>,
}

impl Mdp {
    /// The outcomes of action `a` in state `s` (empty when `a` is not allowed there).
    #[inline]
    #[must_use]
    pub fn outcomes(&self, s: usize, a: usize) -> &[Outcome] {
        let i = s * self.n_actions + a;
        &self.outcomes[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    #[inline]
    #[must_use]
    pub fn is_allowed(&self, s: usize, a: usize) -> bool {
        self.allowed[s] & (1 << a) != 0
    }

    /// The allowed actions of `s`, in declared order.
    pub fn allowed_actions(&self, s: usize) -> impl Iterator<Item = usize> + '_ {
        (0..self.n_actions).filter(move |&a| self.is_allowed(s, a))
    }
}
