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

/// A fresh directory under the system's temporary directory, unique to this test.
fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("rlscript-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn run_with_plot_writes_the_curves_and_a_map_per_learner() {
    let dir = temp_dir("run-plot");
    let out = rlscript()
        .args(["run", "scenarios/cliff_walking.rlgrid", "--plot"])
        .arg(dir.join("nested"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("expectations"),
        "the text report is still printed"
    );
    for name in ["curves", "q-learning", "sarsa", "optimal"] {
        let svg = std::fs::read_to_string(dir.join("nested").join(format!("{name}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg ") && svg.trim_end().ends_with("</svg>"),
            "{name}"
        );
    }
    let curves = std::fs::read_to_string(dir.join("nested/curves.svg")).unwrap();
    assert!(curves.contains("q-learning") && curves.contains("sarsa"));
    let mut names: Vec<String> = std::fs::read_dir(dir.join("nested"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["curves.svg", "optimal.svg", "q-learning.svg", "sarsa.svg"],
        "no temporary files are left behind"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plot_writes_the_pictures_without_the_report() {
    let dir = temp_dir("plot");
    let out = rlscript()
        .args(["plot", "scenarios/book_grid.rlgrid", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(out.stdout.is_empty());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("curves.svg") && stderr.contains("q-learning.svg"),
        "{stderr}"
    );
    assert!(dir.join("optimal.svg").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plot_into_a_file_exits_2_before_training() {
    let dir = temp_dir("plot-file");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("not-a-dir");
    std::fs::write(&file, "x").unwrap();
    for args in [
        vec!["run", "scenarios/cliff_walking.rlgrid", "--plot"],
        vec!["plot", "scenarios/cliff_walking.rlgrid", "--out"],
    ] {
        let out = rlscript().args(&args).arg(&file).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            out.stdout.is_empty(),
            "{args:?}: nothing is trained or reported"
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("exists and is not a directory"), "{stderr}");
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plot_of_an_invalid_file_exits_2() {
    let dir = temp_dir("plot-invalid");
    let out = rlscript()
        .args(["plot", "tests/cli/bad_syntax.rlgrid", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!dir.exists(), "nothing is created for an invalid file");
}
