//! Behaviour policies of the value-based learners: how an action is chosen from a
//! row of action values, and the expectation of a row under that choice (Expected
//! SARSA's target).
//!
//! All choose among the state's allowed actions only (`mdp.allowed`; a CS188 exit
//! cell allows only `exit`). Rows hold `-inf` for actions that are not allowed, so
//! a maximum may scan the whole row. Parameters come from their [`Schedule`] at the
//! episode number (0-based) and stay fixed during the episode.
//!
//! - greedy: an action of maximal value; exactly equal values are ties, broken
//!   uniformly at random with one draw of [`Rng::below`] (no draw without a tie);
//! - ε-greedy: one uniform draw `u`; if `u < ε` a uniformly random allowed action
//!   (which may be the greedy one), else greedy as above. ε is clamped to [0, 1];
//! - softmax: `pi(a) ∝ exp((Q(a) - max Q) / T)`, sampled with one uniform draw; a
//!   temperature that is not positive acts greedily;
//! - uniform: a uniformly random allowed action, whatever the values;
//! - UCB1 (Sutton & Barto §2.7, per state): with `t` the choices made in the state so far,
//!   this one included, and `N(a)` the times `a` was chosen there, an allowed action not
//!   chosen yet (uniformly among them), else one maximizing `Q(a) + c √(ln t / N(a))`
//!   (ties broken as greedy's);
//! - AIMA's exploration function `f(u, n)`: greedy on `f(Q(a), N(a))`, which is `R⁺` while
//!   `N(a) < Nₑ` and `Q(a)` after, `N(a)` the times `a` was chosen in the state.
//!
//! The last two count their choices per state-action (in tables that grow with the
//! states met), so they act through [`Explore::choose`]; their expectation (Expected
//! SARSA's target) is that of the choice they would make next, tied actions sharing it.

use super::trace::Policy;
use crate::rng::Rng;
use crate::scenario::Schedule;

/// The `allowed` masks are `u16`, so no state has more actions than this.
pub(crate) const MAX_ACTIONS: usize = 16;

#[inline]
// n <= 16
pub(crate) fn full_mask(n: usize) -> u16 {
    ((1u32 << n) - 1) as u16
}

/// The index of the `k`-th set bit of `mask` (0-based).
#[inline]
fn nth_bit(mut mask: u16, k: usize) -> usize {
    for _ in 0..k {
        mask &= mask - 1;
    }
    mask.trailing_zeros() as usize
}

/// The largest entry of a row (disallowed entries are `-inf`). Learned values are
/// never NaN, so a plain comparison (cheaper than `f64::max`) is enough.
#[inline(always)]
pub(crate) fn row_max(row: &[f64]) -> f64 {
    let mut best = f64::NEG_INFINITY;
    for &x in row {
        if x > best {
            best = x;
        }
    }
    best
}

/// The mean over the allowed actions of a row.
#[inline]
fn row_mean(row: &[f64], mask: u16) -> f64 {
    if mask == full_mask(row.len()) {
        let n = row.len() as f64;
        row.iter().sum::<f64>() / n
    } else {
        let sum: f64 = crate::plan::mask_actions(mask).map(|a| row[a]).sum();
        f64::from(mask.count_ones()).recip() * sum
    }
}

/// A uniformly random allowed action: one draw of `below(number allowed)`.
#[inline(always)]
pub(crate) fn random_allowed(n_actions: usize, mask: u16, rng: &mut Rng) -> usize {
    if mask == full_mask(n_actions) {
        rng.below(n_actions)
    } else {
        nth_bit(mask, rng.below(mask.count_ones() as usize))
    }
}

/// A greedy action, exactly equal maxima broken uniformly at random.
#[inline(always)]
pub(crate) fn greedy(row: &[f64], mask: u16, rng: &mut Rng) -> usize {
    if mask == full_mask(row.len()) {
        greedy_in(row, |_| true, rng)
    } else {
        greedy_in(row, |a| mask & (1 << a) != 0, rng)
    }
}

