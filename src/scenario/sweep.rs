//! Sweeps in the checked scenario: a learner block whose setting lists several values is
//! one [`Learner`] per value, each carrying its [`SweepPoint`]; [`Scenario::sweeps`]
//! gathers them back into [`Sweep`]s for the reports and the expectations.

use super::{Learner, Scenario};

/// The episodes the interim performance averages by default (the book's Figure 6.3: the
/// first 100).
pub const INTERIM_EPISODES: usize = 100;

/// The episodes the sweep tables average (`sweep windows first K last K`): the interim
/// performance over a point's first episodes, the asymptotic over its last ones. A window
/// longer than the episodes a point ran averages all of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SweepWindows {
    /// `first K`; `None`: the first [`INTERIM_EPISODES`].
    pub first: Option<usize>,
    /// `last K`; `None`: the last half of the episodes, rounded up.
    pub last: Option<usize>,
}

impl SweepWindows {
    /// How many of `episodes` the interim figure averages.
    #[must_use]
    pub fn interim(self, episodes: usize) -> usize {
        episodes.min(self.first.unwrap_or(INTERIM_EPISODES))
    }

    /// How many of `episodes` (the last ones) the asymptotic figure averages.
    #[must_use]
    pub fn asymptotic(self, episodes: usize) -> usize {
        self.last
            .map_or_else(|| episodes.div_ceil(2), |k| episodes.min(k))
    }

    /// Whether the file declared either window.
    #[must_use]
    pub fn declared(self) -> bool {
        self.first.is_some() || self.last.is_some()
    }
}

/// Where a learner sits in its sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    /// The block's own name: `sarsa` for `sarsa[step size=0.5]`.
    pub of: String,
    /// The swept setting as the points name it: `step size`, `epsilon`, `lambda`, ...
    pub setting: &'static str,
    /// The value of this point.
    pub value: f64,
    /// The point's 0-based place in its sweep.
    pub index: usize,
}

/// One swept learner block: its points, in the order the values were written.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The block's name.
    pub of: String,
    /// The swept setting.
    pub setting: &'static str,
    /// The values, point by point.
    pub values: Vec<f64>,
    /// Each point's index into `Scenario::learners`.
    pub learners: Vec<usize>,
}

impl Scenario {
    /// The swept blocks, in file order.
    #[must_use]
    pub fn sweeps(&self) -> Vec<Sweep> {
        sweeps_of(&self.learners)
    }
}

/// The sweeps of these learners, each in the order of its first point.
#[must_use]
pub fn sweeps_of(learners: &[Learner]) -> Vec<Sweep> {
    let mut out: Vec<Sweep> = Vec::new();
    for (i, learner) in learners.iter().enumerate() {
        let Some(p) = &learner.point else { continue };
        // Points of one block are consecutive and start at index 0.
        if p.index == 0 {
            out.push(Sweep {
                of: p.of.clone(),
                setting: p.setting,
                values: Vec::new(),
                learners: Vec::new(),
            });
        }
        if let Some(sweep) = out.last_mut() {
            sweep.values.push(p.value);
            sweep.learners.push(i);
        }
    }
    out
}

/// Whether two values name the same point (they were rounded alike when expanded).
#[must_use]
pub fn same_value(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

#[cfg(test)]
mod tests {
    use super::SweepWindows;

    #[test]
    fn windows_default_to_the_first_100_and_the_last_half_and_are_cut_to_the_episodes() {
        let default = SweepWindows::default();
        assert!(!default.declared());
        // 1001 episodes: the last half rounded up is 501.
        assert_eq!(
            (default.interim(1001), default.asymptotic(1001)),
            (100, 501)
        );
        assert_eq!((default.interim(30), default.asymptotic(30)), (30, 15));
        assert_eq!((default.interim(0), default.asymptotic(0)), (0, 0));
        let declared = SweepWindows {
            first: Some(5),
            last: Some(500),
        };
        assert!(declared.declared());
        assert_eq!(
            (declared.interim(1000), declared.asymptotic(1000)),
            (5, 500)
        );
        assert_eq!((declared.interim(3), declared.asymptotic(300)), (3, 300));
        // One part declared: the other keeps its default.
        let last_only = SweepWindows {
            first: None,
            last: Some(10),
        };
        assert_eq!(
            (last_only.interim(1000), last_only.asymptotic(1000)),
            (100, 10)
        );
    }
}
