//! The JSON of `rlscript run --format json`: the scenario, the optimum, and per learner its
//! settings, its runs (each with its greedy policy and exact evaluation), the statistics
//! over runs (mean tables, majority policy and agreement, the spread of the figures),
//! learning curve and expectations.

use serde::Serialize;

use super::{Num, SCHEMA, Solved, nums, policy_names, q_rows};
use crate::expect::{ExpectationResult, Observed};
use crate::learn::{Majority, StopReason};
use crate::model::Mdp;
use crate::plan::Evaluation;
use crate::render::{describe, warnings};
use crate::report::{LearnerReport, RunReport, Spread, episode_length};
use crate::scenario::{Learner, Scenario, Subject};

#[derive(Debug, Serialize)]
struct RunJson<'a> {
    schema: u32,
    scenario: ScenarioJson<'a>,
    optimal: OptimalJson<'a>,
    learners: Vec<LearnerJson<'a>>,
    /// The sweep tables (`report::SweepTable`); left out when nothing is swept.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    sweeps: Vec<SweepJson>,
    /// Expectations the command line's overrides left out, in file order.
    skipped: Vec<SkippedJson>,
    passed: bool,
    warnings: Vec<WarningJson>,
}

/// Sweeps of one setting over the same values: per learner, its points' names and
/// figures, value by value.
#[derive(Debug, Serialize)]
struct SweepJson {
    setting: &'static str,
    values: Vec<Num>,
    learners: Vec<SweepLineJson>,
}

#[derive(Debug, Serialize)]
struct SweepLineJson {
    name: String,
    points: Vec<String>,
    interim_episodes: Vec<usize>,
    asymptotic_episodes: Vec<usize>,
    interim: Vec<Option<Num>>,
    asymptotic: Vec<Option<Num>>,
}

fn sweeps(scenario: &Scenario, report: &RunReport) -> Vec<SweepJson> {
    crate::report::sweep_tables(scenario, &report.training)
        .into_iter()
        .map(|t| SweepJson {
            setting: t.setting,
            values: t.values.iter().map(|&v| Num(v)).collect(),
            learners: t
                .lines
                .into_iter()
                .map(|l| SweepLineJson {
                    points: l
                        .learners
                        .iter()
                        .map(|&i| scenario.learners[i].name.clone())
                        .collect(),
                    name: l.of,
                    interim_episodes: l.interim_episodes,
                    asymptotic_episodes: l.asymptotic_episodes,
                    interim: l.interim.into_iter().map(|x| x.map(Num)).collect(),
                    asymptotic: l.asymptotic.into_iter().map(|x| x.map(Num)).collect(),
                })
                .collect(),
        })
        .collect()
}

/// A warning of the run ([`crate::render::warnings`]).
#[derive(Debug, Serialize)]
struct WarningJson {
    code: &'static str,
    learner: Option<String>,
    message: String,
    help: String,
}

#[derive(Debug, Serialize)]
struct SkippedJson {
    line: usize,
    text: String,
    reason: String,
}

#[derive(Debug, Serialize)]
struct ScenarioJson<'a> {
    name: &'a str,
    file: &'a str,
    rows: usize,
    cols: usize,
    actions: Vec<&'static str>,
    discount: Num,
    episode_limit: Option<u64>,
    /// How many reward means each run draws (`normal(drawn R, sd)`); left out when none:
    /// then every run has the file's one problem.
    #[serde(skip_serializing_if = "Option::is_none")]
    drawn_means: Option<usize>,
}

#[derive(Debug, Serialize)]
struct OptimalJson<'a> {
    #[serde(flatten)]
    solved: Solved<'a>,
    evaluation: EvaluationJson,
    expectations: Vec<ExpectationJson>,
}

