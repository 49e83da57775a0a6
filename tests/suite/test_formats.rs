//! `rlscript test --format junit` parsed back as XML and checked against the text output,
//! and `rlscript test --partition K/N` splitting the files into disjoint shares.

use std::collections::BTreeMap;
use std::path::Path;

use super::test_command::{rlscript, run, scratch, text};

/// The text and the JUnit output of one run over `paths`, with their exit codes.
fn text_and_junit(dir: &Path, paths: &[&str]) -> ((Option<i32>, String), (Option<i32>, String)) {
    let t = run(rlscript().current_dir(dir).arg("test").args(paths));
    let j = run(rlscript()
        .current_dir(dir)
        .args(["test", "--format", "junit"])
        .args(paths));
    (
        (t.status.code(), text(&t.stdout)),
        (j.status.code(), text(&j.stdout)),
    )
}

fn count(node: roxmltree::Node<'_, '_>, name: &str) -> usize {
    node.attribute(name)
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("`{name}` on <{}>", node.tag_name().name()))
}

fn fixtures() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The layout nextest and pytest write: `testsuites` > `testsuite` per file > `testcase`
/// per expectation, counts that add up, and the same verdicts as the text output.
#[test]
fn junit_has_one_testcase_per_expectation_and_the_text_counts() {
    let paths = [
        "tests/fixtures/pass",
        "tests/fixtures/fail_policy.rlgrid",
        "tests/fixtures/fail_stale_snapshot.rlgrid",
        "tests/fixtures/invalid",
    ];
    let ((text_code, text_out), (code, xml)) = text_and_junit(fixtures(), &paths);
    assert_eq!(code, Some(2));
    assert_eq!(code, text_code);
    assert!(xml.starts_with("<?xml"), "stdout is the XML alone:\n{xml}");
    let doc = roxmltree::Document::parse(&xml).expect("well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "testsuites");
    assert_eq!(root.attribute("name"), Some("rlscript"));

    // What the text output says, per file: (passed, failed) and the files that did not load.
    let mut expected: BTreeMap<String, (usize, usize)> = BTreeMap::new();
    let mut invalid = Vec::new();
    for line in text_out.lines() {
        let Some((verdict, rest)) = line.split_once(' ') else {
            continue;
        };
        if verdict != "PASS" && verdict != "FAIL" {
            continue;
        }
        if let Some(file) = rest.strip_suffix(": the file cannot be loaded") {
            invalid.push(file.to_owned());
            continue;
        }
        let file = rest.split(':').next().expect("file").to_owned();
        let entry = expected.entry(file).or_default();
        if verdict == "PASS" {
            entry.0 += 1;
        } else {
            entry.1 += 1;
        }
    }
    assert!(expected.len() >= 3 && invalid.len() == 1, "{text_out}");

    let suites: Vec<_> = root
        .children()
        .filter(roxmltree::Node::is_element)
        .collect();
    assert_eq!(suites.len(), expected.len() + invalid.len());
    let (mut tests, mut failures, mut errors) = (0, 0, 0);
    for suite in &suites {
        assert_eq!(suite.tag_name().name(), "testsuite");
        let file = suite.attribute("name").expect("name");
        let cases: Vec<_> = suite
            .children()
            .filter(roxmltree::Node::is_element)
            .collect();
        assert_eq!(count(*suite, "tests"), cases.len());
        let failed = cases
            .iter()
            .filter(|c| c.children().any(|n| n.has_tag_name("failure")))
            .count();
        let errored = cases
            .iter()
            .filter(|c| c.children().any(|n| n.has_tag_name("error")))
            .count();
        assert_eq!(count(*suite, "failures"), failed);
        assert_eq!(count(*suite, "errors"), errored);
        assert_eq!(count(*suite, "skipped"), 0);
        for case in &cases {
            assert_eq!(case.tag_name().name(), "testcase");
            assert_eq!(case.attribute("classname"), Some(file));
        }
        if invalid.iter().any(|f| f == file) {
            assert_eq!((cases.len(), errored), (1, 1), "{file}");
            let error = cases[0].first_element_child().expect("error");
            assert_eq!(error.attribute("type"), Some("invalid file"));
            assert!(
                error.text().unwrap_or("").contains("rlgrid::check::"),
                "{file}: the error carries the diagnostics"
            );
        } else {
            assert_eq!(
                expected.get(file).copied(),
                Some((cases.len() - failed, failed)),
                "{file}"
            );
            for case in &cases {
                let name = case.attribute("name").expect("name");
                assert!(
                    name.starts_with("line ") && name.contains(": expect "),
                    "{name}"
                );
                if let Some(f) = case.first_element_child() {
                    assert_eq!(f.attribute("type"), Some("rlgrid::expect::failed"));
                    let body = f.text().unwrap_or("");
                    assert!(body.contains("this expectation does not hold"), "{body}");
                    assert!(!body.contains('\u{1b}'), "no colour: {body}");
                    assert!(!f.attribute("message").unwrap_or("").is_empty());
                }
            }
        }
        tests += cases.len();
        failures += failed;
        errors += errored;
    }
    assert_eq!(count(root, "tests"), tests);
    assert_eq!(count(root, "failures"), failures);
    assert_eq!(count(root, "errors"), errors);
    assert_eq!(count(root, "skipped"), 0);
    // The text closing line counts an invalid file as a failure.
    let closing = format!(
        "{} passed, {} failed",
        tests - failures - errors,
        failures + errors
    );
    assert_eq!(
        text_out.lines().last(),
        Some(closing.as_str()),
        "{text_out}"
    );
}

/// `<`, `&` and quotes in a file name, a statement and a diagnostic survive a round trip.
#[test]
fn junit_escapes_what_a_statement_may_hold() {
    let dir = scratch("junit-escape");
    std::fs::write(
        dir.join("quotes & <angles>.rlgrid"),
        "scenario \"a & b <c> 'd'\"\ngrid {\n  S.G\n}\n\
         tiles {\n  S start\n  . floor\n  \"<\" wall\n  \"&\" wall\n  G goal reward 1\n}\n\
         actions left right\ndynamics deterministic\ndiscount 0.9\n\
         expect optimal value at (0, 0) < 0.5\n\
         expect optimal path avoids \"<\"\n\
         expect optimal path avoids \"&\"\n",
    )
    .expect("write");
    let out = run(rlscript()
        .current_dir(&dir)
        .args(["test", "--format", "junit", "."]));
    let xml = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{xml}{}", text(&out.stderr));
    let doc = roxmltree::Document::parse(&xml).expect("well-formed XML");
    let suite = doc
        .descendants()
        .find(|n| n.has_tag_name("testsuite"))
        .expect("suite");
    assert_eq!(suite.attribute("name"), Some("quotes & <angles>.rlgrid"));
    let cases: Vec<_> = suite
        .children()
        .filter(|n| n.has_tag_name("testcase"))
        .collect();
    let names: Vec<&str> = cases.iter().filter_map(|c| c.attribute("name")).collect();
    assert_eq!(
        names,
        [
            "line 15: expect optimal value at (0, 0) < 0.5",
            "line 16: expect optimal path avoids \"<\"",
            "line 17: expect optimal path avoids \"&\"",
        ]
    );
    let failure = cases[0].first_element_child().expect("a failure");
    assert!(
        failure
            .text()
            .unwrap_or("")
            .contains("expect optimal value at (0, 0) < 0.5"),
        "{xml}"
    );
    assert!(
        failure
            .attribute("message")
            .unwrap_or("")
            .contains("expected `value at (0, 0) < "),
        "{xml}"
    );
}

/// The files of every partition of `count`, in the order they ran, for text and JSON.
fn partitions(dir: &Path, count: usize) -> Vec<(Vec<String>, Vec<serde_json::Value>)> {
    (1..=count)
        .map(|k| {
            let share = format!("{k}/{count}");
            let t = run(rlscript()
                .current_dir(dir)
                .args(["test", "--partition", &share, "."]));
            assert_eq!(t.status.code(), Some(0), "{}", text(&t.stderr));
            let mut files: Vec<String> = text(&t.stdout)
                .lines()
                .filter_map(|l| l.strip_prefix("PASS "))
                .map(|l| l.split(':').next().expect("file").to_owned())
                .collect();
            files.dedup();
            let j = run(rlscript().current_dir(dir).args([
                "test",
                "--format",
                "json",
                "--partition",
                &format!("count:{share}"),
                ".",
            ]));
            (files, json_files(&j.stdout))
        })
        .collect()
}

fn json_files(stdout: &[u8]) -> Vec<serde_json::Value> {
    let v: serde_json::Value = serde_json::from_slice(stdout).expect("JSON");
    v["files"].as_array().expect("files").clone()
}

#[test]
fn partitions_are_disjoint_and_cover_every_file() {
    let dir = scratch("partition");
    let names = [
        "a.rlgrid",
        "b.rlgrid",
        "c.rlgrid",
        "d.rlgrid",
        "sub/e.rlgrid",
    ];
    std::fs::create_dir_all(dir.join("sub")).expect("dir");
    for name in names {
        std::fs::write(
            dir.join(name),
            "grid {\n  S.G\n}\ntiles {\n  S start\n  . floor\n  G goal reward 1\n}\n\
             actions left right\ndynamics deterministic\ndiscount 0.9\n\
             expect optimal path reaches goal\n",
        )
        .expect("write");
    }
    let parts = partitions(&dir, 3);
    // Text: disjoint, and together every file once, each partition a deterministic share.
    let mut all: Vec<String> = parts.iter().flat_map(|(t, _)| t.clone()).collect();
    all.sort();
    assert_eq!(all, names);
    assert_eq!(parts[0].0, ["a.rlgrid", "d.rlgrid"]);
    assert_eq!(parts[1].0, ["b.rlgrid", "sub/e.rlgrid"]);
    assert_eq!(parts[2].0, ["c.rlgrid"]);
    // JSON: the partitions' `files`, concatenated and sorted, are the whole run's.
    let key = |v: &serde_json::Value| v["file"].as_str().expect("file").to_owned();
    let mut joined: Vec<serde_json::Value> = parts.into_iter().flat_map(|(_, j)| j).collect();
    joined.sort_by_key(key);
    let whole = run(rlscript()
        .current_dir(&dir)
        .args(["test", "--format", "json", "."]));
    assert_eq!(joined, json_files(&whole.stdout));
    // One partition of one is the whole run.
    assert_eq!(partitions(&dir, 1)[0].0, names);
}

#[test]
fn a_partition_out_of_range_is_a_usage_error() {
    for bad in ["0/3", "4/3", "1/0", "3", "hash:1/2"] {
        let out = run(rlscript().args(["test", "--partition", bad, "tests/fixtures/pass"]));
        assert_eq!(out.status.code(), Some(2), "{bad}");
        assert!(
            text(&out.stderr).contains("is not a partition"),
            "{bad}: {}",
            text(&out.stderr)
        );
    }
}
