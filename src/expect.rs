//! Evaluating `expect` statements against a training: the checked [`Expectation`]s of the
//! scenario and the [`Training`] in, one [`ExpectationResult`] per statement out
//! ([`evaluate`]; [`crate::report::RunReport::new`] keeps them with the training).
//!
//! What is measured (documented in `docs/expectations.md`):
//! - A learner is seen run by run: each run through its own greedy policy, best actions,
//!   state values, episodes and exact evaluation. With `in at least P% of runs` the
//!   claim is judged in each run. Without it, a metric claim is about the mean over runs
//!   of the per-run figure (kept within the runs' minimum and maximum, so a bound that
//!   holds in every run holds for the mean), and a policy, path or action claim must
//!   hold in every run ([`Observed::EveryRun`] says in how many it held). So a claim that
//!   holds in 100% of runs holds unquantified, except `!=` on a metric (runs at 1 and 3
//!   have mean 2).
//! - The greedy path starts at the most likely start cell (the first of equals), takes
//!   the greedy action and enters the cell the intended move enters (no slip, nominal
//!   wind); a cliff sends it back to the start, a terminal or an exit ends it, a state
//!   seen twice ends it as a loop. A looping path fails every path claim, `avoids`
//!   included: a path that never ends has avoided nothing yet.
//! - A `policy snapshot` body that no longer fits the map (`scenario::Misfit`) fails,
//!   its stale cells counted as differing; so do `values`, `path` and `metrics`
//!   snapshots, judged in [`snapshots`].
//! - Ties: an expected action holds when its value is within 1e-9 of the best.
//! - `==` and `!=` use the tolerance after `within` (1e-9 when none); `<=`/`>=`/`<`/`>`
//!   allow the tolerance as slack in the claim's favour.
//! - The optimum is trusted only when value iteration converged: an expectation that
//!   reads it (about `optimal`, a gap to the optimum, `policy is optimal`) fails otherwise,
//!   saying so. Where the optimal return is unbounded, a value, return or gap there has no
//!   value (the claim fails, saying so) and an action is optimal when it keeps collecting
//!   (`plan::Unbounded`).

mod snapshots;

pub use snapshots::drawn_path;

use crate::Loaded;
use crate::learn::{Episode, StopReason};
use crate::model::Mdp;
use crate::plan::{Evaluation, Unbounded};
use crate::report::{Spread, Training, run_optimal, took_optimal};
use crate::scenario::{
    Action, ArtCell, Claim, Comparison, Expectation, Metric, PathCheck, Quantity, Scenario,
    Subject, TileKind, Window,
};

/// Values within this of the best action's value are ties (the runs' best-action masks
/// are read with it).
pub const TIE_TOLERANCE: f64 = crate::plan::TIE_TOLERANCE;

/// Why an expectation on an optimum that did not converge fails.
const UNCONVERGED: &str =
    "value iteration did not converge within its sweep limit; raise it with `--max-sweeps`";
/// Why a value, return or gap of an unbounded optimum has no value.
const UNBOUNDED: &str =
    "the optimal return is unbounded (+inf): discount 1 and a loop that pays forever";

/// The greedy path from the start.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GreedyPath {
    /// The actions taken, in order.
    pub moves: Vec<Action>,
    /// The states entered, in order (a cliff's cell included, then the start again).
    pub cells: Vec<usize>,
    /// The path ended on a goal.
    pub reached_goal: bool,
    /// The path came back to a state it had left: it never ends.
    pub looped: bool,
}

