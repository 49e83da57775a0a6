//! `rlscript trace`: the lecture's worked updates, the trace as text and JSON from the
//! binary, the same run as `run` bit for bit, and its bounds.

use std::path::Path;
use std::process::Command;

use insta_cmd::{assert_cmd_snapshot, get_cargo_bin};
use rlscript::internal::learn::{
    self, Entry, Parallelism, Tail, Target, TraceLine, TraceStep, Update,
};
use rlscript::internal::scenario::{Algorithm, Exploration, Schedule, Traces, Visit};
use rlscript::{Limits, Loaded};

fn rlscript() -> Command {
    let mut cmd = Command::new(get_cargo_bin("rlscript"));
    cmd.current_dir(env!("CARGO_MANIFEST_DIR"));
    cmd
}

fn load(name: &str) -> Loaded {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name);
    rlscript::load_path(&path, Limits::default()).expect("shipped scenarios load")
}

/// The new value of the first update of `learner`'s trace.
fn first_update(l: &Loaded, learner: &str) -> f64 {
    let learner = l
        .scenario
        .learners
        .iter()
        .find(|x| x.name == learner)
        .expect("declared");
    let trace = learn::trace(&l.mdp, learner, 0, 1000, u64::MAX).expect("traceable");
    let Some(TraceLine::Step(step)) = trace.log.lines.first() else {
        panic!("no step traced");
    };
    match step.updates.first() {
        Some(Update::Value { new, .. }) => *new,
        other => panic!("not a value update: {other:?}"),
    }
}

#[test]
fn the_lecture_q_learning_update_is_0_792() {
    let l = load("lecture_q_update.rlgrid");
    // 0.79 + 0.1·[0 + 0.9·0.90 − 0.79]
    assert!((first_update(&l, "q-learning") - 0.792).abs() < 1e-12);
}

#[test]
fn the_lecture_sarsa_update_is_0_7758_not_the_slides_0_7828() {
    let l = load("lecture_q_update.rlgrid");
    // 0.79 + 0.1·[0 + 0.9·0.72 − 0.79] = 0.7758; the slides' 0.7828 subtracts 0.72.
    assert!((first_update(&l, "sarsa") - 0.7758).abs() < 1e-12);
}

#[test]
fn trace_prints_the_lecture_updates() {
    assert_cmd_snapshot!(rlscript().args(["trace", "scenarios/lecture_q_update.rlgrid"]));
    let out = rlscript()
        .args(["trace", "scenarios/lecture_q_update.rlgrid"])
        .output()
        .expect("runs");
    let text = String::from_utf8(out.stdout).expect("utf-8");
    assert!(text.contains("← 0.79 + 0.1·[0 + 0.9·0.90 − 0.79] = 0.792"));
    assert!(text.contains("← 0.79 + 0.1·[0 + 0.9·0.72 − 0.79] = 0.7758"));
}

#[test]
fn trace_of_an_acting_learner_shows_its_choices() {
    assert_cmd_snapshot!(rlscript().args([
        "trace",
        "scenarios/cliff_walking.rlgrid",
        "--learner",
        "sarsa",
        "--steps",
        "5",
    ]));
}

#[test]
fn trace_json_is_the_same_trace_as_data() {
    assert_cmd_snapshot!(rlscript().args([
        "trace",
        "scenarios/lecture_q_update.rlgrid",
        "--learner",
        "sarsa",
        "--format",
        "json"
    ]));
}

#[test]
fn trace_refuses_a_huge_step_count() {
    assert_cmd_snapshot!(rlscript().args([
        "trace",
        "scenarios/cliff_walking.rlgrid",
        "--steps",
        "100000000"
    ]));
}

#[test]
fn trace_json_final_table_is_runs_table_bit_for_bit() {
    let json = |args: &[&str]| -> serde_json::Value {
        let out = rlscript().args(args).output().expect("runs");
        serde_json::from_slice(&out.stdout).expect("json")
    };
    let file = "scenarios/cliff_walking.rlgrid";
    let common = ["--learner", "q-learning", "--episodes", "30", "--seed", "5"];
    let traced = json(
        &[
            &["trace", file, "--format", "json", "--steps", "10"],
            &common[..],
        ]
        .concat(),
    );
    let run = json(
        &[
            &["run", file, "--format", "json", "--runs", "1"],
            &common[..],
        ]
        .concat(),
    );
    let q = traced["learners"][0]["q"]
        .as_array()
        .expect("a table")
        .clone();
    let rows = run["learners"][0]["mean_q"].as_array().expect("rows");
    let flat: Vec<serde_json::Value> = rows
        .iter()
        .flat_map(|r| r.as_array().expect("a row").clone())
        .collect();
    assert_eq!(q.len(), flat.len());
    assert_eq!(q, flat);
}

