//! Learners of several runs: what is reported is what the runs learned. The scenario is
//! `tests/corpus/ok_many_runs_majority.rlgrid`, where every run reaches the goal but the
//! greedy policy of the mean of the runs' Q tables loops.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use insta_cmd::{assert_cmd_snapshot, get_cargo_bin};
use rlscript::internal::learn::Parallelism;
use rlscript::internal::plan::{self, Policy};
use rlscript::internal::report::RunReport;
use rlscript::{Limits, Loaded};

const FILE: &str = "tests/corpus/ok_many_runs_majority.rlgrid";

fn rlscript() -> Command {
    let mut cmd = Command::new(get_cargo_bin("rlscript"));
    cmd.current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("NO_COLOR")
        .env_remove("CI");
    cmd
}

fn run(cmd: &mut Command) -> Output {
    cmd.output().expect("the binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn source() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(FILE)).expect("read")
}

fn loaded(source: &str) -> Loaded {
    rlscript::load_str(source, FILE, Limits::default()).expect("the file loads")
}

fn report(loaded: &Loaded) -> RunReport {
    loaded.run(&rlscript::internal::report::TrainOptions::new(
        Parallelism::Auto,
    ))
}

/// A fresh directory of its own for a test that writes files.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("many_runs_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create the scratch directory");
    dir
}

#[test]
fn every_run_is_evaluated_on_its_own_policy_not_the_mean_tables() {
    let loaded = loaded(&source());
    let report = report(&loaded);
    let lr = &report.training.learners[0];
    let mdp = &loaded.mdp;
    // The trap this file sets: the mean table's greedy policy never reaches the goal.
    let of_mean = plan::greedy_policy(mdp, &lr.result.mean_q);
    let trap = plan::evaluate(mdp, mdp.discount, Policy::Deterministic(&of_mean));
    assert!(trap.success_in_episode() < 0.01, "{trap:?}");
    // Every run reaches the goal surely, in 6 steps, as the optimum does.
    assert_eq!(lr.runs.len(), 4);
    for (i, run) in lr.runs.iter().enumerate() {
        assert!(run.evaluation.success_in_episode() > 0.999, "run {i}");
        assert!(
            run.gap.is_some_and(|g| g.abs() < 1e-9),
            "run {i}: {:?}",
            run.gap
        );
    }
    let success = lr.figures.success.expect("defined");
    assert!(success.min > 0.999 && success.mean > 0.999, "{success:?}");
    let length = lr.figures.expected_length.expect("defined");
    assert!(
        (length.mean - 6.0).abs() < 1e-9 && length.sd.abs() < 1e-9,
        "{length:?}"
    );
    // The runs do not all agree: the majority says so, and each run's policy differs from
    // the mean table's.
    let m = &lr.result.majority;
    assert!(m.distinct() >= 2, "{m:?}");
    assert!((0..m.policy.len()).any(|s| !m.unanimous(s)));
    assert!(lr.result.runs.iter().all(|r| r.policy != of_mean));
    assert!(report.passed(), "{:?}", report.expectations);
}

#[test]
fn the_report_shows_the_majority_and_the_spread() {
    assert_cmd_snapshot!(rlscript().args(["run", FILE]));
}

#[test]
fn a_policy_claim_must_hold_in_every_run() {
    let mut source = source();
    // The optimum's action in the top right corner; not every run takes it.
    source.push_str("expect q action at (0, 2) is down\n");
    source.push_str("expect q action at (0, 2) is down in at least 50% of runs\n");
    let loaded = loaded(&source);
    let report = report(&loaded);
    let results = &report.expectations;
    let (every, half) = (&results[results.len() - 2], &results[results.len() - 1]);
    assert!(!every.passed && half.passed, "{every:?} {half:?}");
    let said = rlscript::internal::render::describe::actual(every);
    assert!(
        said.starts_with("held in 2 of 4 runs, needed all; run 1:"),
        "{said}"
    );
}

#[test]
fn update_writes_the_majority_with_marks_that_never_fail() {
    let dir = scratch("update");
    let file = dir.join("lake.rlgrid");
    let source = source();
    let cut = source.find("expect q policy snapshot").expect("a snapshot");
    let empty = format!("{}expect q policy snapshot {{\n}}\n", &source[..cut]);
    std::fs::write(&file, &empty).expect("write");
    let out = run(rlscript()
        .current_dir(&dir)
        .args(["test", "--update", "lake.rlgrid"]));
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let written = std::fs::read_to_string(&file).expect("read");
    // The same body as the corpus file's, with its note.
    assert_eq!(written, source);
    let again = run(rlscript().current_dir(&dir).args(["test", "lake.rlgrid"]));
    assert_eq!(again.status.code(), Some(0), "{}", text(&again.stdout));
}

