//! `rlscript fmt` and `rlscript::internal::format::format`: the meaning of every corpus file and
//! shipped scenario is the same before and after (the compiled model, the checked scenario
//! with its learners and expectations, the diagnostics), formatting is idempotent (over the
//! same files and generated ones), and `fmt --check` / `fmt` as a user runs them.

use std::path::{Path, PathBuf};

use insta_cmd::{assert_cmd_snapshot, get_cargo_bin};
use proptest::prelude::*;
use rlscript::internal::scenario::Scenario;
use rlscript::{Limits, LoadError, Loaded};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The corpus and the shipped scenarios, by path relative to the crate.
fn files() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for dir in ["tests/corpus", "scenarios"] {
        for entry in std::fs::read_dir(root().join(dir)).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "rlgrid") {
                files.push(path);
            }
        }
    }
    files.sort();
    assert!(files.len() > 100, "the corpus is missing");
    files
}

/// The checked scenario without where things were written: what the file means.
fn meaning(scenario: &Scenario) -> Scenario {
    let mut s = scenario.clone();
    s.spans = rlscript::internal::scenario::SourceSpans::default();
    for learner in &mut s.learners {
        learner.name_span = rlscript::internal::ast::Span::default();
    }
    for e in &mut s.expectations {
        e.span = rlscript::internal::ast::Span::default();
        e.text.clear();
        use rlscript::internal::scenario::Claim;
        if let Claim::Policy { body_span, .. }
        | Claim::Values { body_span, .. }
        | Claim::PathSnapshot { body_span, .. }
        | Claim::Metrics { body_span, .. } = &mut e.claim
        {
            *body_span = rlscript::internal::ast::Span::default();
        }
    }
    s
}

/// The codes of a load's diagnostics, but for mixed line ends, which formatting removes.
fn codes(result: &Result<Loaded, LoadError>) -> Vec<&'static str> {
    let items = match result {
        Ok(loaded) => &loaded.warnings.items,
        Err(LoadError::Invalid(d)) => &d.items,
        Err(e) => panic!("{e}"),
    };
    items
        .iter()
        .map(|d| d.code)
        .filter(|c| *c != "rlgrid::syntax::mixed_line_endings")
        .collect()
}

/// Formatting `source` keeps its meaning and is idempotent; whether it was formatted.
fn assert_same_meaning(name: &str, source: &str) -> bool {
    let Ok(formatted) = rlscript::internal::format::format(source) else {
        return false;
    };
    assert_eq!(
        rlscript::internal::format::format(&formatted).as_deref(),
        Ok(formatted.as_str()),
        "{name}: formatting twice changes the text"
    );
    let before = rlscript::load_str(source, name, Limits::default());
    let after = rlscript::load_str(&formatted, name, Limits::default());
    assert_eq!(codes(&before), codes(&after), "{name}: other diagnostics");
    if let (Ok(before), Ok(after)) = (&before, &after) {
        assert_eq!(before.mdp, after.mdp, "{name}: another model");
        assert_eq!(
            meaning(&before.scenario),
            meaning(&after.scenario),
            "{name}: another scenario"
        );
        assert_eq!(
            rlscript::internal::render::export::export_json(&before.scenario, &before.mdp),
            rlscript::internal::render::export::export_json(&after.scenario, &after.mdp),
        );
    }
    true
}

#[test]
fn formatting_keeps_the_meaning_of_the_corpus_and_the_scenarios() {
    let mut formatted = 0;
    let mut valid = 0;
    for path in files() {
        let name = path.strip_prefix(root()).unwrap().display().to_string();
        // One corpus file is not UTF-8: it cannot be formatted.
        let Ok(source) = std::fs::read_to_string(&path) else {
            continue;
        };
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let done = assert_same_meaning(&name, &source);
        if !stem.starts_with("err_") {
            assert!(done, "{name} does not format");
            valid += 1;
        }
        formatted += usize::from(done);
    }
    // Every valid file, and the invalid ones whose errors are not syntax errors.
    assert!(valid > 60, "{valid}");
    assert!(
        formatted > valid + 40,
        "{formatted} formatted, {valid} valid"
    );
}

