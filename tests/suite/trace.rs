//! `rlscript trace`: the lecture's worked updates, the trace as text and JSON from the
//! binary, the same run as `run` bit for bit, and its bounds.

use std::path::Path;
use std::process::Command;

use insta_cmd::{assert_cmd_snapshot, get_cargo_bin};
use rlscript::internal::learn::{self, Parallelism, TraceLine, Update};
use rlscript::internal::scenario::{Algorithm, Visit};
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
    ];
    for algorithm in algorithms {
        let mut learner = l.scenario.learners[0].clone();
        learner.algorithm = algorithm.clone();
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
