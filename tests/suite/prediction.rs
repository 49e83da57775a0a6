//! Prediction (`predict`): the random walk's exact values, reproducibility across threads,
//! and the binary's report, JSON and curves of a predicting learner.

use std::process::Command;

use insta_cmd::get_cargo_bin;
use rlscript::internal::learn::{Parallelism, train_with};
use rlscript::{Limits, Loaded};

fn random_walk() -> Loaded {
    let path = format!(
        "{}/scenarios/random_walk.rlgrid",
        env!("CARGO_MANIFEST_DIR")
    );
    let source = std::fs::read_to_string(&path).unwrap();
    rlscript::load_str(&source, "random_walk.rlgrid", Limits::default()).unwrap()
}

#[test]
fn the_random_walk_s_exact_values_are_the_book_s() {
    let loaded = random_walk();
    for learner in &loaded.scenario.learners {
        let result = train_with(&loaded.mdp, learner, Parallelism::Serial);
        let p = result.prediction.expect("a predicting learner");
        // Cells L A B C D E R: the terminals are 0, A to E are 1/6 to 5/6.
        let want = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 0.0].map(|k| k / 6.0);
        for (s, (got, want)) in p.truth.iter().zip(want).enumerate() {
            let got = got.expect("a defined value");
            assert!(
                (got - want).abs() < 1e-12,
                "state {s}: {got} against {want}"
            );
        }
        // The random policy: left and right with 1/2 each in A to E.
        assert_eq!(&p.policy[2..12], &[0.5; 10]);
    }
}

#[test]
fn a_seed_reproduces_a_predicting_run_at_any_thread_count() {
    let loaded = random_walk();
    for learner in &loaded.scenario.learners {
        let one = train_with(&loaded.mdp, learner, Parallelism::Serial);
        let four = train_with(&loaded.mdp, learner, Parallelism::Threads(4));
        assert_eq!(one.prediction, four.prediction);
        assert_eq!(one.runs, four.runs);
        assert_eq!(one.mean_v, four.mean_v);
    }
}

fn rlscript() -> Command {
    let mut cmd = Command::new(get_cargo_bin("rlscript"));
    cmd.current_dir(env!("CARGO_MANIFEST_DIR"));
    cmd
}

