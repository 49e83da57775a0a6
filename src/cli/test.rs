//! `rlscript test`: run scenario files and report their `expect` statements.
//!
//! Takes paths (files, or directories searched recursively for `*.rlgrid`), gives one
//! `PASS`/`FAIL file:line: statement` line per expectation on stdout, a diagnostic for each
//! failure on stderr, a closing `N passed, N failed` line, and the outcome:
//! [`CliError::Invalid`] when any file could not be loaded, else [`CliError::Failed`] when
//! any expectation failed. With `--update`, failing
//! `policy snapshot` bodies are rewritten first ([`crate::update`]), unless `CI` is set;
//! with `--review`, every file runs first, then each snapshot `--update` would rewrite is
//! shown and accepted or not (`review.rs`, `review_term.rs`), and the accepted ones are
//! written, one atomic write a file. `--watch` re-runs what a save changed (`watch.rs`).
//! `--format json` and `--format junit` put the JSON or the JUnit XML alone on stdout;
//! `--partition K/N` tests a deterministic share of the files ([`Partition`]).
//!
//! This module renders for the command: `failure` explains a failed expectation, and
//! formats its numbers (4 decimals).

use std::path::{Path, PathBuf};

mod failure;
mod review;
mod review_term;
#[cfg(feature = "test-watch")]
mod watch;

pub use crate::report::Partition;

use super::collect::collect;
use failure::failure;
use review::{Decision, PendingSnapshot};
use review_term::TermKeys;
#[cfg(feature = "test-watch")]
pub(crate) use watch::watch;

use super::TestFormat;
use super::context::Ctx;
use super::error::CliError;
use super::output::{err, errln, out, out_json, outln};
use crate::diagnostic::json::FileJson;
use crate::diagnostic::{self, Style};
use crate::expect::ExpectationResult;
use crate::files::{self, Stamp, Unchanged};
use crate::learn::Parallelism;
use crate::render::describe::{LineIndex, statement};
use crate::render::json::{TestFile, TestReport};
use crate::render::junit::{self, Case, Outcome, Suite};
use crate::report::RunReport;
use crate::scenario::Expectation;
use crate::update::{self, Rewrite};
use crate::{LoadError, Loaded};

/// Counts over every file.
#[derive(Debug, Default)]
struct Tally {
    passed: usize,
    failed: usize,
    invalid: usize,
}

/// What the run does with the snapshots that fail: nothing, rewrite them all, or ask.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Snapshots {
    Check,
    Update,
    Review,
}

/// Whether `CI` is set to something: `--update` and `--review` are refused then.
fn in_ci() -> bool {
    std::env::var_os("CI").is_some_and(|v| !v.is_empty())
}

/// What the run hands its output, file by file: JSON records or JUnit suites.
struct Outcomes {
    format: TestFormat,
    json: Vec<TestFile>,
    junit: Vec<Suite>,
}

impl Outcomes {
    /// Whether stdout holds a document of its own, so that no line goes there.
    fn machine(&self) -> bool {
        match self.format {
            TestFormat::Text => false,
            TestFormat::Json | TestFormat::Junit => true,
        }
    }

    /// A file that cannot be run: its diagnostics as text (for JUnit) and as data (JSON).
    fn invalid(&mut self, file: &str, diagnostics: String, json: FileJson) {
        match self.format {
            TestFormat::Json => self.json.push(TestFile::invalid(json)),
            TestFormat::Junit => self.junit.push(Suite::invalid(file, diagnostics)),
            TestFormat::Text => {}
        }
    }
}