/// What was observed for an expectation.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Observed {
    /// A figure: a value, a return, a probability, a length or a gap.
    Number(f64),
    /// The quantity has no value (e.g. the expected return of a policy that never ends).
    Undefined(&'static str),
    /// The greedy path from the start.
    Path(GreedyPath),
    /// The greedy action at a cell (`None` where there is no choice).
    Action(Option<Action>),
    /// The greedy policy per state (`None` where there is no choice) and the states that differ
    /// from the expected art or the optimum.
    /// `stale`: the snapshot no longer fits the map, so it fails whatever differs.
    Policy {
        /// Per state, the greedy action.
        actions: Vec<Option<Action>>,
        /// The states whose action is not the expected one.
        differing: Vec<usize>,
        /// The snapshot no longer fits the map.
        stale: bool,
    },
    /// A `values snapshot`: V per state (for a learner of several runs without `in at
    /// least P% of runs`, the mean of the runs' V) and the states beyond the written
    /// precision (or stale). `stale`: the body no longer fits the map.
    Values {
        /// Per state, V.
        values: Vec<f64>,
        /// The states beyond their written precision, or stale.
        differing: Vec<usize>,
        /// The body no longer fits the map.
        stale: bool,
    },
    /// A `path snapshot`: the greedy path, the action it takes per state (`None` off the
    /// path and where there is no choice), the states drawn otherwise in the body (or
    /// stale). `stale`: the body no longer fits the map.
    PathDrawn {
        /// The greedy path from the start.
        path: GreedyPath,
        /// Per state, the action the path takes there.
        drawn: Vec<Option<Action>>,
        /// The states drawn otherwise in the body, or stale.
        differing: Vec<usize>,
        /// The body no longer fits the map.
        stale: bool,
    },
    /// A `metrics snapshot`: each figure in [`Metric::ALL`] order (`None`: no value; for
    /// several runs, the mean of the runs'), and the metrics of the body that differ.
    Metrics {
        /// Each metric's figure, in [`Metric::ALL`] order.
        figures: Vec<Option<f64>>,
        /// The metrics of the body beyond their tolerance.
        differing: Vec<Metric>,
    },
    /// `beats B at every SETTING`: each side's mean return over the window (mean over
    /// runs) at each swept value, and the values where the subject did not beat B.
    Sweep {
        /// The swept setting, as the points name it.
        setting: &'static str,
        /// The swept values.
        values: Vec<f64>,
        /// The subject's figure per value (`None`: no episode in the window).
        mine: Vec<Option<f64>>,
        /// The other learner's figure per value.
        theirs: Vec<Option<f64>>,
        /// Indices into `values` where the claim does not hold.
        failing: Vec<usize>,
    },
    /// `in at least P% of runs`: how many runs held.
    Runs {
        /// Runs for which the claim holds.
        holding: usize,
        /// Runs of the learner.
        runs: usize,
        /// The share of runs that must hold, in percent.
        required: f64,
    },
    /// A policy, path or action claim without `in at least P% of runs` on a learner of
    /// several runs: how many runs held, and what the first run that did not observed
    /// (its 0-based number).
    EveryRun {
        /// Runs for which the claim holds.
        holding: usize,
        /// Runs of the learner.
        runs: usize,
        /// The first run that did not hold, and what it observed.
        failure: Option<(usize, Box<Observed>)>,
    },
}

/// The result of one expectation.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpectationResult {
    /// Index into `Scenario::expectations`.
    pub index: usize,
    /// Whether the expectation holds.
    pub passed: bool,
    /// What was measured.
    pub observed: Observed,
    /// For a comparison with another learner: what the other side measured.
    pub other: Option<Observed>,
}

/// One policy as the claims see it: the optimum, or one run of a learner.
struct View<'a> {
    /// Per state, the mask of actions that count as greedy.
    best: &'a [u16],
    /// Per state, the mask of the optimal actions: the optimum's, or a run's own
    /// problem's when the model draws per run ([`run_optimal`]).
    optimal: &'a [u16],
    v: &'a [f64],
    policy: &'a [Option<usize>],
    episodes: &'a [Episode],
    /// `None` for the optimum, which is not trained.
    stop: Option<StopReason>,
    evaluation: &'a Evaluation,
    gap: Option<f64>,
    /// The optimum's unbounded states (`None` for a learner).
    unbounded: Option<&'a Unbounded>,
    /// A predicting run's RMS error after each episode; empty otherwise.
    errors: &'a [f64],
    /// The run's cumulative reward every `every` steps ([`crate::learn::Cumulative`]).
    cumulative: &'a [f64],
    every: u64,
}

struct Ctx<'a> {
    scenario: &'a Scenario,
    mdp: &'a Mdp,
    training: &'a Training,
    /// The optimum's best actions per state.
    optimal_best: Vec<u16>,
    optimal_gap: Option<f64>,
}

