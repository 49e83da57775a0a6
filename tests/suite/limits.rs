//! The limits on work and memory: what is refused up front (only what is certainly too
//! large), what stops while training or solving (with the flag that raises it), and that
//! what was done before a stop is kept.

use std::path::Path;
use std::process::Command;
use std::sync::atomic::AtomicU64;

use insta_cmd::{assert_cmd_snapshot, get_cargo_bin};
use rlscript::internal::learn::{self, Parallelism, StopReason};
use rlscript::internal::plan::{self, Policy};
use rlscript::{Limits, LoadError, Loaded};

fn rlscript() -> Command {
    let mut cmd = Command::new(get_cargo_bin("rlscript"));
    cmd.current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("NO_COLOR");
    cmd
}

fn load(relative: &str, limits: Limits) -> Result<Loaded, LoadError> {
    rlscript::load_path(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join(relative),
        limits,
    )
}

/// The JSON on stdout of a run that must exit 0, and its stderr.
fn run_json(args: &[&str]) -> (serde_json::Value, String) {
    let out = rlscript().args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    (serde_json::from_slice(&out.stdout).unwrap(), stderr)
}

#[test]
fn a_runaway_learner_stops_at_the_work_budget_and_keeps_what_it_did() {
    // Two runs share 6,000,000 steps: each stops at 3,000,000, after one short episode
    // and two that hit the 1,000,000-step cap; the third capped one is cut, not recorded.
    let (json, stderr) = run_json(&[
        "run",
        "tests/cli/runaway.rlgrid",
        "--max-steps",
        "6000000",
        "--format",
        "json",
    ]);
    let mc = &json["learners"][0];
    assert_eq!(mc["stop_reason"], "work budget");
    assert_eq!(mc["total_steps"], 6_000_000);
    for run in mc["runs"].as_array().unwrap() {
        assert_eq!(run["steps"], 3_000_000);
        assert_eq!(run["episodes"], 3);
        assert_eq!(run["stop_reason"], "work budget");
    }
    assert_eq!(mc["curve"]["return_mean"].as_array().unwrap().len(), 3);
    assert_eq!(mc["step_cap_hits"], 4);
    let codes: Vec<&str> = json["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["code"].as_str().unwrap())
        .collect();
    assert_eq!(codes, ["rlgrid::run::work_budget", "rlgrid::run::step_cap"]);
    assert!(
        json["warnings"][0]["help"]
            .as_str()
            .unwrap()
            .contains("`--max-steps`")
    );
    assert_eq!(
        json["warnings"][1]["message"],
        "4 of 6 episodes of learner `mc` hit the step cap: the greedy policy may never reach a terminal"
    );
    // The same warnings go to stderr as diagnostics at the learner.
    assert!(stderr.contains("rlgrid::run::work_budget"), "{stderr}");
    assert!(stderr.contains("rlgrid::run::step_cap"), "{stderr}");
}

#[test]
fn the_text_report_of_a_stopped_run_says_why_on_stderr() {
    assert_cmd_snapshot!(rlscript().args([
        "run",
        "tests/cli/runaway.rlgrid",
        "--max-steps",
        "6000000"
    ]));
}

#[test]
fn the_work_budget_gives_the_same_result_on_any_thread_count() {
    let loaded = load("tests/cli/runaway.rlgrid", Limits::default()).unwrap();
    let learner = &loaded.scenario.learners[0];
    let train = |parallelism| {
        learn::train_within(
            &loaded.mdp,
            learner,
            parallelism,
            &AtomicU64::new(0),
            2_500_000,
        )
    };
    let serial = train(Parallelism::Serial);
    let threads = train(Parallelism::Threads(3));
    assert_eq!(serial.runs, threads.runs);
    assert_eq!(serial.mean_q, threads.mean_q);
    assert!(serial.runs.iter().all(|r| r.stop == StopReason::WorkBudget));
    assert_eq!(serial.total_steps, 2_500_000);
}

#[test]
fn an_until_budget_smaller_than_the_share_names_the_learners_own_rule() {
    let mut loaded = load("tests/cli/runaway.rlgrid", Limits::default()).unwrap();
    let learner = &mut loaded.scenario.learners[0];
    learner.stop = rlscript::internal::scenario::StopRule::Steps(1000);
    let result = learn::train_within(
        &loaded.mdp,
        learner,
        Parallelism::Serial,
        &AtomicU64::new(0),
        5000,
    );
    assert!(result.runs.iter().all(|r| r.stop == StopReason::StepBudget));
    assert_eq!(result.total_steps, 2000);
}

#[test]
fn learners_share_the_step_budget_in_file_order() {
    // The first learner takes its whole share; the second gets what is left: nothing.
    let limits = Limits {
        max_steps: 2_000_000,
        ..Limits::default()
    };
    let source = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/cli/runaway.rlgrid"),
    )
    .unwrap();
    let two = format!("{source}learner again {{\n  algorithm q-learning\n}}\n");
    let loaded = rlscript::load_str(&two, "two.rlgrid", limits).unwrap();
    let report = loaded.run(&rlscript::internal::report::TrainOptions::new(
        Parallelism::Serial,
    ));
    assert_eq!(report.training.learners[0].result.total_steps, 2_000_000);
    assert_eq!(report.training.learners[1].result.total_steps, 0);
    assert!(
        report.training.learners[1]
            .result
            .runs
            .iter()
            .all(|r| r.stop == StopReason::WorkBudget && r.episodes.is_empty())
    );
}

