//! Snapshots of policies, values, paths and metrics as a review sees them
//! (`update::snapshot_diffs`: the old body, the new body, the changed cells), and the
//! whole `--update` workflow of each kind against the binary.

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
