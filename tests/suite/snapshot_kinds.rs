//! Snapshots of policies, values, paths and metrics as a review sees them
//! (`update::snapshot_diffs`: the old body, the new body, the changed cells), and the
//! whole `--update` workflow of each kind against the binary.

use super::test_command::{rlscript, run, scratch, text};
use rlscript::internal::learn::Parallelism;
use rlscript::internal::report::RunReport;
use rlscript::internal::update::{SnapshotDiff, SnapshotKind, snapshot_diffs};
use rlscript::{Limits, TrainOptions};

/// FrozenLake 4x4 (the map of `stale_snapshot`) with the claim `expect` after it.
fn lake(row2: &str, expect: &str) -> String {
    format!(
        "scenario \"lake\"\ngrid {{\n  S F F F\n  F H F H\n  {row2}\n  H F F G\n}}\n\
         legend frozen-lake\nactions left down right up\ndiscount 0.9\n{expect}\n"
    )
}

/// The diffs of the snapshots of `source` that `--update` would rewrite.
fn diffs(source: &str) -> Vec<SnapshotDiff> {
    let loaded = rlscript::load_str(source, "lake.rlgrid", Limits::default()).expect("loads");
    let training = loaded.train(&TrainOptions::new(Parallelism::Serial));
    let report = RunReport::new(&loaded, training);
    snapshot_diffs(source, &loaded, &report, &report.expectations)
}

fn rows(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .map(|l| l.split_whitespace().map(String::from).collect())
        .collect()
}

#[test]
fn a_stale_policy_snapshot_gives_its_old_and_new_body_and_the_changed_cells() {
    let old = "v > v <\nv H v H\n> v v H\nH > > G";
    let body = format!("{{\n{}\n}}", old.replace('\n', "\n  "));
    let source = lake("F H F F", &format!("expect optimal policy snapshot {body}"));
    let diffs = diffs(&source);
    let [diff] = diffs.as_slice() else {
        panic!("one diff expected: {diffs:?}");
    };
    assert_eq!(diff.kind, SnapshotKind::Policy);
    assert_eq!(diff.old, rows(old));
    assert_eq!(diff.new, rows("> > v <\n^ H v H\n^ H v v\nH > > G"));
    assert_eq!(diff.changed, vec![(0, 0), (1, 0), (2, 0), (2, 1), (2, 3)]);
}

#[test]
fn an_empty_policy_snapshot_changes_every_cell_and_a_holding_one_has_no_diff() {
    let source = lake("F F F H", "expect optimal policy snapshot {\n}");
    let diffs = diffs(&source);
    let [diff] = diffs.as_slice() else {
        panic!("one diff expected: {diffs:?}");
    };
    assert!(diff.old.is_empty());
    assert_eq!(diff.new.len(), 4);
    assert_eq!(diff.changed.len(), 16);
    let pinned = "expect optimal policy snapshot {\n  v > v <\n  v H v H\n  > v v H\n  H > > G\n}";
    assert!(super::snapshot_kinds::diffs(&lake("F F F H", pinned)).is_empty());
}

/// A 2 x 4 grid whose optimum walks the top row to the goal; `{discount}` and `{goal}` (the
/// goal's reward) vary, and `{expect}` follows.
fn small(discount: &str, goal: &str, expect: &str) -> String {
    format!(
        "scenario \"kinds\"\ngrid {{\n  S..G\n  .#.H\n}}\ntiles {{\n  S   start\n  .   floor\n  \
         \"#\" wall\n  G   goal reward {goal}\n  H   hole\n}}\nactions up right down left\n\
         discount {discount}\nlearner q {{\n  algorithm q-learning\n  exploration epsilon-greedy 0.2\n  \
         step size 0.5\n  episodes 200\n  runs 3\n  seed 1\n}}\n{expect}\n"
    )
}

/// `rlscript test [--update] kinds.rlgrid` in `dir`, with `CI` set when `ci`.
fn test_in(dir: &std::path::Path, args: &[&str], ci: bool) -> (Option<i32>, String, String) {
    let mut cmd = rlscript();
    cmd.current_dir(dir)
        .arg("test")
        .args(args)
        .arg("kinds.rlgrid");
    if ci {
        cmd.env("CI", "true");
    }
    let out = run(&mut cmd);
    (out.status.code(), text(&out.stdout), text(&out.stderr))
}

const VALUES_09: &str =
    "expect optimal values snapshot {\n  0.8100 0.9000 1.0000 G\n  0.7290      # 0.9000 H\n}";