/// Every algorithm's traced replicate ends with the table `train` ends with.
#[test]
fn a_traced_run_is_the_trained_run_for_every_algorithm() {
    let l = load("book_grid.rlgrid");
    let algorithms = [
        Algorithm::QLearning,
        Algorithm::Sarsa,
        Algorithm::ExpectedSarsa,
        Algorithm::DoubleQ,
        Algorithm::MonteCarlo {
            visit: Visit::First,
        },
        Algorithm::Reinforce { baseline: true },
        Algorithm::ActorCritic,
        Algorithm::NStepSarsa { steps: 3 },
        Algorithm::NStepExpectedSarsa { steps: 2 },
        Algorithm::SarsaLambda {
            lambda: 0.9,
            traces: Traces::Accumulating,
        },
        Algorithm::WatkinsQ {
            lambda: 0.8,
            traces: Traces::Replacing,
        },
        Algorithm::DynaQ { planning: 5 },
        Algorithm::DynaQPlus {
            planning: 5,
            kappa: 0.001,
        },
        Algorithm::PrioritizedSweeping {
            planning: 5,
            theta: 0.0001,
        },
    ];
    let explorations = [
        None,
        Some(Exploration::Ucb(Schedule::Constant(2.0))),
        Some(Exploration::Optimistic {
            reward: 1.0,
            tries: 3,
        }),
    ];
    // The explorations that count their choices, with a one-step and a multi-step learner.
    let counting =
        |a: &Algorithm| matches!(a, Algorithm::QLearning | Algorithm::SarsaLambda { .. });
    let cases = algorithms.iter().flat_map(|a| {
        explorations
            .iter()
            .filter(move |e| e.is_none() || counting(a))
            .map(move |e| (a.clone(), e.clone()))
    });
    for (algorithm, exploration) in cases {
        let mut learner = l.scenario.learners[0].clone();
        learner.algorithm = algorithm.clone();
        if let Some(e) = exploration {
            learner.exploration = e;
        }
        learner.max_episodes = 20;
        learner.runs = 1;
        learner.seed = 11;
        let trained = learn::train_with(&l.mdp, &learner, Parallelism::Serial);
        let traced = learn::trace(&l.mdp, &learner, 0, 50, u64::MAX).expect("traceable");
        let bits = |q: &[f64]| q.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&traced.q), bits(&trained.mean_q), "{algorithm:?}");
        assert_eq!(traced.run, trained.runs[0], "{algorithm:?}");
        assert_eq!(traced.log.steps, 50, "{algorithm:?}");
        assert!(traced.log.cut, "{algorithm:?}");
    }
}

#[test]
fn trace_refuses_a_run_the_learner_does_not_have() {
    // cliff_walking's learners have 50 runs: 0 to 49.
    let out = rlscript()
        .args(["trace", "scenarios/cliff_walking.rlgrid", "--run", "50"])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).expect("utf-8");
    assert!(err.contains("`--run` is 0 to 49"), "{err}");
    assert!(out.stdout.is_empty());
}

/// A learner of `tests/trace/fed_learners.rlgrid`, fed one episode along a corridor.
fn fed(name: &str) -> Vec<TraceStep> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/trace/fed_learners.rlgrid");
    let l = rlscript::load_path(&path, Limits::default()).expect("loads");
    let learner = l
        .scenario
        .learners
        .iter()
        .find(|x| x.name == name)
        .expect("declared");
    let trace = learn::trace(&l.mdp, learner, 0, 1000, u64::MAX).expect("traceable");
    trace
        .log
        .lines
        .into_iter()
        .filter_map(|line| match line {
            TraceLine::Step(step) => Some(step),
            TraceLine::EpisodeEnd { .. } => None,
        })
        .collect()
}

fn close(got: f64, want: f64) {
    assert!((got - want).abs() < 1e-12, "{got} is not {want}");
}

/// The new value and target of a `Value` update.
fn value_update(u: &Update) -> (Entry, Target, f64) {
    match *u {
        Update::Value {
            entry, target, new, ..
        } => (entry, target, new),
        ref other => panic!("not a value update: {other:?}"),
    }
}

