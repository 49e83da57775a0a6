//! What a learner keeps of its runs: each run's final table is read into the run's
//! greedy policy, its best actions and its state values, then dropped; only its
//! entrywise mean over runs survives, as a named statistic ([`super::TrainResult::mean_q`]).
//! Over the runs' greedy policies, `majority` sums them up.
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn best_actions_are_those_within_the_tie_tolerance() {
        let row = [1.0, 1.0 - 1e-12, 0.5, f64::NAN];
        assert_eq!(best_actions(&row, 0b1111), 0b0011);
        assert_eq!(best_actions(&row, 0b0110), 0b0010);
        assert_eq!(best_actions(&row, 0), 0);
    }
}
