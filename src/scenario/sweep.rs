//! Sweeps in the checked scenario: a learner block whose setting lists several values is
//! one [`Learner`] per value, each carrying its [`SweepPoint`]; [`Scenario::sweeps`]
//! gathers them back into [`Sweep`]s for the reports and the expectations.

use super::{Learner, Scenario};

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
