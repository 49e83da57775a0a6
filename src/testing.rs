//! `rlscript test`: run scenario files and report their `expect` statements.
//!
//! Takes paths (files, or directories searched recursively for `*.rlgrid`), gives one
//! `PASS`/`FAIL file:line: statement` line per expectation on stdout, a diagnostic for each
//! failure on stderr, a closing `N passed, N failed` line, and an exit code: 2 when any file
//! could not be loaded, else 1 when any expectation failed, else 0. With `--update`, failing
//! `policy snapshot` bodies are rewritten first ([`crate::update`]), unless `CI` is set.
//! `--format json` and `--format junit` put the JSON or the JUnit XML alone on stdout;
//! `--partition K/N` tests a deterministic share of the files ([`Partition`]).
//!
//! This module renders for the command, so it formats numbers (4 decimals).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

mod partition;

pub use partition::Partition;

use crate::Loaded;
use crate::ast::Span;
use crate::cli::{Ctx, TestFormat, err, errln, outln};
use crate::diagnostic::{self, Diagnostic};
use crate::expect::{ExpectationResult, GreedyPath, Observed};
use crate::files::{self, Stamp, Unchanged};
use crate::learn::Parallelism;
use crate::render::describe::{LineIndex, quantity_name, statement};
use crate::render::json::{TestFile, TestReport};
use crate::render::junit::{self, Case, Outcome, Suite};
use crate::render::terminal::pad_right;
use crate::report::RunReport;
use crate::scenario::{ArtCell, Claim, Expectation, Misfit, PathCheck, PolicyArt};
use crate::update::{self, art_rows, cell_token, glyph};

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
        self.format != TestFormat::Text
    }

    fn invalid(&mut self, file: &str, diagnostics: String) {
        match self.format {
            TestFormat::Json => self.json.push(TestFile::invalid(file)),
            TestFormat::Junit => self.junit.push(Suite::invalid(file, diagnostics)),
            TestFormat::Text => {}
        }
    }
}

/// Run the `test` subcommand.
pub(crate) fn run(
    ctx: &Ctx,
    paths: &[PathBuf],
    update: bool,
    format: TestFormat,
    partition: Option<Partition>,
) -> ExitCode {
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
            let line = format!(
                "error: {}",
                crate::LoadError::Io {
                    path: path.clone(),
                    error
                }
            );
            errln(&line);
            tally.invalid += 1;
            outcomes.invalid(&path, line);
        }
        if none {
            let line = format!("error: no `.rlgrid` file under `{}`", path.display());
            errln(&line);
            tally.invalid += 1;
            outcomes.invalid(&path.display().to_string(), line);
        }
    }
    for (i, file) in files.iter().enumerate() {
        if partition.is_none_or(|p| p.holds(i)) {
            test_file(ctx, file, update, &mut outcomes, &mut tally);
        }
    }
    match format {
        TestFormat::Json => crate::cli::out_json(TestReport::new(outcomes.json).to_json()),
        TestFormat::Junit => crate::cli::out(&junit::render(&outcomes.junit)),
        TestFormat::Text => outln(&crate::render::text::closing_line(
            tally.passed,
            tally.failed + tally.invalid,
            0,
        )),
    }
    if tally.invalid > 0 {
        ExitCode::from(crate::cli::INVALID)
    } else if tally.failed > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// The scenario files named by `path`: itself, or every `*.rlgrid` below it, sorted; and
/// the entries that could not be read (a directory that cannot be listed is reported and
/// the walk goes on with the rest). Links to directories are not followed, so a walk ends.
fn collect(path: &Path) -> (Vec<PathBuf>, Vec<(PathBuf, std::io::Error)>) {
    let mut out = Vec::new();
    let mut unreadable = Vec::new();
    match std::fs::metadata(path) {
        Ok(meta) if meta.is_dir() => {}
        Ok(_) => return (vec![path.to_path_buf()], unreadable),
        Err(e) => return (out, vec![(path.to_path_buf(), e)]),
    }
    let mut stack = vec![path.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let entries = match std::fs::read_dir(&dir) {
            Ok(entries) => entries,
            Err(e) => {
                unreadable.push((relative(dir), e));
                continue;
            }
        };
        for entry in entries {
            let entry = match entry {
                Ok(entry) => entry,
                Err(e) => {
                    unreadable.push((relative(dir.clone()), e));
                    continue;
                }
            };
            let p = entry.path();
            match entry.file_type() {
                Ok(t) if t.is_dir() => stack.push(p),
                Ok(_) if p.extension().is_some_and(|e| e == "rlgrid") => out.push(relative(p)),
                Ok(_) => {}
                Err(e) => unreadable.push((relative(p), e)),
            }
        }
    }
    out.sort();
    unreadable.sort_by(|a, b| a.0.cmp(&b.0));
    (out, unreadable)
}