#[derive(Debug, Serialize)]
struct LearnerJson<'a> {
    name: &'a str,
    algorithm: &'static str,
    settings: Settings,
    episodes: usize,
    total_steps: u64,
    train_seconds: Num,
    stop_reason: &'static str,
    step_cap_hits: u64,
    runs: Vec<RunJson1>,
    mean_q: Vec<Vec<Num>>,
    mean_values: Vec<Num>,
    majority_policy: Vec<Option<&'static str>>,
    agreement: Vec<Option<Num>>,
    distinct_policies: usize,
    curve: CurveJson,
    /// The cumulative reward over steps of a learner stopped `until N steps`; left out
    /// for others.
    #[serde(skip_serializing_if = "Option::is_none")]
    cumulative_reward: Option<CumulativeJson>,
    evaluation: FiguresJson,
    /// A predicting learner's policy, exact values and error; left out for control.
    #[serde(skip_serializing_if = "Option::is_none")]
    prediction: Option<PredictionJson>,
    expectations: Vec<ExpectationJson>,
}

/// The mean over runs of the reward collected up to step `(i + 1) * every`, for point `i`.
#[derive(Debug, Serialize)]
struct CumulativeJson {
    every: u64,
    /// How many runs reached the point's step.
    runs: Vec<u32>,
    mean: Vec<Num>,
}

/// What a predicting learner estimated, and how well.
#[derive(Debug, Serialize)]
struct PredictionJson {
    /// `td(0)`, `4-step td`, `td(λ 0.80)`, `monte-carlo every-visit`.
    method: String,
    /// `π(a | s)`, one row per state in declared action order.
    policy: Vec<Vec<Num>>,
    /// `v_π` per state; `null` where undefined.
    true_values: Vec<Num>,
    /// Per episode, the mean over runs of the RMS error over states.
    rms_error: Vec<Num>,
    /// Per run, its RMS error after its last episode.
    final_rms_error: Vec<Num>,
}

