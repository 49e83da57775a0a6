//! What the binary writes when the output cannot be written, or the input would make it
//! huge or act on the terminal: write errors, closed pipes, caps on diagnostics, escaped
//! control characters.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use insta_cmd::get_cargo_bin;
use rlscript::internal::diagnostic::Style;
use rlscript::{Limits, LoadError};

fn rlscript() -> Command {
    let mut cmd = Command::new(get_cargo_bin("rlscript"));
    cmd.current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("NO_COLOR")
        .env_remove("CI");
    cmd
}

/// A fresh directory for this test under the target directory.
fn temp_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("output-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A `rows` x `cols` grid from `S` to `G` and nothing else.
fn open_grid(rows: usize, cols: usize) -> String {
    let mut source = String::from("grid {\n");
    for r in 0..rows {
        let mut row = vec!['.'; cols];
        if r == 0 {
            row[0] = 'S';
        }
        if r == rows - 1 {
            row[cols - 1] = 'G';
        }
        source.push_str("  ");
        source.extend(row);
        source.push('\n');
    }
    source.push_str("}\ntiles {\n  . floor\n  S start\n  G goal\n}\nstep reward -1\n");
    source
}

/// The commands whose stdout is checked: (arguments, exit code when all is written).
fn writers(big: &Path) -> Vec<(Vec<String>, i32)> {
    let s = |xs: &[&str]| xs.iter().map(ToString::to_string).collect::<Vec<_>>();
    vec![
        (s(&["run", "tests/cli/tiny.rlgrid", "--format", "json"]), 0),
        (s(&["run", "tests/cli/tiny.rlgrid"]), 0),
        (s(&["export", &big.display().to_string()]), 0),
        (s(&["solve", "scenarios/cliff_walking.rlgrid"]), 0),
        (s(&["show", "scenarios/cliff_walking.rlgrid"]), 0),
        (s(&["test", "tests/cli/tiny.rlgrid"]), 0),
    ]
}

fn big_grid() -> PathBuf {
    let dir = temp_dir("big");
    let path = dir.join("big.rlgrid");
    std::fs::write(&path, open_grid(200, 200)).unwrap();
    path
}

fn stderr_of(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_is_one_line_and_exit_2() {
    let big = big_grid();
    for (args, _) in writers(&big) {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let output = rlscript().args(&args).stdout(full).output().unwrap();
        let stderr = stderr_of(&output);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(
            stderr.starts_with("error: cannot write the output: "),
            "{args:?}: {stderr}"
        );
    }
}

#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    let big = big_grid();
    for (args, code) in writers(&big) {
        let mut child = rlscript()
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // The reader goes away before the first byte is written.
        drop(child.stdout.take());
        let mut stderr = String::new();
        child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut stderr)
            .unwrap();
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(code), "{args:?}: {stderr}");
        assert!(stderr.is_empty(), "{args:?}: {stderr}");
    }
}

