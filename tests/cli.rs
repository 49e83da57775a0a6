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
    assert_cmd_snapshot!(rlscript().args(["check", "tests/cli/no_such_file.rlgrid"]));
}

#[test]
fn check_a_directory_exits_2() {
    assert_cmd_snapshot!(rlscript().args(["check", "tests/cli"]));
}

#[test]
fn limits_are_overridable() {
    // 1000 runs x 10 episodes x 100 steps: within the default limits, not within these.
    assert_cmd_snapshot!(rlscript().args([
        "check",
        "--max-cells",
        "2",
        "--max-episodes",
        "5000",
        "tests/cli/limits.rlgrid"
    ]));
    assert_cmd_snapshot!(rlscript().args([
        "check",
        "--max-steps",
        "100000",
        "tests/cli/limits.rlgrid"
    ]));
    let ok = rlscript()
        .args(["check", "tests/cli/limits.rlgrid"])
        .output()
        .unwrap();
    assert_eq!(ok.status.code(), Some(0), "{ok:?}");
}

#[test]
fn solve_iterations_past_the_sweep_limit_exit_2() {
    assert_cmd_snapshot!(rlscript().args([
        "solve",
        "--max-sweeps",
        "10",
        "--iterations",
        "11",
        "tests/cli/limits.rlgrid"
    ]));
}

#[test]
fn usage_errors_exit_2() {
    let out = rlscript().args(["frobnicate"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}