/// `greedy` over the actions `allowed` accepts; generic so the all-allowed case
/// compiles to a plain scan.
#[inline(always)]
fn greedy_in(row: &[f64], allowed: impl Fn(usize) -> bool, rng: &mut Rng) -> usize {
    let mut best = f64::NEG_INFINITY;
    let mut first = usize::MAX;
    let mut ties = 0usize;
    for (a, &x) in row.iter().enumerate() {
        if !allowed(a) {
            continue;
        }
        if x > best || first == usize::MAX {
            best = x;
            first = a;
            ties = 1;
        } else if x == best {
            ties += 1;
        }
    }
    if ties <= 1 {
        return first;
    }
    let mut k = rng.below(ties);
    for (a, &x) in row.iter().enumerate().skip(first) {
        if allowed(a) && x == best {
            if k == 0 {
                return a;
            }
            k -= 1;
        }
    }
    first
}

/// `exp((row - max) / temperature)` over the allowed actions into `weights`
/// (0 elsewhere); returns their sum.
#[inline]
pub(crate) fn softmax_weights(
    row: &[f64],
    mask: u16,
    temperature: f64,
    weights: &mut [f64; MAX_ACTIONS],
) -> f64 {
    let top = crate::plan::mask_actions(mask)
        .map(|a| row[a])
        .fold(f64::NEG_INFINITY, f64::max);
    let mut sum = 0.0;
    for (a, w) in weights.iter_mut().enumerate().take(row.len()) {
        *w = if mask & (1 << a) != 0 {
            // `libm::exp`: the same bits on every target (`f64::exp` is the platform's).
            libm::exp((row[a] - top) / temperature)
        } else {
            0.0
        };
        sum += *w;
    }
    sum
}

/// Samples an action from unnormalised `weights` with one uniform draw.
#[inline]
pub(crate) fn sample_weights(weights: &[f64], sum: f64, mask: u16, rng: &mut Rng) -> usize {
    let mut u = rng.uniform() * sum;
    let mut last = 0;
    for a in crate::plan::mask_actions(mask) {
        last = a;
        u -= weights[a];
        if u < 0.0 {
            return a;
        }
    }
    last
}

/// A behaviour policy over rows of action values.
pub(crate) trait Explore {
    fn begin_episode(&mut self, episode: u64);
    fn act(&self, row: &[f64], mask: u16, rng: &mut Rng) -> usize;
    /// `sum_a pi(a) row[a]` under this policy (ties share the greedy probability).
    fn expected(&self, row: &[f64], mask: u16) -> f64;
    /// The action taken in state `s`: [`Explore::act`], except for the policies that
    /// count their choices per state.
    #[inline(always)]
    fn choose(&mut self, _s: usize, row: &[f64], mask: u16, rng: &mut Rng) -> usize {
        self.act(row, mask, rng)
    }
    /// [`Explore::expected`] in state `s`.
    #[inline(always)]
    fn expected_in(&self, _s: usize, row: &[f64], mask: u16) -> f64 {
        self.expected(row, mask)
    }
    /// The policy and its parameter in force, for the trace.
    fn in_force(&self) -> Policy {
        Policy::Other
    }
}

pub(crate) struct Greedy;

impl Explore for Greedy {
    fn begin_episode(&mut self, _: u64) {}

    #[inline(always)]
    fn act(&self, row: &[f64], mask: u16, rng: &mut Rng) -> usize {
        greedy(row, mask, rng)
    }

    #[inline]
    fn expected(&self, row: &[f64], _: u16) -> f64 {
        row_max(row)
    }

    fn in_force(&self) -> Policy {
        Policy::Greedy
    }
}

pub(crate) struct EpsilonGreedy {
    schedule: Schedule,
    epsilon: f64,
}

impl EpsilonGreedy {
    pub fn new(schedule: &Schedule) -> EpsilonGreedy {
        EpsilonGreedy {
            schedule: schedule.clone(),
            epsilon: schedule.at(0).clamp(0.0, 1.0),
        }
    }
}

impl Explore for EpsilonGreedy {
    fn begin_episode(&mut self, episode: u64) {
        self.epsilon = self.schedule.at(episode).clamp(0.0, 1.0);
    }

    #[inline(always)]
    fn act(&self, row: &[f64], mask: u16, rng: &mut Rng) -> usize {
        if rng.uniform() < self.epsilon {
            random_allowed(row.len(), mask, rng)
        } else {
            greedy(row, mask, rng)
        }
    }

    #[inline]
    fn expected(&self, row: &[f64], mask: u16) -> f64 {
        (1.0 - self.epsilon) * row_max(row) + self.epsilon * row_mean(row, mask)
    }

    fn in_force(&self) -> Policy {
        Policy::EpsilonGreedy(self.epsilon)
    }
}