#[test]
fn a_values_snapshot_is_filled_fails_with_old_and_new_and_is_updated() {
    let dir = scratch("values");
    let file = dir.join("kinds.rlgrid");
    let read = || std::fs::read_to_string(&file).expect("read");
    std::fs::write(
        &file,
        small("0.9", "1", "expect optimal values snapshot {\n}"),
    )
    .expect("write");
    // Empty: fails, and under CI nothing is written.
    let (code, _, stderr) = test_in(&dir, &[], false);
    assert_eq!(code, Some(1));
    assert!(stderr.contains("the snapshot is empty"), "{stderr}");
    let (code, _, _) = test_in(&dir, &["--update"], true);
    assert_eq!(code, Some(1));
    assert_eq!(
        read(),
        small("0.9", "1", "expect optimal values snapshot {\n}")
    );
    // Filled: 4 decimals, right-aligned, the wall as its symbol; then it passes.
    let (code, stdout, stderr) = test_in(&dir, &["--update"], false);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    assert!(
        stdout.contains("updated kinds.rlgrid:23: expect optimal values snapshot"),
        "{stdout}"
    );
    assert_eq!(read(), small("0.9", "1", VALUES_09));
    assert_eq!(test_in(&dir, &[], false).0, Some(0));
    // `rlscript fmt` leaves the written body as it is.
    let fmt = run(rlscript()
        .current_dir(&dir)
        .args(["fmt", "--check", "kinds.rlgrid"]));
    assert_eq!(fmt.status.code(), Some(0), "{}", text(&fmt.stdout));
    // Another discount: every value changes beyond its precision, shown old → new.
    std::fs::write(&file, small("0.8", "1", VALUES_09)).expect("write");
    let (code, _, stderr) = test_in(&dir, &[], false);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains("4 cells differ beyond the snapshot's precision"),
        "{stderr}"
    );
    assert!(stderr.contains("(0, 0)  0.8100 → 0.6400"), "{stderr}");
    assert!(stderr.contains("(1, 0)  0.7290 → 0.5120"), "{stderr}");
    assert!(stderr.contains("0.8100* 0.9000* 1.0000  G"), "{stderr}");
    let words = stderr.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        words.contains("run `rlscript test --update` to accept it"),
        "{stderr}"
    );
    // The cell that still holds (1.0000) is kept as written; the others are rewritten.
    assert_eq!(test_in(&dir, &["--update"], false).0, Some(0));
    let repinned =
        "expect optimal values snapshot {\n  0.6400 0.8000 1.0000 G\n  0.5120      # 0.8000 H\n}";
    assert_eq!(read(), small("0.8", "1", repinned));
}

#[test]
fn a_value_holds_within_one_unit_of_its_last_decimal_and_fails_beyond() {
    // V(0, 0) is 0.81 exactly (0.9 squared, one unit in the last decimal is 0.0001).
    let body =
        |v00: &str| format!("expect optimal values snapshot {{\n  {v00} ? ? G\n  ? # ? H\n}}");
    for (written, holds) in [
        ("0.8101", true),
        ("0.8099", true),
        ("0.8102", false),
        ("0.8098", false),
        ("0.82", true),
        ("0.83", false),
        ("1", true),
        ("2", false),
    ] {
        let source = small("0.9", "1", &body(written));
        let loaded = rlscript::load_str(&source, "kinds.rlgrid", Limits::default()).expect("loads");
        let training = loaded.train(&TrainOptions::new(Parallelism::Serial));
        let report = RunReport::new(&loaded, training);
        let optimal = report.expectations.first().expect("one expectation");
        assert_eq!(optimal.passed, holds, "{written}");
    }
}

#[test]
fn a_values_body_of_another_size_fails_and_update_rewrites_it() {
    let dir = scratch("values-size");
    let file = dir.join("kinds.rlgrid");
    let short = "expect optimal values snapshot {\n  0.8100 0.9000 1.0000 G\n}";
    std::fs::write(&file, small("0.9", "1", short)).expect("write");
    let (code, _, stderr) = test_in(&dir, &[], false);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains("the snapshot has 1 row, the grid 2"),
        "{stderr}"
    );
    assert_eq!(test_in(&dir, &["--update"], false).0, Some(0));
    assert_eq!(
        std::fs::read_to_string(&file).expect("read"),
        small("0.9", "1", VALUES_09)
    );
}