/// `key -> value` as the learner block writes them, in a fixed order.
#[derive(Debug)]
struct Settings(Vec<(&'static str, String)>);

impl Serialize for Settings {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

/// One replicate's episodes, steps, why it stopped, and its greedy policy and its
/// exact evaluation.
#[derive(Debug, Serialize)]
struct RunJson1 {
    episodes: usize,
    steps: u64,
    stop_reason: &'static str,
    policy: Vec<Option<&'static str>>,
    evaluation: EvaluationJson,
}

/// A learner's figures over its runs; `null` where undefined in some run.
#[derive(Debug, Serialize)]
struct FiguresJson {
    success_probability: Option<SpreadJson>,
    expected_return: Option<SpreadJson>,
    expected_length: Option<SpreadJson>,
    gap_to_optimum: Option<SpreadJson>,
}

#[derive(Debug, Serialize)]
struct SpreadJson {
    mean: Num,
    sd: Num,
    min: Num,
    max: Num,
}

impl SpreadJson {
    fn of(s: Option<Spread>) -> Option<SpreadJson> {
        s.map(|s| SpreadJson {
            mean: Num(s.mean),
            sd: Num(s.sd),
            min: Num(s.min),
            max: Num(s.max),
        })
    }
}

#[derive(Debug, Serialize)]
struct CurveJson {
    runs: Vec<u32>,
    return_mean: Vec<Num>,
    return_sd: Vec<Num>,
    length_mean: Vec<Num>,
    length_sd: Vec<Num>,
    success_rate: Vec<Num>,
}

#[derive(Debug, Serialize)]
struct EvaluationJson {
    success_probability: Num,
    expected_return: Option<Num>,
    expected_length: Option<Num>,
    #[serde(skip_serializing_if = "Option::is_none")]
    gap_to_optimum: Option<Option<Num>>,
}

/// One expectation's result (shared with the JSON of `rlscript test`).
#[derive(Debug, Serialize)]
pub(super) struct ExpectationJson {
    line: usize,
    text: String,
    pub(super) passed: bool,
    expected: String,
    actual: String,
    /// The observed number when there is one.
    value: Option<Num>,
}

/// The run as a JSON value, keys sorted (tests redact `train_seconds` in it).
#[must_use]
pub fn run_value(
    scenario: &Scenario,
    mdp: &Mdp,
    source: &str,
    report: &RunReport,
) -> serde_json::Value {
    serde_json::to_value(build(scenario, mdp, source, report)).unwrap_or_default()
}

/// `rlscript run --format json`, on one line, keys in the documented order.
#[must_use]
pub fn run_json(scenario: &Scenario, mdp: &Mdp, source: &str, report: &RunReport) -> String {
    super::to_string(&build(scenario, mdp, source, report))
}

fn build<'a>(
    scenario: &'a Scenario,
    mdp: &'a Mdp,
    source: &str,
    report: &'a RunReport,
) -> RunJson<'a> {
    let lines = describe::LineIndex::new(source);
    let about = |subject: Subject| -> Vec<ExpectationJson> {
        report
            .expectations
            .iter()
            .filter(|r| {
                scenario
                    .expectations
                    .get(r.index)
                    .is_some_and(|e| e.subject == subject)
            })
            .filter_map(|r| expectation(scenario, source, &lines, r))
            .collect()
    };
    RunJson {
        schema: SCHEMA,
        scenario: ScenarioJson {
            name: &scenario.name,
            file: &report.training.file,
            rows: scenario.rows,
            cols: scenario.cols,
            actions: scenario.actions.iter().map(|a| a.name()).collect(),
            discount: Num(scenario.discount),
            episode_limit: scenario.episode_limit,
            drawn_means: scenario
                .explicit
                .as_ref()
                .map(crate::scenario::Explicit::drawn)
                .filter(|&n| n > 0),
        },
        optimal: OptimalJson {
            solved: Solved::new(mdp, &report.training.optimal),
            evaluation: evaluation(&report.training.optimal_evaluation, None),
            expectations: about(Subject::Optimal),
        },
        learners: scenario
            .learners
            .iter()
            .zip(&report.training.learners)
            .enumerate()
            .map(|(i, (learner, lr))| learner_json(mdp, learner, lr, about(Subject::Learner(i))))
            .collect(),
        sweeps: sweeps(scenario, report),
        skipped: scenario
            .skipped
            .iter()
            .map(|s| SkippedJson {
                line: describe::line_of(source, s.span.start),
                text: s.text.split_whitespace().collect::<Vec<_>>().join(" "),
                reason: s.reason.clone(),
            })
            .collect(),
        passed: report.passed(),
        warnings: {
            let names: Vec<&str> = report
                .training
                .learners
                .iter()
                .map(|l| l.name.as_str())
                .collect();
            let words = report
                .training
                .warnings
                .iter()
                .map(|w| warnings::words(w, &names));
            words
                .map(|w| WarningJson {
                    code: w.code,
                    learner: w.learner,
                    message: w.message,
                    help: w.help,
                })
                .collect()
        },
    }
}

fn learner_json<'a>(
    mdp: &Mdp,
    learner: &Learner,
    lr: &'a LearnerReport,
    expectations: Vec<ExpectationJson>,
) -> LearnerJson<'a> {
    let r = &lr.result;
    let c = &r.curves;
    LearnerJson {
        name: &lr.name,
        algorithm: lr.algorithm,
        settings: Settings(describe::settings(learner)),
        episodes: r
            .runs
            .iter()
            .map(|run| run.episodes.len())
            .max()
            .unwrap_or(0),
        total_steps: r.total_steps,
        train_seconds: Num(r.wall_time),
        stop_reason: common_stop(r.runs.iter().map(|run| run.stop)),
        step_cap_hits: lr.step_cap_hits,
        runs: r
            .runs
            .iter()
            .zip(&lr.runs)
            .map(|(run, e)| RunJson1 {
                episodes: run.episodes.len(),
                steps: run.steps,
                stop_reason: stop_name(run.stop),
                policy: policy_names(mdp, &run.policy),
                evaluation: evaluation(&e.evaluation, Some(e.gap)),
            })
            .collect(),
        mean_q: q_rows(mdp, &r.mean_q),
        mean_values: nums(&r.mean_v),
        majority_policy: policy_names(mdp, &r.majority.policy),
        agreement: agreement(&r.majority),
        distinct_policies: r.majority.distinct(),
        curve: CurveJson {
            runs: c.runs.clone(),
            return_mean: nums(&c.return_mean),
            return_sd: nums(&c.return_sd),
            length_mean: nums(&c.length_mean),
            length_sd: nums(&c.length_sd),
            success_rate: nums(&c.success_rate),
        },
        cumulative_reward: (r.cumulative.every != 0).then(|| CumulativeJson {
            every: r.cumulative.every,
            runs: r.cumulative.runs.clone(),
            mean: nums(&r.cumulative.mean),
        }),
        evaluation: FiguresJson {
            success_probability: SpreadJson::of(lr.figures.success),
            expected_return: SpreadJson::of(lr.figures.expected_return),
            expected_length: SpreadJson::of(lr.figures.expected_length),
            gap_to_optimum: SpreadJson::of(lr.figures.gap),
        },
        prediction: learner
            .prediction
            .as_ref()
            .zip(r.prediction.as_ref())
            .map(|(p, result)| PredictionJson {
                method: crate::render::text::predict::method(p.method),
                policy: q_rows(mdp, &result.policy),
                true_values: result
                    .truth
                    .iter()
                    .map(|t| Num(t.unwrap_or(f64::NAN)))
                    .collect(),
                rms_error: nums(&result.rms_error),
                final_rms_error: result
                    .run_errors
                    .iter()
                    .map(|e| Num(e.last().copied().unwrap_or(f64::NAN)))
                    .collect(),
            }),
        expectations,
    }
}

