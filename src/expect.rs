//! Evaluating `expect` statements against a run: the checked [`Expectation`]s of the
//! scenario and the [`RunReport`] in, one [`ExpectationResult`] per statement out.
//!
//! What is measured (documented in `docs/expectations.md`):
//! - A learner is seen through its reported tables (the mean over runs); with
//!   `in at least P% of runs` each run is seen through its own tables and episodes.
//! - The greedy path starts at the most likely start cell (the first of equals), takes
//!   the greedy action and enters the cell the intended move enters (no slip, nominal
//!   wind); a cliff sends it back to the start, a terminal or an exit ends it, a state
//!   seen twice ends it as a loop.
//! - Ties: an expected action holds when its value is within 1e-9 of the best.
//! - `==` and `!=` use the tolerance after `within` (1e-9 when none); `<=`/`>=`/`<`/`>`
//!   allow the tolerance as slack in the claim's favour.
//! - The optimum is trusted only when value iteration converged: an expectation that
//!   reads it (about `optimal`, a gap to the optimum, `policy is optimal`) fails otherwise,
//!   saying so. Where the optimal return is unbounded, a value, return or gap there has no
//!   value (the claim fails, saying so) and an action is optimal when it keeps collecting
//!   (`plan::Unbounded`).

use crate::Loaded;
use crate::learn::{Episode, StopReason};
use crate::model::Mdp;
use crate::plan::{self, Evaluation, Policy, Unbounded};
use crate::report::RunReport;
use crate::scenario::{
    Action, ArtCell, Claim, Comparison, Expectation, PathCheck, Quantity, Scenario, Subject,
    TileKind, Window,
};

/// Why an expectation on an optimum that did not converge fails.
const UNCONVERGED: &str =
    "value iteration did not converge within its sweep limit; raise it with `--max-sweeps`";
/// Why a value, return or gap of an unbounded optimum has no value.
const UNBOUNDED: &str =
    "the optimal return is unbounded (+inf): discount 1 and a loop that pays forever";

/// Values within this of the best action's value are ties.
pub const TIE_TOLERANCE: f64 = 1e-9;

/// The greedy path from the start.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GreedyPath {
    pub moves: Vec<Action>,
    /// The states entered, in order (a cliff's cell included, then the start again).
    pub cells: Vec<usize>,
    pub reached_goal: bool,
    /// The path came back to a state it had left: it never ends.
    pub looped: bool,
}

/// What was observed for an expectation.
#[derive(Debug, Clone, PartialEq)]
pub enum Observed {
    Number(f64),
    /// The quantity has no value (e.g. the expected return of a policy that never ends).
    Undefined(&'static str),
    Path(GreedyPath),
    Action(Option<Action>),
    /// The greedy policy per state (`None` where there is no choice) and the states that differ
    /// from the expected art or the optimum.
    Policy {
        actions: Vec<Option<Action>>,
        differing: Vec<usize>,
    },
    /// `in at least P% of runs`: how many runs held.
    Runs {
        holding: usize,
        runs: usize,
        required: f64,
    },
}

/// The result of one expectation.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpectationResult {
    /// Index into `Scenario::expectations`.
    pub index: usize,
    pub passed: bool,
    pub observed: Observed,
    /// For a comparison with another learner: what the other side measured.
    pub other: Option<Observed>,
}

/// One way of looking at a subject: its tables, its episodes, and (lazily) its evaluation.
struct View<'a> {
    q: &'a [f64],
    v: &'a [f64],
    policy: &'a [Option<usize>],
    episodes: Vec<&'a [Episode]>,
    stops: Vec<StopReason>,
    evaluation: Option<&'a Evaluation>,
    /// The optimum's unbounded states, whose optimal actions are given there.
    unbounded: Option<&'a Unbounded>,
}

struct Ctx<'a> {
    scenario: &'a Scenario,
    mdp: &'a Mdp,
    report: &'a RunReport,
}