/// `./a.rlgrid` reads better as `a.rlgrid`; the path stays relative.
fn relative(p: PathBuf) -> PathBuf {
    p.strip_prefix("./").map(Path::to_path_buf).unwrap_or(p)
}

/// Run one file: its lines on stdout (none for JSON or JUnit), failure diagnostics on
/// stderr, its record in `outcomes`.
fn test_file(ctx: &Ctx, path: &Path, update: bool, outcomes: &mut Outcomes, tally: &mut Tally) {
    let file = path.display().to_string();
    let machine = outcomes.machine();
    // Taken before the file is read: `--update` writes only while the file is as read.
    let stamp = update.then(|| Stamp::of(path).ok()).flatten();
    let loaded = match ctx.load_or_diagnostics(path) {
        Ok(loaded) => loaded,
        Err(diagnostics) => {
            if !machine {
                outln(&format!("FAIL {file}: the file cannot be loaded"));
            }
            tally.invalid += 1;
            outcomes.invalid(&file, diagnostics);
            return;
        }
    };
    let report = crate::render::progress::run_report(ctx.bar, &loaded, &file, Parallelism::Auto);
    let mut results = report.expectations.clone();
    // After an update, lines and statements are those of the file as it now is.
    let loaded = if update {
        bless(ctx, path, stamp, loaded, &report, &mut results, machine)
    } else {
        loaded
    };
    let source = loaded.warnings.source.as_str();
    let renderer = diagnostic::Renderer::new(&file, source, ctx.style());
    let junit = (outcomes.format == TestFormat::Junit)
        .then(|| diagnostic::Renderer::new(&file, source, diagnostic::Style::Plain));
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
    machine: bool,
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
            if machine {
                errln(&line);
            } else {
                outln(&line);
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
    match &e.claim {
        Claim::Policy { body_span, .. } if body_span.start >= e.span.start => source
            .get(e.span.start..body_span.start)
            .unwrap_or_default()
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" "),
        _ => statement(source, e),
    }
}

fn num(x: f64) -> String {
    format!("{x:.4}")
}

/// The diagnostic of a failed expectation and text to print after it (policy grids).
fn failure(
    loaded: &Loaded,
    report: &RunReport,
    e: &Expectation,
    r: &ExpectationResult,
) -> (Diagnostic, String) {
    let base = Diagnostic::error(
        "rlgrid::expect::failed",
        "this expectation does not hold",
        Span::new(e.span.start, e.span.end),
    );
    let (label, help, extra) = failure_parts(loaded, report, e, r);
    (base.with_label(label).with_help(help), extra)
}

