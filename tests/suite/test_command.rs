//! `rlscript test` as a user runs it: exit codes, PASS/FAIL lines, failure diagnostics,
//! and `--update` rewriting policy snapshots in place.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use insta_cmd::{assert_cmd_snapshot, get_cargo_bin};

/// The binary, run from the crate root, without the environment that changes its output.
pub(crate) fn rlscript() -> Command {
    let mut cmd = Command::new(get_cargo_bin("rlscript"));
    cmd.current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("NO_COLOR")
        .env_remove("CI")
        .arg("--color")
        .arg("never");
    cmd
}

pub(crate) fn run(cmd: &mut Command) -> Output {
    cmd.output().expect("the binary runs")
}

pub(crate) fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A fresh directory of its own for a test that writes files.
pub(crate) fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("test-command-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir
}

#[test]
fn passing_directory_exits_0() {
    assert_cmd_snapshot!(rlscript().args(["test", "tests/fixtures/pass"]));
}

#[test]
fn every_fail_fixture_fails_with_exit_1() {
    let mut files: Vec<PathBuf> =
        std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures"))
            .expect("fixtures")
            .map(|e| e.expect("entry").path())
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("fail_") && n.ends_with(".rlgrid"))
            })
            .collect();
    files.sort();
    assert!(files.len() >= 3, "{files:?}");
    for path in files {
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .expect("name")
            .to_owned();
        let rel = format!("tests/fixtures/{stem}.rlgrid");
        let out = run(rlscript().args(["test", &rel]));
        let stdout = text(&out.stdout);
        // The prefix says these must fail: check it before a snapshot could bless a pass.
        assert_eq!(
            out.status.code(),
            Some(1),
            "{rel}\n{stdout}{}",
            text(&out.stderr)
        );
        assert!(
            !stdout.contains("PASS"),
            "{rel}: an expectation passed\n{stdout}"
        );
        insta::assert_snapshot!(
            stem.clone(),
            format!("--- stdout\n{stdout}--- stderr\n{}", text(&out.stderr))
        );
    }
}

#[test]
fn invalid_file_exits_2_and_counts_as_failed() {
    assert_cmd_snapshot!(rlscript().args(["test", "tests/fixtures/invalid"]));
}

#[test]
fn invalid_wins_over_failed() {
    let out = run(rlscript().args([
        "test",
        "tests/fixtures/fail_paths.rlgrid",
        "tests/fixtures/invalid/err_unknown_learner.rlgrid",
    ]));
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stdout).ends_with("0 passed, 5 failed\n"),
        "{}",
        text(&out.stdout)
    );
}

#[test]
fn missing_path_exits_2() {
    let out = run(rlscript().args(["test", "tests/fixtures/no_such.rlgrid"]));
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("cannot read `tests/fixtures/no_such.rlgrid`"));
}

#[test]
fn directory_without_scenarios_exits_2() {
    let dir = scratch("empty");
    let out = run(rlscript().arg("test").arg(&dir));
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("no `.rlgrid` file"),
        "{}",
        text(&out.stderr)
    );
}

/// A scenario with comments, CRLF line endings, non-ASCII text, an indented empty snapshot
/// with a comment on its opening line, a stale snapshot and one that still holds.
const BEFORE: &str = concat!(
    "# Übung: ein Korridor ❄ — comments stay\r\n",
    "scenario \"corridor ❄\"\r\n",
    "description \"Eis, Löcher und ein Ziel\"\r\n",
    "grid {\r\n",
    "  S.G\r\n",
    "}\r\n",
    "tiles {\r\n",
    "  S start   # Start\r\n",
    "  . floor\r\n",
    "  G goal reward 1\r\n",
    "}\r\n",
    "actions up right down left\r\n",
    "dynamics deterministic\r\n",
    "discount 0.9\r\n",
    "\r\n",
    "learner q {\r\n",
    "  algorithm q-learning\r\n",
    "  exploration epsilon-greedy 0.3\r\n",
    "  step size 0.5\r\n",
    "  episodes 40\r\n",
    "  runs 2\r\n",
    "  seed 1\r\n",
    "}\r\n",
    "\r\n",
    "    expect q policy snapshot {   # filled in by --update\r\n",
    "}\r\n",
    "expect optimal policy snapshot {\r\n",
    "  < < G\r\n",
    "}\r\n",
    "expect optimal policy snapshot {\r\n",
    " ? >   G\r\n",
    "}\r\n",
    "# the end: ✓\r\n",
);