/// Evaluate every expectation of the scenario.
#[must_use]
pub fn evaluate_all(loaded: &Loaded, report: &RunReport) -> Vec<ExpectationResult> {
    let ctx = Ctx {
        scenario: &loaded.scenario,
        mdp: &loaded.mdp,
        report,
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
        if uses_optimum(e) && !self.report.optimal.converged {
            return ExpectationResult {
                index,
                passed: false,
                observed: Observed::Undefined(UNCONVERGED),
                other: None,
            };
        }
        match (e.in_runs, e.subject) {
            (Some(required), Subject::Learner(i)) => {
                let runs = &self.report.learners[i].result.runs;
                let holding = (0..runs.len())
                    .filter(|&r| self.claim(&self.run_view(i, r), &e.claim).0)
                    .count();
                #[allow(clippy::cast_precision_loss)]
                let passed =
                    !runs.is_empty() && holding as f64 >= required * runs.len() as f64 - 1e-12;
                ExpectationResult {
                    index,
                    passed,
                    observed: Observed::Runs {
                        holding,
                        runs: runs.len(),
                        required,
                    },
                    other: None,
                }
            }
            _ => {
                let view = self.view(e.subject);
                let (passed, observed, other) = self.claim(&view, &e.claim);
                ExpectationResult {
                    index,
                    passed,
                    observed,
                    other,
                }
            }
        }
    }

    fn view(&self, subject: Subject) -> View<'a> {
        match subject {
            Subject::Optimal => View {
                q: &self.report.optimal.q,
                v: &self.report.optimal.v,
                policy: &self.report.optimal.policy,
                episodes: Vec::new(),
                stops: Vec::new(),
                evaluation: Some(&self.report.optimal_evaluation),
                unbounded: self.report.optimal.unbounded.as_ref(),
            },
            Subject::Learner(i) => {
                let l = &self.report.learners[i];
                View {
                    q: &l.result.q,
                    v: &l.result.v,
                    policy: &l.result.policy,
                    episodes: l
                        .result
                        .runs
                        .iter()
                        .map(|r| r.episodes.as_slice())
                        .collect(),
                    stops: l.result.runs.iter().map(|r| r.stop).collect(),
                    evaluation: Some(&l.evaluation),
                    unbounded: None,
                }
            }
        }
    }

    fn run_view(&self, learner: usize, run: usize) -> View<'a> {
        let r = &self.report.learners[learner].result.runs[run];
        View {
            q: &r.q,
            v: &r.v,
            policy: &r.policy,
            episodes: vec![r.episodes.as_slice()],
            stops: vec![r.stop],
            evaluation: None,
            unbounded: None,
        }
    }

    fn claim(&self, view: &View<'_>, claim: &Claim) -> (bool, Observed, Option<Observed>) {
        match claim {
            Claim::Policy { art, .. } => {
                let actions = self.actions(view);
                let differing: Vec<usize> = match art {
                    Some(art) => (0..self.mdp.n_states)
                        .filter(|&s| match art.cells[s] {
                            ArtCell::Action(a) => !self.is_greedy(view, s, a),
                            ArtCell::Any | ArtCell::Tile => false,
                        })
                        .collect(),
                    None => Vec::new(),
                };
                let passed = art.is_some() && differing.is_empty();
                (passed, Observed::Policy { actions, differing }, None)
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
                    PathCheck::Avoids { tiles, .. } => !path
                        .cells
                        .iter()
                        .any(|&s| tiles.contains(&self.scenario.cells[s])),
                    PathCheck::Moves(moves) => !path.looped && path.moves == *moves,
                };
                (passed, Observed::Path(path), None)
            }
            Claim::Number {
                quantity,
                cmp,
                value,
                tolerance,
            } => {
                let got = self.quantity(view, quantity);
                let passed =
                    matches!(got, Observed::Number(x) if compare(x, *cmp, *value, *tolerance));
                (passed, got, None)
            }
            Claim::Versus {
                quantity,
                cmp,
                other,
                other_quantity,
            } => {
                let got = self.quantity(view, quantity);
                let theirs = self.quantity(&self.view(*other), other_quantity);
                let passed = match (&got, &theirs) {
                    (Observed::Number(x), Observed::Number(y)) => compare(*x, *cmp, *y, 0.0),
                    _ => false,
                };
                (passed, got, Some(theirs))
            }
            Claim::Optimal => {
                let actions = self.actions(view);
                let optimal = self.view(Subject::Optimal);
                let differing: Vec<usize> = reachable(self.mdp, view.policy)
                    .into_iter()
                    .filter(|&s| match view.policy[s] {
                        Some(a) => !self.is_greedy(&optimal, s, self.mdp.actions[a]),
                        None => false,
                    })
                    .collect();
                (
                    differing.is_empty(),
                    Observed::Policy { actions, differing },
                    None,
                )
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
        if !self.mdp.is_allowed(s, a) {
            return false;
        }
        if let Some(u) = view.unbounded.filter(|u| u.states[s]) {
            return u.is_optimal(s, a);
        }
        let n = self.mdp.n_actions;
        let row = &view.q[s * n..(s + 1) * n];
        let best = self
            .mdp
            .allowed_actions(s)
            .map(|b| row[b])
            .fold(f64::NEG_INFINITY, f64::max);
        row[a] >= best - TIE_TOLERANCE
    }

    fn greedy_path(&self, policy: &[Option<usize>]) -> GreedyPath {
        let mdp = self.mdp;
        let start = most_likely_start(mdp);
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
            let tile = &self.scenario.tiles[self.scenario.cells[cell]];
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
            Quantity::SuccessProbability => {
                Observed::Number(self.evaluation(view).success_in_episode())
            }
            Quantity::ExpectedReturn => match episode_return(&self.evaluation(view)) {
                Some(r) => Observed::Number(r),
                None if self.starts_unbounded(view) => Observed::Undefined(UNBOUNDED),
                None => Observed::Undefined("the greedy policy may never end an episode"),
            },
            Quantity::Value(cell) => {
                let s = self.scenario.state_of(*cell);
                match view.unbounded {
                    Some(u) if u.states[s] => Observed::Undefined(UNBOUNDED),
                    _ => Observed::Number(view.v[s]),
                }
            }
            Quantity::EpisodesToConverge => {
                let mut total = 0.0;
                for stop in &view.stops {
                    match stop {
                        StopReason::Converged { episode } => total += *episode as f64,
                        _ => return Observed::Undefined("a run did not meet its convergence rule"),
                    }
                }
                if view.stops.is_empty() {
                    return Observed::Undefined("nothing was trained");
                }
                Observed::Number(total / view.stops.len() as f64)
            }
            Quantity::GapToOptimum => {
                let best = episode_return(&self.report.optimal_evaluation);
                match (best, episode_return(&self.evaluation(view))) {
                    (Some(b), Some(g)) => Observed::Number(b - g),
                    (None, _) if self.starts_unbounded(&self.view(Subject::Optimal)) => {
                        Observed::Undefined(UNBOUNDED)
                    }
                    _ => Observed::Undefined("a policy may never end an episode"),
                }
            }
        }
    }

    /// The view is an optimum whose return is unbounded from a start state.
    fn starts_unbounded(&self, view: &View<'_>) -> bool {
        view.unbounded.is_some_and(|u| {
            self.mdp
                .initial
                .iter()
                .any(|&(s, p)| p > 0.0 && u.states[s])
        })
    }

    fn evaluation(&self, view: &View<'_>) -> Evaluation {
        match view.evaluation {
            Some(e) => e.clone(),
            None => plan::evaluate(
                self.mdp,
                self.mdp.discount,
                Policy::Deterministic(view.policy),
            ),
        }
    }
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
            Claim::Policy { .. } | Claim::ActionAt { .. } | Claim::Path(_) => false,
        }
}