/// The label, help and text after the diagnostic of a failed expectation.
fn failure_parts(
    loaded: &Loaded,
    report: &RunReport,
    e: &Expectation,
    r: &ExpectationResult,
) -> (String, String, String) {
    match (&r.observed, &e.claim) {
        (
            Observed::Runs {
                holding,
                runs,
                required,
            },
            _,
        ) => (
            format!("held in {holding} of {runs} runs"),
            format!(
                "expected it to hold in at least {:.1}% of runs, it held in {:.1}%.",
                required * 100.0,
                share(*holding, *runs) * 100.0
            ),
            String::new(),
        ),
        (
            Observed::EveryRun {
                holding,
                runs,
                failure: Some((run, observed)),
            },
            _,
        ) => {
            let one = ExpectationResult {
                observed: (**observed).clone(),
                ..r.clone()
            };
            let (label, help, extra) = failure_parts(loaded, report, e, &one);
            (
                format!("held in {holding} of {runs} runs; run {}: {label}", run + 1),
                format!(
                    "without `in at least P% of runs` it must hold in every run. In run {}: {help}",
                    run + 1
                ),
                extra,
            )
        }
        (
            Observed::Policy {
                actions, differing, ..
            },
            claim,
        ) => policy_failure(loaded, report, claim, actions, differing),
        (Observed::Path(path), Claim::Path(check)) => path_failure(loaded, path, check),
        (Observed::Action(got), Claim::ActionAt { cell, action }) => {
            let got = got.map_or_else(|| String::from("no action"), |a| format!("`{}`", a.name()));
            (
                format!("the greedy action is {got}"),
                format!(
                    "expected `{}` at ({}, {}), the greedy action there is {got}.",
                    action.name(),
                    cell.row,
                    cell.col
                ),
                String::new(),
            )
        }
        (
            observed,
            Claim::Number {
                quantity,
                cmp,
                value,
                tolerance,
            },
        ) => {
            let within = if *tolerance > crate::expect::TIE_TOLERANCE {
                format!(" within {}", num(*tolerance))
            } else {
                String::new()
            };
            let expected = format!(
                "{} {} {}{within}",
                quantity_name(quantity),
                cmp.symbol(),
                num(*value)
            );
            match observed {
                Observed::Number(x) => (
                    format!("actual {}", num(*x)),
                    format!(
                        "expected `{expected}`, actual {} (difference {}).",
                        num(*x),
                        num(x - value)
                    ),
                    String::new(),
                ),
                other => undefined(&expected, other),
            }
        }
        (
            observed,
            Claim::Versus {
                quantity,
                cmp,
                other,
                other_quantity,
            },
        ) => {
            let other_name = match other {
                crate::scenario::Subject::Optimal => "optimal",
                crate::scenario::Subject::Learner(i) => loaded.scenario.learners[*i].name.as_str(),
            };
            let expected = format!(
                "{} {} {other_name} {}",
                quantity_name(quantity),
                cmp.symbol(),
                quantity_name(other_quantity)
            );
            match (observed, &r.other) {
                (Observed::Number(x), Some(Observed::Number(y))) => (
                    format!("actual {} vs {}", num(*x), num(*y)),
                    format!(
                        "expected `{expected}`: this side is {}, `{other_name}` is {}.",
                        num(*x),
                        num(*y)
                    ),
                    String::new(),
                ),
                (Observed::Number(_), Some(o)) => undefined(&expected, o),
                (o, _) => undefined(&expected, o),
            }
        }
        (other, _) => (
            String::from("does not hold"),
            format!("observed {}.", describe(other)),
            String::new(),
        ),
    }
}

#[allow(clippy::cast_precision_loss)]
fn share(part: usize, whole: usize) -> f64 {
    if whole == 0 {
        0.0
    } else {
        part as f64 / whole as f64
    }
}

fn undefined(expected: &str, observed: &Observed) -> (String, String, String) {
    (
        String::from("undefined"),
        format!("expected `{expected}`, but {}.", describe(observed)),
        String::new(),
    )
}

fn describe(observed: &Observed) -> String {
    match observed {
        Observed::Number(x) => num(*x),
        Observed::Undefined(why) => (*why).to_owned(),
        Observed::Path(p) => format!("the path `{}`", moves(p)),
        Observed::Action(a) => {
            a.map_or_else(|| String::from("no action"), |a| format!("`{}`", a.name()))
        }
        Observed::Policy { differing, .. } => format!("{} differing cells", differing.len()),
        Observed::Runs { holding, runs, .. } | Observed::EveryRun { holding, runs, .. } => {
            format!("{holding} of {runs} runs")
        }
    }
}

fn moves(path: &GreedyPath) -> String {
    path.moves.iter().map(|a| glyph(*a)).collect()
}

fn path_failure(loaded: &Loaded, path: &GreedyPath, check: &PathCheck) -> (String, String, String) {
    let n = path.moves.len();
    let ending = if path.looped {
        String::from("it loops and never ends")
    } else if path.reached_goal {
        String::from("it reaches a goal")
    } else {
        let end = path.cells.last().copied().unwrap_or(0);
        let c = loaded.scenario.cell_of(end);
        format!("it ends at ({}, {}) without reaching a goal", c.row, c.col)
    };
    let label = format!("the greedy path is `{}` ({n} moves)", moves(path));
    let help = match check {
        PathCheck::ReachesGoal => format!("expected the greedy path to reach a goal; {ending}."),
        PathCheck::Length(cmp, k) => {
            format!(
                "expected a path length {} {k}, the path has {n} moves; {ending}.",
                cmp.symbol()
            )
        }
        PathCheck::Avoids { tiles, name } => {
            let at = path
                .cells
                .iter()
                .find(|&&s| tiles.contains(&loaded.scenario.cells[s]))
                .map(|&s| loaded.scenario.cell_of(s));
            match at {
                Some(c) => format!(
                    "expected the path to avoid `{name}`, it enters ({}, {}).",
                    c.row, c.col
                ),
                None => format!("expected the path to avoid `{name}`; {ending}."),
            }
        }
        PathCheck::Moves(expected) => format!(
            "expected the path `{}` ({} moves), the greedy path is `{}` ({n} moves); {ending}.",
            expected.iter().map(|a| glyph(*a)).collect::<String>(),
            expected.len(),
            moves(path)
        ),
    };
    (label, help, String::new())
}

