//! Exact evaluation of a fixed policy: per-state values, and from the start
//! distribution the expected return, the probability of reaching a goal and the
//! expected episode length, with no time limit and within the MDP's episode limit.
//!
//! Without a limit, each quantity `x` solves `x(s) = sum_e p_e (c_e + g_e x(s'_e))`
//! over the policy's chain, with `g_e = gamma` for the return and 1 for the others
//! (0 on edges that end the episode) and `c_e` the reward, the success indicator of
//! an ending edge, or 1 per step. The chain's strongly connected components are
//! solved successors first: a component of one state directly (a self-loop in
//! closed form), a larger one by Gauss-Seidel sweeps to a relative 1e-13 (at most
//! [`MAX_COMPONENT_SWEEPS`] sweeps, reported in `converged`). A component of
//! [`krylov::KRYLOV_STATES`] states or more first gets a start from a preconditioned
//! Krylov solve (`krylov`), so the sweeps that follow only confirm and polish it:
//! undiscounted quantities on a large slippery grid would otherwise take tens of
//! thousands of sweeps. Its sweeps visit its states in the Krylov start's order
//! (`krylov::order`), in memory order. A smaller component gets the same start once
//! [`SLOW_SWEEPS`] sweeps have not converged, then the rest of its sweeps.
//!
//! The work is bounded ([`evaluate_within`]): Gauss-Seidel sweeps and the steps of the
//! push-forward below each cost one unit per state they visit, and once the budget is
//! spent the evaluation stops there and reports `converged: false`.
//!
//! Improper policies are found by graph structure, never by iterating forever:
//! with `g = 1`, a closed component (no edge leaves it, none ends the episode) is
//! never left, so its states' quantity is 0 if every cost on it is 0 (a zero-reward
//! loop: return 0, success 0) and undefined otherwise (`None`: the length is
//! infinite, the return diverges or has no limit); a state that can reach an
//! undefined state is undefined too. With `gamma < 1` the return is always finite.
//!
//! Within the limit `H`, the start distribution is pushed forward `H` steps over
//! the states it actually reaches, so the cost is `H` times the reached support.

use super::chain::{Chain, Components, Edge};
use super::krylov;
use crate::model::Mdp;

/// Cap on Gauss-Seidel sweeps over one component.
pub const MAX_COMPONENT_SWEEPS: u64 = 1_000_000;
/// Sweeps after which a component below [`krylov::KRYLOV_STATES`] states is slow
/// enough for a Krylov start (`solve_from`): a component that converges in fewer
/// keeps the exact numbers of plain Gauss-Seidel.
const SLOW_SWEEPS: u64 = 10_000;
const RELATIVE_TOLERANCE: f64 = 1e-13;

/// A policy to evaluate.
#[derive(Debug, Clone, Copy)]
pub enum Policy<'a> {
    /// One action per state, `None` where there is none (terminal, wall). A state
    /// given `None` or a disallowed action ends the episode there, without success.
    Deterministic(&'a [Option<usize>]),
    /// `probs[s * n_actions + a]` is `pi(a | s)`; only allowed actions are read.
    Stochastic(&'a [f64]),
}

/// Quantities within the MDP's episode limit (the episode is truncated at `limit` steps).
#[derive(Debug, Clone, PartialEq)]
pub struct Horizon {
    pub limit: u64,
    /// Probability of reaching a goal within `limit` steps.
    pub success: f64,
    /// Expected discounted return of the truncated episode.
    pub expected_return: f64,
    /// Expected number of steps, `E[min(T, limit)]`.
    pub expected_length: f64,
}

/// The exact evaluation of a policy.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Expected discounted return from each state, no time limit; `None` where it is
    /// undefined (discount 1 and a possibly endless loop with non-zero rewards).
    /// Terminal and wall states have `Some(0.0)`.
    pub values: Vec<Option<f64>>,
    /// From the start distribution; `None` if any start state's value is `None`.
    pub expected_return: Option<f64>,
    /// Probability of reaching a goal from the start distribution, no time limit.
    pub success: f64,
    /// Expected episode length from the start distribution; `None` when the policy
    /// may run forever (does not end with probability 1).
    pub expected_length: Option<f64>,
    /// The same within the MDP's episode limit; `None` when it has none.
    pub within_limit: Option<Horizon>,
    /// False when some component ran out of sweeps or the work budget ran out (the
    /// values are then approximate).
    pub converged: bool,
}