#[test]
fn n_step_sarsa_traces_its_n_step_returns() {
    // steps 2, α 0.5, γ 0.9, fed -1, -1, then +10 onto the goal.
    let steps = fed("n-step");
    assert_eq!(steps.len(), 3);
    assert!(steps[0].updates.is_empty(), "no pair has 2 rewards yet");
    // G = -1 + 0.9·(-1) + 0.81·Q((0, 2), right) = -1.9; Q ← 0.5·(-1.9).
    let [first] = &steps[1].updates[..] else {
        panic!("one update at step 2: {:?}", steps[1].updates)
    };
    let (entry, target, new) = value_update(first);
    assert_eq!(
        entry,
        Entry::Q {
            state: steps[0].state,
            action: steps[0].action
        }
    );
    let Target::NStep {
        t,
        rewards,
        sum,
        discount,
        tail:
            Some(Tail {
                next,
                action,
                value,
                ..
            }),
    } = target
    else {
        panic!("not a bootstrapped n-step return: {target:?}")
    };
    assert_eq!(
        (t, rewards, next, action),
        (1, 2, steps[1].next, Some(steps[2].action))
    );
    close(sum, -1.9);
    close(discount, 0.81);
    close(value, 0.0);
    close(new, -0.95);
    // At the end, the two pairs left, with no bootstrap: -1 + 0.9·10 and 10.
    let ends: Vec<(Target, f64)> = steps[2]
        .updates
        .iter()
        .map(|u| {
            let (_, target, new) = value_update(u);
            (target, new)
        })
        .collect();
    assert!(matches!(
        ends[0].0,
        Target::NStep {
            t: 2,
            rewards: 2,
            tail: None,
            ..
        }
    ));
    assert!(matches!(
        ends[1].0,
        Target::NStep {
            t: 3,
            rewards: 1,
            tail: None,
            ..
        }
    ));
    close(ends[0].1, 4.0);
    close(ends[1].1, 5.0);
}

#[test]
fn sarsa_lambda_traces_its_td_errors_and_traces() {
    // λ 0.5, accumulating, α 0.5, γ 0.9: the traces decay by γλ = 0.45.
    let steps = fed("lambda");
    let moved = |step: &TraceStep| -> Vec<f64> {
        step.updates
            .iter()
            .filter_map(|u| match *u {
                Update::Eligible { new, .. } => Some(new),
                _ => None,
            })
            .collect()
    };
    let delta = |step: &TraceStep| match step.updates.first() {
        Some(Update::TdError { delta, trace, .. }) => (*delta, *trace),
        other => panic!("the TD error first: {other:?}"),
    };
    let last = |step: &TraceStep| *step.updates.last().expect("updates");
    assert_eq!(delta(&steps[0]), (-1.0, 1.0));
    assert_eq!(moved(&steps[0]), vec![-0.5]);
    assert!(matches!(
        last(&steps[0]),
        Update::Traces {
            cut: false,
            pairs: 1,
            ..
        }
    ));
    // δ = -1 again; Q((0, 0), right) moves by 0.5·(-1)·0.45.
    assert_eq!(delta(&steps[1]), (-1.0, 1.0));
    let m = moved(&steps[1]);
    close(m[0], -0.725);
    close(m[1], -0.5);
    // δ = 10 at the goal; traces 0.2025, 0.45 and 1; then all cut.
    assert_eq!(delta(&steps[2]), (10.0, 1.0));
    let m = moved(&steps[2]);
    assert_eq!(m.len(), 3);
    close(m[0], 0.2875);
    close(m[1], 1.75);
    close(m[2], 5.0);
    assert!(matches!(
        last(&steps[2]),
        Update::Traces {
            cut: true,
            pairs: 0,
            ..
        }
    ));
}

#[test]
fn dyna_q_traces_the_real_update_then_plans_from_the_experiences_fed() {
    // planning steps 3, α 0.5, γ 0.9. After the first experience the model knows only
    // `(0, 0) right → -1, (0, 1)`: the three planning updates replay it.
    let steps = fed("dyna");
    let planned = |step: &TraceStep| -> Vec<(Entry, f64, f64)> {
        step.updates[1..]
            .iter()
            .map(|u| match *u {
                Update::Planned {
                    entry, target, new, ..
                } => {
                    let reward = match target {
                        Target::Max { reward, .. } | Target::Reward { reward } => reward,
                        other => panic!("a one-step target: {other:?}"),
                    };
                    (entry, reward, new)
                }
                ref other => panic!("a planning update: {other:?}"),
            })
            .collect()
    };
    let first = Entry::Q {
        state: steps[0].state,
        action: steps[0].action,
    };
    let (entry, _, new) = value_update(&steps[0].updates[0]);
    assert_eq!(entry, first);
    close(new, -0.5);
    let plan = planned(&steps[0]);
    assert_eq!(plan.len(), 3);
    for ((entry, reward, new), want) in plan.into_iter().zip([-0.75, -0.875, -0.9375]) {
        assert_eq!((entry, reward), (first, -1.0));
        close(new, want);
    }
    // Later, every planning update is of a pair fed so far, with the reward fed.
    for (k, step) in steps.iter().enumerate() {
        let fed_so_far: Vec<(Entry, f64)> = steps[..=k]
            .iter()
            .map(|s| {
                let entry = Entry::Q {
                    state: s.state,
                    action: s.action,
                };
                (entry, s.reward)
            })
            .collect();
        let plan = planned(step);
        assert_eq!(plan.len(), 3);
        for (entry, reward, _) in plan {
            assert!(fed_so_far.contains(&(entry, reward)), "{entry:?} {reward}");
        }
    }
}

