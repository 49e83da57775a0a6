//! `check --format json` and the diagnostics in `test --format json`: the diagnostics as
//! data, with byte spans, lines and columns (scalar values and UTF-16 units), bounded.

use std::process::Command;

use insta_cmd::get_cargo_bin;
use serde_json::Value;

/// Two errors and a warning; an emoji (1 scalar value, 2 UTF-16 units) comes before the
/// first error on its line.
const EMOJI: &str = "tests/cli/emoji_errors.rlgrid";

/// The parsed stdout and the stderr of `rlscript ARGS`, which must exit with `code`.
fn json_and_stderr(args: &[&str], code: i32) -> (Value, String) {
    let out = Command::new(get_cargo_bin("rlscript"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(code), "{stdout}{stderr}");
    assert_eq!(stdout.lines().count(), 1, "one line of JSON: {stdout}");
    (serde_json::from_str(&stdout).unwrap(), stderr)
}

fn codes(file: &Value) -> Vec<(&str, &str)> {
    file["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| (d["severity"].as_str().unwrap(), d["code"].as_str().unwrap()))
        .collect()
}

#[test]
fn check_json_gives_every_diagnostic_with_lines_and_both_columns() {
    let (json, stderr) = json_and_stderr(&["check", "--format", "json", EMOJI], 2);
    assert_eq!(stderr, "", "nothing on stderr in JSON mode");
    let file = &json["files"][0];
    assert_eq!(file["valid"], false);
    assert_eq!(
        codes(file),
        [
            ("warning", "rlgrid::syntax::mixed_line_endings"),
            ("error", "rlgrid::syntax::expected"),
            ("error", "rlgrid::check::out_of_range"),
        ]
    );
    // `description "🧊 ice" discont`: `discont` is byte column 24, scalar column 21 and
    // UTF-16 column 22 of line 10.
    let label = &file["diagnostics"][1]["labels"][0];
    assert_eq!(label["start"]["line"], 10);
    assert_eq!(label["start"]["column"], 21);
    assert_eq!(label["start"]["column_utf16"], 22);
    assert_eq!(label["end"]["column"], 28);
    let source = std::fs::read_to_string(EMOJI).unwrap();
    let (start, end) = (
        label["span"]["start"].as_u64().unwrap() as usize,
        label["span"]["end"].as_u64().unwrap() as usize,
    );
    assert_eq!(&source[start..end], "discont");
    // The warning's second label, where the first line ending was, is a related one.
    let related = &file["diagnostics"][0]["labels"][1];
    assert_eq!(related["primary"], false);
    assert_eq!(related["start"]["line"], 1);
    insta::assert_json_snapshot!(json);
}

#[test]
fn check_json_of_a_valid_file_lists_its_warnings_and_exits_0() {
    let (json, stderr) = json_and_stderr(
        &[
            "check",
            "--format",
            "json",
            "tests/corpus/warn_unreachable_goal.rlgrid",
            "tests/cli/tiny.rlgrid",
        ],
        0,
    );
    assert_eq!(stderr, "");
    assert_eq!(json["schema"], 1);
    let files = json["files"].as_array().unwrap();
    assert_eq!(files.len(), 2);
    assert!(files.iter().all(|f| f["valid"] == true));
    let warnings = codes(&files[0]);
    assert!(!warnings.is_empty());
    assert!(warnings.iter().all(|(severity, _)| *severity == "warning"));
    assert_eq!(files[1]["diagnostics"], serde_json::json!([]));
}

#[test]
fn check_json_of_a_missing_file_is_an_io_diagnostic() {
    let (json, stderr) = json_and_stderr(
        &[
            "check",
            "--format",
            "json",
            "tests/cli/tiny.rlgrid",
            "tests/cli/no_such_file.rlgrid",
        ],
        2,
    );
    assert_eq!(stderr, "");
    assert_eq!(json["files"][0]["valid"], true);
    let missing = &json["files"][1];
    assert_eq!(missing["valid"], false);
    assert_eq!(codes(missing), [("error", "rlgrid::io::unreadable")]);
    assert_eq!(
        missing["diagnostics"][0]["message"],
        "cannot read `tests/cli/no_such_file.rlgrid`: no such file"
    );
    assert_eq!(missing["diagnostics"][0]["labels"], serde_json::json!([]));
}

#[test]
fn check_json_of_twenty_thousand_errors_is_bounded() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("diagjson-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("many.rlgrid");
    let source = format!("scenario \"many\"\n{}", "bogus 1\n".repeat(20_000));
    std::fs::write(&path, source).unwrap();
    let out = Command::new(get_cargo_bin("rlscript"))
        .args(["check", "--format", "json", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stderr.is_empty());
    // 50 diagnostics of a few hundred bytes each, whatever the count in the file.
    assert!(out.stdout.len() < 100_000, "{} bytes", out.stdout.len());
    let json: Value = serde_json::from_slice(&out.stdout).unwrap();
    let file = &json["files"][0];
    let shown = file["diagnostics"].as_array().unwrap().len();
    assert_eq!(shown, 50);
    let not_shown = file["not_shown"].as_u64().unwrap();
    // One per unknown statement, and possibly one that the file has no grid.
    assert!((19_950..=19_951).contains(&not_shown), "{not_shown}");
}

#[test]
fn test_json_of_an_invalid_file_has_its_diagnostics() {
    let (json, _) = json_and_stderr(
        &["test", "--format", "json", EMOJI, "tests/cli/tiny.rlgrid"],
        2,
    );
    let invalid = &json["files"][0];
    assert_eq!(invalid["loaded"], false);
    assert_eq!(invalid["failed"], 1);
    assert_eq!(invalid["not_shown"], 0);
    let (check, _) = json_and_stderr(&["check", "--format", "json", EMOJI], 2);
    assert_eq!(invalid["diagnostics"], check["files"][0]["diagnostics"]);
    let ran = &json["files"][1];
    assert_eq!(ran["loaded"], true);
    assert!(
        ran.get("diagnostics").is_none(),
        "only an invalid file has them"
    );
}

#[test]
fn test_json_of_a_path_without_scenarios_is_an_io_diagnostic() {
    let (json, _) = json_and_stderr(&["test", "--format", "json", "tests/cli/no_such_dir"], 2);
    let file = &json["files"][0];
    assert_eq!(file["loaded"], false);
    assert_eq!(codes(file), [("error", "rlgrid::io::unreadable")]);
}