impl Evaluation {
    /// The success probability of an episode as the MDP runs it: within the episode
    /// limit when there is one, otherwise without limit.
    #[must_use]
    pub fn success_in_episode(&self) -> f64 {
        self.within_limit
            .as_ref()
            .map_or(self.success, |h| h.success)
    }

    /// The expected return of an episode as the MDP runs it: within the episode limit
    /// when there is one, otherwise without limit (`None` where that is undefined).
    /// What `expected return` expectations and the gap to the optimum compare.
    #[must_use]
    pub fn return_in_episode(&self) -> Option<f64> {
        match &self.within_limit {
            Some(h) => Some(h.expected_return),
            None => self.expected_return,
        }
    }
}

/// Evaluates `policy` on `mdp` with this discount, within the default work budget
/// ([`crate::limits::DEFAULT_MAX_STATE_SWEEPS`]).
#[must_use]
pub fn evaluate(mdp: &Mdp, discount: f64, policy: Policy<'_>) -> Evaluation {
    evaluate_within(
        mdp,
        discount,
        policy,
        crate::limits::DEFAULT_MAX_STATE_SWEEPS,
    )
}

/// As [`evaluate`], within `work` state visits (module doc).
#[must_use]
pub fn evaluate_within(mdp: &Mdp, discount: f64, policy: Policy<'_>, work: u64) -> Evaluation {
    evaluate_with(mdp, discount, policy, work, krylov::KRYLOV_STATES)
}

/// As [`evaluate_within`], with a Krylov start on components of at least
/// `krylov_states` states (`usize::MAX`: plain Gauss-Seidel, for comparisons).
pub(super) fn evaluate_with(
    mdp: &Mdp,
    discount: f64,
    policy: Policy<'_>,
    work: u64,
    krylov_states: usize,
) -> Evaluation {
    let chain = Chain::build(mdp, policy);
    let comps = Components::of(&chain);
    let mut work = Work(work);
    let mut quantity = |g: f64, cost: &dyn Fn(&Edge) -> f64| {
        solve(&chain, &comps, g, cost, &mut work, krylov_states)
    };
    let (values, ok_v) = quantity(discount, &|e| e.reward);
    // Only the start's success and length are kept: each table (16 bytes a state) is
    // dropped as soon as it is read, before the next quantity's solve.
    let (success, ok_s) = {
        let (x, ok) = quantity(1.0, &success_cost);
        (from_start(mdp, &x).unwrap_or(0.0), ok)
    };
    let (expected_length, ok_l) = {
        let (x, ok) = quantity(1.0, &|_| 1.0);
        (from_start(mdp, &x), ok)
    };
    let within_limit = mdp
        .episode_limit
        .map(|limit| horizon(mdp, &chain, discount, limit, &mut work));
    let ok_h = within_limit.as_ref().is_none_or(|(_, ok)| *ok);
    Evaluation {
        expected_return: from_start(mdp, &values),
        success,
        expected_length,
        values,
        within_limit: within_limit.map(|(h, _)| h),
        converged: ok_v && ok_s && ok_l && ok_h,
    }
}

/// State visits left in an evaluation's budget.
pub(super) struct Work(u64);

impl Work {
    /// Spends `n` visits; false when the budget does not have them.
    pub(super) fn spend(&mut self, n: usize) -> bool {
        let n = n as u64;
        if self.0 < n {
            self.0 = 0;
            return false;
        }
        self.0 -= n;
        true
    }
}

/// The success probability of a deterministic policy as the MDP runs episodes
/// (within the episode limit when there is one): what `good-enough` stop rules test.
#[must_use]
pub fn success_in_episode(mdp: &Mdp, policy: &[Option<usize>]) -> f64 {
    if let Some(limit) = mdp.episode_limit {
        let chain = Chain::build(mdp, Policy::Deterministic(policy));
        let mut work = Work(crate::limits::DEFAULT_MAX_STATE_SWEEPS);
        return horizon(mdp, &chain, 1.0, limit, &mut work).0.success;
    }
    // Without a limit: the warm solve, started from nothing.
    success_in_episode_from(mdp, policy, &mut Vec::new())
}

