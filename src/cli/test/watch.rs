//! `rlscript test --watch PATH...`: run every file, then re-run the files each save changes
//! and print only what changed since the last run, for a teacher editing scenarios.
//!
//! The file system's own notifications come through `notify` (inotify, FSEvents, ...),
//! never by polling. A burst of events (an editor writes a temporary file, renames it, sets
//! its mode) is gathered until [`QUIET`] passes without one, then each changed `*.rlgrid`
//! under the paths runs once. After a re-run stdout gets the `PASS`/`FAIL` line of each
//! expectation that is new or whose result changed (a new failure, a fixed one, a failure
//! that now reads differently, whose diagnostic goes to stderr), `FAIL FILE: the file cannot
//! be loaded` when a file became invalid, and the closing `N passed, N failed` line over
//! every watched file. It runs until it is stopped (Ctrl-C).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

use notify::{EventKind, RecursiveMode, Watcher};

use super::{FileRun, Outcomes, Snapshots, Tally, Verdict, files_of, test_file};
use crate::cli::TestFormat;
use crate::cli::context::Ctx;
use crate::cli::error::CliError;
use crate::cli::output::{err, errln, outln};
use crate::files::{reason, shown};
use crate::render::text::closing_line;

/// How long the file system must stay quiet before the changed files run.
const QUIET: Duration = Duration::from_millis(200);

/// A watched path: as named (for the output) and where it is.
struct Root {
    named: PathBuf,
    real: PathBuf,
    dir: bool,
}

/// Run `paths`, then re-run what changes, until stopped.
pub(crate) fn watch(ctx: &Ctx, paths: &[PathBuf]) -> Result<(), CliError> {
    let default = [PathBuf::from(".")];
    let paths = if paths.is_empty() {
        &default[..]
    } else {
        paths
    };
    let (send, events) = mpsc::channel();
    let mut watcher = notify::recommended_watcher(send).map_err(stopped)?;
    let mut roots = Vec::new();
    for named in paths {
        let real = std::fs::canonicalize(named).map_err(|e| {
            CliError::Stopped(format!("cannot watch `{}`: {}", shown(named), reason(&e)))
        })?;
        let dir = real.is_dir();
        // A file is watched through its directory: an editor that saves by renaming a new
        // file over it would otherwise leave the watch on the old one.
        let (at, mode) = if dir {
            (real.clone(), RecursiveMode::Recursive)
        } else {
            let parent = real.parent().unwrap_or(&real).to_path_buf();
            (parent, RecursiveMode::NonRecursive)
        };
        watcher.watch(&at, mode).map_err(stopped)?;
        roots.push(Root {
            named: named.clone(),
            real,
            dir,
        });
    }
    let mut last = BTreeMap::new();
    let mut tally = Tally::default();
    let mut outcomes = Outcomes {
        format: TestFormat::Text,
        json: Vec::new(),
        junit: Vec::new(),
    };
    for file in files_of(paths, None, &mut outcomes, &mut tally) {
        let run = test_file(
            ctx,
            &file,
            Snapshots::Check,
            &mut outcomes,
            &mut tally,
            true,
        );
        last.insert(file, run);
    }
    outln(&totals(&last));
    errln("watching for changes (Ctrl-C to stop)");
    loop {
        let changed = next_changes(&events, &roots)?;
        if changed.is_empty() {
            continue;
        }
        for file in changed {
            if !file.is_file() {
                last.remove(&file);
                continue;
            }
            let mut tally = Tally::default();
            let run = test_file(
                ctx,
                &file,
                Snapshots::Check,
                &mut outcomes,
                &mut tally,
                false,
            );
            print_changes(&file, last.get(&file), &run);
            last.insert(file, run);
        }
        outln(&totals(&last));
    }
}

fn stopped(e: notify::Error) -> CliError {
    let why = match &e.kind {
        notify::ErrorKind::Io(io) => reason(io),
        _ => e.to_string(),
    };
    CliError::Stopped(format!("cannot watch the files: {why}"))
}

/// Wait for a change, gather the burst it starts, and give the changed scenario files
/// under the roots, as the user named them.
fn next_changes(
    events: &mpsc::Receiver<notify::Result<notify::Event>>,
    roots: &[Root],
) -> Result<Vec<PathBuf>, CliError> {
    let closed = || CliError::Stopped(String::from("the file watcher stopped"));
    let mut batch = vec![events.recv().map_err(|_| closed())?];
    loop {
        match events.recv_timeout(QUIET) {
            Ok(event) => batch.push(event),
            Err(mpsc::RecvTimeoutError::Timeout) => break,
            Err(mpsc::RecvTimeoutError::Disconnected) => return Err(closed()),
        }
    }
    let mut changed = Vec::new();
    for event in batch {
        let event = match event {
            Ok(event) => event,
            Err(e) => {
                errln(&format!("warning: the file watcher: {e}"));
                continue;
            }
        };
        // Reading a file (our own runs do) is no change.
        if matches!(event.kind, EventKind::Access(_)) {
            continue;
        }
        changed.extend(event.paths.iter().filter_map(|p| named(p, roots)));
    }
    changed.sort();
    changed.dedup();
    Ok(changed)
}

