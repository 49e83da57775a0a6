//! Snapshots of one replicate's table while it trains, for `rlscript watch` and its
//! animated pictures: a [`Recording`] handed to [`super::train_recording`] collects, for
//! replicate 0 only, the reported table before the first episode and after every
//! `every`-th recorded episode, plus the final table. Recording only reads the agent's
//! rows between episodes (it draws nothing and changes nothing), so the result is
//! bit-identical to an unrecorded run's; `tests.rs` checks it.

use std::sync::Mutex;

use super::run::Agent;
use crate::model::Mdp;

/// The table of a run after `episode` recorded episodes (flat `s * n_actions + a`, as
/// [`super::TrainResult::mean_q`]; `-inf` where an action is not allowed).
#[derive(Debug, Clone, PartialEq)]
pub struct TableSnapshot {
    /// Recorded episodes before the snapshot (0: before the first).
    pub episode: u64,
    /// The reported table then.
    pub table: Vec<f64>,
}

/// Where the snapshots of replicate 0 are collected.
#[derive(Debug)]
pub struct Recording {
    every: u64,
    snapshots: Mutex<Vec<TableSnapshot>>,
}

impl Recording {
    /// Snapshots every `every` episodes (at least 1).
    #[must_use]
    pub fn every(every: u64) -> Recording {
        Recording {
            every: every.max(1),
            snapshots: Mutex::new(Vec::new()),
        }
    }

    /// The snapshots in episode order: episode 0, every `every`-th, and the last.
    #[must_use]
    pub fn into_snapshots(self) -> Vec<TableSnapshot> {
        // A poisoned lock means a training thread panicked; its snapshots are still whole
        // (each is pushed at once), so they are kept.
        self.snapshots
            .into_inner()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Called after `done` recorded episodes (0 before the first); takes a snapshot when
    /// `done` is a multiple of `every`.
    pub(crate) fn episode_done<A: Agent>(&self, mdp: &Mdp, agent: &A, done: u64) {
        if done.is_multiple_of(self.every) {
            self.push(done, table_of(mdp, agent));
        }
    }

    /// Called with the run's final table after `done` episodes; kept unless the last
    /// snapshot already is of `done`.
    pub(crate) fn finished(&self, done: u64, table: &[f64]) {
        let taken = self.lock().last().is_some_and(|s| s.episode == done);
        if !taken {
            self.push(done, table.to_vec());
        }
    }

    fn push(&self, episode: u64, table: Vec<f64>) {
        self.lock().push(TableSnapshot { episode, table });
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Vec<TableSnapshot>> {
        self.snapshots
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

/// The agent's reported rows, every state's.
fn table_of<A: Agent>(mdp: &Mdp, agent: &A) -> Vec<f64> {
    let n = mdp.n_actions;
    let mut table = vec![f64::NEG_INFINITY; mdp.n_states * n];
    for (s, row) in table
        .chunks_exact_mut(n.max(1))
        .enumerate()
        .take(mdp.n_states)
    {
        agent.row(s, row);
    }
    table
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::AtomicU64;

    use super::Recording;
    use crate::learn::testkit::{self, learner};
    use crate::learn::{Parallelism, TrainResult, train_recording, train_within};
    use crate::scenario::Algorithm;

    /// Everything but the wall-clock time.
    fn same(a: &TrainResult, b: &TrainResult) -> bool {
        (&a.mean_q, &a.mean_v, &a.runs, &a.curves, a.total_steps)
            == (&b.mean_q, &b.mean_v, &b.runs, &b.curves, b.total_steps)
    }

    #[test]
    fn recording_changes_nothing_and_ends_with_the_final_table() {
        let mdp = testkit::cliff();
        for algorithm in [Algorithm::QLearning, Algorithm::Sarsa, Algorithm::DoubleQ] {
            let mut l = learner(&mdp, algorithm.clone());
            l.max_episodes = 95;
            l.runs = 1;
            let plain = train_within(&mdp, &l, Parallelism::Serial, &AtomicU64::new(0), u64::MAX);
            let record = Recording::every(10);
            let recorded = train_recording(
                &mdp,
                &l,
                Parallelism::Serial,
                &AtomicU64::new(0),
                u64::MAX,
                Some(&record),
            );
            assert!(same(&plain, &recorded), "{algorithm:?}");
            let snapshots = record.into_snapshots();
            let episodes: Vec<u64> = snapshots.iter().map(|s| s.episode).collect();
            let expected: Vec<u64> = (0..=9).map(|k| k * 10).chain([95]).collect();
            assert_eq!(episodes, expected, "{algorithm:?}");
            // With one run the mean table is that run's: the last snapshot is it.
            let last = &snapshots[snapshots.len() - 1].table;
            assert_eq!(last, &plain.mean_q, "{algorithm:?}");
            // Before training, the table is the initial one: every allowed entry 0.
            assert!(
                snapshots[0]
                    .table
                    .iter()
                    .all(|&x| x == 0.0 || x == f64::NEG_INFINITY)
            );
        }
    }

    #[test]
    fn only_the_first_replicate_is_recorded_on_any_threads() {
        let mdp = testkit::cliff();
        let mut l = learner(&mdp, Algorithm::QLearning);
        l.max_episodes = 30;
        l.runs = 4;
        let tables = |parallelism| {
            let record = Recording::every(30);
            let result = train_recording(
                &mdp,
                &l,
                parallelism,
                &AtomicU64::new(0),
                u64::MAX,
                Some(&record),
            );
            (result.runs[0].clone(), record.into_snapshots())
        };
        let (serial_run, serial) = tables(Parallelism::Serial);
        let (_, threaded) = tables(Parallelism::Threads(2));
        assert_eq!(serial.len(), 2);
        assert_eq!(serial, threaded);
        assert_eq!(
            crate::plan::greedy_policy(&mdp, &serial[1].table),
            serial_run.policy
        );
    }
}
