//! The map-change workflow of `rlscript test`: pin a policy snapshot, change the map,
//! see the snapshot fail beside the optimal policy, `--update`, and pass again.

use std::path::Path;

use super::test_command::{rlscript, run, scratch, text};

/// FrozenLake 4x4 with the optimal policy pinned; `{row2}` is the third row of the grid.
fn lake(row2: &str, body: &str) -> String {
    format!(
        "scenario \"lake\"\ngrid {{\n  S F F F\n  F H F H\n  {row2}\n  H F F G\n}}\n\
         legend frozen-lake\nactions left down right up\ndiscount 0.9\n\
         expect optimal policy snapshot {{{body}}}\n"
    )
}

const PINNED: &str = "\n  v > v <\n  v H v H\n  > v v H\n  H > > G\n";
const REPINNED: &str = "\n  > > v <\n  ^ H v H\n  ^ H v v\n  H > > G\n";

fn test(dir: &Path, update: bool) -> (Option<i32>, String, String) {
    let mut cmd = rlscript();
    cmd.current_dir(dir).arg("test");
    if update {
        cmd.arg("--update");
    }
    let out = run(cmd.arg("lake.rlgrid"));
    (out.status.code(), text(&out.stdout), text(&out.stderr))
}

#[test]
fn a_map_change_fails_the_snapshot_and_update_rewrites_it() {
    let dir = scratch("map-change");
    let file = dir.join("lake.rlgrid");
    std::fs::write(&file, lake("F F F H", " ")).expect("write");
    // Pin.
    assert_eq!(test(&dir, true).0, Some(0));
    assert_eq!(
        std::fs::read_to_string(&file).expect("read"),
        lake("F F F H", PINNED)
    );
    // Change the map: a hole where the snapshot has `v`, a floor where it has `H`.
    std::fs::write(&file, lake("F H F F", PINNED)).expect("write");
    let (code, stdout, stderr) = test(&dir, false);
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    assert!(stdout.contains("FAIL lake.rlgrid:11:"), "{stdout}");
    assert!(
        stderr.contains("the snapshot no longer fits the map"),
        "{stderr}"
    );
    assert!(
        stderr.contains("`v` at (2, 1) is not an action on a hole"),
        "{stderr}"
    );
    assert!(stderr.contains("snapshot | optimal"), "{stderr}");
    // Update rewrites the body with the new optimum, which then passes.
    let (code, stdout, stderr) = test(&dir, true);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    assert!(stdout.contains("updated lake.rlgrid:11:"), "{stdout}");
    assert_eq!(
        std::fs::read_to_string(&file).expect("read"),
        lake("F H F F", REPINNED)
    );
    assert_eq!(test(&dir, false).0, Some(0));
}

#[test]
fn a_snapshot_of_the_wrong_size_fails_and_update_rewrites_it() {
    let dir = scratch("wrong-size");
    let file = dir.join("lake.rlgrid");
    let short = "\n  > > v <\n  ^ H v H\n  H > > G\n";
    std::fs::write(&file, lake("F H F F", short)).expect("write");
    let (code, stdout, stderr) = test(&dir, false);
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    assert!(
        stderr.contains("the snapshot has 3 rows, the grid 4"),
        "{stderr}"
    );
    assert_eq!(test(&dir, true).0, Some(0));
    assert_eq!(
        std::fs::read_to_string(&file).expect("read"),
        lake("F H F F", REPINNED)
    );
}

#[test]
fn an_unreadable_cell_in_a_snapshot_is_still_an_invalid_file() {
    let dir = scratch("unreadable");
    let file = dir.join("lake.rlgrid");
    let body = PINNED.replace("> v v H", "> v Q H");
    std::fs::write(&file, lake("F F F H", &body)).expect("write");
    let (code, stdout, stderr) = test(&dir, true);
    assert_eq!(code, Some(2), "{stdout}{stderr}");
    assert!(stderr.contains("`Q` is not an action here"), "{stderr}");
    assert!(stderr.contains("lake.rlgrid:14:7"), "{stderr}");
    assert_eq!(
        std::fs::read_to_string(&file).expect("read"),
        lake("F F F H", &body)
    );
}

/// Several runs: the rewritten body keeps `?` where the runs disagree, and the note.
#[test]
fn a_stale_snapshot_of_several_runs_is_rewritten_with_question_marks() {
    let dir = scratch("many-runs");
    let file = dir.join("lake.rlgrid");
    let source = |row2: &str, body: &str| {
        format!(
            "scenario \"lake\"\ngrid {{\n  S F F F\n  F H F H\n  {row2}\n  H F F G\n}}\n\
             legend frozen-lake\nactions left down right up\ndynamics deterministic\n\
             episode limit 100 steps\ndiscount 0.99\n\
             learner q {{\n  algorithm q-learning\n  \
             exploration epsilon-greedy linear 1 to 0.05 over 1500 episodes\n  \
             step size 0.1\n  episodes 2000\n  runs 4\n  seed 7\n}}\n\
             expect q policy snapshot {{{body}}}\n"
        )
    };
    std::fs::write(&file, source("F F F H", " ")).expect("write");
    assert_eq!(test(&dir, true).0, Some(0));
    let pinned = std::fs::read_to_string(&file).expect("read");
    assert!(pinned.contains('?'), "{pinned}");
    let body = &pinned[pinned.find("snapshot {").expect("snapshot") + "snapshot {".len()..];
    std::fs::write(
        &file,
        source("F H F F", body.trim_end().trim_end_matches('}')),
    )
    .expect("write");
    let (code, stdout, stderr) = test(&dir, false);
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    assert!(stderr.contains("no longer fits the map"), "{stderr}");
    assert_eq!(test(&dir, true).0, Some(0));
    let after = std::fs::read_to_string(&file).expect("read");
    insta::assert_snapshot!(&after[after.find("expect").expect("expect")..]);
    assert_eq!(test(&dir, false).0, Some(0));
}

/// The JSON of a stale snapshot says why it fails, also when no cell can be compared.
#[test]
fn json_says_the_snapshot_no_longer_fits() {
    let out = run(rlscript().args([
        "test",
        "--format",
        "json",
        "tests/fixtures/fail_stale_snapshot.rlgrid",
    ]));
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let expectations = v["files"][0]["expectations"].as_array().expect("array");
    assert_eq!(expectations.len(), 3);
    for e in expectations {
        assert_eq!(e["passed"], false, "{e}");
        let expected = e["expected"].as_str().expect("expected");
        assert!(expected.contains("no longer fits the map: "), "{e}");
        assert_eq!(e["actual"], "the snapshot no longer fits the map", "{e}");
    }
    assert!(
        expectations[1]["expected"]
            .as_str()
            .is_some_and(|s| s.ends_with("the snapshot has 3 rows, the grid 4")),
        "{}",
        expectations[1]
    );
}