/// The scenario file at `real` as the user would name it, when it is one the roots hold.
fn named(real: &Path, roots: &[Root]) -> Option<PathBuf> {
    if real.extension().is_none_or(|e| e != "rlgrid") {
        return None;
    }
    roots.iter().find_map(|root| {
        if root.dir {
            let rest = real.strip_prefix(&root.real).ok()?;
            let named = root.named.join(rest);
            // As `collect` names them: `./a.rlgrid` is `a.rlgrid`.
            Some(
                named
                    .strip_prefix(".")
                    .map_or(named.clone(), Path::to_path_buf),
            )
        } else {
            (real == root.real).then(|| root.named.clone())
        }
    })
}

/// Print what differs between the last run of `file` and this one.
fn print_changes(file: &Path, before: Option<&FileRun>, now: &FileRun) {
    let verdicts = match now {
        FileRun::Invalid => {
            if !matches!(before, Some(FileRun::Invalid)) {
                outln(&format!(
                    "FAIL {}: the file cannot be loaded",
                    file.display()
                ));
            }
            return;
        }
        FileRun::Ran { verdicts, .. } => verdicts,
    };
    let old = match before {
        Some(FileRun::Ran { verdicts, .. }) => verdicts.as_slice(),
        _ => &[],
    };
    for v in changes(old, verdicts) {
        let verdict = if v.passed { "PASS" } else { "FAIL" };
        outln(&format!(
            "{verdict} {}:{}: {}",
            file.display(),
            v.line,
            v.statement
        ));
        err(&v.explanation);
    }
}

/// The verdicts of `now` that are new or differ from the same statement's in `before`
/// (the k-th statement of a text is matched with the k-th of that text, wherever it moved).
fn changes<'a>(before: &[Verdict], now: &'a [Verdict]) -> Vec<&'a Verdict> {
    let mut seen: BTreeMap<&str, usize> = BTreeMap::new();
    now.iter()
        .filter(|v| {
            let k = seen.entry(v.statement.as_str()).or_default();
            let same = before.iter().filter(|b| b.statement == v.statement).nth(*k);
            *k += 1;
            same.is_none_or(|b| b.passed != v.passed || b.reason != v.reason)
        })
        .collect()
}

/// The closing line over every file's last run.
fn totals(last: &BTreeMap<PathBuf, FileRun>) -> String {
    let (mut passed, mut failed) = (0, 0);
    for run in last.values() {
        match run {
            FileRun::Invalid => failed += 1,
            FileRun::Ran { verdicts, .. } => {
                let p = verdicts.iter().filter(|v| v.passed).count();
                passed += p;
                failed += verdicts.len() - p;
            }
        }
    }
    closing_line(passed, failed, 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(line: usize, statement: &str, passed: bool, reason: &str) -> Verdict {
        Verdict {
            line,
            statement: statement.to_owned(),
            passed,
            // The rendered diagnostic shows the line; the comparison must not read it.
            explanation: format!("at line {line}: {reason}"),
            reason: reason.to_owned(),
        }
    }

    #[test]
    fn only_new_and_changed_results_are_printed() {
        let before = [
            v(3, "expect a", true, ""),
            v(4, "expect b", false, "0.5"),
            v(5, "expect c", false, "0.1"),
            v(6, "expect d", true, ""),
            v(7, "expect f", false, "0.3"),
        ];
        // `a` moved a line down and still holds; `b` was fixed; `c` fails differently;
        // `d` now fails; `e` is new; `f` moved and fails as before.
        let now = [
            v(9, "expect f", false, "0.3"),
            v(4, "expect a", true, ""),
            v(5, "expect b", true, ""),
            v(6, "expect c", false, "0.2"),
            v(7, "expect d", false, "0.9"),
            v(8, "expect e", true, ""),
        ];
        let lines: Vec<usize> = changes(&before, &now).iter().map(|v| v.line).collect();
        assert_eq!(lines, [5, 6, 7, 8]);
    }

    #[test]
    fn repeated_statements_are_matched_in_order() {
        let before = [v(1, "expect a", true, ""), v(2, "expect a", false, "x")];
        let now = [v(1, "expect a", true, ""), v(2, "expect a", true, "")];
        let lines: Vec<usize> = changes(&before, &now).iter().map(|v| v.line).collect();
        assert_eq!(lines, [2]);
    }

    #[test]
    fn watched_names_are_the_users() {
        let roots = [
            Root {
                named: PathBuf::from("."),
                real: PathBuf::from("/w"),
                dir: true,
            },
            Root {
                named: PathBuf::from("one.rlgrid"),
                real: PathBuf::from("/x/one.rlgrid"),
                dir: false,
            },
        ];
        let at = |p: &str| named(Path::new(p), &roots);
        assert_eq!(at("/w/sub/a.rlgrid"), Some(PathBuf::from("sub/a.rlgrid")));
        assert_eq!(at("/x/one.rlgrid"), Some(PathBuf::from("one.rlgrid")));
        assert_eq!(at("/x/two.rlgrid"), None);
        assert_eq!(at("/w/sub/a.rlgrid.swp"), None);
    }
}