#[test]
fn the_shipped_scenarios_are_formatted() {
    for path in files()
        .iter()
        .filter(|p| p.starts_with(root().join("scenarios")))
    {
        let source = std::fs::read_to_string(path).unwrap();
        assert_eq!(
            rlscript::internal::format::format(&source).as_deref(),
            Ok(source.as_str()),
            "{}: run `rlscript fmt scenarios/`",
            path.display()
        );
    }
}

/// A statement or block with random blanks where the grammar allows them.
fn piece() -> impl Strategy<Value = String> {
    let blank = || prop_oneof![Just(" "), Just("  "), Just("\t"), Just(" \t ")];
    let cell = (blank(), blank()).prop_map(|(a, b)| format!("({a}0,{b}0 )"));
    prop_oneof![
        blank().prop_map(|b| format!("scenario{b}\"a  b\"")),
        (blank(), blank()).prop_map(|(a, b)| format!("step{a}reward{b}-1   # c")),
        (blank(), blank()).prop_map(|(a, b)| format!("sweep{a}windows last{b}10{a}first 5  # w")),
        (blank(), blank()).prop_map(|(a, b)| format!("{a}grid {{\n{b}S .{a}.\n . {b}G .\n}}")),
        Just("grid {\n  S.G\n\n}".to_owned()),
        (blank(), blank()).prop_map(|(a, b)| format!(
            "tiles {{{a}# legend\n{b}S start\n. floor{a}\n\n  G{b}goal reward{a}normal( 1 ,{b}2)\n   \"#\" wall\n}}"
        )),
        (cell.clone(), blank()).prop_map(|(c, b)| format!("start {{\n{b}{c}{b}1\n}}")),
        (blank(), blank()).prop_map(|(a, b)| format!(
            "learner q {{\n{a}episodes{b}10\n   # a comment\n{b}exploration epsilon-greedy{a}linear 1 to 0.1 over 5 episodes\n}}"
        )),
        (cell, blank()).prop_map(|(c, b)| format!("expect optimal value at{b}{c} =={b}-2 within 0.1")),
        blank().prop_map(|b| format!("expect q mean return over episodes 1{b}..{b}5 > -9")),
        blank().prop_map(|b| format!("expect optimal policy {{{b}\n{b}> > G\n}}{b}# art")),
        Just(String::new()),
        Just("# a comment".to_owned()),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Generated files, valid or not: formatting is idempotent and keeps their meaning.
    #[test]
    fn formatting_is_idempotent(pieces in prop::collection::vec(piece(), 1..12), crlf in any::<bool>()) {
        let mut source = pieces.join("\n");
        if crlf {
            source = source.replace('\n', "\r\n");
        }
        assert_same_meaning("generated.rlgrid", &source);
    }
}

fn fmt_command() -> std::process::Command {
    let mut cmd = std::process::Command::new(get_cargo_bin("rlscript"));
    cmd.env("NO_COLOR", "1");
    cmd
}

/// A copy of a file in a temporary directory, to format.
fn scratch(text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("messy.rlgrid");
    std::fs::write(&path, text).unwrap();
    (dir, path)
}

const MESSY: &str = "scenario   \"messy\"\ngrid {\n S . G\n}\ntiles {\nS start\n. floor\n G goal reward 1\n}\nexpect optimal value at (0,0)==  1\n";

#[test]
fn fmt_check_prints_a_diff_and_exits_1_without_writing() {
    let (dir, path) = scratch(MESSY);
    assert_cmd_snapshot!(fmt_command().current_dir(dir.path()).args([
        "fmt",
        "--check",
        "messy.rlgrid"
    ]));
    assert_eq!(std::fs::read_to_string(&path).unwrap(), MESSY);
}

#[test]
fn fmt_rewrites_the_file_then_check_is_clean() {
    let (dir, path) = scratch(MESSY);
    let status = fmt_command()
        .current_dir(dir.path())
        .args(["fmt", "."])
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(0));
    let formatted = std::fs::read_to_string(&path).unwrap();
    assert_eq!(
        formatted,
        rlscript::internal::format::format(MESSY).unwrap()
    );
    assert_ne!(formatted, MESSY);
    let check = fmt_command()
        .current_dir(dir.path())
        .args(["fmt", "--check", "messy.rlgrid"])
        .output()
        .unwrap();
    assert_eq!(check.status.code(), Some(0));
    assert!(check.stdout.is_empty());
}

