//! The binary as a user runs it: exit codes, stdout and stderr.

use std::process::Command;

use insta_cmd::{assert_cmd_snapshot, get_cargo_bin};

fn rlscript() -> Command {
    let mut cmd = Command::new(get_cargo_bin("rlscript"));
    cmd.current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("NO_COLOR");
    cmd
}

#[test]
fn check_reports_every_mistake_and_exits_2() {
    assert_cmd_snapshot!(rlscript().args(["check", "tests/cli/bad_syntax.rlgrid"]));
}

#[test]
fn check_a_missing_file_exits_2() {
    let out = rlscript()
        .args(["check", "tests/cli/no_such_file.rlgrid"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("cannot read `tests/cli/no_such_file.rlgrid`"),
        "{stderr}"
    );
}

#[test]
fn check_a_directory_exits_2() {
    let out = rlscript().args(["check", "tests/cli"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn usage_errors_exit_2() {
    let out = rlscript().args(["frobnicate"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// stdout of a command that must exit with `code`, parsed as JSON.
fn json_of(args: &[&str], code: i32) -> serde_json::Value {
    let out = rlscript().args(args).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(code),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(stdout.lines().count(), 1, "one line of JSON: {stdout}");
    serde_json::from_str(&stdout).unwrap()
}

#[test]
fn run_json_of_a_tiny_scenario() {
    let json = json_of(&["run", "tests/cli/tiny.rlgrid", "--format", "json"], 0);
    assert_eq!(json["schema"], 1);
    // Wall time differs from run to run: check its type, then redact it.
    for learner in json["learners"].as_array().unwrap() {
        assert!(learner["train_seconds"].as_f64().unwrap() >= 0.0);
    }
    insta::assert_json_snapshot!(json, {".learners[].train_seconds" => "[seconds]"});
}

#[test]
fn solve_json_keeps_its_keys_and_has_a_schema() {
    let json = json_of(&["solve", "tests/cli/tiny.rlgrid", "--format", "json"], 0);
    insta::assert_json_snapshot!(json);
}

#[test]
fn test_json_reports_every_file_and_the_totals() {
    let json = json_of(
        &[
            "test",
            "tests/cli/tiny.rlgrid",
            "tests/fixtures/fail_numbers.rlgrid",
            "--format",
            "json",
        ],
        1,
    );
    insta::assert_json_snapshot!(json);
}

#[test]
fn disallowed_actions_are_null_in_json() {
    let json = json_of(&["run", "tests/cli/tiny.rlgrid", "--format", "json"], 0);
    // The goal (state 2) allows no action: its Q row is all null, its policy null.
    assert!(
        json["optimal"]["q"][2]
            .as_array()
            .unwrap()
            .iter()
            .all(serde_json::Value::is_null)
    );
    assert!(json["learners"][0]["policy"][2].is_null());
}