/// As [`success_in_episode`], for a policy checked again and again while it is learned
/// (`good-enough` stop rules): `last` holds the previous check's per-state success
/// probabilities (empty at first), and the new solve starts from them instead of from
/// scratch. Within an episode limit the start distribution is pushed forward as before.
#[must_use]
pub fn success_in_episode_from(mdp: &Mdp, policy: &[Option<usize>], last: &mut Vec<f64>) -> f64 {
    if mdp.episode_limit.is_some() {
        return success_in_episode(mdp, policy);
    }
    let chain = Chain::build(mdp, Policy::Deterministic(policy));
    let comps = Components::of(&chain);
    let mut work = Work(crate::limits::DEFAULT_MAX_STATE_SWEEPS);
    let start = if last.len() == mdp.n_states {
        std::mem::take(last)
    } else {
        vec![0.0; mdp.n_states]
    };
    let (success, _) = solve_from(
        &chain,
        &comps,
        1.0,
        success_cost,
        &mut work,
        krylov::KRYLOV_STATES,
        start,
    );
    *last = success.iter().map(|x| x.unwrap_or(0.0)).collect();
    from_start(mdp, &success).unwrap_or(0.0)
}

/// Per-state values only (policy iteration's evaluation step).
pub(crate) fn state_values(
    mdp: &Mdp,
    discount: f64,
    policy: Policy<'_>,
) -> (Vec<Option<f64>>, bool) {
    let chain = Chain::build(mdp, policy);
    let comps = Components::of(&chain);
    let mut work = Work(crate::limits::DEFAULT_MAX_STATE_SWEEPS);
    solve(
        &chain,
        &comps,
        discount,
        |e| e.reward,
        &mut work,
        krylov::KRYLOV_STATES,
    )
}

fn success_cost(e: &Edge) -> f64 {
    if e.ends && e.success { 1.0 } else { 0.0 }
}

fn from_start(mdp: &Mdp, x: &[Option<f64>]) -> Option<f64> {
    mdp.initial
        .iter()
        .filter(|(_, p)| *p > 0.0)
        .try_fold(0.0, |acc, &(s, p)| x[s].map(|v| acc + p * v))
}

/// Solves one quantity over all components, successors first.
fn solve(
    chain: &Chain,
    comps: &Components,
    g: f64,
    cost: impl Fn(&Edge) -> f64,
    work: &mut Work,
    krylov_states: usize,
) -> (Vec<Option<f64>>, bool) {
    let start = vec![0.0; chain.n_states()];
    solve_from(chain, comps, g, cost, work, krylov_states, start)
}

/// As [`solve`], with the iterations starting from `x` (one value per state): a
/// previous solution of a policy that changed little needs few sweeps.
fn solve_from(
    chain: &Chain,
    comps: &Components,
    g: f64,
    cost: impl Fn(&Edge) -> f64,
    work: &mut Work,
    krylov_states: usize,
    mut x: Vec<f64>,
) -> (Vec<Option<f64>>, bool) {
    let n = chain.n_states();
    let mut undefined = vec![false; n];
    let mut converged = true;
    // Scratch of `krylov::start`, allocated for the first large component.
    let mut local: Vec<u32> = Vec::new();
    for comp in comps.iter() {
        let leaks = comp.iter().any(|&s| {
            chain
                .edges(s as usize)
                .iter()
                .any(|e| !e.ends && undefined[e.next as usize])
        });
        let closed = g == 1.0 && comps.is_closed(chain, comp);
        if leaks || (closed && comp_costs_something(chain, comp, &cost)) {
            for &s in comp {
                undefined[s as usize] = true;
            }
        } else if closed {
            // A zero-cost loop that is never left: the quantity is 0.
            for &s in comp {
                x[s as usize] = 0.0;
            }
        } else if let [s] = comp {
            x[*s as usize] = single(chain, *s as usize, g, &cost, &x);
        } else {
            let large = comp.len() >= krylov_states;
            // A large component is swept in the Krylov start's order (`krylov::order`);
            // a small one keeps the graph search's, and plain Gauss-Seidel's numbers.
            let ordered;
            let comp = if large {
                ordered = krylov::order(comp);
                local.resize(n, u32::MAX);
                krylov::start(chain, &ordered, g, &cost, &mut x, &mut local, work);
                &ordered
            } else {
                comp
            };
            // A small component the chain leaves slowly (a loop of near ties, say,
            // left once in 500 000 steps) gets the Krylov start too once plain sweeps
            // have shown that they are slow, and then the rest of the sweeps.
            let rescue = !large && krylov_states != usize::MAX;
            let first = if rescue {
                SLOW_SWEEPS
            } else {
                MAX_COMPONENT_SWEEPS
            };
            let mut ok = gauss_seidel(chain, comp, g, &cost, &mut x, work, first);
            if !ok && rescue {
                local.resize(n, u32::MAX);
                let order = krylov::order(comp);
                krylov::start(chain, &order, g, &cost, &mut x, &mut local, work);
                let rest = MAX_COMPONENT_SWEEPS - SLOW_SWEEPS;
                ok = gauss_seidel(chain, comp, g, &cost, &mut x, work, rest);
            }
            converged &= ok;
        }
    }
    let values = x
        .into_iter()
        .zip(undefined)
        .map(|(v, u)| if u { None } else { Some(v) })
        .collect();
    (values, converged)
}