#[test]
fn run_reports_the_error_curve_in_text_json_and_csv() {
    let json = rlscript()
        .args(["run", "scenarios/random_walk.rlgrid", "--format", "json"])
        .output()
        .unwrap();
    assert_eq!(json.status.code(), Some(0), "{json:?}");
    let value: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    let td = &value["learners"][0];
    assert_eq!(td["algorithm"], "td");
    assert_eq!(td["settings"]["predict"], "random");
    let p = &td["prediction"];
    assert_eq!(p["method"], "td(0)");
    assert_eq!(p["rms_error"].as_array().unwrap().len(), 100);
    assert_eq!(p["final_rms_error"].as_array().unwrap().len(), 100);
    let truth: Vec<f64> = p["true_values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!((truth[3] - 0.5).abs() < 1e-12);
    // The expectations about the error hold, and say what they measured.
    let expectations = td["expectations"].as_array().unwrap();
    assert!(expectations.iter().all(|e| e["passed"] == true));
    assert!(
        expectations[0]["expected"]
            .as_str()
            .unwrap()
            .starts_with("rms error over last 10 episodes")
    );

    let csv = rlscript()
        .args([
            "run",
            "scenarios/random_walk.rlgrid",
            "--curve-csv",
            "/dev/stdout",
        ])
        .output()
        .unwrap();
    assert_eq!(csv.status.code(), Some(0), "{csv:?}");
    let text = String::from_utf8(csv.stdout).unwrap();
    assert!(text.contains("rms error per episode"));
    let header = text.lines().find(|l| l.starts_with("episode,")).unwrap();
    assert!(header.contains(",td_episode_length,td_rms_error,mc_return_mean,"));
}

#[test]
fn a_predicting_mistake_is_one_diagnostic_and_exit_2() {
    let out = rlscript()
        .args(["check", "tests/corpus/err_prediction_mistakes.rlgrid"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8(out.stderr).unwrap();
    // Twelve learners and expectations with one mistake each: twelve diagnostics, the old
    // spelling `trace decay` the parser's (it suggests `lambda`), the others the checker's.
    assert_eq!(stderr.matches("rlgrid::check::").count(), 11, "{stderr}");
    assert_eq!(stderr.matches("rlgrid::syntax::").count(), 1, "{stderr}");
    assert!(stderr.contains("did you mean `lambda`?"));
    assert!(stderr.contains("rlgrid::check::missing_policy"));
    assert!(stderr.contains("rlgrid::check::no_prediction"));
}

#[test]
fn a_drawn_policy_is_followed_where_drawn_and_uniform_at_its_question_marks() {
    let source = "grid {\n  S . G\n}\ntiles {\n  S start\n  . floor\n  G goal reward 1\n}\n\
                  actions left right\nstep reward -1\npolicy p {\n  > ? G\n}\n\
                  learner td {\n  algorithm td\n  predict p\n  episodes 5\n}\n";
    let loaded = rlscript::load_str(source, "drawn.rlgrid", Limits::default()).unwrap();
    let result = train_with(
        &loaded.mdp,
        &loaded.scenario.learners[0],
        Parallelism::Serial,
    );
    let p = result.prediction.expect("a predicting learner");
    // Actions left, right: the start goes right; the middle is 1/2 each; the goal none.
    assert_eq!(p.policy, vec![0.0, 1.0, 0.5, 0.5, 0.0, 0.0]);
    // By hand, undiscounted: a step pays -1, the step onto the goal pays its 1 instead.
    // v(m) = (-1 + v(s))/2 + 1/2 (left back to S, right onto G) and v(s) = -1 + v(m), so
    // v(m) = -1 and v(s) = -2.
    let want = [-2.0, -1.0, 0.0];
    for (got, want) in p.truth.iter().zip(want) {
        let got = got.expect("a defined value");
        assert!((got - want).abs() < 1e-9, "{got} against {want}");
    }
}

/// A corridor whose wall opens after 300 steps, predicted by TD(0) under the random policy.
const OPENING: &str = "scenario \"opening\"
grid {
  S.#.G
  .....
}
grid after 300 steps {
  S...G
  .....
}
tiles {
  . floor
  S start
  G goal reward 1
  \"#\" wall
}
step reward -0.1
discount 0.9
learner td {
  predict random
  algorithm td
  step size 0.1
  episodes 60
  runs 4
}
";

#[test]
fn a_predicting_learner_in_a_changing_map_is_measured_against_the_final_map() {
    let changing = rlscript::load_str(OPENING, "opening.rlgrid", Limits::default()).unwrap();
    // The same file with the final map only.
    let final_only = OPENING.replace(
        "grid {\n  S.#.G\n  .....\n}\ngrid after 300 steps {",
        "grid {",
    );
    assert_ne!(final_only, OPENING);
    let final_only = rlscript::load_str(&final_only, "final.rlgrid", Limits::default()).unwrap();
    let learner = &changing.scenario.learners[0];
    let moving = train_with(&changing.mdp, learner, Parallelism::Serial);
    let fixed = train_with(
        &final_only.mdp,
        &final_only.scenario.learners[0],
        Parallelism::Serial,
    );
    let (p, q) = (
        moving.prediction.as_ref().unwrap(),
        fixed.prediction.as_ref().unwrap(),
    );
    // The exact values the error is measured against are the final map's, bit for bit.
    assert_eq!(p.truth, q.truth);
    assert_eq!(p.policy, q.policy);
    // The runs did walk the first map: the same seeds give other episodes than in the
    // final map alone.
    let lengths = |r: &rlscript::TrainResult| -> Vec<u64> {
        r.runs[0].episodes.iter().map(|e| e.length).collect()
    };
    assert_ne!(lengths(&moving), lengths(&fixed));
    // Once the map has changed, the error shrinks as in a fixed map: the last episodes'
    // mean error is below the first ones'.
    let mean = |xs: &[f64]| xs.iter().sum::<f64>() / xs.len() as f64;
    let e = &p.rms_error;
    assert_eq!(e.len(), 60);
    assert!(mean(&e[50..]) < mean(&e[..5]), "{e:?}");
}
