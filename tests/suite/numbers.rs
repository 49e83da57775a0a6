//! Numbers a user can trust, through the binary: unbounded optima, `V_k` of a model
//! that diverges, large finite rewards, unconverged optima and overflowing inputs.

use std::process::{Command, Output};

use insta_cmd::get_cargo_bin;

fn rlscript(args: &[&str]) -> Output {
    Command::new(get_cargo_bin("rlscript"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("NO_COLOR")
        .args(args)
        .output()
        .unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn v_k_of_a_diverging_model_is_exact_and_says_it_diverges() {
    let o = rlscript(&[
        "solve",
        "--iterations",
        "100",
        "--format",
        "json",
        "tests/corpus/warn_unbounded_cs188_living_reward.rlgrid",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(json["diverged"], true);
    assert_eq!(json["iterations"], 100);
    // V_100 of a state that collects 1 a step: 100, as CS188 reports it (finite, no marker).
    let start = 8;
    let v = json["values"][start].as_f64().unwrap();
    assert!((v - 100.0).abs() < 1e-9, "{v}");
    assert!(json.get("unbounded").is_none());
}

#[test]
fn solve_marks_unbounded_values_null_in_json_and_inf_in_text() {
    let file = "tests/corpus/warn_unbounded_aima_living_reward.rlgrid";
    let json: serde_json::Value =
        serde_json::from_str(&stdout(&rlscript(&["solve", "--format", "json", file]))).unwrap();
    assert_eq!(json["diverged"], true);
    assert_eq!(json["values"][8], serde_json::Value::Null);
    assert_eq!(json["values"][3], 0.0, "the +1 exit is terminal");
    let unbounded: Vec<u64> = json["unbounded"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap())
        .collect();
    assert_eq!(unbounded, vec![0, 1, 2, 4, 6, 8, 9, 10, 11]);
    assert_eq!(json["policy"][2], "left");
    let text = stdout(&rlscript(&["solve", file]));
    assert!(
        text.contains("+inf +inf +inf") && text.contains("returns unbounded"),
        "{text}"
    );
}

#[test]
fn a_large_goal_is_not_divergence() {
    let o = rlscript(&["run", "tests/cli/huge_goal.rlgrid"]);
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    assert!(!stdout(&o).contains("diverges"));
    let json: serde_json::Value = serde_json::from_str(&stdout(&rlscript(&[
        "solve",
        "--format",
        "json",
        "tests/cli/huge_goal.rlgrid",
    ])))
    .unwrap();
    assert_eq!(json["diverged"], false);
    assert_eq!(json["converged"], true);
    // A 2e15 goal is past the bound on rewards: a diagnostic, not a false "diverges".
    let big = std::env::temp_dir().join(format!("rlscript-2e15-{}.rlgrid", std::process::id()));
    let source = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/cli/huge_goal.rlgrid"),
    )
    .unwrap()
    .replace("reward 2e11", "reward 2e15");
    std::fs::write(&big, source).unwrap();
    let o = rlscript(&["run", big.to_str().unwrap()]);
    std::fs::remove_file(&big).unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("rlgrid::check::too_large"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn an_unconverged_optimum_fails_its_expectations() {
    let o = rlscript(&["test", "tests/cli/slow_discount.rlgrid"]);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    let o = rlscript(&["run", "tests/cli/slow_discount.rlgrid"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stdout(&o).contains("did not converge") && stdout(&o).contains("--max-sweeps"));
    let o = rlscript(&["run", "--max-sweeps", "0", "tests/cli/unswept.rlgrid"]);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    assert!(stdout(&o).contains("did not converge"));
    let o = rlscript(&["run", "tests/cli/unswept.rlgrid"]);
    assert_eq!(o.status.code(), Some(1), "V* is -2, not 0");
}

#[test]
fn overflowing_inputs_are_diagnostics() {
    let o = rlscript(&["run", "tests/corpus/err_too_large_numbers.rlgrid"]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    // Four diagnostics, two of them alike but for their place, so drawn once with a count.
    assert_eq!(err.matches("rlgrid::check::too_large").count(), 3, "{err}");
    assert!(err.contains("and 1 more like this one"), "{err}");
    assert!(stdout(&o).is_empty());
    assert!(!err.contains("inf") && !err.contains("NaN"), "{err}");
}

/// Every number that must be finite in a learner's JSON: values, curves and evaluation.
fn assert_finite(x: &serde_json::Value, path: &str) {
    match x {
        serde_json::Value::Number(n) => {
            assert!(n.as_f64().is_some_and(f64::is_finite), "{path}: {n}");
        }
        serde_json::Value::Null => panic!("{path} is null: not finite"),
        serde_json::Value::Array(xs) => {
            for (i, x) in xs.iter().enumerate() {
                assert_finite(x, &format!("{path}[{i}]"));
            }
        }
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                assert_finite(x, &format!("{path}.{k}"));
            }
        }
        _ => {}
    }
}

#[test]
fn inputs_at_the_bound_keep_every_sum_and_mean_finite() {
    let file = "tests/cli/at_the_bound.rlgrid";
    let o = rlscript(&["run", file]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = stdout(&o).to_lowercase().replace("reinforce", "");
    assert!(!text.contains("nan") && !text.contains("inf"), "{text}");
    let json: serde_json::Value =
        serde_json::from_str(&stdout(&rlscript(&["run", "--format", "json", file]))).unwrap();
    let learners = json["learners"].as_array().unwrap();
    assert_eq!(learners.len(), 21);
    for l in learners {
        let name = l["name"].as_str().unwrap();
        for key in ["mean_values", "curve"] {
            assert_finite(&l[key], &format!("{name}.{key}"));
        }
        for (i, run) in l["runs"].as_array().unwrap().iter().enumerate() {
            assert_finite(&run["evaluation"], &format!("{name}.runs[{i}].evaluation"));
        }
        for key in ["success_probability", "expected_return", "expected_length"] {
            assert_finite(&l["evaluation"][key], &format!("{name}.evaluation.{key}"));
        }
    }
}