/// Run the `test` subcommand.
pub(crate) fn test(
    ctx: &Ctx,
    paths: &[PathBuf],
    snapshots: Snapshots,
    format: TestFormat,
    partition: Option<Partition>,
) -> Result<(), CliError> {
    let snapshots = match snapshots {
        Snapshots::Update if in_ci() => {
            errln(
                "warning: `--update` is ignored because `CI` is set: snapshots are never blessed in CI; \
                 run `rlscript test --update` locally and commit the result.",
            );
            Snapshots::Check
        }
        Snapshots::Review => {
            if let Some(why) = review_term::refusal() {
                return Err(usage(why));
            }
            if format != TestFormat::Text {
                return Err(usage(
                    "`--review` asks on the terminal and goes with the text format only, not `--format json` or `junit`",
                ));
            }
            Snapshots::Review
        }
        other => other,
    };
    let mut tally = Tally::default();
    let mut outcomes = Outcomes {
        format,
        json: Vec::new(),
        junit: Vec::new(),
    };
    let files = files_of(paths, partition, &mut outcomes, &mut tally);
    let mut reviewed = Vec::new();
    for (i, file) in files.iter().enumerate() {
        if partition.is_none_or(|p| p.holds(i)) {
            let run = test_file(ctx, file, snapshots, &mut outcomes, &mut tally, true);
            if let FileRun::Ran {
                review: Some(r), ..
            } = run
            {
                reviewed.push(r);
            }
        }
    }
    if !reviewed.is_empty() {
        review_and_write(ctx, reviewed, &mut tally)?;
    } else if snapshots == Snapshots::Review {
        errln("review: no snapshot to review");
    }
    match format {
        TestFormat::Json => out_json(TestReport::new(outcomes.json).to_json()),
        TestFormat::Junit => out(&junit::render(&outcomes.junit)),
        TestFormat::Text => outln(&crate::render::text::closing_line(
            tally.passed,
            tally.failed + tally.invalid,
            0,
        )),
    }
    if tally.invalid > 0 {
        Err(CliError::Invalid)
    } else if tally.failed > 0 {
        Err(CliError::Failed)
    } else {
        Ok(())
    }
}

/// A usage error of the command line (exit 2) with this message.
fn usage(why: &str) -> CliError {
    CliError::Usage(clap::Error::raw(
        clap::error::ErrorKind::ArgumentConflict,
        format!("{why}\n"),
    ))
}

/// The files under `paths` (the current directory when none), sorted as they are found;
/// a path that names no file is reported (by the first partition only) and counted.
fn files_of(
    paths: &[PathBuf],
    partition: Option<Partition>,
    outcomes: &mut Outcomes,
    tally: &mut Tally,
) -> Vec<PathBuf> {
    let default = [PathBuf::from(".")];
    let paths = if paths.is_empty() {
        &default[..]
    } else {
        paths
    };
    let mut files = Vec::new();
    // Paths that name no file are reported once over all partitions: by the first.
    let report_paths = partition.is_none_or(Partition::is_first);
    for path in paths {
        let (found, unreadable) = collect(path);
        let none = found.is_empty() && unreadable.is_empty();
        files.extend(found);
        if !report_paths {
            continue;
        }
        for (entry, error) in unreadable {
            let path = entry.display().to_string();
            let message = crate::LoadError::Io {
                path: path.clone(),
                error,
            }
            .to_string();
            let line = format!("error: {message}");
            errln(&line);
            tally.invalid += 1;
            outcomes.invalid(&path, line, FileJson::unreadable(&path, &message));
        }
        if none {
            let path = path.display().to_string();
            let message = format!("no `.rlgrid` file under `{path}`");
            let line = format!("error: {message}");
            errln(&line);
            tally.invalid += 1;
            outcomes.invalid(&path, line, FileJson::unreadable(&path, &message));
        }
    }
    files
}

/// A file's snapshots that `--review` asks about, and what writing the accepted ones needs.
struct ToReview {
    path: PathBuf,
    stamp: Option<Stamp>,
    source: String,
    expectations: usize,
    pending: Vec<PendingSnapshot>,
}