#[test]
fn trace_prints_the_multi_step_and_planning_updates() {
    assert_cmd_snapshot!(rlscript().args(["trace", "tests/trace/fed_learners.rlgrid"]));
}

#[test]
fn a_traced_prediction_is_the_trained_run_for_every_method() {
    use rlscript::internal::scenario::PredictMethod;
    let l = load("random_walk.rlgrid");
    let methods = [
        PredictMethod::Td { steps: 1 },
        PredictMethod::Td { steps: 3 },
        PredictMethod::TdLambda {
            lambda: 0.8,
            traces: Traces::Accumulating,
        },
        PredictMethod::TdLambda {
            lambda: 0.5,
            traces: Traces::Replacing,
        },
        PredictMethod::MonteCarlo {
            visit: Visit::First,
        },
        PredictMethod::MonteCarlo {
            visit: Visit::Every,
        },
    ];
    for method in methods {
        let mut learner = l.scenario.learners[0].clone();
        let mut prediction = learner.prediction.clone().expect("td predicts");
        prediction.method = method;
        learner.prediction = Some(prediction);
        learner.max_episodes = 20;
        learner.runs = 1;
        learner.seed = 5;
        let trained = learn::train_with(&l.mdp, &learner, Parallelism::Serial);
        let traced = learn::trace(&l.mdp, &learner, 0, 40, u64::MAX).expect("traceable");
        // The reported table is the target policy, `-inf` where no action is allowed in
        // the trace and 0 in the trained mean.
        let bits = |q: &[f64]| {
            q.iter()
                .map(|x| if x.is_finite() { x.to_bits() } else { 0 })
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&traced.q), bits(&trained.mean_q), "{method:?}");
        assert_eq!(traced.run, trained.runs[0], "{method:?}");
        assert_eq!(traced.log.steps, 40, "{method:?}");
        // Every method describes its updates of V.
        let updates = traced.log.lines.iter().flat_map(|line| match line {
            TraceLine::Step(step) => step.updates.iter(),
            TraceLine::EpisodeEnd { updates, .. } => updates.iter(),
        });
        assert!(updates.count() > 0, "{method:?}");
    }
}

#[test]
fn td_0_traces_the_book_s_update_of_v() {
    // The random walk's TD(0) learner, α 0.1, V = 0.5 everywhere, undiscounted.
    let l = load("random_walk.rlgrid");
    let trace = learn::trace(&l.mdp, &l.scenario.learners[0], 0, 1000, u64::MAX).unwrap();
    let steps: Vec<&TraceStep> = trace
        .log
        .lines
        .iter()
        .filter_map(|line| match line {
            TraceLine::Step(step) if step.episode == 1 => Some(step),
            _ => None,
        })
        .collect();
    // From C (state 3), every step pays 0: V(C) ← 0.5 + 0.1·[0 + 1·V(S') − 0.5] = 0.5.
    let (entry, target, new) = value_update(&steps[0].updates[0]);
    assert_eq!(entry, Entry::V { state: 3 });
    assert!(
        matches!(target, Target::Bootstrap { reward, gamma, value, .. }
        if reward == 0.0 && gamma == 1.0 && value == 0.5)
    );
    close(new, 0.5);
    // The last step ends the episode: no bootstrap. Left into L pays 0 (0.5 − 0.05),
    // right into R pays 1 (0.5 + 0.05).
    let last = steps.last().expect("a step");
    assert_eq!(last.end, learn::StepEnd::Ended);
    let (_, target, new) = value_update(&last.updates[0]);
    match target {
        Target::Reward { reward: 0.0 } => close(new, 0.45),
        Target::Reward { reward: 1.0 } => close(new, 0.55),
        other => panic!("the last step bootstraps: {other:?}"),
    }
}

#[test]
fn trace_prints_a_predicting_learner_s_updates_of_v() {
    let out = rlscript()
        .args(["trace", "scenarios/random_walk.rlgrid", "--learner", "mc"])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8(out.stdout).expect("utf-8");
    assert!(
        text.starts_with("mc (monte-carlo every-visit, predicting the random policy"),
        "{text}"
    );
    assert!(text.contains("end of episode 1: V((0, "), "{text}");
    assert!(text.contains("(G_1)"), "{text}");
}