fn comp_costs_something(chain: &Chain, comp: &[u32], cost: &impl Fn(&Edge) -> f64) -> bool {
    comp.iter()
        .any(|&s| chain.edges(s as usize).iter().any(|e| cost(e) != 0.0))
}

/// The closed form for a one-state component: `x = (b + p_self c_self) / (1 - g p_self)`.
fn single(chain: &Chain, s: usize, g: f64, cost: &impl Fn(&Edge) -> f64, x: &[f64]) -> f64 {
    let mut rest = 0.0;
    let mut p_self = 0.0;
    for e in chain.edges(s) {
        if e.ends {
            rest += e.prob * cost(e);
        } else if e.next as usize == s {
            rest += e.prob * cost(e);
            p_self += e.prob;
        } else {
            rest += e.prob * (cost(e) + g * x[e.next as usize]);
        }
    }
    let keep = 1.0 - g * p_self;
    // keep > 0 unless rounding made an open self-loop look closed.
    if p_self == 0.0 || keep <= 0.0 {
        rest
    } else {
        rest / keep
    }
}

/// At most `sweeps` Gauss-Seidel sweeps over one component; false when it ran out of
/// sweeps or work.
fn gauss_seidel(
    chain: &Chain,
    comp: &[u32],
    g: f64,
    cost: &impl Fn(&Edge) -> f64,
    x: &mut [f64],
    work: &mut Work,
    sweeps: u64,
) -> bool {
    for _ in 0..sweeps {
        if !work.spend(comp.len()) {
            return false;
        }
        let mut change: f64 = 0.0;
        let mut scale: f64 = 1.0;
        for &s in comp {
            let s = s as usize;
            let new: f64 = chain
                .edges(s)
                .iter()
                .map(|e| {
                    let future = if e.ends { 0.0 } else { g * x[e.next as usize] };
                    e.prob * (cost(e) + future)
                })
                .sum();
            change = change.max((new - x[s]).abs());
            scale = scale.max(new.abs());
            x[s] = new;
        }
        if change <= RELATIVE_TOLERANCE * scale {
            return true;
        }
    }
    false
}

/// Pushes the start distribution forward `limit` steps; false when the work ran out first.
fn horizon(
    mdp: &Mdp,
    chain: &Chain,
    discount: f64,
    limit: u64,
    work: &mut Work,
) -> (Horizon, bool) {
    let n = chain.n_states();
    let mut mass = vec![0.0; n];
    let mut next_mass = vec![0.0; n];
    let mut stamp = vec![0u64; n];
    let mut active: Vec<u32> = Vec::new();
    let mut next_active: Vec<u32> = Vec::new();
    for &(s, p) in &mdp.initial {
        if p > 0.0 {
            if stamp[s] == 0 {
                stamp[s] = 1;
                #[allow(clippy::cast_possible_truncation)] // state numbers fit u32
                active.push(s as u32);
            }
            mass[s] += p;
        }
    }
    let mut out = Horizon {
        limit,
        success: 0.0,
        expected_return: 0.0,
        expected_length: 0.0,
    };
    let mut weight = 1.0;
    for t in 0..limit {
        if active.is_empty() {
            break;
        }
        if !work.spend(active.len()) {
            return (out, false);
        }
        for &s in &active {
            let s = s as usize;
            let m = std::mem::take(&mut mass[s]);
            let edges = chain.edges(s);
            if !edges.is_empty() {
                out.expected_length += m;
            }
            for e in edges {
                let w = m * e.prob;
                out.expected_return += weight * w * e.reward;
                if e.ends {
                    if e.success {
                        out.success += w;
                    }
                } else {
                    let next = e.next as usize;
                    next_mass[next] += w;
                    if stamp[next] != t + 2 {
                        stamp[next] = t + 2;
                        next_active.push(e.next);
                    }
                }
            }
        }
        active.clear();
        std::mem::swap(&mut active, &mut next_active);
        std::mem::swap(&mut mass, &mut next_mass);
        weight *= discount;
    }
    (out, true)
}