/// Evaluate every expectation of the scenario against its training, in file order.
#[must_use]
pub fn evaluate(loaded: &Loaded, training: &Training) -> Vec<ExpectationResult> {
    let mdp = &loaded.mdp;
    let optimal_best = crate::report::optimal_actions(mdp, training);
    let optimal_return = training.optimal_evaluation.return_in_episode();
    let ctx = Ctx {
        scenario: &loaded.scenario,
        mdp,
        training,
        optimal_best,
        optimal_gap: optimal_return.map(|_| 0.0),
    };
    loaded
        .scenario
        .expectations
        .iter()
        .enumerate()
        .map(|(index, e)| ctx.evaluate(index, e))
        .collect()
}

impl<'a> Ctx<'a> {
    fn evaluate(&self, index: usize, e: &Expectation) -> ExpectationResult {
        if uses_optimum(e) && !self.training.optimal.converged {
            return ExpectationResult {
                index,
                passed: false,
                observed: Observed::Undefined(UNCONVERGED),
                other: None,
            };
        }
        if let Claim::SweepBeats {
            mine,
            theirs,
            values,
            setting,
            window,
        } = &e.claim
        {
            let observed = self.sweep_beats((mine, theirs), values, setting, *window);
            let passed = matches!(&observed, Observed::Sweep { failing, .. } if failing.is_empty());
            return ExpectationResult {
                index,
                passed,
                observed,
                other: None,
            };
        }
        let (passed, observed, other) = match (e.in_runs, e.subject) {
            (Some(required), Subject::Learner(_)) => {
                let views = self.views(e.subject);
                let holding = views.iter().filter(|v| self.claim(v, &e.claim).0).count();
                let passed =
                    !views.is_empty() && holding as f64 >= required * views.len() as f64 - 1e-12;
                let observed = Observed::Runs {
                    holding,
                    runs: views.len(),
                    required,
                };
                (passed, observed, None)
            }
            _ => self.unquantified(e.subject, &e.claim),
        };
        ExpectationResult {
            index,
            passed,
            observed,
            other,
        }
    }

    /// A claim without `in at least P% of runs`: see the module docs.
    fn unquantified(&self, subject: Subject, claim: &Claim) -> (bool, Observed, Option<Observed>) {
        let views = self.views(subject);
        if let [view] = views.as_slice() {
            return self.claim(view, claim);
        }
        match claim {
            Claim::Number {
                quantity,
                cmp,
                value,
                tolerance,
            } => number_claim(
                self.mean_quantity(&views, quantity),
                *cmp,
                *value,
                *tolerance,
            ),
            Claim::Versus {
                quantity,
                cmp,
                other,
                other_quantity,
            } => self.versus(
                self.mean_quantity(&views, quantity),
                *cmp,
                *other,
                other_quantity,
            ),
            Claim::Values { art, .. } => self.values_claim(&views, art.as_ref()),
            Claim::Metrics { lines, .. } => self.metrics_claim(&views, lines.as_deref()),
            // An empty body fails alike in every run: shown once, as a learner of one run.
            Claim::PathSnapshot { art: None, .. } if !views.is_empty() => {
                self.claim(&views[0], claim)
            }
            _ => {
                let mut holding = 0;
                let mut failure = None;
                for (run, view) in views.iter().enumerate() {
                    let (held, observed, _) = self.claim(view, claim);
                    if held {
                        holding += 1;
                    } else if failure.is_none() {
                        failure = Some((run, Box::new(observed)));
                    }
                }
                let observed = Observed::EveryRun {
                    holding,
                    runs: views.len(),
                    failure,
                };
                (holding == views.len(), observed, None)
            }
        }
    }