#[test]
fn a_model_too_large_for_memory_is_refused_before_it_is_built() {
    assert_cmd_snapshot!(rlscript().args([
        "check",
        "--max-memory",
        "1M",
        "tests/cli/windy_king.rlgrid"
    ]));
    let ok = rlscript()
        .args(["check", "tests/cli/windy_king.rlgrid"])
        .output()
        .unwrap();
    assert_eq!(ok.status.code(), Some(0), "{ok:?}");
}

#[test]
fn max_memory_takes_a_byte_count_with_a_suffix() {
    let out = rlscript()
        .args(["check", "--max-memory", "4X", "tests/cli/tiny.rlgrid"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("is not a byte count"));
}

#[test]
fn the_outcome_bound_holds_for_every_shipped_and_corpus_model() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut checked = 0;
    for dir in ["scenarios", "tests/corpus", "tests/cli"] {
        for entry in std::fs::read_dir(root.join(dir)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_none_or(|e| e != "rlgrid") {
                continue;
            }
            let Ok(loaded) = rlscript::load_path(&path, Limits::default()) else {
                continue;
            };
            let bound = rlscript::internal::model::outcome_bound(&loaded.scenario);
            let stored = loaded.mdp.outcomes.len() as u64;
            assert!(
                bound >= stored,
                "{}: bound {bound} < {stored}",
                path.display()
            );
            checked += 1;
        }
    }
    assert!(checked > 50, "only {checked} models");
}

#[test]
fn value_iteration_stops_at_the_state_sweep_budget_with_the_flag_named() {
    // 199 states and a budget of 10,000 state updates: 50 sweeps, a quarter of those needed.
    assert_cmd_snapshot!(rlscript().args([
        "solve",
        "--max-state-sweeps",
        "10000",
        "tests/cli/row.rlgrid"
    ]));
    let out = rlscript()
        .args([
            "solve",
            "--max-state-sweeps",
            "10000",
            "--iterations",
            "51",
            "tests/cli/row.rlgrid",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("limit of 50 sweeps on 199 states"),
        "{stderr}"
    );
    assert!(stderr.contains("`--max-state-sweeps`"), "{stderr}");
}

#[test]
fn a_run_reports_an_optimum_cut_short_by_the_state_sweep_budget() {
    let (json, _) = run_json(&[
        "run",
        "tests/cli/row.rlgrid",
        "--max-state-sweeps",
        "10000",
        "--format",
        "json",
    ]);
    assert_eq!(json["optimal"]["converged"], false);
    assert_eq!(json["optimal"]["iterations"], 50);
    assert_eq!(json["warnings"][0]["code"], "rlgrid::run::sweep_budget");
    assert!(
        json["warnings"][0]["help"]
            .as_str()
            .unwrap()
            .contains("`--max-state-sweeps`")
    );
}

#[test]
fn the_exact_evaluation_keeps_to_its_work_budget() {
    // FrozenLake's 100-step limit: the push-forward alone visits hundreds of states.
    let loaded = load("scenarios/frozen_lake_4x4.rlgrid", Limits::default()).unwrap();
    let optimum = plan::value_iteration(&loaded.mdp, 0.99, plan::Sweeps::default());
    let policy = Policy::Deterministic(&optimum.policy);
    let full = plan::evaluate_within(&loaded.mdp, 0.99, policy, u64::MAX);
    assert!(full.converged);
    assert_eq!(full, plan::evaluate(&loaded.mdp, 0.99, policy));
    let cut = plan::evaluate_within(&loaded.mdp, 0.99, policy, 100);
    assert!(!cut.converged);
}

#[test]
fn the_corpus_file_of_every_algorithm_trains_little() {
    // It once ran REINFORCE for 496 million steps to the step cap (most of a minute).
    let loaded = load(
        "tests/corpus/ok_learner_algorithms.rlgrid",
        Limits::default(),
    )
    .unwrap();
    let report = loaded.run(&rlscript::internal::report::TrainOptions::new(
        Parallelism::Serial,
    ));
    let steps: u64 = report
        .training
        .learners
        .iter()
        .map(|l| l.result.total_steps)
        .sum();
    assert!(steps < 200_000, "{steps} steps");
    assert!(
        report
            .training
            .learners
            .iter()
            .all(|l| l.step_cap_hits == 0)
    );
    assert!(
        report.training.warnings.is_empty(),
        "{:?}",
        report.training.warnings
    );
}

#[test]
fn test_prints_the_warnings_of_a_run_as_run_does() {
    let out = rlscript()
        .args(["test", "tests/cli/runaway.rlgrid", "--max-steps", "6000000"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("rlgrid::run::work_budget"), "{stderr}");
    assert!(stderr.contains("rlgrid::run::step_cap"), "{stderr}");
    // The warnings do not change what `test` reports on stdout or its exit code.
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(!stdout.contains("rlgrid::run"), "{stdout}");
}