/// Per state, the share of runs whose greedy action is the majority's; `null` where
/// there is no choice.
fn agreement(m: &Majority) -> Vec<Option<Num>> {
    m.policy
        .iter()
        .zip(&m.agreeing)
        .map(|(a, &n)| a.map(|_| Num(f64::from(n) / f64::from(m.runs.max(1)))))
        .collect()
}

/// The stop reason's name in the JSON.
#[must_use]
pub fn stop_name(stop: StopReason) -> &'static str {
    match stop {
        StopReason::Episodes => "episodes",
        StopReason::StepBudget => "step budget",
        StopReason::WorkBudget => "work budget",
        StopReason::Converged { .. } => "converged",
        StopReason::GoodEnough { .. } => "good enough",
    }
}

/// The reason every run stopped for, or `mixed`.
fn common_stop(mut stops: impl Iterator<Item = StopReason>) -> &'static str {
    let Some(first) = stops.next().map(stop_name) else {
        return "episodes";
    };
    if stops.all(|s| stop_name(s) == first) {
        first
    } else {
        "mixed"
    }
}

fn evaluation(e: &Evaluation, gap: Option<Option<f64>>) -> EvaluationJson {
    EvaluationJson {
        success_probability: Num(e.success_in_episode()),
        expected_return: e.return_in_episode().map(Num),
        expected_length: episode_length(e).map(Num),
        gap_to_optimum: gap.map(|g| g.map(Num)),
    }
}

/// `None` when `r` is not about one of the scenario's expectations.
pub(super) fn expectation(
    scenario: &Scenario,
    source: &str,
    lines: &describe::LineIndex,
    r: &ExpectationResult,
) -> Option<ExpectationJson> {
    let e = scenario.expectations.get(r.index)?;
    Some(ExpectationJson {
        line: lines.line(e.span.start),
        text: describe::statement(source, e),
        passed: r.passed,
        expected: describe::expected(scenario, e),
        actual: describe::actual(r),
        value: match r.observed {
            Observed::Number(x) => Some(Num(x)),
            _ => None,
        },
    })
}
