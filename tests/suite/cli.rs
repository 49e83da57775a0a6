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
fn a_file_over_the_input_limit_exits_2() {
    // tests/cli/tiny.rlgrid is 554 bytes.
    assert_cmd_snapshot!(rlscript().args([
        "check",
        "--max-input-bytes",
        "553",
        "tests/cli/tiny.rlgrid"
    ]));
    let at_the_limit = rlscript()
        .args(["check", "--max-input-bytes", "554", "tests/cli/tiny.rlgrid"])
        .output()
        .unwrap();
    assert_eq!(at_the_limit.status.code(), Some(0), "{at_the_limit:?}");
}

#[test]
fn reading_stops_one_byte_past_the_input_limit() {
    // An endless stream: the read returns, with just enough bytes to tell it is too long.
    let bytes = rlscript::internal::load::read_at_most(std::io::repeat(b'#'), 1000).unwrap();
    assert_eq!(bytes.len(), 1001);
    let small = rlscript::internal::load::read_at_most(&b"grid {"[..], 1000).unwrap();
    assert_eq!(small, b"grid {");
}

#[test]
fn limits_are_overridable() {
    // 1000 runs x 10 episodes of at least 2 steps: within the default limits, not within these.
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
        "10000",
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
fn solve_a_discount_outside_0_to_1_exits_2_with_nothing_on_stdout() {
    for discount in ["1.5", "-0.1", "NaN"] {
        let out = rlscript()
            .args([
                "solve",
                &format!("--discount={discount}"),
                "tests/cli/tiny.rlgrid",
            ])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{out:?}");
        assert!(out.stdout.is_empty(), "{out:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(
            stderr,
            format!("error: `--discount` must be between 0 and 1, not {discount}\n")
        );
    }
    // At the ends of the range it solves.
    for discount in ["0", "1"] {
        let json = json_of(
            &[
                "solve",
                "--discount",
                discount,
                "--format",
                "json",
                "tests/cli/tiny.rlgrid",
            ],
            0,
        );
        assert_eq!(json["converged"], true, "{json}");
    }
}

#[test]
fn help_and_version_exit_0_on_stdout() {
    for flag in ["--help", "--version"] {
        let out = rlscript().arg(flag).output().unwrap();
        assert_eq!(out.status.code(), Some(0), "{out:?}");
        assert!(!out.stdout.is_empty() && out.stderr.is_empty(), "{out:?}");
    }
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
    assert_eq!(json["schema"], 2);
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
    assert!(json["learners"][0]["majority_policy"][2].is_null());
    assert!(json["learners"][0]["runs"][0]["policy"][2].is_null());
    assert!(json["learners"][0]["majority_policy"][0].is_string());
}

/// stdout and stderr of a run that must exit with `code`.
fn outcome(args: &[&str], code: i32) -> (String, String) {
    let out = rlscript().args(args).output().unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    assert_eq!(out.status.code(), Some(code), "{stdout}{stderr}");
    (stdout, stderr)
}

const TINY: &str = "tests/cli/tiny.rlgrid";

#[test]
fn set_out_of_range_gives_the_checkers_own_diagnostic() {
    let (_, stderr) = outcome(&["run", TINY, "--set", "sarsa.step size=2"], 2);
    insta::assert_snapshot!(stderr);
}

#[test]
fn set_unknown_learner_suggests_a_name() {
    let (_, stderr) = outcome(&["run", TINY, "--set", "sarsaa.step size=0.2"], 2);
    insta::assert_snapshot!(stderr);
}

#[test]
fn learner_unknown_suggests_a_name() {
    let (_, stderr) = outcome(&["run", TINY, "--learner", "qq"], 2);
    assert!(stderr.contains("no learner is called `qq`"), "{stderr}");
    assert!(stderr.contains("did you mean `q`?"), "{stderr}");
}

#[test]
fn set_without_equals_is_a_usage_error() {
    let (_, stderr) = outcome(&["run", TINY, "--set", "sarsa.seed"], 2);
    assert!(stderr.contains("rlgrid::cli::bad_override"), "{stderr}");
}

#[test]
fn set_unknown_setting_gets_the_parsers_diagnostic() {
    let (_, stderr) = outcome(&["run", TINY, "--set", "q.speed=3"], 2);
    assert!(
        stderr.contains("unknown learner setting `speed`"),
        "{stderr}"
    );
}

#[test]
fn overrides_change_the_learners_and_keep_the_files_lines() {
    let json = json_of(
        &[
            "run",
            TINY,
            "--format",
            "json",
            "--learner",
            "q",
            "--seed",
            "7",
            "--episodes",
            "3",
            "--runs",
            "1",
            "--set",
            "q.exploration=epsilon-greedy 0.2",
            "--set",
            "q.until=100 steps",
        ],
        // Three episodes are too few to find the goal: the expectation fails.
        1,
    );
    let learners = json["learners"].as_array().unwrap();
    assert_eq!(learners.len(), 1);
    let settings = &learners[0]["settings"];
    assert_eq!(settings["seed"], "7");
    assert_eq!(settings["episodes"], "3");
    assert_eq!(settings["runs"], "1");
    assert_eq!(settings["exploration"], "epsilon-greedy 0.2");
    assert_eq!(settings["until"], "100 steps");
    // `until` was added as a line, yet the expectation keeps its line in the file.
    assert_eq!(learners[0]["expectations"][0]["line"], 34);
    assert_eq!(json["optimal"]["expectations"][0]["line"], 33);
}

#[test]
fn the_same_seed_from_the_file_or_the_command_line_gives_the_same_report() {
    let json = |extra: &[&str]| {
        let mut args = vec!["run", TINY, "--format", "json"];
        args.extend_from_slice(extra);
        let mut v = json_of(&args, 0);
        for l in v["learners"].as_array_mut().unwrap() {
            l["train_seconds"] = serde_json::Value::Null;
        }
        v
    };
    assert_eq!(
        json(&[]),
        json(&[
            "--seed",
            "1",
            "--learner",
            "q",
            "--learner",
            "sarsa",
            "--set",
            "sarsa.seed=2"
        ])
    );
}

#[test]
fn curve_csv_has_a_header_and_a_row_per_episode() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("curves.csv");
    outcome(&["run", TINY, "--curve-csv", path.to_str().unwrap()], 0);
    let csv = std::fs::read_to_string(&path).unwrap();
    insta::assert_snapshot!(csv);
}