#[test]
fn a_learner_of_several_runs_pins_the_mean_of_its_runs_values() {
    let dir = scratch("values-runs");
    let file = dir.join("kinds.rlgrid");
    let source = small("0.9", "1", "expect q values snapshot {\n}");
    std::fs::write(&file, &source).expect("write");
    assert_eq!(test_in(&dir, &["--update"], false).0, Some(0));
    let written = std::fs::read_to_string(&file).expect("read");
    // The mean over the three runs of each cell's V, at 4 decimals.
    let loaded = rlscript::load_str(&source, "kinds.rlgrid", Limits::default()).expect("loads");
    let training = loaded.train(&TrainOptions::new(Parallelism::Serial));
    let runs = &training.learners[0].result.runs;
    assert_eq!(runs.len(), 3);
    let mean = |s: usize| runs.iter().map(|r| r.v[s]).sum::<f64>() / 3.0;
    let first_row: Vec<String> = (0..3).map(|s| format!("{:.4}", mean(s))).collect();
    let line = written
        .lines()
        .find(|l| l.trim_start().starts_with(&first_row[0]))
        .unwrap_or_else(|| panic!("no row starts with {}:\n{written}", first_row[0]));
    let cells: Vec<&str> = line.split_whitespace().collect();
    assert_eq!(cells, [&first_row[0], &first_row[1], &first_row[2], "G"]);
    assert_eq!(test_in(&dir, &[], false).0, Some(0));
}

#[test]
fn a_path_snapshot_is_filled_fails_when_the_path_changes_and_is_updated() {
    let dir = scratch("path");
    let file = dir.join("kinds.rlgrid");
    let read = || std::fs::read_to_string(&file).expect("read");
    std::fs::write(
        &file,
        small("0.9", "1", "expect optimal path snapshot {\n}"),
    )
    .expect("write");
    assert_eq!(test_in(&dir, &["--update"], false).0, Some(0));
    let pinned = "expect optimal path snapshot {\n  > > > G\n  . # . H\n}";
    assert_eq!(read(), small("0.9", "1", pinned));
    let fmt = run(rlscript()
        .current_dir(&dir)
        .args(["fmt", "--check", "kinds.rlgrid"]));
    assert_eq!(fmt.status.code(), Some(0), "{}", text(&fmt.stdout));
    // A goal that costs: the optimum now ends the episode in the hole instead.
    std::fs::write(&file, small("0.9", "-1", pinned)).expect("write");
    let (code, _, stderr) = test_in(&dir, &[], false);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("from the snapshot's path"), "{stderr}");
    assert!(stderr.contains("snapshot | optimal"), "{stderr}");
    assert!(stderr.contains('*'), "{stderr}");
    assert_eq!(test_in(&dir, &["--update"], false).0, Some(0));
    assert_ne!(read(), small("0.9", "-1", pinned));
    assert_eq!(test_in(&dir, &[], false).0, Some(0));
}

#[test]
fn a_metrics_snapshot_is_filled_fails_beyond_its_tolerance_and_is_updated() {
    let dir = scratch("metrics");
    let file = dir.join("kinds.rlgrid");
    let read = || std::fs::read_to_string(&file).expect("read");
    std::fs::write(&file, small("0.9", "1", "expect q metrics snapshot {\n}")).expect("write");
    assert_eq!(test_in(&dir, &["--update"], false).0, Some(0));
    let pinned = "expect q metrics snapshot {\n  success probability 1.0000 ± 0.0001\n  \
                  expected return     0.8100 ± 0.0001\n  expected length     3.0000 ± 0.0001\n  \
                  gap to optimum      0.0000 ± 0.0001\n}";
    assert_eq!(read(), small("0.9", "1", pinned));
    let fmt = run(rlscript()
        .current_dir(&dir)
        .args(["fmt", "--check", "kinds.rlgrid"]));
    assert_eq!(fmt.status.code(), Some(0), "{}", text(&fmt.stdout));
    // A hand-widened tolerance is kept; a discount of 0.8 moves the return beyond it.
    let widened = pinned.replace("0.8100 ± 0.0001", "0.8100 ± 0.1");
    std::fs::write(&file, small("0.8", "1", &widened)).expect("write");
    let (code, _, stderr) = test_in(&dir, &[], false);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(
        stderr.contains("1 metric differs beyond its tolerance"),
        "{stderr}"
    );
    assert!(
        stderr.contains("* expected return      0.8100 → 0.6400  (± 0.1)"),
        "{stderr}"
    );
    assert_eq!(test_in(&dir, &["--update"], false).0, Some(0));
    let repinned = widened.replace("0.8100 ± 0.1", "0.6400 ± 0.1");
    assert_eq!(read(), small("0.8", "1", &repinned));
}

#[test]
fn the_diffs_of_values_and_metrics_change_only_beyond_the_precision() {
    let source = small("0.8", "1", VALUES_09);
    let diffs = diffs(&source);
    let [diff] = diffs.as_slice() else {
        panic!("one diff expected: {diffs:?}");
    };
    assert_eq!(diff.kind, SnapshotKind::Values);
    assert_eq!(diff.old, rows("0.8100 0.9000 1.0000 G\n0.7290 # 0.9000 H"));
    assert_eq!(diff.new, rows("0.6400 0.8000 1.0000 G\n0.5120 # 0.8000 H"));
    // 1.0000 still holds, so it is kept and unchanged.
    assert_eq!(diff.changed, vec![(0, 0), (0, 1), (1, 0), (1, 2)]);
}