pub(crate) struct Softmax {
    schedule: Schedule,
    temperature: f64,
}

impl Softmax {
    pub fn new(schedule: &Schedule) -> Softmax {
        Softmax {
            schedule: schedule.clone(),
            temperature: schedule.at(0),
        }
    }
}

impl Explore for Softmax {
    fn begin_episode(&mut self, episode: u64) {
        self.temperature = self.schedule.at(episode);
    }

    #[inline(always)]
    fn act(&self, row: &[f64], mask: u16, rng: &mut Rng) -> usize {
        if self.temperature.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return greedy(row, mask, rng);
        }
        let mut weights = [0.0; MAX_ACTIONS];
        let sum = softmax_weights(row, mask, self.temperature, &mut weights);
        sample_weights(&weights, sum, mask, rng)
    }

    #[inline]
    fn expected(&self, row: &[f64], mask: u16) -> f64 {
        if self.temperature.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return row_max(row);
        }
        let mut weights = [0.0; MAX_ACTIONS];
        let sum = softmax_weights(row, mask, self.temperature, &mut weights);
        crate::plan::mask_actions(mask)
            .map(|a| weights[a] * row[a])
            .sum::<f64>()
            / sum
    }

    fn in_force(&self) -> Policy {
        Policy::Softmax(self.temperature)
    }
}

pub(crate) struct Uniform;

impl Explore for Uniform {
    fn begin_episode(&mut self, _: u64) {}

    #[inline(always)]
    fn act(&self, row: &[f64], mask: u16, rng: &mut Rng) -> usize {
        random_allowed(row.len(), mask, rng)
    }

    #[inline]
    fn expected(&self, row: &[f64], mask: u16) -> f64 {
        row_mean(row, mask)
    }

    fn in_force(&self) -> Policy {
        Policy::Uniform
    }
}

/// How many times each action was chosen in each state, and each state chosen in; grown
/// to the states met.
#[derive(Default)]
struct Tries {
    per_action: Vec<u64>,
    per_state: Vec<u64>,
}

impl Tries {
    fn of(&mut self, s: usize, n: usize) -> (&mut u64, &mut [u64]) {
        if self.per_state.len() <= s {
            self.per_state.resize(s + 1, 0);
            self.per_action.resize((s + 1) * n, 0);
        }
        (
            &mut self.per_state[s],
            &mut self.per_action[s * n..(s + 1) * n],
        )
    }

    /// The counts of state `s` without growing (zeros for a state not met).
    fn get(&self, s: usize, a: usize, n: usize) -> (u64, u64) {
        let state = self.per_state.get(s).copied().unwrap_or(0);
        let action = self.per_action.get(s * n + a).copied().unwrap_or(0);
        (state, action)
    }
}

/// The mean of `row` over the actions `best` marks (at least one of them allowed).
fn mean_over(row: &[f64], best: u16) -> f64 {
    let sum: f64 = crate::plan::mask_actions(best).map(|a| row[a]).sum();
    sum / f64::from(best.count_ones().max(1))
}

/// The allowed actions of maximal `score`, as a mask.
fn best_of(score: &[f64], mask: u16) -> u16 {
    let top = crate::plan::mask_actions(mask)
        .map(|a| score[a])
        .fold(f64::NEG_INFINITY, f64::max);
    crate::plan::mask_actions(mask)
        .filter(|&a| score[a] == top)
        .fold(0, |m, a| m | (1 << a))
}

pub(crate) struct Ucb {
    schedule: Schedule,
    c: f64,
    tries: Tries,
}

impl Ucb {
    pub fn new(schedule: &Schedule) -> Ucb {
        Ucb {
            schedule: schedule.clone(),
            c: schedule.at(0),
            tries: Tries::default(),
        }
    }
}

/// The actions UCB1 picks among at the `t`-th choice in a state whose actions were chosen
/// `counts` times: those never chosen, or else those of maximal upper bound `Q(a) +
/// c √(ln t / N(a))`; `scores` receives the bounds.
fn ucb_candidates(
    c: f64,
    counts: &[u64],
    t: u64,
    row: &[f64],
    mask: u16,
    scores: &mut [f64],
) -> u16 {
    let untried = crate::plan::mask_actions(mask)
        .filter(|&a| counts[a] == 0)
        .fold(0u16, |m, a| m | (1 << a));
    if untried != 0 {
        return untried;
    }
    // exact below 2^53 choices
    let log_t = libm::log(t as f64);
    for a in crate::plan::mask_actions(mask) {
        scores[a] = row[a] + c * (log_t / counts[a] as f64).sqrt();
    }
    best_of(scores, mask)
}

