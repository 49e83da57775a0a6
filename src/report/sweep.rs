//! The summary of a scenario's sweeps, as Sutton & Barto's Figure 6.3 draws it: for each
//! swept value, each learner's interim performance (the mean return per episode over its
//! first episodes) and asymptotic performance (over its last ones, past most of the
//! learning), both averaged over runs. The windows are the file's `sweep windows`
//! ([`SweepWindows`]; by default the first [`INTERIM_EPISODES`] and the last half, rounded
//! up), cut to the episodes a point ran. Sweeps of the same setting over the same values
//! share one table, a column pair per learner. Data only: `render` draws it.

use super::Training;
use crate::scenario::{Scenario, SweepWindows, same_value};

pub use crate::scenario::INTERIM_EPISODES;

/// Sweeps of one setting over the same values.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepTable {
    /// The swept setting, as the points name it.
    pub setting: &'static str,
    /// The swept values, row by row.
    pub values: Vec<f64>,
    /// One line per swept learner, in file order.
    pub lines: Vec<SweepLine>,
    /// The windows the figures average, as the file declares them.
    pub windows: SweepWindows,
}

/// One swept learner of a [`SweepTable`].
#[derive(Debug, Clone, PartialEq)]
pub struct SweepLine {
    /// The learner block's name.
    pub of: String,
    /// Each point's index into the learners, value by value.
    pub learners: Vec<usize>,
    /// Per value, the mean return per episode over the first episodes (`None`: none run).
    pub interim: Vec<Option<f64>>,
    /// Per value, the mean return per episode over the last episodes.
    pub asymptotic: Vec<Option<f64>>,
    /// Per value, the episodes the interim mean covers (the first ones).
    pub interim_episodes: Vec<usize>,
    /// Per value, the episodes the asymptotic mean covers (the last ones).
    pub asymptotic_episodes: Vec<usize>,
}

/// The sweep tables of a trained scenario, in the order of their first learner.
#[must_use]
pub fn tables(scenario: &Scenario, training: &Training) -> Vec<SweepTable> {
    let windows: SweepWindows = scenario.sweep_windows;
    let mut out: Vec<SweepTable> = Vec::new();
    for sweep in scenario.sweeps() {
        let mean = |xs: &[f64]| (!xs.is_empty()).then(|| xs.iter().sum::<f64>() / xs.len() as f64);
        let curves = sweep
            .learners
            .iter()
            .map(|&i| &training.learners[i].result.curves.return_mean);
        let line = SweepLine {
            of: sweep.of.clone(),
            learners: sweep.learners.clone(),
            interim: curves
                .clone()
                .map(|c| mean(&c[..windows.interim(c.len())]))
                .collect(),
            asymptotic: curves
                .clone()
                .map(|c| mean(&c[c.len() - windows.asymptotic(c.len())..]))
                .collect(),
            interim_episodes: curves.clone().map(|c| windows.interim(c.len())).collect(),
            asymptotic_episodes: curves.map(|c| windows.asymptotic(c.len())).collect(),
        };
        let same = |t: &SweepTable| {
            t.setting == sweep.setting
                && t.values.len() == sweep.values.len()
                && t.values
                    .iter()
                    .zip(&sweep.values)
                    .all(|(&a, &b)| same_value(a, b))
        };
        match out.iter_mut().find(|t| same(t)) {
            Some(table) => table.lines.push(line),
            None => out.push(SweepTable {
                setting: sweep.setting,
                values: sweep.values,
                lines: vec![line],
                windows,
            }),
        }
    }
    out
}