/// Ask about every pending snapshot, then write each file's accepted ones in one atomic
/// write; those written count as passed. A key that cannot be read writes nothing.
fn review_and_write(ctx: &Ctx, files: Vec<ToReview>, tally: &mut Tally) -> Result<(), CliError> {
    let pending: Vec<PendingSnapshot> = files.iter().flat_map(|f| f.pending.clone()).collect();
    // The file of each pending snapshot, by its place in `files`.
    let owners: Vec<usize> = (0..files.len())
        .flat_map(|i| std::iter::repeat_n(i, files[i].pending.len()))
        .collect();
    let decisions = review::review(&pending, &mut TermKeys::new(), &mut |screen| {
        errln("");
        for line in screen.lines() {
            errln(line);
        }
    })
    .map_err(|e| {
        CliError::Stopped(format!(
            "cannot read a key ({e}): the review stopped and nothing was written"
        ))
    })?;
    errln(&review::summary(&decisions));
    for (i, file) in files.iter().enumerate() {
        let accepted: Vec<Rewrite> = pending
            .iter()
            .zip(&decisions)
            .zip(&owners)
            .filter(|((_, d), owner)| **owner == i && **d == Decision::Accept)
            .map(|((p, _), _)| p.rewrite.clone())
            .collect();
        if accepted.is_empty() {
            continue;
        }
        let Some((new, reloaded)) = write_rewrites(
            ctx,
            &file.path,
            file.stamp,
            &file.source,
            file.expectations,
            &accepted,
        ) else {
            continue;
        };
        print_updated(&file.path, &new, &reloaded, &accepted, TestFormat::Text);
        tally.passed += accepted.len();
        tally.failed = tally.failed.saturating_sub(accepted.len());
    }
    Ok(())
}

/// Load a file, printing its diagnostics (warnings too) to stderr; when it cannot be
/// loaded, its diagnostics without colour and as data too.
fn load(ctx: &Ctx, path: &Path) -> Result<Loaded, (String, FileJson)> {
    match crate::load_path(path, ctx.limits) {
        Ok(loaded) => {
            ctx.print_warnings(&loaded);
            Ok(loaded)
        }
        Err(LoadError::Invalid(d)) => {
            err(&d.render(ctx.style()));
            Err((d.render(Style::Plain), FileJson::new(&d)))
        }
        Err(e @ LoadError::Io { .. }) => {
            let line = format!("error: {e}");
            errln(&line);
            let json = FileJson::unreadable(&path.display().to_string(), &e.to_string());
            Err((line, json))
        }
    }
}

/// What one file gave: each expectation's verdict (for `--watch`) and, with `--review`,
/// the snapshots to ask about.
enum FileRun {
    Invalid,
    Ran {
        // Read by `--watch` alone, which the feature `test-watch` builds.
        #[cfg_attr(not(feature = "test-watch"), allow(dead_code))]
        verdicts: Vec<Verdict>,
        review: Option<ToReview>,
    },
}

/// One expectation's outcome as the text output shows it.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Verdict {
    pub line: usize,
    /// The statement on one line, as the `PASS`/`FAIL` line has it.
    pub statement: String,
    pub passed: bool,
    /// The failure's diagnostic and the text after it (empty when it passed).
    pub explanation: String,
    /// What the failure says, without where it is (empty when it passed): a failure that
    /// only moved to another line reads the same.
    pub reason: String,
}

