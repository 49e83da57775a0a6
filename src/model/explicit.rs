//! A `states` block's MDP: [`Explicit`] -> [`Mdp`], its outcomes as written.
//!
//! State `s` is the `s`-th state of the block (the cell `(0, s)` of its one-row grid);
//! action `a` is the `a`-th action name. A state allows the actions it writes; a terminal
//! (or goal) state has none. Each outcome `p s' reward R` is one [`Outcome`]: the mean of R
//! as its reward, R's distribution interned in [`Mdp::reward_dists`] when it is random,
//! terminated when `s'` is terminal, a success when `s'` is a goal. Outcomes are sorted by
//! `(next, reward)` as the grid's are (the checker refused two with the same next state and
//! reward), so `cum` is cumulative with the last exactly 1. No outcome sends an episode back
//! to the start: an explicit MDP writes that as an outcome leading to the start state.
//! What the greedy path walks (`intended`) is each action's most probable next state. An
//! outcome of probability 0 is dropped.
//!
//! A reward with a drawn mean (`normal(drawn R, sd)`) is the average problem's normal about
//! `R`'s mean, in a distribution of its own (never shared, as each run redraws it), and a
//! [`Draw`] in [`Mdp::draws`] saying where it is: [`Mdp::problem`] redraws them per run.

use std::collections::BTreeMap;

use super::{Draw, Mdp, Outcome, Outcomes, TooLarge, offset, state_u32};
use crate::scenario::{Explicit, Reward, Scenario, TileKind};

/// At most this many outcomes: what `compile(scenario).outcomes.len()` is.
#[must_use]
pub fn outcome_bound(explicit: &Explicit) -> u64 {
    explicit
        .moves
        .iter()
        .flatten()
        .map(|o| o.len() as u64)
        .sum()
}

pub(super) fn compile(
    scenario: &Scenario,
    explicit: &Explicit,
    max_outcomes: usize,
) -> Result<Mdp, TooLarge> {
    let n_states = explicit.names.len();
    let n_actions = scenario.actions.len();
    let kinds: Vec<&TileKind> = (0..n_states)
        .map(|s| &scenario.tiles[scenario.cells[s]].kind)
        .collect();
    let mut initial: Vec<(usize, f64)> = scenario
        .start
        .0
        .iter()
        .map(|(cell, p)| (cell.col, *p))
        .collect();
    initial.sort_by_key(|&(s, _)| s);
    let mut mdp = Mdp {
        rows: 1,
        cols: n_states,
        n_states,
        n_actions,
        actions: scenario.actions.clone(),
        initial,
        terminal: kinds.iter().map(|k| k.is_terminal()).collect(),
        wall: vec![false; n_states],
        allowed: Vec::with_capacity(n_states),
        offsets: Vec::with_capacity(n_states * n_actions + 1),
        outcomes: Outcomes::default(),
        reward_dists: Vec::new(),
        intended: Vec::with_capacity(n_states * n_actions),
        discount: scenario.discount,
        episode_limit: scenario.episode_limit,
        // A states file has one map: `grid after` needs a grid.
        earlier: Vec::new(),
        draws: Vec::new(),
    };
    mdp.offsets.push(0);
    let mut interned = BTreeMap::new();
    for (s, per_action) in explicit.moves.iter().enumerate() {
        let mut allowed = 0u16;
        for (a, list) in per_action.iter().enumerate() {
            if mdp.outcomes.len() + list.len() > max_outcomes {
                return Err(TooLarge {
                    outcomes: (mdp.outcomes.len() + list.len()) as u64,
                    states: s,
                });
            }
            if list.iter().any(|o| o.prob > 0.0) {
                // The checker allows at most 16 action names, the width of the mask.
                allowed |= 1u16
                    .checked_shl(u32::try_from(a).unwrap_or(u32::MAX))
                    .unwrap_or(0);
            }
            // An outcome of probability 0 never happens: it is not stored.
            let mut written: Vec<(Outcome, Option<&Reward>)> = Vec::with_capacity(list.len());
            for o in list.iter().filter(|o| o.prob > 0.0) {
                let dist = match (&o.reward, &o.drawn) {
                    (Reward::Constant(_), None) => Outcome::CONSTANT_REWARD,
                    (random, None) => intern(&mut mdp.reward_dists, &mut interned, random),
                    (average, Some(_)) => {
                        mdp.reward_dists.push(average.clone());
                        // Invariant: at most one distribution per outcome, as in `intern`.
                        u32::try_from(mdp.reward_dists.len() - 1)
                            .expect("reward distributions fit in u32")
                    }
                };
                let outcome = Outcome {
                    prob: o.prob,
                    cum: 0.0,
                    reward: o.reward.mean(),
                    next: state_u32(o.next),
                    reward_dist: dist,
                    terminated: mdp.terminal[o.next],
                    success: matches!(kinds[o.next], TileKind::Goal),
                };
                written.push((outcome, o.drawn.as_ref()));
            }
            written.sort_by(|(x, _), (y, _)| {
                x.next
                    .cmp(&y.next)
                    .then(x.reward.total_cmp(&y.reward))
                    .then(x.reward_dist.cmp(&y.reward_dist))
            });
            let mut cum = 0.0;
            for (o, _) in &mut written {
                cum += o.prob;
                o.cum = cum;
            }
            if let Some((last, _)) = written.last_mut() {
                last.cum = 1.0;
            }
            let likeliest = written
                .iter()
                .map(|(o, _)| o)
                .fold(None::<&Outcome>, |best, o| match best {
                    Some(b) if b.prob >= o.prob => Some(b),
                    _ => Some(o),
                })
                .map_or(Mdp::NO_CELL, |o| o.next);
            for (o, drawn) in written {
                let dist = mdp.reward_dists.get(o.reward_dist as usize);
                if let (Some(from), Some(Reward::Normal { sd, .. })) = (drawn, dist) {
                    mdp.draws.push(Draw {
                        outcome: mdp.outcomes.len(),
                        dist: o.reward_dist,
                        sd: *sd,
                        from: from.clone(),
                    });
                }
                mdp.outcomes.push(o);
            }
            mdp.intended.push(likeliest);
            mdp.offsets.push(offset(mdp.outcomes.len()));
        }
        mdp.allowed.push(allowed);
    }
    Ok(mdp)
}

/// The index of `reward` in `dists`, added the first time it is seen; `seen` finds it by
/// its numbers in logarithmic time (a scan of `dists` would make many distinct rewards
/// quadratic).
fn intern(dists: &mut Vec<Reward>, seen: &mut BTreeMap<Vec<u64>, u32>, reward: &Reward) -> u32 {
    *seen.entry(key(reward)).or_insert_with(|| {
        dists.push(reward.clone());
        // Invariant: at most one distribution per outcome, and the outcomes fit in u32.
        u32::try_from(dists.len() - 1).expect("reward distributions fit in u32")
    })
}

/// A reward's numbers as bits, equal exactly when the rewards are (`-0.0` is `0.0`).
fn key(reward: &Reward) -> Vec<u64> {
    let bits = |x: f64| (x + 0.0).to_bits();
    match reward {
        Reward::Constant(v) => vec![0, bits(*v)],
        Reward::Normal { mean, sd } => vec![1, bits(*mean), bits(*sd)],
        Reward::Choice(items) => std::iter::once(2)
            .chain(items.iter().flat_map(|&(v, p)| [bits(v), bits(p)]))
            .collect(),
    }
}