    /// Each side's mean return over `window` at each value, and where `mine` is not higher.
    fn sweep_beats(
        &self,
        (mine, theirs): (&[usize], &[usize]),
        values: &[f64],
        setting: &'static str,
        window: Window,
    ) -> Observed {
        let figure = |i: usize| match self.mean_quantity(
            &self.views(Subject::Learner(i)),
            &Quantity::MeanReturn(window),
        ) {
            Observed::Number(x) => Some(x),
            _ => None,
        };
        let mine: Vec<Option<f64>> = mine.iter().map(|&i| figure(i)).collect();
        let theirs: Vec<Option<f64>> = theirs.iter().map(|&i| figure(i)).collect();
        let failing = (0..values.len())
            .filter(|&k| !matches!((mine[k], theirs[k]), (Some(a), Some(b)) if a > b))
            .collect();
        Observed::Sweep {
            setting,
            values: values.to_vec(),
            mine,
            theirs,
            failing,
        }
    }

    /// The optimum, or each run of a learner in run order.
    fn views(&self, subject: Subject) -> Vec<View<'_>> {
        match subject {
            Subject::Optimal => vec![View {
                best: &self.optimal_best,
                optimal: &self.optimal_best,
                v: &self.training.optimal.v,
                policy: &self.training.optimal.policy,
                episodes: &[],
                stop: None,
                evaluation: &self.training.optimal_evaluation,
                gap: self.optimal_gap,
                unbounded: self.training.optimal.unbounded.as_ref(),
                errors: &[],
                cumulative: &[],
                every: 0,
            }],
            Subject::Learner(i) => {
                let l = &self.training.learners[i];
                let errors = l.result.prediction.as_ref().map(|p| &p.run_errors);
                l.result
                    .runs
                    .iter()
                    .zip(&l.runs)
                    .enumerate()
                    .map(|(k, (r, e))| View {
                        best: &r.best,
                        optimal: run_optimal(&self.optimal_best, r),
                        v: &r.v,
                        policy: &r.policy,
                        episodes: &r.episodes,
                        stop: Some(r.stop),
                        evaluation: &e.evaluation,
                        gap: e.gap,
                        unbounded: None,
                        errors: errors.and_then(|x| x.get(k)).map_or(&[], Vec::as_slice),
                        cumulative: &r.cumulative,
                        every: l.result.cumulative.every,
                    })
                    .collect()
            }
        }
    }

    /// The mean over `views` of a quantity; undefined when it is undefined in one.
    fn mean_quantity(&self, views: &[View<'_>], q: &Quantity) -> Observed {
        self.mean_of(views, |view| self.quantity(view, q))
    }

    /// The mean over `views` of a figure; undefined when it is undefined in one.
    fn mean_of(&self, views: &[View<'_>], figure: impl Fn(&View<'_>) -> Observed) -> Observed {
        let mut values = Vec::with_capacity(views.len());
        for view in views {
            match figure(view) {
                Observed::Number(x) => values.push(Some(x)),
                undefined => return undefined,
            }
        }
        match Spread::of(values) {
            Some(s) => Observed::Number(s.mean),
            None => Observed::Undefined("the runs' figures have no mean"),
        }
    }

    fn versus(
        &self,
        got: Observed,
        cmp: Comparison,
        other: Subject,
        other_quantity: &Quantity,
    ) -> (bool, Observed, Option<Observed>) {
        let theirs = self.mean_quantity(&self.views(other), other_quantity);
        let passed = match (&got, &theirs) {
            (Observed::Number(x), Observed::Number(y)) => compare(*x, cmp, *y, 0.0),
            _ => false,
        };
        (passed, got, Some(theirs))
    }

    fn claim(&self, view: &View<'_>, claim: &Claim) -> (bool, Observed, Option<Observed>) {
        match claim {
            Claim::Policy { art, .. } => {
                let actions = self.actions(view);
                let differing: Vec<usize> = match art {
                    Some(art) => {
                        // A snapshot that no longer fits has no cells when its size is wrong.
                        let mut differing: Vec<usize> = (0..self.mdp.n_states)
                            .filter(|&s| match art.cells.get(s) {
                                Some(ArtCell::Action(a)) => !self.is_greedy(view, s, *a),
                                _ => false,
                            })
                            .collect();
                        if let Some(misfit) = &art.misfit {
                            differing.extend(&misfit.cells);
                            differing.sort_unstable();
                            differing.dedup();
                        }
                        differing
                    }
                    None => Vec::new(),
                };
                let stale = art.as_ref().is_some_and(|a| a.misfit.is_some());
                let passed = art.is_some() && !stale && differing.is_empty();
                let observed = Observed::Policy {
                    actions,
                    differing,
                    stale,
                };
                (passed, observed, None)
            }
            Claim::ActionAt { cell, action } => {
                let s = self.scenario.state_of(*cell);
                let got = view.policy[s].map(|a| self.mdp.actions[a]);
                (
                    self.is_greedy(view, s, *action),
                    Observed::Action(got),
                    None,
                )
            }
            Claim::Path(check) => {
                let path = self.greedy_path(view.policy);
                let passed = match check {
                    PathCheck::ReachesGoal => path.reached_goal,
                    PathCheck::Length(cmp, n) => {
                        !path.looped && compare(path.moves.len() as f64, *cmp, *n as f64, 0.0)
                    }
                    // A path that never ends has not avoided anything yet.
                    PathCheck::Avoids { tiles, .. } => {
                        !path.looped
                            && !path
                                .cells
                                .iter()
                                .any(|&s| tiles.contains(&self.scenario.cells[s]))
                    }
                    PathCheck::Moves(moves) => !path.looped && path.moves == *moves,
                };
                (passed, Observed::Path(path), None)
            }
            Claim::Number {
                quantity,
                cmp,
                value,
                tolerance,
            } => number_claim(self.quantity(view, quantity), *cmp, *value, *tolerance),
            Claim::Versus {
                quantity,
                cmp,
                other,
                other_quantity,
            } => self.versus(self.quantity(view, quantity), *cmp, *other, other_quantity),
            Claim::Values { art, .. } => {
                self.values_claim(std::slice::from_ref(view), art.as_ref())
            }
            Claim::PathSnapshot { art, .. } => self.path_snapshot_claim(view, art.as_ref()),
            Claim::Metrics { lines, .. } => {
                self.metrics_claim(std::slice::from_ref(view), lines.as_deref())
            }
            // Judged on whole sweeps in `evaluate`, never run by run.
            Claim::SweepBeats { .. } => (false, Observed::Undefined("a whole sweep"), None),
            Claim::Optimal => {
                let actions = self.actions(view);
                let optimal = &self.views(Subject::Optimal)[0];
                let reached = self.mdp.reachable(Some(view.policy));
                let differing: Vec<usize> = (0..self.mdp.n_states)
                    .filter(|&s| reached[s])
                    .filter(|&s| match view.policy[s] {
                        Some(a) => !self.is_greedy(optimal, s, self.mdp.actions[a]),
                        None => false,
                    })
                    .collect();
                let differing_empty = differing.is_empty();
                let observed = Observed::Policy {
                    actions,
                    differing,
                    stale: false,
                };
                (differing_empty, observed, None)
            }
        }
    }

    fn actions(&self, view: &View<'_>) -> Vec<Option<Action>> {
        view.policy
            .iter()
            .map(|a| a.map(|a| self.mdp.actions[a]))
            .collect()
    }

    /// Whether `action` is among the best actions of `view` in `s`.
    fn is_greedy(&self, view: &View<'_>, s: usize, action: Action) -> bool {
        let Some(a) = self.mdp.actions.iter().position(|&x| x == action) else {
            return false;
        };
        self.mdp.is_allowed(s, a) && view.best[s] & (1 << a) != 0
    }

    fn greedy_path(&self, policy: &[Option<usize>]) -> GreedyPath {
        greedy_path(self.scenario, self.mdp, policy)
    }

    /// A quantity as claims see it: a number that is not finite has no value, so no
    /// comparison can pass on it.
    fn quantity(&self, view: &View<'_>, q: &Quantity) -> Observed {
        match self.measure(view, q) {
            Observed::Number(x) if !x.is_finite() => Observed::Undefined("not a finite number"),
            other => other,
        }
    }

    fn measure(&self, view: &View<'_>, q: &Quantity) -> Observed {
        match q {
            Quantity::MeanReturn(w) => window_mean(view, *w, |e| e.ret),
            Quantity::MeanLength(w) => window_mean(view, *w, |e| e.length as f64),
            Quantity::SuccessRate(w) => window_mean(view, *w, |e| f64::from(u8::from(e.success))),
            Quantity::SuccessProbability => Observed::Number(view.evaluation.success_in_episode()),
            Quantity::ExpectedReturn => match view.evaluation.return_in_episode() {
                Some(r) => Observed::Number(r),
                None if self.starts_unbounded(view.unbounded) => Observed::Undefined(UNBOUNDED),
                None => Observed::Undefined("the greedy policy may never end an episode"),
            },
            Quantity::Value(cell) => {
                let s = self.scenario.state_of(*cell);
                match view.unbounded {
                    Some(u) if u.states[s] => Observed::Undefined(UNBOUNDED),
                    _ => Observed::Number(view.v[s]),
                }
            }
            Quantity::EpisodesToConverge => match view.stop {
                Some(StopReason::Converged { episode }) => Observed::Number(episode as f64),
                Some(_) => Observed::Undefined("a run did not meet its convergence rule"),
                None => Observed::Undefined("nothing was trained"),
            },
            Quantity::RmsError(w) => window_mean_of(view.errors, *w, |&x| x),
            Quantity::CumulativeReward { from, to } => {
                match (cumulative_at(view, *from), cumulative_at(view, *to)) {
                    (Some(a), Some(b)) => Observed::Number(b - a),
                    _ => Observed::Undefined("a run stopped before that step"),
                }
            }
            Quantity::ActionRate {
                action,
                state,
                window,
            } => {
                let s = self.scenario.state_of(*state);
                let a = self.mdp.actions.iter().position(|x| x == action);
                let from_s: Vec<&Episode> = window_slice(view.episodes, *window)
                    .iter()
                    .filter(|e| e.start as usize == s)
                    .collect();
                if from_s.is_empty() {
                    return Observed::Undefined("no episode of the window started there");
                }
                let took = from_s
                    .iter()
                    .filter(|e| a.is_some_and(|a| usize::from(e.first) == a))
                    .count();
                Observed::Number(took as f64 / from_s.len() as f64)
            }
            Quantity::OptimalActionRate(w) => window_mean(view, *w, |e| {
                f64::from(u8::from(took_optimal(view.optimal, e)))
            }),
            Quantity::GapToOptimum => match view.gap {
                Some(g) => Observed::Number(g),
                None if self.starts_unbounded(self.training.optimal.unbounded.as_ref()) => {
                    Observed::Undefined(UNBOUNDED)
                }
                None => Observed::Undefined("a policy may never end an episode"),
            },
        }
    }

    /// Whether the return is unbounded from a start state, under these unbounded states.
    fn starts_unbounded(&self, unbounded: Option<&Unbounded>) -> bool {
        unbounded.is_some_and(|u| {
            self.mdp
                .initial
                .iter()
                .any(|&(s, p)| p > 0.0 && u.states[s])
        })
    }
}