const AFTER: &str = concat!(
    "# Übung: ein Korridor ❄ — comments stay\r\n",
    "scenario \"corridor ❄\"\r\n",
    "description \"Eis, Löcher und ein Ziel\"\r\n",
    "grid {\r\n",
    "  S.G\r\n",
    "}\r\n",
    "tiles {\r\n",
    "  S start   # Start\r\n",
    "  . floor\r\n",
    "  G goal reward 1\r\n",
    "}\r\n",
    "actions up right down left\r\n",
    "dynamics deterministic\r\n",
    "discount 0.9\r\n",
    "\r\n",
    "learner q {\r\n",
    "  algorithm q-learning\r\n",
    "  exploration epsilon-greedy 0.3\r\n",
    "  step size 0.5\r\n",
    "  episodes 40\r\n",
    "  runs 2\r\n",
    "  seed 1\r\n",
    "}\r\n",
    "\r\n",
    "    expect q policy snapshot {   # filled in by --update\r\n",
    "      > > G\r\n",
    "    }\r\n",
    "expect optimal policy snapshot {\r\n",
    "  > > G\r\n",
    "}\r\n",
    "expect optimal policy snapshot {\r\n",
    " ? >   G\r\n",
    "}\r\n",
    "# the end: ✓\r\n",
);

#[test]
fn update_rewrites_only_the_snapshot_bodies() {
    let dir = scratch("update");
    let file = dir.join("corridor.rlgrid");
    std::fs::write(&file, BEFORE).expect("write");

    let before = run(rlscript()
        .current_dir(&dir)
        .args(["test", "corridor.rlgrid"]));
    assert_eq!(before.status.code(), Some(1), "{}", text(&before.stderr));

    let mut update = rlscript();
    update
        .current_dir(&dir)
        .args(["test", "--update", "corridor.rlgrid"]);
    let out = run(&mut update);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(std::fs::read_to_string(&file).expect("read"), AFTER);
    insta::assert_snapshot!(text(&out.stdout), @r#"
    updated corridor.rlgrid:25: expect q policy snapshot
    updated corridor.rlgrid:28: expect optimal policy snapshot
    PASS corridor.rlgrid:25: expect q policy snapshot { … }
    PASS corridor.rlgrid:28: expect optimal policy snapshot { … }
    PASS corridor.rlgrid:31: expect optimal policy snapshot { … }
    3 passed, 0 failed
    "#);

    let again = run(rlscript()
        .current_dir(&dir)
        .args(["test", "corridor.rlgrid"]));
    assert_eq!(again.status.code(), Some(0), "{}", text(&again.stdout));

    let twice = run(&mut update);
    assert_eq!(twice.status.code(), Some(0));
    assert!(
        !text(&twice.stdout).contains("updated"),
        "{}",
        text(&twice.stdout)
    );
    assert_eq!(std::fs::read_to_string(&file).expect("read"), AFTER);
    // No temporary file is left behind.
    assert_eq!(std::fs::read_dir(&dir).expect("dir").count(), 1);
}

#[test]
fn update_is_refused_in_ci() {
    let dir = scratch("ci");
    let file = dir.join("corridor.rlgrid");
    std::fs::write(&file, BEFORE).expect("write");
    let out = run(rlscript().current_dir(&dir).env("CI", "1").args([
        "test",
        "--update",
        "corridor.rlgrid",
    ]));
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("`--update` is ignored because `CI` is set"),
        "{}",
        text(&out.stderr)
    );
    assert!(!text(&out.stdout).contains("updated"));
    assert_eq!(std::fs::read(&file).expect("read"), BEFORE.as_bytes());
}

#[test]
fn update_leaves_an_invalid_file_untouched() {
    let dir = scratch("invalid");
    let file = dir.join("broken.rlgrid");
    let broken = BEFORE.replace("discount 0.9", "discont 0.9");
    std::fs::write(&file, &broken).expect("write");
    let out = run(rlscript()
        .current_dir(&dir)
        .args(["test", "--update", "broken.rlgrid"]));
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read(&file).expect("read"), broken.as_bytes());
    assert_eq!(std::fs::read_dir(&dir).expect("dir").count(), 1);
}