#[test]
fn fmt_refuses_a_file_with_syntax_errors_and_leaves_it() {
    let bad = "scenario \"x\"\ngird {\n}\n";
    let (dir, path) = scratch(bad);
    assert_cmd_snapshot!(
        fmt_command()
            .current_dir(dir.path())
            .args(["fmt", "messy.rlgrid"])
    );
    assert_eq!(std::fs::read_to_string(&path).unwrap(), bad);
}

#[cfg(unix)]
#[test]
fn fmt_writes_through_a_symlink_to_its_target() {
    let (dir, path) = scratch(MESSY);
    let link = dir.path().join("link.rlgrid");
    std::os::unix::fs::symlink(&path, &link).unwrap();
    let status = fmt_command()
        .current_dir(dir.path())
        .args(["fmt", "link.rlgrid"])
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(0));
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        rlscript::internal::format::format(MESSY).unwrap()
    );
}

#[test]
fn fmt_of_stdin_writes_stdout() {
    use std::io::Write as _;
    let mut child = fmt_command()
        .args(["fmt", "-"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(MESSY.as_bytes())
        .unwrap();
    let output = child.wait_with_output().unwrap();
    assert_eq!(output.status.code(), Some(0));
    assert_eq!(
        String::from_utf8(output.stdout).unwrap(),
        rlscript::internal::format::format(MESSY).unwrap()
    );
}

#[test]
fn fmt_of_a_directory_formats_the_valid_files_and_exits_2_for_the_invalid_one() {
    let (dir, path) = scratch(MESSY);
    let bad = dir.path().join("bad.rlgrid");
    std::fs::write(&bad, "gird {\n}\n").unwrap();
    let output = fmt_command()
        .current_dir(dir.path())
        .args(["fmt", "."])
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8(output.stderr).unwrap();
    assert!(stderr.contains("bad.rlgrid:1:1"), "{stderr}");
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        rlscript::internal::format::format(MESSY).unwrap()
    );
    assert_eq!(std::fs::read_to_string(&bad).unwrap(), "gird {\n}\n");
    let empty = tempfile::tempdir().unwrap();
    let none = fmt_command()
        .current_dir(empty.path())
        .args(["fmt", "--check"])
        .output()
        .unwrap();
    assert_eq!(none.status.code(), Some(2));
    assert_eq!(
        String::from_utf8(none.stderr).unwrap(),
        "error: no `.rlgrid` file under `.`\n"
    );
}

#[test]
fn values_and_metrics_bodies_keep_their_inner_spacing_and_path_bodies_are_aligned() {
    let source = "grid {\n  S.G\n}\ntiles {\n  S start\n  . floor\n  G goal\n}\n\
                  expect optimal values snapshot {\n      0.81  1.0000 G\n}\n\
                  expect optimal metrics snapshot {\n success probability   1.0 ± 0.1\n}\n\
                  expect optimal path snapshot {\n  >    > G\n}\n";
    let formatted = rlscript::internal::format::format(source).expect("formats");
    assert!(
        formatted.contains("values snapshot {\n  0.81  1.0000 G\n}"),
        "{formatted}"
    );
    assert!(
        formatted.contains("metrics snapshot {\n  success probability   1.0 ± 0.1\n}"),
        "{formatted}"
    );
    assert!(
        formatted.contains("path snapshot {\n  > > G\n}"),
        "{formatted}"
    );
    assert_same_meaning("snapshots.rlgrid", source);
}