/// One of the actions of `pick`: a draw only when there are several.
fn one_of(n: usize, pick: u16, rng: &mut Rng) -> usize {
    if pick.count_ones() == 1 {
        pick.trailing_zeros() as usize
    } else {
        random_allowed(n, pick, rng)
    }
}

impl Explore for Ucb {
    fn begin_episode(&mut self, episode: u64) {
        self.c = self.schedule.at(episode);
    }

    /// Without the state there are no counts: greedy (never called by the learners).
    fn act(&self, row: &[f64], mask: u16, rng: &mut Rng) -> usize {
        greedy(row, mask, rng)
    }

    fn expected(&self, row: &[f64], _: u16) -> f64 {
        row_max(row)
    }

    fn choose(&mut self, s: usize, row: &[f64], mask: u16, rng: &mut Rng) -> usize {
        let n = row.len();
        let mut scores = [f64::NEG_INFINITY; MAX_ACTIONS];
        let c = self.c;
        let (visits, counts) = self.tries.of(s, n);
        *visits += 1;
        let pick = ucb_candidates(c, counts, *visits, row, mask, &mut scores[..n]);
        let a = one_of(n, pick, rng);
        counts[a] += 1;
        a
    }

    fn in_force(&self) -> Policy {
        Policy::Ucb(self.c)
    }

    fn expected_in(&self, s: usize, row: &[f64], mask: u16) -> f64 {
        let n = row.len();
        let mut counts = [0u64; MAX_ACTIONS];
        for (a, c) in counts.iter_mut().enumerate().take(n) {
            *c = self.tries.get(s, a, n).1;
        }
        let t = self.tries.get(s, 0, n).0 + 1;
        let mut scores = [f64::NEG_INFINITY; MAX_ACTIONS];
        let pick = ucb_candidates(self.c, &counts[..n], t, row, mask, &mut scores[..n]);
        mean_over(row, pick)
    }
}

/// AIMA's `f(u, n)`: `R⁺` while an action was chosen fewer than `Nₑ` times in the state.
pub(crate) struct Optimistic {
    reward: f64,
    tries: u64,
    counts: Tries,
}

impl Optimistic {
    pub fn new(reward: f64, tries: u64) -> Optimistic {
        Optimistic {
            reward,
            tries,
            counts: Tries::default(),
        }
    }

    /// `f(Q(s, a), N(s, a))` for every action of `s` into `out`.
    fn f_row(&self, s: usize, row: &[f64], out: &mut [f64]) {
        let n = row.len();
        for (a, (o, &u)) in out.iter_mut().zip(row).enumerate() {
            let tried = self.counts.get(s, a, n).1;
            *o = if u.is_finite() && tried < self.tries {
                self.reward
            } else {
                u
            };
        }
    }
}

impl Explore for Optimistic {
    fn begin_episode(&mut self, _: u64) {}

    /// Without the state there are no counts: greedy (never called by the learners).
    fn act(&self, row: &[f64], mask: u16, rng: &mut Rng) -> usize {
        greedy(row, mask, rng)
    }

    fn expected(&self, row: &[f64], _: u16) -> f64 {
        row_max(row)
    }

    fn choose(&mut self, s: usize, row: &[f64], mask: u16, rng: &mut Rng) -> usize {
        let n = row.len();
        let mut f = [f64::NEG_INFINITY; MAX_ACTIONS];
        self.counts.of(s, n);
        self.f_row(s, row, &mut f[..n]);
        let a = greedy(&f[..n], mask, rng);
        let (visits, counts) = self.counts.of(s, n);
        *visits += 1;
        counts[a] += 1;
        a
    }

    fn in_force(&self) -> Policy {
        Policy::Optimistic {
            reward: self.reward,
            tries: self.tries,
        }
    }

    fn expected_in(&self, s: usize, row: &[f64], mask: u16) -> f64 {
        let n = row.len();
        let mut f = [f64::NEG_INFINITY; MAX_ACTIONS];
        self.f_row(s, row, &mut f[..n]);
        mean_over(row, best_of(&f[..n], mask))
    }
}