/// The report of `source`, trained serially.
fn report_of(source: &str) -> (rlscript::Loaded, RunReport) {
    let loaded = rlscript::load_str(source, "kinds.rlgrid", Limits::default()).expect("loads");
    let training = loaded.train(&TrainOptions::new(Parallelism::Serial));
    let report = RunReport::new(&loaded, training);
    (loaded, report)
}

#[test]
fn with_in_at_least_p_percent_of_runs_each_runs_values_are_compared() {
    // After 12 episodes the runs' V at (1, 0) still differ: pin their mean at 4 decimals.
    let source = |expect: &str| small("0.9", "1", expect).replace("episodes 200", "episodes 12");
    let (_, report) = report_of(&source(""));
    let runs = &report.training.learners[0].result.runs;
    let mean = runs.iter().map(|r| r.v[4]).sum::<f64>() / runs.len() as f64;
    let written = format!("{mean:.4}");
    let body = format!("{{\n  ? ? ? G\n  {written} # ? H\n}}");
    let pinned: f64 = written.parse().expect("a number");
    let each = runs
        .iter()
        .filter(|r| (r.v[4] - pinned).abs() <= 0.0001 * (1.0 + 1e-9))
        .count();
    assert!(each < runs.len(), "the runs should differ: {each} hold");
    for percent in [100, 50, 1, 0] {
        let claim = format!("expect q values snapshot {body} in at least {percent}% of runs");
        let (_, report) = report_of(&source(&claim));
        let result = &report.expectations[0];
        let needed = (percent * runs.len()).div_ceil(100);
        assert_eq!(
            result.passed,
            each >= needed,
            "{percent}%: {each} runs hold"
        );
    }
    // Without the suffix the mean is compared, and it is within the written precision.
    let (_, report) = report_of(&source(&format!("expect q values snapshot {body}")));
    assert!(
        report.expectations[0].passed,
        "{:?}",
        report.expectations[0]
    );
}

#[test]
fn a_path_snapshot_of_several_runs_must_hold_in_every_run() {
    let dir = scratch("path-runs");
    let file = dir.join("kinds.rlgrid");
    // After 3 episodes the runs have not all found the same path.
    let source =
        small("0.9", "1", "expect q path snapshot {\n}").replace("episodes 200", "episodes 3");
    std::fs::write(&file, &source).expect("write");
    let (code, stdout, stderr) = test_in(&dir, &["--update"], false);
    assert!(stdout.contains("updated kinds.rlgrid:"), "{stdout}{stderr}");
    // It holds after the update exactly when every run takes the path written.
    let (loaded, report) = report_of(&source);
    let paths: Vec<_> = report.training.learners[0]
        .result
        .runs
        .iter()
        .map(|r| rlscript::internal::expect::drawn_path(&loaded.scenario, &loaded.mdp, &r.policy).1)
        .collect();
    assert!(
        paths.iter().any(|p| *p != paths[0]),
        "the runs should disagree"
    );
    // A rewritten snapshot counts as passed in the run that writes it; the next run finds
    // that the run taking another path than the most common one fails it.
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    let (code, _, stderr) = test_in(&dir, &[], false);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("must hold in every run"), "{stderr}");
    assert!(stderr.contains("held in 2 of 3 runs"), "{stderr}");
}

#[test]
fn a_number_on_what_is_now_a_wall_is_a_stale_body_not_an_error() {
    let dir = scratch("values-wall");
    let file = dir.join("kinds.rlgrid");
    let stale =
        "expect optimal values snapshot {\n  0.8100 0.9000 1.0000 G\n  0.7290 0.5 0.9000 H\n}";
    std::fs::write(&file, small("0.9", "1", stale)).expect("write");
    let check = run(rlscript().current_dir(&dir).args(["check", "kinds.rlgrid"]));
    assert_eq!(check.status.code(), Some(0), "{}", text(&check.stderr));
    let (code, _, stderr) = test_in(&dir, &[], false);
    assert_eq!(code, Some(1), "{stderr}");
    let words = stderr.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(
        words.contains("`0.5` at (1, 1) is a value, but the cell is now a wall"),
        "{stderr}"
    );
    assert!(
        stderr.contains("0.7290  0.5   * 0.9000  H       | 0.7290  #     *"),
        "{stderr}"
    );
    assert_eq!(test_in(&dir, &["--update"], false).0, Some(0));
    assert_eq!(
        std::fs::read_to_string(&file).expect("read"),
        small("0.9", "1", VALUES_09)
    );
}