/// A run's cumulative reward at `step` (0 at step 0); `None` when the run did not reach it
/// (the checker allows only points of the curve).
fn cumulative_at(view: &View<'_>, step: u64) -> Option<f64> {
    if step == 0 {
        return Some(0.0);
    }
    let every = view.every.max(1);
    let i = usize::try_from(step / every).ok()?.checked_sub(1)?;
    view.cumulative.get(i).copied()
}

/// A number claim on what was observed: it holds only on a number that compares as claimed.
fn number_claim(
    got: Observed,
    cmp: Comparison,
    value: f64,
    tolerance: f64,
) -> (bool, Observed, Option<Observed>) {
    let passed = matches!(got, Observed::Number(x) if compare(x, cmp, value, tolerance));
    (passed, got, None)
}

/// The expectation reads the optimum: about `optimal`, compared with it, a gap to it,
/// or `policy is optimal`.
fn uses_optimum(e: &Expectation) -> bool {
    let gap = |q: &Quantity| matches!(q, Quantity::GapToOptimum);
    e.subject == Subject::Optimal
        || match &e.claim {
            Claim::Optimal => true,
            Claim::Number { quantity, .. } => gap(quantity),
            Claim::Versus {
                quantity,
                other,
                other_quantity,
                ..
            } => gap(quantity) || gap(other_quantity) || *other == Subject::Optimal,
            // An empty body is filled with every metric, the gap among them.
            Claim::Metrics { lines, .. } => lines
                .as_ref()
                .is_none_or(|lines| lines.iter().any(|l| l.metric == Metric::GapToOptimum)),
            Claim::Policy { .. }
            | Claim::ActionAt { .. }
            | Claim::Path(_)
            | Claim::Values { .. }
            | Claim::PathSnapshot { .. }
            | Claim::SweepBeats { .. } => false,
        }
}

