//! `rlscript test`: run scenario files and report their `expect` statements.
//!
//! Takes paths (files, or directories searched recursively for `*.rlgrid`), gives one
//! `PASS`/`FAIL file:line: statement` line per expectation on stdout, a diagnostic for each
//! failure on stderr, a closing `N passed, N failed` line, and the outcome:
//! [`CliError::Invalid`] when any file could not be loaded, else [`CliError::Failed`] when
//! any expectation failed. With `--update`, failing
//! `policy snapshot` bodies are rewritten first ([`crate::update`]), unless `CI` is set.
//! `--format json` and `--format junit` put the JSON or the JUnit XML alone on stdout;
//! `--partition K/N` tests a deterministic share of the files ([`Partition`]).
//!
//! This module renders for the command: `failure` explains a failed expectation, and
//! formats its numbers (4 decimals).

use std::path::{Path, PathBuf};

mod failure;
mod partition;

pub use partition::Partition;

use super::collect::collect;
use failure::failure;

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
use crate::update;
use crate::{LoadError, Loaded};

/// Counts over every file.
#[derive(Debug, Default)]
struct Tally {
    passed: usize,
    failed: usize,
    invalid: usize,
}

/// Whether `CI` is set to something: `--update` is refused then.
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
    update: bool,
    format: TestFormat,
    partition: Option<Partition>,
) -> Result<(), CliError> {
    let update = if update && in_ci() {
        errln(
            "warning: `--update` is ignored because `CI` is set: snapshots are never blessed in CI; \
             run `rlscript test --update` locally and commit the result.",
        );
        false
    } else {
        update
    };
    let default = [PathBuf::from(".")];
    let paths = if paths.is_empty() {
        &default[..]
    } else {
        paths
    };
    let mut tally = Tally::default();
    let mut files = Vec::new();
    let mut outcomes = Outcomes {
        format,
        json: Vec::new(),
        junit: Vec::new(),
    };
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
    for (i, file) in files.iter().enumerate() {
        if partition.is_none_or(|p| p.holds(i)) {
            test_file(ctx, file, update, &mut outcomes, &mut tally);
        }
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

/// Run one file: its lines on stdout (none for JSON or JUnit), failure diagnostics on
/// stderr, its record in `outcomes`.
fn test_file(ctx: &Ctx, path: &Path, update: bool, outcomes: &mut Outcomes, tally: &mut Tally) {
    let file = path.display().to_string();
    let machine = outcomes.machine();
    // Taken before the file is read: `--update` writes only while the file is as read.
    let stamp = update.then(|| Stamp::of(path).ok()).flatten();
    let loaded = match load(ctx, path) {
        Ok(loaded) => loaded,
        Err((diagnostics, json)) => {
            if !machine {
                outln(&format!("FAIL {file}: the file cannot be loaded"));
            }
            tally.invalid += 1;
            outcomes.invalid(&file, diagnostics, json);
            return;
        }
    };
    let training = crate::render::progress::train(ctx.bar, &loaded, Parallelism::Auto);
    let report = RunReport::new(&loaded, training);
    // As `run` does: a limit that cut the work short, or episodes that never ended.
    ctx.print_run_warnings(&loaded, &report.training.warnings);
    let mut results = report.expectations.clone();
    // After an update, lines and statements are those of the file as it now is.
    let loaded = if update {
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
        if let Some((d, extra)) = &failed {
            if shown < diagnostic::MAX_SHOWN {
                shown += 1;
                stderr.push_str(&renderer.one(d));
                stderr.push_str(extra);
            } else {
                not_shown += 1;
            }
        }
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
    stderr.push_str(&diagnostic::not_shown(not_shown, &file));
    err(&stderr);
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
    let file = &path.display().to_string();
    let source = loaded.warnings.source.as_str();
    let rewrites = update::plan(source, &loaded, report, results);
    if rewrites.is_empty() {
        return loaded;
    }
    let new = update::apply(source, &rewrites);
    // Never write a file that would not load, or whose expectations would change.
    let reloaded = match crate::load_str(&new, file, ctx.limits) {
        Ok(l) if l.scenario.expectations.len() == loaded.scenario.expectations.len() => l,
        Ok(_) => {
            errln(&format!(
                "error: not updating `{file}`: the rewritten file has other expectations; this is a bug in `rlscript test --update`."
            ));
            return loaded;
        }
        Err(e) => {
            errln(&format!(
                "error: not updating `{file}`: the rewritten file would not load; this is a bug in `rlscript test --update`:"
            ));
            err(&e.to_string());
            return loaded;
        }
    };
    let unchanged = Unchanged {
        stamp,
        content: source.as_bytes(),
    };
    if let Err(e) = files::write_atomically(path, new.as_bytes(), Some(unchanged)) {
        err(&e.render(ctx.style()));
        return loaded;
    }
    let lines = LineIndex::new(&new);
    // Where each expectation's result is, so that many rewrites stay n log n.
    let position: std::collections::BTreeMap<usize, usize> = results
        .iter()
        .enumerate()
        .map(|(i, r)| (r.index, i))
        .collect();
    for rw in &rewrites {
        if let Some(e) = reloaded.scenario.expectations.get(rw.index) {
            // With `--format json` or `junit`, stdout holds the document alone.
            let line = format!(
                "updated {file}:{}: {}",
                lines.line(e.span.start),
                header(&new, e)
            );
            match format {
                TestFormat::Text => outln(&line),
                TestFormat::Json | TestFormat::Junit => errln(&line),
            }
        }
        if let Some(&i) = position.get(&rw.index) {
            results[i].passed = true;
        }
    }
    reloaded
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