/// Run one file: with `print`, its lines on stdout (none for JSON or JUnit) and failure
/// diagnostics on stderr; its record in `outcomes`.
fn test_file(
    ctx: &Ctx,
    path: &Path,
    snapshots: Snapshots,
    outcomes: &mut Outcomes,
    tally: &mut Tally,
    print: bool,
) -> FileRun {
    let file = path.display().to_string();
    let machine = outcomes.machine() || !print;
    // Taken before the file is read: a snapshot is written only while the file is as read.
    let stamp = (snapshots != Snapshots::Check)
        .then(|| Stamp::of(path).ok())
        .flatten();
    let loaded = match load(ctx, path) {
        Ok(loaded) => loaded,
        Err((diagnostics, json)) => {
            if !machine {
                outln(&format!("FAIL {file}: the file cannot be loaded"));
            }
            tally.invalid += 1;
            outcomes.invalid(&file, diagnostics, json);
            return FileRun::Invalid;
        }
    };
    let training = crate::render::progress::train(ctx.bar, &loaded, Parallelism::Auto);
    let report = RunReport::new(&loaded, training);
    // As `run` does: a limit that cut the work short, or episodes that never ended.
    ctx.print_run_warnings(&loaded, &report.training.warnings);
    let mut results = report.expectations.clone();
    let review = (snapshots == Snapshots::Review)
        .then(|| to_review(path, stamp, &loaded, &report, &results))
        .flatten();
    // After an update, lines and statements are those of the file as it now is.
    let loaded = if snapshots == Snapshots::Update {
        bless(
            ctx,
            path,
            stamp,
            loaded,
            &report,
            &mut results,
            outcomes.format,
        )
    } else {
        loaded
    };
    let source = loaded.warnings.source.as_str();
    let renderer = diagnostic::Renderer::new(&file, source, ctx.style());
    let junit = match outcomes.format {
        TestFormat::Junit => Some(diagnostic::Renderer::new(&file, source, Style::Plain)),
        TestFormat::Text | TestFormat::Json => None,
    };
    let mut cases = Vec::new();
    let mut verdicts = Vec::new();
    let mut stderr = String::new();
    // The first failures are drawn, the rest counted, as for any file's diagnostics.
    let (mut shown, mut not_shown) = (0, 0);
    let lines = LineIndex::new(source);
    for r in &results {
        let Some(e) = loaded.scenario.expectations.get(r.index) else {
            continue;
        };
        let line = lines.line(e.span.start);
        let verdict = if r.passed { "PASS" } else { "FAIL" };
        if !machine {
            outln(&format!(
                "{verdict} {file}:{line}: {}",
                statement(source, e)
            ));
        }
        if r.passed {
            tally.passed += 1;
        } else {
            tally.failed += 1;
        }
        let failed = (!r.passed).then(|| failure(&loaded, &report, e, r));
        let (mut explanation, mut reason) = (String::new(), String::new());
        if let Some((d, extra)) = &failed {
            reason = format!(
                "{}\n{}\n{extra}",
                d.label,
                d.help.as_deref().unwrap_or_default()
            );
            // Past the first failures only `--watch` (not printing) needs them drawn.
            if shown < diagnostic::MAX_SHOWN || !print {
                explanation = renderer.one(d) + extra;
            }
            if shown < diagnostic::MAX_SHOWN {
                shown += 1;
                stderr.push_str(&explanation);
            } else {
                not_shown += 1;
            }
        }
        verdicts.push(Verdict {
            line,
            statement: statement(source, e),
            passed: r.passed,
            explanation,
            reason,
        });
        if let Some(plain) = &junit {
            let outcome = match failed {
                None => Outcome::Passed,
                Some((d, extra)) => Outcome::Failed {
                    message: d.help.clone().unwrap_or_else(|| d.message.clone()),
                    text: plain.one(&d) + &extra,
                },
            };
            cases.push((e.span.start, case(line, &statement(source, e), outcome)));
        }
    }
    if print {
        stderr.push_str(&diagnostic::not_shown(not_shown, &file));
        err(&stderr);
    }
    match outcomes.format {
        TestFormat::Json => {
            outcomes
                .json
                .push(TestFile::ran(&file, &loaded.scenario, source, &results))
        }
        TestFormat::Junit => {
            cases.extend(loaded.scenario.skipped.iter().map(|s| {
                let outcome = Outcome::Skipped(s.reason.clone());
                (
                    s.span.start,
                    case(lines.line(s.span.start), &s.text, outcome),
                )
            }));
            // In file order, skipped statements among the others.
            cases.sort_by_key(|(at, _)| *at);
            outcomes.junit.push(Suite {
                name: file,
                cases: cases.into_iter().map(|(_, c)| c).collect(),
            });
        }
        TestFormat::Text => {}
    }
    FileRun::Ran { verdicts, review }
}

/// The snapshots of a file that `--update` would rewrite, for `--review`; `None` when none.
fn to_review(
    path: &Path,
    stamp: Option<Stamp>,
    loaded: &Loaded,
    report: &RunReport,
    results: &[ExpectationResult],
) -> Option<ToReview> {
    let file = path.display().to_string();
    let source = loaded.warnings.source.as_str();
    let lines = LineIndex::new(source);
    let pending: Vec<PendingSnapshot> = update::plan(source, loaded, report, results)
        .into_iter()
        .filter_map(|rw| {
            let e = loaded.scenario.expectations.get(rw.index)?;
            let line = lines.line(e.span.start);
            Some(PendingSnapshot::new(
                &file,
                line,
                header(source, e),
                // Every rewrite is of a snapshot; drawn as a grid if ever not.
                update::snapshot_kind(&e.claim).unwrap_or(update::SnapshotKind::Policy),
                source,
                rw,
            ))
        })
        .collect();
    (!pending.is_empty()).then(|| ToReview {
        path: path.to_path_buf(),
        stamp,
        source: source.to_owned(),
        expectations: loaded.scenario.expectations.len(),
        pending,
    })
}

