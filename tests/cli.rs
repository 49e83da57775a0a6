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