/// The path `policy` takes from the most likely start, following each action's intended
/// cell, as `path` expectations read it (also for front ends that draw it).
#[must_use]
pub fn greedy_path(scenario: &Scenario, mdp: &Mdp, policy: &[Option<usize>]) -> GreedyPath {
    greedy_path_from(scenario, mdp, policy, most_likely_start(mdp))
}

/// As [`greedy_path`], from the state `start` (the value maps draw one from each start).
#[must_use]
pub fn greedy_path_from(
    scenario: &Scenario,
    mdp: &Mdp,
    policy: &[Option<usize>],
    start: usize,
) -> GreedyPath {
    let mut path = GreedyPath {
        moves: Vec::new(),
        cells: vec![start],
        reached_goal: false,
        looped: false,
    };
    let mut seen = vec![false; mdp.n_states];
    let mut s = start;
    loop {
        if std::mem::replace(&mut seen[s], true) {
            path.looped = true;
            return path;
        }
        let Some(a) = policy[s] else { return path };
        let action = mdp.actions[a];
        path.moves.push(action);
        let cell = mdp.intended[s * mdp.n_actions + a] as usize;
        let tile = &scenario.tiles[scenario.cells[cell]];
        match &tile.kind {
            TileKind::Exit { success, .. } if action == Action::Exit => {
                path.reached_goal = *success;
                return path;
            }
            TileKind::Goal => {
                path.cells.push(cell);
                path.reached_goal = true;
                return path;
            }
            TileKind::Hole => {
                path.cells.push(cell);
                return path;
            }
            TileKind::Cliff => {
                path.cells.push(cell);
                path.cells.push(start);
                s = start;
            }
            _ => {
                path.cells.push(cell);
                s = cell;
            }
        }
    }
}