/// The testcase of the statement at `line`: `line 12: expect ...`.
fn case(line: usize, statement: &str, outcome: Outcome) -> Case {
    let statement = statement.split_whitespace().collect::<Vec<_>>().join(" ");
    Case {
        name: format!("line {line}: {statement}"),
        outcome,
    }
}

/// Rewrite failing snapshots in the file; those written count as passed. Gives the file as
/// it is afterwards (the same when nothing was written).
fn bless(
    ctx: &Ctx,
    path: &Path,
    stamp: Option<Stamp>,
    loaded: Loaded,
    report: &RunReport,
    results: &mut [ExpectationResult],
    format: TestFormat,
) -> Loaded {
    let source = loaded.warnings.source.as_str();
    let rewrites = update::plan(source, &loaded, report, results);
    if rewrites.is_empty() {
        return loaded;
    }
    let expectations = loaded.scenario.expectations.len();
    let Some((new, reloaded)) = write_rewrites(ctx, path, stamp, source, expectations, &rewrites)
    else {
        return loaded;
    };
    print_updated(path, &new, &reloaded, &rewrites, format);
    // Where each expectation's result is, so that many rewrites stay n log n.
    let position: std::collections::BTreeMap<usize, usize> = results
        .iter()
        .enumerate()
        .map(|(i, r)| (r.index, i))
        .collect();
    for rw in &rewrites {
        if let Some(&i) = position.get(&rw.index) {
            results[i].passed = true;
        }
    }
    reloaded
}

/// Write `rewrites` into the file at `path`, read as `source` after its `stamp` was taken:
/// the new text and the file loaded from it, or `None` (the reason printed) when the new
/// text would not load with the same number of expectations or the write is refused.
fn write_rewrites(
    ctx: &Ctx,
    path: &Path,
    stamp: Option<Stamp>,
    source: &str,
    expectations: usize,
    rewrites: &[Rewrite],
) -> Option<(String, Loaded)> {
    let file = &path.display().to_string();
    let new = update::apply(source, rewrites);
    // Never write a file that would not load, or whose expectations would change.
    let reloaded = match crate::load_str(&new, file, ctx.limits) {
        Ok(l) if l.scenario.expectations.len() == expectations => l,
        Ok(_) => {
            errln(&format!(
                "error: not updating `{file}`: the rewritten file has other expectations; this is a bug in `rlscript test --update`."
            ));
            return None;
        }
        Err(e) => {
            errln(&format!(
                "error: not updating `{file}`: the rewritten file would not load; this is a bug in `rlscript test --update`:"
            ));
            err(&e.to_string());
            return None;
        }
    };
    let unchanged = Unchanged {
        stamp,
        content: source.as_bytes(),
    };
    if let Err(e) = files::write_atomically(path, new.as_bytes(), Some(unchanged)) {
        err(&e.render(ctx.style()));
        return None;
    }
    Some((new, reloaded))
}

/// An `updated FILE:LINE: STATEMENT` line for each rewrite written into `new` (on stderr
/// when stdout holds a JSON or JUnit document alone).
fn print_updated(
    path: &Path,
    new: &str,
    reloaded: &Loaded,
    rewrites: &[Rewrite],
    format: TestFormat,
) {
    let file = path.display();
    let lines = LineIndex::new(new);
    for rw in rewrites {
        if let Some(e) = reloaded.scenario.expectations.get(rw.index) {
            let line = format!(
                "updated {file}:{}: {}",
                lines.line(e.span.start),
                header(new, e)
            );
            match format {
                TestFormat::Text => outln(&line),
                TestFormat::Json | TestFormat::Junit => errln(&line),
            }
        }
    }
}

/// The statement up to its policy body: `expect q policy snapshot`.
fn header(source: &str, e: &Expectation) -> String {
    match e.claim.body_span() {
        Some(body_span) if body_span.start >= e.span.start => source
            .get(e.span.start..body_span.start)
            .unwrap_or_default()
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" "),
        _ => statement(source, e),
    }
}