#[test]
fn json_gives_each_run_its_policy_and_evaluation() {
    let out = run(rlscript().args(["run", "--format", "json", FILE]));
    assert_eq!(out.status.code(), Some(0));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let learner = &json["learners"][0];
    assert!(learner.get("policy").is_none() && learner.get("q").is_none());
    assert_eq!(learner["mean_q"].as_array().map(Vec::len), Some(16));
    assert_eq!(learner["majority_policy"][14], "right");
    assert_eq!(learner["agreement"][14], 1.0);
    assert_eq!(learner["agreement"][5], serde_json::Value::Null);
    assert!(learner["distinct_policies"].as_u64() >= Some(2));
    let runs = learner["runs"].as_array().expect("runs");
    assert_eq!(runs.len(), 4);
    for run in runs {
        assert_eq!(run["policy"].as_array().map(Vec::len), Some(16));
        assert_eq!(run["evaluation"]["success_probability"], 1.0);
        assert_eq!(run["evaluation"]["expected_length"], 6.0);
    }
    let success = &learner["evaluation"]["success_probability"];
    assert_eq!(
        (&success["mean"], &success["min"]),
        (&1.0.into(), &1.0.into())
    );
}

#[test]
fn csv_gives_each_run_its_curve_on_request() {
    let dir = scratch("csv");
    let csv = dir.join("curves.csv");
    let out = run(rlscript()
        .args(["run", FILE, "--per-run", "--curve-csv"])
        .arg(&csv));
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let written = std::fs::read_to_string(&csv).expect("read");
    let mut lines = written.lines();
    assert_eq!(
        lines.next(),
        Some(
            "episode,q_return_mean,q_return_sd,q_success_rate,q_episode_length,q_run1_return,q_run2_return,q_run3_return,q_run4_return"
        )
    );
    let report = report(&loaded(&source()));
    let runs = &report.training.learners[0].result.runs;
    for (e, line) in lines.enumerate() {
        let cells: Vec<f64> = line
            .split(',')
            .map(|c| c.parse().expect("a number"))
            .collect();
        let episodes: Vec<_> = runs.iter().map(|r| r.episodes[e]).collect();
        let returns: Vec<f64> = episodes.iter().map(|ep| ep.ret).collect();
        assert_eq!(cells[5..], returns[..], "episode {}", e + 1);
        // The share of the runs that reached a goal, and their mean length.
        let n = episodes.len() as f64;
        let successes = episodes.iter().filter(|ep| ep.success).count() as f64;
        let length = episodes.iter().map(|ep| ep.length as f64).sum::<f64>() / n;
        assert_eq!(cells[3], successes / n, "episode {}", e + 1);
        assert!((cells[4] - length).abs() < 1e-12, "episode {}", e + 1);
    }
    let plain = run(rlscript().args(["run", FILE, "--curve-csv"]).arg(&csv));
    assert_eq!(plain.status.code(), Some(0));
    let header = std::fs::read_to_string(&csv).expect("read");
    assert!(
        header.starts_with("episode,q_return_mean,q_return_sd,q_success_rate,q_episode_length\n")
    );
}

#[test]
fn the_value_map_draws_disagreement() {
    let loaded = loaded(&source());
    let report = report(&loaded);
    let svg = rlscript::internal::render::svg::learner_svg(
        &loaded.scenario,
        &loaded.mdp,
        &report.training.learners[0],
    )
    .expect("draws");
    assert!(svg.contains("majority greedy action of 4 runs and mean state values"));
    let m = &report.training.learners[0].result.majority;
    let split = (0..16).filter(|&s| !m.unanimous(s)).count();
    // One share label per cell where the runs disagree, e.g. `75%`, and faint arrows.
    let share = |l: &str| {
        l.strip_suffix('%')
            .is_some_and(|n| n.parse::<u32>().is_ok())
    };
    assert_eq!(svg.lines().filter(|l| share(l)).count(), split, "{svg}");
    assert!(svg.contains("opacity=\"0.35\""), "{svg}");
}