fn policy_failure(
    loaded: &Loaded,
    report: &RunReport,
    claim: &Claim,
    actions: &[Option<crate::scenario::Action>],
    differing: &[usize],
) -> (String, String, String) {
    let scenario = &loaded.scenario;
    let learned = art_rows(scenario, actions);
    let (expected, what): (Option<Vec<Vec<String>>>, &str) = match claim {
        Claim::Policy {
            art:
                Some(PolicyArt {
                    misfit: Some(misfit),
                    ..
                }),
            ..
        } => return stale_failure(misfit, &learned, differing),
        Claim::Policy { art: Some(art), .. } => (
            Some(
                (0..scenario.rows)
                    .map(|r| {
                        (0..scenario.cols)
                            .map(|c| {
                                let s = r * scenario.cols + c;
                                match art.cells[s] {
                                    ArtCell::Any => String::from("?"),
                                    ArtCell::Action(a) => glyph(a).to_string(),
                                    ArtCell::Tile => cell_token(scenario, s, None),
                                }
                            })
                            .collect()
                    })
                    .collect(),
            ),
            "expected",
        ),
        Claim::Optimal => (
            Some(art_rows(
                scenario,
                &update::greedy_actions(loaded, report, crate::scenario::Subject::Optimal),
            )),
            "optimal",
        ),
        _ => (None, ""),
    };
    let Some(expected) = expected else {
        return (
            String::from("the snapshot is empty"),
            String::from(
                "run `rlscript test --update` to fill the snapshot in with the learned policy, then review and commit it.",
            ),
            format!(
                "  learned policy:\n{}\n\n",
                side_by_side(None, &learned, &[])
            ),
        );
    };
    let n = differing.len();
    let cells = if n == 1 {
        "cell differs"
    } else {
        "cells differ"
    };
    let help = match claim {
        Claim::Policy { snapshot: true, .. } => format!(
            "{what} | learned: cells marked `*` differ. If the new policy is right, run `rlscript test --update`."
        ),
        _ => format!("{what} | learned: cells marked `*` differ."),
    };
    (
        format!("{n} {cells} from the {what} policy"),
        help,
        format!(
            "  {what} | learned\n{}\n\n",
            side_by_side(Some(&expected), &learned, differing)
        ),
    )
}

/// A snapshot body that no longer fits the map, beside the learned policy.
fn stale_failure(
    misfit: &Misfit,
    learned: &[Vec<String>],
    differing: &[usize],
) -> (String, String, String) {
    (
        String::from("the snapshot no longer fits the map"),
        format!(
            "{}: the map changed since the snapshot was taken. If the new policy is right, run `rlscript test --update`.",
            misfit.reason
        ),
        format!(
            "  snapshot | learned\n{}\n\n",
            side_by_side(Some(&misfit.drawn), learned, differing)
        ),
    )
}

/// Two grids side by side, `expected | learned`, differing cells marked `*` on both sides.
fn side_by_side(
    expected: Option<&[Vec<String>]>,
    learned: &[Vec<String>],
    differing: &[usize],
) -> String {
    let width = learned
        .iter()
        .chain(expected.into_iter().flatten())
        .flatten()
        .map(|t| t.chars().count())
        .max()
        .unwrap_or(1);
    let cols = learned.first().map_or(0, Vec::len);
    let draw = |row: usize, cells: &[String]| -> String {
        cells
            .iter()
            .enumerate()
            .map(|(c, t)| {
                let mark = if differing.contains(&(row * cols + c)) {
                    '*'
                } else {
                    ' '
                };
                format!("{}{mark}", pad_right(t, width))
            })
            .collect::<Vec<_>>()
            .join(" ")
    };
    let Some(expected) = expected else {
        return learned
            .iter()
            .enumerate()
            .map(|(r, row)| format!("  {}", draw(r, row)).trim_end().to_owned())
            .collect::<Vec<_>>()
            .join("\n");
    };
    // A stale snapshot may have other rows and columns than the grid: the left side is
    // padded to its widest row, and a side without the row is left blank.
    let left: Vec<String> = expected
        .iter()
        .enumerate()
        .map(|(r, row)| draw(r, row))
        .collect();
    let left_width = left.iter().map(|l| l.chars().count()).max().unwrap_or(0);
    (0..learned.len().max(left.len()))
        .map(|r| {
            let l = left.get(r).map_or("", String::as_str);
            let right = learned.get(r).map_or_else(String::new, |row| draw(r, row));
            format!("  {} | {right}", pad_right(l, left_width))
                .trim_end()
                .to_owned()
        })
        .collect::<Vec<_>>()
        .join("\n")
}