fn most_likely_start(mdp: &Mdp) -> usize {
    let mut best = mdp.initial[0];
    for &(s, p) in &mdp.initial {
        if p > best.1 {
            best = (s, p);
        }
    }
    best.0
}

/// The mean over the run's episodes in the window.
fn window_mean(view: &View<'_>, w: Window, f: impl Fn(&Episode) -> f64) -> Observed {
    window_mean_of(view.episodes, w, f)
}

/// The items of `episodes` (one per episode) in the window.
fn window_slice<T>(episodes: &[T], w: Window) -> &[T] {
    let len = episodes.len() as u64;
    let (from, to) = match w {
        Window::Last(k) => (len.saturating_sub(k), len),
        Window::First(k) => (0, k.min(len)),
        Window::Range { first, last } => ((first - 1).min(len), last.min(len)),
    };
    &episodes[from as usize..to as usize]
}

/// The mean of `f` over the items of `episodes` (one per episode) in the window.
fn window_mean_of<T>(episodes: &[T], w: Window, f: impl Fn(&T) -> f64) -> Observed {
    let mut total = 0.0;
    let mut n = 0usize;
    for e in window_slice(episodes, w) {
        total += f(e);
        n += 1;
    }
    if n == 0 {
        return Observed::Undefined("no episode falls in the window");
    }
    Observed::Number(total / n as f64)
}

fn compare(x: f64, cmp: Comparison, v: f64, tol: f64) -> bool {
    match cmp {
        Comparison::Eq => (x - v).abs() <= tol,
        Comparison::Ne => (x - v).abs() > tol,
        Comparison::Lt => x < v + tol,
        Comparison::Le => x <= v + tol,
        Comparison::Gt => x > v - tol,
        Comparison::Ge => x >= v - tol,
    }
}