#[test]
fn export_of_a_big_grid_into_head_stops_quietly() {
    let big = big_grid();
    let mut child = rlscript()
        .args(["export", &big.display().to_string()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // `head -c 10`: read ten bytes, then close.
    let mut first = [0u8; 10];
    child
        .stdout
        .as_mut()
        .unwrap()
        .read_exact(&mut first)
        .unwrap();
    drop(child.stdout.take());
    let output = child.wait_with_output().unwrap();
    assert_eq!(&first[..1], b"{");
    assert_eq!(output.status.code(), Some(0), "{}", stderr_of(&output));
    assert!(output.stderr.is_empty(), "{}", stderr_of(&output));
}

#[test]
fn a_closed_stderr_does_not_panic() {
    let mut child = rlscript()
        .args(["check", "tests/cli/bad_syntax.rlgrid"])
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    drop(child.stderr.take());
    assert_eq!(child.wait().unwrap().code(), Some(2));
}

/// The rendered diagnostics of a source that must not load.
fn diagnostics_of(source: &str) -> String {
    match rlscript::load_str(source, "big.rlgrid", Limits::default()) {
        Err(LoadError::Invalid(d)) => d.render(Style::Plain),
        Ok(_) => panic!("should not load"),
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn a_million_backslashes_in_a_string_give_a_short_diagnostic() {
    let source = format!("scenario \"{}\n", "\\".repeat(1_000_000));
    let shown = diagnostics_of(&source);
    assert!(
        shown.contains("rlgrid::syntax::unterminated_string"),
        "{shown}"
    );
    assert!(shown.contains("big.rlgrid:1:10"), "{shown}");
    assert!(shown.len() < 4096, "{} bytes:\n{shown}", shown.len());
}

#[test]
fn a_label_past_column_65535_renders() {
    let source = format!("{}x\n", " ".repeat(200_000));
    let shown = diagnostics_of(&source);
    assert!(shown.contains("big.rlgrid:1:200001"), "{shown}");
    assert!(shown.lines().all(|l| l.chars().count() <= 140), "{shown}");
}

#[test]
fn twenty_thousand_repeats_are_reported_once_with_a_count() {
    let dir = temp_dir("repeats");
    let path = dir.join("up.rlgrid");
    std::fs::write(&path, format!("actions {}\n", "up ".repeat(20_000))).unwrap();
    let output = rlscript()
        .args(["check", &path.display().to_string()])
        .output()
        .unwrap();
    let stderr = stderr_of(&output);
    assert_eq!(output.status.code(), Some(2));
    assert!(
        output.stderr.len() < 64 * 1024,
        "{} bytes",
        output.stderr.len()
    );
    assert_eq!(stderr.matches("action `up` is listed twice").count(), 1);
    assert!(
        stderr.contains("and 19998 more like this one, on line 1"),
        "{stderr}"
    );
}

#[test]
fn at_most_fifty_diagnostics_are_drawn_then_a_count() {
    let source: String = (0..1000).map(|i| format!("word{i} 1\n")).collect();
    let shown = diagnostics_of(&source);
    assert_eq!(shown.matches("× unknown statement").count(), 50, "{shown}");
    assert!(shown.contains("unknown statement `word49`"));
    assert!(!shown.contains("`word50`"));
    assert!(
        shown.ends_with("and 950 more diagnostics in `big.rlgrid`, not shown\n"),
        "{}",
        &shown[shown.len() - 200..]
    );
}

#[test]
fn a_label_over_many_lines_is_drawn_on_its_first() {
    let source = format!(
        "{}tiles {{\n  S start\n}}\n",
        open_grid(300, 3).replace("tiles {\n  . floor\n  S start\n  G goal\n}\n", "")
    );
    let loaded = rlscript::load_str(&source, "tall.rlgrid", Limits::default());
    let shown = match loaded {
        Err(LoadError::Invalid(d)) => d.render(Style::Plain),
        Ok(l) => l.warnings.render(Style::Plain),
        Err(e) => panic!("{e}"),
    };
    assert!(shown.lines().count() < 60, "{shown}");
}

/// Whether `text` has a character a terminal acts on (a tab and line ends are fine).
fn has_control(text: &str) -> bool {
    text.chars()
        .any(|c| c.is_control() && !matches!(c, '\n' | '\t'))
}

#[test]
fn control_characters_reach_no_terminal_raw() {
    let file = "tests/corpus/ok_control_characters.rlgrid";
    // (arguments, how the name's escape character is written)
    for (args, escape) in [
        (vec!["show", file], "\\u{1b}"),
        (vec!["run", file], "\\u{1b}"),
        (vec!["solve", file], "\\u{1b}"),
        (vec!["export", file], "\\u001b"),
        (vec!["run", file, "--format", "json"], "\\u001b"),
        (vec!["solve", file, "--format", "json"], ""),
        (vec!["test", file], ""),
    ] {
        let output = rlscript().args(&args).output().unwrap();
        let stdout = String::from_utf8(output.stdout).unwrap();
        assert_eq!(output.status.code(), Some(0), "{args:?}");
        assert!(!has_control(&stdout), "{args:?}: {stdout:?}");
        let name = format!("retitle {escape}]0;owned");
        assert!(
            escape.is_empty() || stdout.contains(&name),
            "{args:?}: {stdout}"
        );
    }
    let json = rlscript().args(["export", file]).output().unwrap().stdout;
    let value: serde_json::Value = serde_json::from_slice(&json).unwrap();
    assert_eq!(
        value["name"],
        "retitle \u{1b}]0;owned\u{7} and clear \u{1b}[2J"
    );
}

#[test]
fn control_characters_in_file_names_are_escaped() {
    let dir = temp_dir("names");
    let bad = dir.join("a\u{1b}[2J\u{7}.rlgrid");
    std::fs::write(&bad, "grid {\n  S.G\n}\n").unwrap();
    let missing = dir.join("b\u{1b}]0;x\u{7}.rlgrid");
    for path in [&bad, &missing] {
        for command in ["check", "test"] {
            let output = rlscript().arg(command).arg(path).output().unwrap();
            let stderr = stderr_of(&output);
            let stdout = String::from_utf8_lossy(&output.stdout);
            assert_eq!(output.status.code(), Some(2), "{command}: {stderr}");
            assert!(stderr.contains("\\u{1b}"), "{command}: {stderr:?}");
            assert!(!has_control(&stderr), "{command}: {stderr:?}");
            assert!(!has_control(&stdout), "{command}: {stdout:?}");
        }
    }
}

#[test]
fn control_characters_in_the_name_of_a_good_file_are_escaped() {
    let dir = temp_dir("good-names");
    let good = dir.join("c\u{1b}[2J\u{9b}.rlgrid");
    let mut source = open_grid(1, 3);
    source.push_str("expect optimal path is \"> >\"  # \u{1b}]0;title\u{7}\n");
    std::fs::write(&good, source).unwrap();
    for command in ["run", "solve", "test"] {
        let output = rlscript().arg(command).arg(&good).output().unwrap();
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert_eq!(
            output.status.code(),
            Some(0),
            "{command}: {}",
            stderr_of(&output)
        );
        assert!(
            stdout.contains("c\\u{1b}[2J\\u{9b}.rlgrid"),
            "{command}: {stdout}"
        );
        assert!(!has_control(&stdout), "{command}: {stdout:?}");
    }
}

#[test]
fn show_pads_a_symbol_wider_than_a_format_width() {
    // `check` refuses such a symbol; `show` must still not panic on a scenario built so.
    let mut scenario = rlscript::Scenario::from_str(&open_grid(1, 3), "wide.rlgrid")
        .unwrap_or_else(|e| panic!("{e}"));
    scenario.tiles[0].symbol = "x".repeat(70_000);
    let shown = rlscript::internal::render::show::show(&scenario);
    assert!(shown.lines().any(|l| l.len() > 70_000));
}

#[test]
fn test_draws_at_most_fifty_failures_of_a_file() {
    let dir = temp_dir("failures");
    let path = dir.join("sixty.rlgrid");
    let mut source = open_grid(1, 3);
    for _ in 0..60 {
        source.push_str("expect optimal path length == 5\n");
    }
    std::fs::write(&path, source).unwrap();
    let output = rlscript()
        .args(["test", &path.display().to_string()])
        .output()
        .unwrap();
    let stderr = stderr_of(&output);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert_eq!(stdout.matches("FAIL ").count(), 60, "{stdout}");
    assert!(stdout.ends_with("0 passed, 60 failed\n"), "{stdout}");
    assert_eq!(stderr.matches("rlgrid::expect::failed").count(), 50);
    assert!(stderr.ends_with("sixty.rlgrid`, not shown\n"), "{stderr}");
    assert!(stderr.contains("and 10 more diagnostics in `"), "{stderr}");
}

/// A file that draws a new problem per run says how many means it draws, in the text report
/// and the JSON; a file with one problem says nothing of it.
#[test]
fn a_new_problem_per_run_is_noted_in_the_report_and_the_json() {
    let run = |file: &str, json: bool| {
        let mut cmd = rlscript();
        cmd.args(["run", file, "--runs", "2", "--episodes", "300"]);
        if json {
            cmd.args(["--format", "json"]);
        }
        let out = cmd.output().unwrap();
        String::from_utf8(out.stdout).unwrap()
    };
    let testbed = "scenarios/ten_armed_testbed.rlgrid";
    assert!(
        run(testbed, false).contains("a new problem per run: 10 reward means drawn once per run")
    );
    assert!(run(testbed, true).contains("\"drawn_means\":10"));
    let fixed = "scenarios/maximization_bias.rlgrid";
    assert!(!run(fixed, false).contains("a new problem per run"));
    let json = run(fixed, true);
    assert!(json.contains("\"episode_limit\":null"), "{json}");
    assert!(!json.contains("drawn_means"));
}
