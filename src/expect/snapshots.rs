//! Judging `values snapshot`, `path snapshot` and `metrics snapshot` claims.
//!
//! - Values: a cell holds when the learned V is within one unit of the last decimal the
//!   body wrote (`0.8100` within 0.0001); for a learner of several runs, V is the mean of
//!   the runs' V (as `value at` reads it), and with `in at least P% of runs`, each run's.
//! - Path: the greedy path drawn on the map must be the body's drawing, cell by cell; for
//!   several runs, in every run (as every path claim).
//! - Metrics: each line's figure of the greedy policy's exact evaluation within the line's
//!   tolerance; for several runs, the mean of the runs' figures (as number claims).
//!
//! An empty body never holds, and a body that no longer fits the map fails.

use super::{Ctx, GreedyPath, Observed, Quantity, View, greedy_path};
use crate::model::Mdp;
use crate::report::{Spread, episode_length};
use crate::scenario::{Action, ArtCell, Metric, MetricLine, PolicyArt, Scenario, ValuesArt};

type Judged = (bool, Observed, Option<Observed>);

impl Ctx<'_> {
    /// A values snapshot against one view, or the mean of several.
    pub(super) fn values_claim(&self, views: &[View<'_>], art: Option<&ValuesArt>) -> Judged {
        let values = mean_values(views, self.mdp.n_states);
        let mut differing: Vec<usize> = match art {
            Some(art) if !art.cells.is_empty() => (0..self.mdp.n_states)
                .filter(|&s| art.cells.get(s).is_some_and(|c| !c.holds(values[s])))
                .collect(),
            _ => Vec::new(),
        };
        let stale = art.and_then(|a| a.misfit.as_ref());
        if let Some(misfit) = stale {
            differing.extend(&misfit.cells);
            differing.sort_unstable();
            differing.dedup();
        }
        let passed = art.is_some() && stale.is_none() && differing.is_empty();
        let observed = Observed::Values {
            values,
            differing,
            stale: stale.is_some(),
        };
        (passed, observed, None)
    }

    /// A path snapshot against one view.
    pub(super) fn path_snapshot_claim(&self, view: &View<'_>, art: Option<&PolicyArt>) -> Judged {
        let (path, drawn) = drawn_path(self.scenario, self.mdp, view.policy);
        let mut differing: Vec<usize> = match art {
            Some(art) => (0..self.mdp.n_states)
                .filter(|&s| match art.cells.get(s) {
                    Some(ArtCell::Action(a)) => drawn[s] != Some(*a),
                    Some(ArtCell::Tile) => drawn[s].is_some(),
                    Some(ArtCell::Any) | None => false,
                })
                .collect(),
            None => Vec::new(),
        };
        let stale = art.and_then(|a| a.misfit.as_ref());
        if let Some(misfit) = stale {
            differing.extend(&misfit.cells);
            differing.sort_unstable();
            differing.dedup();
        }
        let passed = art.is_some() && stale.is_none() && differing.is_empty();
        let observed = Observed::PathDrawn {
            path,
            drawn,
            differing,
            stale: stale.is_some(),
        };
        (passed, observed, None)
    }

    /// A metrics snapshot against one view, or the mean of several.
    pub(super) fn metrics_claim(&self, views: &[View<'_>], lines: Option<&[MetricLine]>) -> Judged {
        let figures: Vec<Option<f64>> = Metric::ALL
            .into_iter()
            .map(|m| match self.mean_of(views, |v| self.metric(v, m)) {
                Observed::Number(x) => Some(x),
                _ => None,
            })
            .collect();
        let figure = |m: Metric| figures[Metric::ALL.iter().position(|&x| x == m).unwrap_or(0)];
        let differing: Vec<Metric> = lines
            .unwrap_or_default()
            .iter()
            .filter(|l| !l.holds(figure(l.metric)))
            .map(|l| l.metric)
            .collect();
        let passed = lines.is_some() && differing.is_empty();
        (passed, Observed::Metrics { figures, differing }, None)
    }

    /// One figure of a view's exact evaluation.
    fn metric(&self, view: &View<'_>, m: Metric) -> Observed {
        let quantity = match m {
            Metric::SuccessProbability => Quantity::SuccessProbability,
            Metric::ExpectedReturn => Quantity::ExpectedReturn,
            Metric::GapToOptimum => Quantity::GapToOptimum,
            Metric::ExpectedLength => {
                return match episode_length(view.evaluation) {
                    Some(x) if x.is_finite() => Observed::Number(x),
                    _ => Observed::Undefined("the greedy policy may never end an episode"),
                };
            }
        };
        self.quantity(view, &quantity)
    }
}

/// Per state, the mean over the views of V, kept within the views' extremes.
fn mean_values(views: &[View<'_>], n_states: usize) -> Vec<f64> {
    (0..n_states)
        .map(|s| {
            let runs = views.iter().map(|v| Some(v.v[s]));
            Spread::of(runs).map_or(f64::NAN, |spread| spread.mean)
        })
        .collect()
}

/// The greedy path of `policy` and, per state, the action it takes there (`None` off the
/// path and where there is no choice): what a `path snapshot` draws.
#[must_use]
pub fn drawn_path(
    scenario: &Scenario,
    mdp: &Mdp,
    policy: &[Option<usize>],
) -> (GreedyPath, Vec<Option<Action>>) {
    let path = greedy_path(scenario, mdp, policy);
    let mut drawn = vec![None; mdp.n_states];
    for &s in &path.cells {
        let tile = &scenario.tiles[scenario.cells[s]];
        if !tile.kind.has_no_choice() {
            drawn[s] = policy[s].map(|a| mdp.actions[a]);
        }
    }
    (path, drawn)
}
