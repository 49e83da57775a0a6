//! `run --partition K/N` and `rlscript merge` through the binary: the merged parts give the
//! single run's report byte for byte (text and JSON, stderr and exit code too), in any
//! order of the parts; parts that are not the whole of one run, and a merge the step
//! budget would make inexact, are refused with exit 2.

use std::path::{Path, PathBuf};
use std::process::Command;

use insta_cmd::get_cargo_bin;

const SWEEP: &str = "scenarios/cliff_step_sizes.rlgrid";
const UNSWEPT: &str = "scenarios/cliff_walking.rlgrid";

struct Out {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn rlscript(args: &[&str]) -> Out {
    let out = Command::new(get_cargo_bin("rlscript"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("NO_COLOR", "1")
        .args(args)
        .output()
        .unwrap();
    Out {
        code: out.status.code(),
        stdout: String::from_utf8(out.stdout).unwrap(),
        stderr: String::from_utf8(out.stderr).unwrap(),
    }
}

/// Write partitions 1/N to N/N of `run FILE extra...` into `dir`; their paths, in K order.
fn parts(dir: &Path, file: &str, n: usize, extra: &[&str]) -> Vec<PathBuf> {
    (1..=n)
        .map(|k| {
            let share = format!("{k}/{n}");
            let mut args = vec!["run", file, "--partition", share.as_str(), "-q"];
            args.extend_from_slice(extra);
            let out = rlscript(&args);
            assert_eq!(out.code, Some(0), "{share}: {}", out.stderr);
            assert!(out.stdout.starts_with('{'), "{share}: {}", out.stdout);
            let path = dir.join(format!("part{k}of{n}.json"));
            std::fs::write(&path, &out.stdout).unwrap();
            path
        })
        .collect()
}

/// The JSON with each `train_seconds` (wall-clock time, the one field that varies from
/// run to run) set to 0; every other byte is kept.
fn without_seconds(json: &str) -> String {
    let key = "\"train_seconds\":";
    let mut out = String::with_capacity(json.len());
    let mut rest = json;
    while let Some(at) = rest.find(key) {
        let value = at + key.len();
        out.push_str(&rest[..value]);
        out.push('0');
        let end = rest[value..]
            .find([',', '}'])
            .map_or(rest.len(), |e| value + e);
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

/// `merge FILE PARTS... [extra]`, the parts in the order given.
fn merge(file: &str, parts: &[&PathBuf], extra: &[&str]) -> Out {
    let mut args = vec!["merge", file];
    args.extend(parts.iter().map(|p| p.to_str().unwrap()));
    args.extend_from_slice(extra);
    rlscript(&args)
}

/// The merged report equals the single run's, as JSON and as text, with `extra` options.
fn assert_merge_is_the_run(file: &str, n: usize, order: &[usize], extra: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let written = parts(dir.path(), file, n, extra);
    let given: Vec<&PathBuf> = order.iter().map(|&k| &written[k - 1]).collect();
    let mut json_args = vec!["run", file, "--format", "json", "-q"];
    json_args.extend_from_slice(extra);
    let single = rlscript(&json_args);
    let merged = merge(file, &given, &["--format", "json"]);
    assert_eq!(merged.code, single.code, "{}", merged.stderr);
    assert_eq!(merged.stderr, single.stderr);
    assert!(single.stdout.len() > 1000, "{}", single.stdout);
    assert!(single.stdout.contains("\"train_seconds\":"));
    assert!(
        without_seconds(&merged.stdout) == without_seconds(&single.stdout),
        "{file} in {n} parts: the merged JSON differs from the single run's"
    );
    let mut text_args = vec!["run", file, "-q"];
    text_args.extend_from_slice(extra);
    let single = rlscript(&text_args);
    let merged = merge(file, &given, &[]);
    assert_eq!(merged.code, single.code, "{}", merged.stderr);
    assert_eq!(merged.stderr, single.stderr);
    assert!(single.stdout.contains("passed"), "{}", single.stdout);
    assert_eq!(merged.stdout, single.stdout, "{file} in {n} parts, as text");
}

#[test]
fn three_parts_of_a_sweep_merge_into_the_single_run() {
    // Learner i is in part i mod 3 + 1: every part holds points of each swept learner.
    assert_merge_is_the_run(SWEEP, 3, &[3, 1, 2], &[]);
}

#[test]
fn parts_of_a_sweep_with_declared_windows_merge_into_the_single_run() {
    // `sweep windows first 5 last 10`: the merged table averages the windows the file says.
    assert_merge_is_the_run("tests/corpus/ok_sweep_windows.rlgrid", 2, &[2, 1], &[]);
}

#[test]
fn parts_of_an_unswept_scenario_merge_into_the_single_run_with_its_options() {
    // Two learners in three parts: the third part holds none, and is still needed.
    let options = ["--seed", "7", "--episodes", "200", "--runs", "3"];
    assert_merge_is_the_run(UNSWEPT, 3, &[2, 3, 1], &options);
    assert_merge_is_the_run(UNSWEPT, 1, &[1], &options);
}

#[test]
fn parts_of_a_new_problem_per_run_merge_into_the_single_run() {
    // Each run's optimal actions are its own problem's: they travel in the parts, and the
    // merged optimal action rates are the single run's.
    let options = ["--episodes", "300", "--runs", "40"];
    assert_merge_is_the_run("scenarios/ten_armed_testbed.rlgrid", 2, &[2, 1], &options);
}

#[test]
fn a_merge_exits_1_when_the_single_run_does() {
    // Three episodes are too few for the file's expectations.
    assert_merge_is_the_run(UNSWEPT, 2, &[1, 2], &["--episodes", "3"]);
    assert_eq!(
        rlscript(&["run", UNSWEPT, "--episodes", "3", "-q"]).code,
        Some(1)
    );
}

#[test]
fn a_part_records_its_scenario_share_and_options() {
    let out = rlscript(&["run", UNSWEPT, "--partition", "2/2", "--seed", "7", "-q"]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let part: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    assert_eq!(part["format"], "rlscript-partial-run");
    assert_eq!(part["version"], 1);
    assert_eq!(part["file"], UNSWEPT);
    assert_eq!(
        (part["index"].as_u64(), part["count"].as_u64()),
        (Some(2), Some(2))
    );
    assert_eq!(part["options"]["overrides"]["seed"], 7);
    assert_eq!(part["options"]["limits"]["max_steps"], 2_000_000_000_u64);
    let source = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(UNSWEPT)).unwrap();
    let hash = part["source_sha256"].as_str().unwrap();
    assert_eq!(
        hash,
        rlscript::internal::report::source_sha256(std::str::from_utf8(&source).unwrap())
    );
    let learners = part["learners"].as_array().unwrap();
    assert_eq!(learners.len(), 1, "learner 1 of 0 and 1");
    assert_eq!(learners[0]["index"], 1);
    // A disallowed action's value is -inf, which JSON has no number for.
    assert!(out.stdout.contains("\"-inf\""));
}

fn assert_refused(out: &Out, code: &str, words: &[&str]) {
    assert_eq!(out.code, Some(2), "{}", out.stderr);
    assert!(out.stdout.is_empty(), "{}", out.stdout);
    assert!(out.stderr.contains(code), "{}", out.stderr);
    assert!(out.stderr.contains("help:"), "{}", out.stderr);
    // miette wraps the message and the help at 100 columns.
    let flat = out.stderr.split_whitespace().collect::<Vec<_>>().join(" ");
    for w in words {
        assert!(flat.contains(w), "`{w}` in {}", out.stderr);
    }
}

#[test]
fn parts_that_are_not_the_whole_of_one_run_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = parts(dir.path(), UNSWEPT, 3, &["--episodes", "20"]);
    let missing = merge(UNSWEPT, &[&p[0], &p[2]], &[]);
    assert_refused(
        &missing,
        "rlgrid::merge::missing_part",
        &["2/3", "--partition 2/3 --episodes 20`"],
    );
    let twice = merge(UNSWEPT, &[&p[0], &p[1], &p[0], &p[2]], &[]);
    assert_refused(&twice, "rlgrid::merge::duplicate_part", &["partition 1/3"]);
    let other_file = merge(
        "scenarios/cliff_step_sizes.rlgrid",
        &[&p[0], &p[1], &p[2]],
        &[],
    );
    assert_refused(
        &other_file,
        "rlgrid::merge::other_scenario",
        &["part1of3.json"],
    );
    let other = dir.path().join("other");
    std::fs::create_dir(&other).unwrap();
    let seeded = parts(&other, UNSWEPT, 3, &["--episodes", "20", "--seed", "9"]);
    let options = merge(UNSWEPT, &[&p[0], &seeded[1], &p[2]], &[]);
    assert_refused(
        &options,
        "rlgrid::merge::different_options",
        &["other options"],
    );
    let halves = parts(&other, UNSWEPT, 2, &["--episodes", "20"]);
    let split = merge(UNSWEPT, &[&p[0], &halves[1]], &[]);
    assert_refused(
        &split,
        "rlgrid::merge::different_options",
        &["in 2 partitions"],
    );
    let limits = rlscript(&[
        "--max-steps",
        "5000000",
        "merge",
        UNSWEPT,
        p[0].to_str().unwrap(),
        p[1].to_str().unwrap(),
        p[2].to_str().unwrap(),
    ]);
    assert_refused(&limits, "rlgrid::merge::different_options", &["`--max-*`"]);
}

#[test]
fn files_that_are_not_parts_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("report.json");
    let full = rlscript(&["run", UNSWEPT, "--format", "json", "--episodes", "20", "-q"]);
    std::fs::write(&report, full.stdout).unwrap();
    let scenario = PathBuf::from(UNSWEPT);
    let absent = dir.path().join("absent.json");
    assert_refused(
        &merge(UNSWEPT, &[&report], &[]),
        "rlgrid::merge::not_a_part",
        &["no `format` field"],
    );
    assert_refused(
        &merge(UNSWEPT, &[&scenario], &[]),
        "rlgrid::merge::not_a_part",
        &["not JSON"],
    );
    assert_refused(
        &merge(UNSWEPT, &[&absent], &[]),
        "rlgrid::merge::unreadable",
        &["absent.json"],
    );
    let usage = rlscript(&["merge", UNSWEPT]);
    assert_eq!(usage.code, Some(2), "a merge needs a part");
}

#[test]
fn run_partition_refuses_a_bad_share_and_the_whole_run_outputs() {
    for share in ["0/3", "4/3", "1/0", "x"] {
        let out = rlscript(&["run", UNSWEPT, "--partition", share]);
        assert_eq!(out.code, Some(2), "{share}");
        assert!(out.stderr.contains("is not a partition"), "{}", out.stderr);
    }
    for flag in [
        &["--format", "text"][..],
        &["--curve-csv", "curves.csv"],
        &["--plot", "plots"],
        // The width of the text report, which only `merge` writes.
        &["--width", "100"],
    ] {
        let mut args = vec!["run", UNSWEPT, "--partition", "1/2"];
        args.extend_from_slice(flag);
        let out = rlscript(&args);
        assert_eq!(out.code, Some(2), "{flag:?}");
        assert!(out.stdout.is_empty());
        assert!(out.stderr.contains("`rlscript merge"), "{}", out.stderr);
        assert!(
            out.stderr.contains(&format!("`{}", flag[0])),
            "{}",
            out.stderr
        );
    }
}

#[test]
fn merge_takes_the_report_flags_of_run_and_its_quiet() {
    let dir = tempfile::tempdir().unwrap();
    let written = parts(dir.path(), UNSWEPT, 2, &["--episodes", "50"]);
    let given: Vec<&PathBuf> = written.iter().collect();
    let single = rlscript(&["run", UNSWEPT, "--episodes", "50", "--width", "200", "-q"]);
    for quiet in ["--quiet", "-q"] {
        let merged = merge(UNSWEPT, &given, &["--width", "200", quiet]);
        assert_eq!(merged.code, single.code, "{quiet}: {}", merged.stderr);
        assert_eq!(merged.stderr, single.stderr);
        assert_eq!(merged.stdout, single.stdout, "{quiet}");
    }
    // The width reaches the merged report as it does the single run's: two learners side
    // by side at 200 columns, one after the other at 60.
    let narrow = merge(UNSWEPT, &given, &["--width", "60"]);
    assert_eq!(narrow.code, single.code, "{}", narrow.stderr);
    assert_ne!(narrow.stdout, single.stdout);
    let single_narrow = rlscript(&["run", UNSWEPT, "--episodes", "50", "--width", "60", "-q"]);
    assert_eq!(narrow.stdout, single_narrow.stdout);
}

/// A corridor where exploring takes more steps than the checker's lower bound: a small
/// `--max-steps` passes the check and still stops the second learner.
const CORRIDOR: &str = "grid {\n  S........G\n}\ntiles {\n  S start\n  . floor\n  G goal reward 1\n}\n\
    discount 0.9\nlearner first {\n  algorithm q-learning\n  exploration epsilon-greedy 0.5\n  \
    episodes 20\n}\nlearner second {\n  algorithm sarsa\n  exploration epsilon-greedy 0.5\n  \
    episodes 20\n}\n";

#[test]
fn a_merge_the_step_budget_would_change_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("corridor.rlgrid");
    std::fs::write(&file, CORRIDOR).unwrap();
    let file = file.to_str().unwrap();
    let budget = ["--max-steps", "1000"];
    let single = rlscript(&["--max-steps", "1000", "run", file, "-q"]);
    assert!(
        single.stderr.contains("rlgrid::run::work_budget"),
        "the second learner runs out in the single run: {}",
        single.stderr
    );
    let written: Vec<PathBuf> = (1..=2)
        .map(|k| {
            let share = format!("{k}/2");
            let mut args = budget.to_vec();
            args.extend(["run", file, "--partition", &share, "-q"]);
            let out = rlscript(&args);
            assert_eq!(out.code, Some(0), "{}", out.stderr);
            let path = dir.path().join(format!("{k}.json"));
            std::fs::write(&path, out.stdout).unwrap();
            path
        })
        .collect();
    let out = merge(file, &[&written[0], &written[1]], &[]);
    assert_refused(
        &out,
        "rlgrid::merge::step_budget",
        &[
            "learner `second`",
            "had 1000 steps",
            "unpartitioned",
            "--max-steps",
        ],
    );
    // One part is the whole run: its warning comes out as the single run's.
    let mut args = budget.to_vec();
    args.extend(["run", file, "--partition", "1/1", "-q"]);
    let whole = rlscript(&args);
    let path = dir.path().join("whole.json");
    std::fs::write(&path, whole.stdout).unwrap();
    let merged = merge(file, &[&path], &[]);
    assert_eq!(merged.code, single.code);
    assert_eq!(merged.stderr, single.stderr);
    assert_eq!(merged.stdout, single.stdout);
}