/// The expected return of an episode as the model runs it: within the episode limit when
/// there is one.
#[must_use]
pub fn episode_return(e: &Evaluation) -> Option<f64> {
    match &e.within_limit {
        Some(h) => Some(h.expected_return),
        None => e.expected_return,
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

/// States the policy can reach from the start under the model's real dynamics.
fn reachable(mdp: &Mdp, policy: &[Option<usize>]) -> Vec<usize> {
    let mut seen = vec![false; mdp.n_states];
    let mut stack: Vec<usize> = mdp.initial.iter().map(|&(s, _)| s).collect();
    let mut out = Vec::new();
    while let Some(s) = stack.pop() {
        if std::mem::replace(&mut seen[s], true) {
            continue;
        }
        out.push(s);
        if let Some(a) = policy[s] {
            for o in mdp.outcomes(s, a) {
                if o.prob > 0.0 && !o.terminated {
                    stack.push(o.next as usize);
                }
            }
        }
    }
    out.sort_unstable();
    out
}

/// The mean over every run's episodes in the window.
fn window_mean(view: &View<'_>, w: Window, f: impl Fn(&Episode) -> f64) -> Observed {
    let mut total = 0.0;
    let mut n = 0usize;
    for episodes in &view.episodes {
        let len = episodes.len() as u64;
        let (from, to) = match w {
            Window::Last(k) => (len.saturating_sub(k), len),
            Window::First(k) => (0, k.min(len)),
            Window::Range { first, last } => ((first - 1).min(len), last.min(len)),
        };
        #[allow(clippy::cast_possible_truncation)]
        for e in &episodes[from as usize..to as usize] {
            total += f(e);
            n += 1;
        }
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
