//! Expectations and learner settings in words: what an `expect` statement asks for, what
//! was observed, and a learner's settings as the file would write them. Shared by the text
//! report, `rlscript test` and the JSON, so they all say the same thing.

use crate::expect::{ExpectationResult, Observed};
use crate::render::number::{claim, literal, percent};
use crate::scenario::{
    Algorithm, Cell, Claim, Comparison, Coords, Expectation, Exploration, InitialValues, Learner,
    PathCheck, Quantity, Scenario, Schedule, StepSize, StopRule, Subject, Traces, Window,
};
use crate::vocab::LearnerSetting;

/// The 1-based line of byte `at`. For the lines of many offsets use [`LineIndex`]: this
/// counts from the start each time.
#[must_use]
pub fn line_of(source: &str, at: usize) -> usize {
    source.as_bytes()[..at.min(source.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// The line numbers of one source, counted as [`line_of`] counts them, built once so that
/// reporting on n statements costs n log n rather than n times the file's length.
#[derive(Debug, Clone)]
pub struct LineIndex {
    /// The offset of every `\n`, in order.
    newlines: Vec<usize>,
    len: usize,
}

impl LineIndex {
    #[must_use]
    pub fn new(source: &str) -> LineIndex {
        LineIndex {
            newlines: source
                .bytes()
                .enumerate()
                .filter(|&(_, b)| b == b'\n')
                .map(|(i, _)| i)
                .collect(),
            len: source.len(),
        }
    }

    /// The 1-based line of byte `at`, the same as [`line_of`].
    #[must_use]
    pub fn line(&self, at: usize) -> usize {
        let at = at.min(self.len);
        self.newlines.partition_point(|&n| n < at) + 1
    }

    /// The byte offset where the line of byte `at` begins.
    #[must_use]
    pub fn line_start(&self, at: usize) -> usize {
        match self.line(at) {
            1 => 0,
            line => self.newlines[line - 2] + 1,
        }
    }
}

/// The statement on one line, whitespace collapsed; a policy body is shown as `{ … }`.
#[must_use]
pub fn statement(source: &str, e: &Expectation) -> String {
    let text = source.get(e.span.start..e.span.end).unwrap_or(&e.text);
    let one_line = match e.claim.body_span() {
        Some(body_span) if body_span.start >= e.span.start && body_span.end <= e.span.end => {
            let before = source.get(e.span.start..body_span.start).unwrap_or("");
            let after = source.get(body_span.end..e.span.end).unwrap_or("");
            format!("{before}{{ … }}{after}")
        }
        _ => text.to_owned(),
    };
    one_line.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// A count and its noun, the noun in the plural unless the count is 1: `1 run`, `50 runs`.
#[must_use]
pub fn plural(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

/// A cell as every text output writes it: `(row, col)`, row 0 at the top, or as the
/// file's `cells` statement says (`(x, y)` from the bottom left).
#[must_use]
pub fn cell(coords: Coords, c: Cell) -> String {
    let (a, b) = coords.written(c);
    format!("({a}, {b})")
}

#[must_use]
pub fn subject_name(scenario: &Scenario, subject: Subject) -> &str {
    match subject {
        Subject::Optimal => "optimal",
        Subject::Learner(i) => scenario.learners.get(i).map_or("?", |l| l.name.as_str()),
    }
}

#[must_use]
pub fn window_name(w: Window) -> String {
    match w {
        Window::Last(n) => format!("last {n} episodes"),
        Window::First(n) => format!("first {n} episodes"),
        Window::Range { first, last } => format!("episodes {first}..{last}"),
    }
}

#[must_use]
pub fn quantity_name(scenario: &Scenario, q: &Quantity) -> String {
    match q {
        Quantity::MeanReturn(w) => format!("mean return over {}", window_name(*w)),
        Quantity::MeanLength(w) => format!("mean length over {}", window_name(*w)),
        Quantity::SuccessRate(w) => format!("success rate over {}", window_name(*w)),
        Quantity::SuccessProbability => String::from("success probability"),
        Quantity::ExpectedReturn => String::from("expected return"),
        Quantity::Value(c) => format!("value at {}", scenario.place_name(*c)),
        Quantity::EpisodesToConverge => String::from("episodes to converge"),
        Quantity::GapToOptimum => String::from("gap to optimum"),
        Quantity::RmsError(w) => format!("rms error over {}", window_name(*w)),
        Quantity::CumulativeReward { from: 0, to } => format!("cumulative reward at step {to}"),
        Quantity::CumulativeReward { from, to } => {
            format!("cumulative reward over steps {from}..{to}")
        }
        Quantity::ActionRate {
            action,
            state,
            window,
        } => format!(
            "rate of {} at {} over {}",
            action.name(),
            scenario.place_name(*state),
            window_name(*window)
        ),
        Quantity::OptimalActionRate(w) => {
            format!("optimal action rate over {}", window_name(*w))
        }
    }
}

/// A number claim in words: `expected return >= -13.0000 within 0.0100` (the tolerance
/// only when it is wider than a tie).
#[must_use]
pub fn number_claim(
    scenario: &Scenario,
    quantity: &Quantity,
    cmp: Comparison,
    value: f64,
    tolerance: f64,
) -> String {
    let within = if tolerance > crate::expect::TIE_TOLERANCE {
        format!(" within {}", claim(tolerance))
    } else {
        String::new()
    };
    format!(
        "{} {} {}{within}",
        quantity_name(scenario, quantity),
        cmp.symbol(),
        claim(value)
    )
}

/// A claim comparing with another subject in words: `expected return >= optimal expected
/// return`.
#[must_use]
pub fn versus_claim(
    scenario: &Scenario,
    quantity: &Quantity,
    cmp: Comparison,
    other: Subject,
    other_quantity: &Quantity,
) -> String {
    format!(
        "{} {} {} {}",
        quantity_name(scenario, quantity),
        cmp.symbol(),
        subject_name(scenario, other),
        quantity_name(scenario, other_quantity)
    )
}

/// What the claim of an expectation asks for, in words (without its subject).
#[must_use]
pub fn expected(scenario: &Scenario, e: &Expectation) -> String {
    let claim = match &e.claim {
        Claim::Number {
            quantity,
            cmp,
            value,
            tolerance,
        } => number_claim(scenario, quantity, *cmp, *value, *tolerance),
        Claim::Versus {
            quantity,
            cmp,
            other,
            other_quantity,
        } => versus_claim(scenario, quantity, *cmp, *other, other_quantity),
        Claim::Policy { art: None, .. } => String::from("a policy snapshot (empty)"),
        Claim::Policy {
            art:
                Some(crate::scenario::PolicyArt {
                    misfit: Some(misfit),
                    ..
                }),
            ..
        } => format!(
            "the snapshot drawn in the file, which no longer fits the map: {}",
            misfit.reason
        ),
        Claim::Policy { .. } => String::from("the greedy policy drawn in the file"),
        Claim::ActionAt { cell, action } => {
            format!("`{}` at {}", action.name(), scenario.place_name(*cell))
        }
        Claim::Path(check) => match check {
            PathCheck::ReachesGoal => String::from("path reaches a goal"),
            PathCheck::Length(cmp, n) => format!("path length {} {n}", cmp.symbol()),
            PathCheck::Avoids { name, .. } => format!("path avoids `{name}`"),
            PathCheck::Moves(moves) => {
                format!(
                    "path `{}`",
                    moves.iter().map(|&a| a.glyph()).collect::<String>()
                )
            }
        },
        Claim::Optimal => String::from("the optimal policy"),
        Claim::Values { art: None, .. } => String::from("a values snapshot (empty)"),
        Claim::Values { .. } => String::from("the values drawn in the file"),
        Claim::PathSnapshot { art: None, .. } => String::from("a path snapshot (empty)"),
        Claim::PathSnapshot { .. } => String::from("the greedy path drawn in the file"),
        Claim::Metrics { lines: None, .. } => String::from("a metrics snapshot (empty)"),
        Claim::Metrics { .. } => String::from("the metrics written in the file"),
        Claim::SweepBeats {
            theirs,
            setting,
            window,
            ..
        } => {
            let other = scenario.learners[theirs[0]]
                .point
                .as_ref()
                .map_or("", |p| p.of.as_str());
            format!(
                "beats `{other}` at every {setting} in {}",
                quantity_name(scenario, &crate::scenario::Quantity::MeanReturn(*window))
            )
        }
    };
    match e.in_runs {
        Some(p) => format!("{claim} in at least {}% of runs", percent(p)),
        None => claim,
    }
}

/// What was observed, in words; for a comparison with another subject, both sides.
#[must_use]
pub fn actual(result: &ExpectationResult) -> String {
    match (&result.observed, &result.other) {
        (o, Some(other)) => format!("{} vs {}", observed(o), observed(other)),
        (o, None) => observed(o),
    }
}

/// A short description of an observed value.
#[must_use]
pub fn observed(o: &Observed) -> String {
    match o {
        Observed::Number(x) => claim(*x),
        Observed::Undefined(why) => format!("no value: {why}"),
        Observed::Path(p) => {
            let moves: String = p.moves.iter().map(|&a| a.glyph()).collect();
            let end = if p.reached_goal {
                "reaches a goal"
            } else if p.looped {
                "loops"
            } else {
                "does not reach a goal"
            };
            format!("path \"{moves}\" of {} moves, {end}", p.moves.len())
        }
        Observed::Action(a) => a.map_or(String::from("no action"), |a| format!("`{}`", a.name())),
        Observed::Policy { stale: true, .. } => String::from("the snapshot no longer fits the map"),
        Observed::Policy { differing, .. } => match differing.len() {
            1 => String::from("1 cell differs"),
            n => format!("{n} cells differ"),
        },
        Observed::Values { stale: true, .. } | Observed::PathDrawn { stale: true, .. } => {
            String::from("the snapshot no longer fits the map")
        }
        Observed::Values { differing, .. } | Observed::PathDrawn { differing, .. } => {
            match differing.len() {
                1 => String::from("1 cell differs"),
                n => format!("{n} cells differ"),
            }
        }
        Observed::Metrics { differing, .. } => match differing.len() {
            1 => String::from("1 metric differs"),
            n => format!("{n} metrics differ"),
        },
        Observed::Runs {
            holding,
            runs,
            required,
        } => format!("{holding} of {runs} runs, needed {}%", percent(*required)),
        Observed::Sweep {
            setting,
            values,
            mine,
            theirs,
            failing,
        } => sweep_observed(setting, values, (mine, theirs), failing),
        Observed::EveryRun {
            holding,
            runs,
            failure,
        } => match failure {
            None => format!("held in all {runs} runs"),
            Some((run, o)) => format!(
                "held in {holding} of {runs} runs, needed all; run {}: {}",
                run + 1,
                observed(o)
            ),
        },
    }
}

/// A sweep comparison: where it failed, each value with both sides' figures.
fn sweep_observed(
    setting: &str,
    values: &[f64],
    (mine, theirs): (&[Option<f64>], &[Option<f64>]),
    failing: &[usize],
) -> String {
    let side = |x: Option<f64>| x.map_or_else(|| String::from("no value"), claim);
    if failing.is_empty() {
        return format!("held at all {} values of {setting}", values.len());
    }
    let at: Vec<String> = failing
        .iter()
        .map(|&k| {
            format!(
                "{} ({} vs {})",
                literal(values[k]),
                side(mine[k]),
                side(theirs[k])
            )
        })
        .collect();
    format!(
        "not at {} of {} values of {setting}: {}",
        failing.len(),
        values.len(),
        at.join(", ")
    )
}

/// A schedule as the file writes it.
#[must_use]
pub fn schedule(s: &Schedule) -> String {
    match *s {
        Schedule::Constant(v) => literal(v),
        Schedule::Linear { from, to, episodes } => format!(
            "linear {} to {} over {episodes} episodes",
            literal(from),
            literal(to)
        ),
        // The checker's floor when none is written; leaving it out reads back the same.
        Schedule::Exponential { from, rate, floor } if floor == f64::MIN_POSITIVE => {
            format!("exponential {} decay {}", literal(from), literal(rate))
        }
        Schedule::Exponential { from, rate, floor } => format!(
            "exponential {} decay {} floor {}",
            literal(from),
            literal(rate),
            literal(floor)
        ),
    }
}

/// Every setting of a learner, defaults filled in, as `(key, value)` the way a learner block
/// (or `--set learner.key=value`) writes them; shortest round-trip numbers.
#[must_use]
pub fn settings(learner: &Learner) -> Vec<(&'static str, String)> {
    use LearnerSetting as Key;
    let mut out = vec![(Key::Algorithm, algorithm(learner))];
    out.extend(parameters(&learner.algorithm));
    if let Some(p) = &learner.prediction {
        out.extend(prediction_settings(p));
    } else if Key::Exploration.applies_to(&learner.algorithm) {
        out.push((Key::Exploration, exploration(&learner.exploration)));
    } else {
        out.push((Key::PolicyStepSize, schedule(&learner.policy_step_size)));
    }
    out.push((
        Key::StepSize,
        match &learner.step_size {
            StepSize::SampleAverage => String::from("1/N"),
            StepSize::Count { a, b } => format!("{}/({} + N)", literal(*a), literal(*b)),
            StepSize::Power(omega) => format!("1/N^{}", literal(*omega)),
            StepSize::Schedule(s) => schedule(s),
        },
    ));
    if let Some(d) = learner.own_discount {
        out.push((Key::Discount, literal(d)));
    }
    out.push((
        Key::InitialValues,
        match learner.initial {
            InitialValues::Constant(v) => literal(v),
            InitialValues::Uniform { low, high } => {
                format!("uniform {} {}", literal(low), literal(high))
            }
        },
    ));
    out.push((Key::Episodes, learner.max_episodes.to_string()));
    if let Some(until) = stop_rule(&learner.stop) {
        out.push((Key::Until, until));
    }
    out.push((Key::Runs, learner.runs.to_string()));
    out.push((Key::Seed, learner.seed.to_string()));
    out.into_iter()
        .map(|(key, value)| (key.name(), value))
        .collect()
}

/// A predicting learner's `predict` line and its method's own setting, as written.
fn prediction_settings(p: &crate::scenario::Prediction) -> Vec<(LearnerSetting, String)> {
    use crate::scenario::{PredictMethod, TargetPolicy};
    let policy = match &p.target {
        TargetPolicy::Random => "random",
        TargetPolicy::Optimal => "optimal",
        TargetPolicy::Declared { name, .. } => name.as_str(),
    };
    let predict = if p.epsilon_soft > 0.0 {
        format!("{policy} epsilon-soft {}", literal(p.epsilon_soft))
    } else {
        policy.to_owned()
    };
    let mut out = vec![(LearnerSetting::Predict, predict)];
    match p.method {
        PredictMethod::Td { steps } if steps > 1 => {
            out.push((LearnerSetting::Steps, steps.to_string()));
        }
        PredictMethod::TdLambda { lambda, traces } => {
            out.push((LearnerSetting::Lambda, literal(lambda)));
            let traces = match traces {
                Traces::Accumulating => "accumulating",
                Traces::Replacing => "replacing",
            };
            out.push((LearnerSetting::Traces, traces.to_owned()));
        }
        _ => {}
    }
    out
}

/// The stop rule as `until` writes it; `None` for all episodes.
fn stop_rule(stop: &StopRule) -> Option<String> {
    match stop {
        StopRule::Episodes => None,
        StopRule::Steps(n) => Some(format!("{n} steps")),
        StopRule::Converged {
            tolerance,
            episodes,
        } => Some(format!(
            "converged within {} for {episodes} episodes",
            literal(*tolerance)
        )),
        StopRule::GoodEnough { level, every } => Some(format!(
            "success probability {} every {every} episodes",
            literal(*level)
        )),
    }
}

/// The settings that parameterize a multi-step or planning algorithm, as a block writes
/// them (`planning steps`, `50`); none for the other algorithms.
#[must_use]
pub fn parameters(algorithm: &Algorithm) -> Vec<(LearnerSetting, String)> {
    use LearnerSetting as Key;
    let traces = |t: &Traces| match t {
        Traces::Accumulating => String::from("accumulating"),
        Traces::Replacing => String::from("replacing"),
    };
    match algorithm {
        Algorithm::NStepSarsa { steps } | Algorithm::NStepExpectedSarsa { steps } => {
            vec![(Key::Steps, steps.to_string())]
        }
        Algorithm::SarsaLambda { lambda, traces: t }
        | Algorithm::WatkinsQ { lambda, traces: t } => {
            vec![(Key::Lambda, literal(*lambda)), (Key::Traces, traces(t))]
        }
        Algorithm::DynaQ { planning } => vec![(Key::PlanningSteps, planning.to_string())],
        Algorithm::DynaQPlus { planning, kappa } => vec![
            (Key::PlanningSteps, planning.to_string()),
            (Key::Kappa, literal(*kappa)),
        ],
        Algorithm::PrioritizedSweeping { planning, theta } => vec![
            (Key::PlanningSteps, planning.to_string()),
            (Key::Theta, literal(*theta)),
        ],
        _ => Vec::new(),
    }
}

/// The algorithm as the file writes it, options included (`reinforce with baseline`).
#[must_use]
pub fn algorithm(learner: &Learner) -> String {
    learner.algorithm.written().to_owned()
}

fn exploration(e: &Exploration) -> String {
    match e {
        Exploration::Greedy | Exploration::Uniform => e.name().to_owned(),
        Exploration::EpsilonGreedy(s) | Exploration::Softmax(s) | Exploration::Ucb(s) => {
            format!("{} {}", e.name(), schedule(s))
        }
        Exploration::Optimistic { reward, tries } => {
            format!("optimistic {} until {tries} tries", literal(*reward))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{cell, plural};
    use crate::scenario::{Cell, Coords};

    #[test]
    fn counts_and_cells_in_words() {
        assert_eq!(plural(1, "run"), "1 run");
        assert_eq!(plural(0, "run"), "0 runs");
        assert_eq!(plural(50, "cell"), "50 cells");
        assert_eq!(cell(Coords::RowCol, Cell { row: 3, col: 11 }), "(3, 11)");
        let xy = Coords::XyFromBottom { rows: 3 };
        assert_eq!(cell(xy, Cell { row: 0, col: 2 }), "(2, 2)");
        assert_eq!(cell(xy, Cell { row: 2, col: 0 }), "(0, 0)");
        assert_eq!(xy.read(2.0, 2.0), (0.0, 2.0));
    }
}