#[test]
fn curve_csv_into_a_missing_directory_exits_2_before_training() {
    let (stdout, stderr) = outcome(
        &["run", TINY, "--curve-csv", "tests/no/such/dir/curves.csv"],
        2,
    );
    assert!(stdout.is_empty(), "{stdout}");
    assert!(
        stderr.contains("cannot write `tests/no/such/dir/curves.csv`"),
        "{stderr}"
    );
}

#[test]
fn run_without_a_terminal_shows_no_progress_and_no_colour() {
    let (stdout, stderr) = outcome(&["run", TINY], 0);
    assert!(stderr.is_empty(), "{stderr}");
    assert!(!stdout.contains('\u{1b}'), "{stdout}");
}

#[test]
fn color_always_shades_the_values() {
    let (stdout, _) = outcome(&["--color", "always", "run", TINY], 0);
    assert!(stdout.contains("\u{1b}["), "{stdout}");
}

#[test]
fn run_draws_learners_side_by_side_when_wide_enough() {
    let (wide, _) = outcome(&["run", TINY, "--width", "200"], 0);
    insta::assert_snapshot!(wide);
    let (narrow, _) = outcome(&["run", TINY, "--width", "60"], 0);
    let (default, _) = outcome(&["run", TINY], 0);
    // Too narrow: one after another, and every line within the width.
    assert!(
        narrow.contains("\nq (") && narrow.contains("\nsarsa ("),
        "{narrow}"
    );
    assert!(narrow.lines().all(|l| l.chars().count() <= 60), "{narrow}");
    assert_ne!(wide, default);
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

/// The lines of the report's expectations section, from `expectations` to the closing line.
fn expectation_lines(stdout: &str) -> Vec<&str> {
    stdout
        .lines()
        .skip_while(|l| *l != "expectations")
        .skip(1)
        .collect()
}

#[test]
fn episodes_below_a_window_skip_that_expectation_and_run_the_rest() {
    // The cliff's line 57 measures the last 100 episodes; 50 are asked for. Its learners do
    // not learn the cliff's path in 50 episodes, so others fail (exit 1), but the file is
    // valid and every learner runs.
    let (stdout, stderr) = outcome(
        &["run", "scenarios/cliff_walking.rlgrid", "--episodes", "50"],
        1,
    );
    assert!(!stderr.contains("rlgrid::"), "{stderr}");
    let lines = expectation_lines(&stdout);
    assert_eq!(
        lines
            .iter()
            .filter(|l| l.trim_start().starts_with("SKIP"))
            .collect::<Vec<_>>(),
        [
            &"  SKIP scenarios/cliff_walking.rlgrid:57: expect sarsa mean return over last 100 episodes > q-learning mean return over last 100 episodes  (the window reaches episode 100, but `sarsa` trains for 50)"
        ]
    );
    assert_eq!(lines.last(), Some(&"2 passed, 4 failed, 1 skipped"));
    assert!(stdout.contains("q-learning (") && stdout.contains("sarsa ("));
}

#[test]
fn expectations_about_learners_not_picked_are_skipped() {
    let (stdout, _) = outcome(&["run", TINY, "--learner", "q"], 0);
    let lines = expectation_lines(&stdout);
    assert!(
        lines.contains(&"  SKIP tests/cli/tiny.rlgrid:35: expect sarsa success probability >= 0  (`sarsa` does not run: it is not picked with `--learner`)"),
        "{stdout}"
    );
    assert_eq!(lines.last(), Some(&"2 passed, 0 failed, 1 skipped"));
    // Nothing skipped: the closing line has no `skipped`.
    let (stdout, _) = outcome(&["run", TINY], 0);
    assert_eq!(
        expectation_lines(&stdout).last(),
        Some(&"3 passed, 0 failed")
    );
}

#[test]
fn skipped_expectations_are_in_the_json_with_their_reason() {
    let json = json_of(
        &[
            "run",
            TINY,
            "--format",
            "json",
            "--episodes",
            "2",
            "--learner",
            "q",
        ],
        // After 2 episodes one of q's two runs has no path to the goal yet, and a path
        // claim on a learner of several runs must hold in every run.
        1,
    );
    let skipped = json["skipped"].as_array().unwrap();
    assert_eq!(skipped.len(), 1, "{skipped:?}");
    assert_eq!(skipped[0]["line"], 35);
    assert_eq!(skipped[0]["text"], "expect sarsa success probability >= 0");
    assert!(
        skipped[0]["reason"]
            .as_str()
            .unwrap()
            .contains("not picked with `--learner`")
    );
}

#[test]
fn test_and_plot_take_quiet_and_show_no_bar_without_a_terminal() {
    // The bar is drawn on a terminal's stderr only (checked by hand under `script`); here
    // stderr is a pipe, so `test` writes nothing there, and `plot` only the files' names.
    for args in [&["test", TINY][..], &["test", "--quiet", TINY][..]] {
        let (stdout, stderr) = outcome(args, 0);
        assert!(stderr.is_empty(), "{stderr}");
        assert!(stdout.ends_with("3 passed, 0 failed\n"), "{stdout}");
    }
    let dir = temp_dir("plot-quiet");
    for quiet in [false, true] {
        let mut cmd = rlscript();
        cmd.args(["plot", TINY, "--out"]).arg(&dir);
        if quiet {
            cmd.arg("-q");
        }
        let out = cmd.output().unwrap();
        assert_eq!(out.status.code(), Some(0));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.lines().all(|l| l.starts_with("wrote ")), "{stderr}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn version_prints_the_crate_version() {
    let out = rlscript().arg("--version").output().expect("run rlscript");
    assert_eq!(out.status.code(), Some(0));
    let stdout = String::from_utf8(out.stdout).expect("utf-8");
    assert_eq!(stdout, format!("rlscript {}\n", env!("CARGO_PKG_VERSION")));
}

#[test]
fn solve_without_a_terminal_shows_no_progress_bar_even_when_slow() {
    // On a terminal the bar appears once a solve has lasted a second; through a pipe it
    // never does. Double the single-state updates until a solve lasts over a second.
    let file = "scenarios/bridge_grid.rlgrid";
    let mut updates: u64 = 1 << 20;
    loop {
        let start = std::time::Instant::now();
        let k = updates.to_string();
        let (stdout, stderr) = outcome(
            &[
                "--max-sweeps",
                "1000000000000",
                "--max-state-sweeps",
                "100000000000000",
                "solve",
                file,
                "--method",
                "in-place",
                "--iterations",
                &k,
            ],
            0,
        );
        assert!(stderr.is_empty(), "{stderr}");
        assert!(stdout.contains(&format!("{k} updates")), "{stdout}");
        if start.elapsed() > std::time::Duration::from_millis(1500) {
            break;
        }
        updates *= 2;
        assert!(updates < 1 << 36, "the solves never lasted a second");
    }
}
