//! What a learner keeps of its runs: each run's final table is read into the run's
//! greedy policy, its best actions and its state values, then dropped; only its
//! entrywise mean over runs survives, as a named statistic ([`super::TrainResult::mean_q`]).
//! Over the runs' greedy policies, the [`Majority`] policy per state and how many runs
//! agree with it.
//!
//! Memory: a run keeps one `Option<usize>` (16 bytes), one `u16` and one `f64` per state,
//! plus its episodes; the full tables of at most [`crate::limits::CHUNK`] runs exist at once.

use super::{Episode, RunResult, StopReason};
use crate::model::Mdp;
use crate::plan;

impl RunResult {
    /// The run as it is kept, read from its final table `q` (flat `s * n_actions + a`)
    /// and, for learners that have one, its own state-value table `v`.
    pub(crate) fn from_table(
        mdp: &Mdp,
        q: &[f64],
        v: Option<Vec<f64>>,
        episodes: Vec<Episode>,
        steps: u64,
        stop: StopReason,
    ) -> RunResult {
        // One pass over the table for the three things read from it (it is as large as
        // the model, and this runs once a replicate): what `plan::v_from_q`,
        // `plan::greedy_policy` and `best_actions` read, row by row.
        let n = mdp.n_actions;
        let mut values = Vec::with_capacity(if v.is_none() { mdp.n_states } else { 0 });
        let mut policy = Vec::with_capacity(mdp.n_states);
        let mut best = Vec::with_capacity(mdp.n_states);
        for (s, row) in q.chunks_exact(n.max(1)).take(mdp.n_states).enumerate() {
            let mask = mdp.allowed[s];
            let (top, tied) = plan::best_of_row(row, mask);
            let closed = mdp.terminal[s] || mdp.wall[s];
            if v.is_none() {
                values.push(if mask == 0 || closed { 0.0 } else { top });
            }
            policy.push(if closed {
                None
            } else {
                plan::greedy_of(mask, tied)
            });
            best.push(tied);
        }
        RunResult {
            v: v.unwrap_or(values),
            policy,
            best,
            episodes,
            steps,
            stop,
            cumulative: Vec::new(),
            optimal: Vec::new(),
        }
    }
}

/// The actions of `mask` whose value ties with the best ([`plan::ties`]), as
/// a mask (the actions an expectation accepts as greedy).
#[must_use]
pub(crate) fn best_actions(q_row: &[f64], mask: u16) -> u16 {
    plan::best_of_row(q_row, mask).1
}

/// The runs' greedy policies summed up per state.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Majority {
    /// Per state, the action most runs' greedy policies take (the first in declared
    /// order among equally common ones); `None` where no run has a choice.
    pub policy: Vec<Option<usize>>,
    /// Per state, how many runs take that action.
    pub agreeing: Vec<u32>,
    /// How many runs there are.
    pub runs: u32,
    /// Per run, which of the distinct greedy policies it follows, numbered from 0 in
    /// order of first appearance: runs with equal numbers have equal policies.
    pub class: Vec<u32>,
}

impl Majority {
    /// The majority of `runs`' greedy policies.
    #[must_use]
    pub fn of(runs: &[RunResult]) -> Majority {
        let n_states = runs.first().map_or(0, |r| r.policy.len());
        let mut policy = Vec::with_capacity(n_states);
        let mut agreeing = Vec::with_capacity(n_states);
        for s in 0..n_states {
            let mut counts = [0u32; 16];
            for a in runs.iter().filter_map(|r| r.policy[s]) {
                counts[a.min(15)] += 1;
            }
            // `max_by_key` keeps the last of equals; reversing keeps the first.
            let (a, &n) = counts
                .iter()
                .enumerate()
                .rev()
                .max_by_key(|&(_, n)| *n)
                .unwrap_or((0, &0));
            policy.push((n > 0).then_some(a));
            agreeing.push(n);
        }
        // runs are counted in u32
        Majority {
            policy,
            agreeing,
            runs: runs.len() as u32,
            class: classes(runs),
        }
    }

    /// How many distinct greedy policies the runs follow.
    #[must_use]
    pub fn distinct(&self) -> usize {
        self.class.iter().max().map_or(0, |&c| c as usize + 1)
    }

    /// Whether every run takes the majority action in `s` (true where there is no choice).
    #[must_use]
    pub fn unanimous(&self, s: usize) -> bool {
        self.policy[s].is_none() || self.agreeing[s] == self.runs
    }

    /// Whether more than half of the runs take the majority action in `s` (true where
    /// there is no choice).
    #[must_use]
    pub fn has_majority(&self, s: usize) -> bool {
        self.policy[s].is_none() || 2 * u64::from(self.agreeing[s]) > u64::from(self.runs)
    }
}

/// Each run's policy class, numbered in order of first appearance.
fn classes(runs: &[RunResult]) -> Vec<u32> {
    let mut order: Vec<usize> = (0..runs.len()).collect();
    order.sort_by(|&a, &b| runs[a].policy.cmp(&runs[b].policy).then(a.cmp(&b)));
    // The first run of each group of equal policies names the group.
    let mut leader = vec![0usize; runs.len()];
    for (i, &r) in order.iter().enumerate() {
        leader[r] = if i > 0 && runs[order[i - 1]].policy == runs[r].policy {
            leader[order[i - 1]]
        } else {
            r
        };
    }
    let mut number = vec![u32::MAX; runs.len()];
    let mut next = 0;
    leader
        .iter()
        .map(|&l| {
            if number[l] == u32::MAX {
                number[l] = next;
                next += 1;
            }
            number[l]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(policy: &[Option<usize>]) -> RunResult {
        RunResult {
            v: vec![0.0; policy.len()],
            policy: policy.to_vec(),
            best: vec![0; policy.len()],
            episodes: Vec::new(),
            steps: 0,
            stop: StopReason::Episodes,
            cumulative: Vec::new(),
            optimal: Vec::new(),
        }
    }

    #[test]
    fn the_majority_counts_each_state_and_numbers_the_policies() {
        let runs = [
            run(&[Some(1), Some(0), None]),
            run(&[Some(2), Some(0), None]),
            run(&[Some(1), Some(0), None]),
            run(&[Some(2), Some(3), None]),
        ];
        let m = Majority::of(&runs);
        // State 0: two runs each for actions 1 and 2; the first in order wins.
        assert_eq!(m.policy, vec![Some(1), Some(0), None]);
        assert_eq!(m.agreeing, vec![2, 3, 0]);
        assert_eq!(m.class, vec![0, 1, 0, 2]);
        assert_eq!(m.distinct(), 3);
        assert!(!m.unanimous(0) && !m.unanimous(1) && m.unanimous(2));
    }

    #[test]
    fn best_actions_are_those_within_the_tie_tolerance() {
        let row = [1.0, 1.0 - 1e-12, 0.5, f64::NAN];
        assert_eq!(best_actions(&row, 0b1111), 0b0011);
        assert_eq!(best_actions(&row, 0b0110), 0b0010);
        assert_eq!(best_actions(&row, 0), 0);
    }
}
