//! Loading: text, bytes or a file -> parse ([`crate::syntax`]) -> check ([`crate::check`])
//! -> compile ([`crate::model`]) -> lint, within the [`Limits`]. Gives a [`Loaded`]
//! scenario, or every diagnostic of the file in a [`LoadError`].

use std::collections::BTreeSet;
use std::io::Read as _;
use std::path::Path;

use crate::diagnostic::{Diagnostic, Diagnostics};
use crate::limits::Limits;
use crate::scenario::Scenario;
use crate::{ast, check, files, lint, model, syntax};

/// Why a file could not be loaded.
#[derive(Debug)]
#[non_exhaustive]
pub enum LoadError {
    /// The file could not be read (missing, a directory, no permission).
    Io {
        /// The path as it was given (never made absolute).
        path: String,
        /// What reading it failed with.
        error: std::io::Error,
    },
    /// The file was read and has errors; the diagnostics say where.
    Invalid(Diagnostics),
}

impl std::fmt::Display for LoadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LoadError::Io { path, error } => match error.kind() {
                // The OS's own words carry an error number and vary by platform.
                std::io::ErrorKind::NotFound => write!(f, "cannot read `{path}`: no such file"),
                std::io::ErrorKind::PermissionDenied => {
                    write!(f, "cannot read `{path}`: permission denied")
                }
                _ => write!(f, "cannot read `{path}`: {error}"),
            },
            LoadError::Invalid(d) => write!(f, "{d}"),
        }
    }
}

impl std::error::Error for LoadError {}

/// A checked scenario, its compiled model, and the warnings found on the way.
///
/// Plain data: its fields are public, to read and to adjust (fewer runs or episodes, as the
/// command line's overrides do) before solving or training.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The checked scenario, every name resolved.
    pub scenario: Scenario,
    /// Its compiled model: the single source of the dynamics.
    pub mdp: model::Mdp,
    /// Warnings (never errors): rendered with [`Diagnostics::render`] like errors are.
    pub warnings: Diagnostics,
    /// The limits it was loaded under; solving and training keep to them too.
    pub limits: Limits,
}

impl Loaded {
    /// The maps of a changing environment (`grid after N steps`), 1 for a fixed one.
    #[must_use]
    pub fn maps(&self) -> usize {
        self.mdp.earlier.len() + 1
    }

    /// The scenario as it is during its `k`-th map (1: the first grid; [`Loaded::maps`]:
    /// the final one, the scenario itself), as a fixed environment of that map alone:
    /// for `solve --map K`. `None` when there is no such map.
    #[must_use]
    pub fn map(&self, k: usize) -> Option<Loaded> {
        if k == self.maps() {
            return Some(self.clone());
        }
        let earlier = self.mdp.earlier.get(k.checked_sub(1)?)?;
        let cells = self.scenario.earlier.get(k - 1)?.cells.clone();
        let scenario = Scenario {
            cells,
            earlier: Vec::new(),
            ..self.scenario.clone()
        };
        Some(Loaded {
            scenario,
            mdp: earlier.mdp.clone(),
            warnings: self.warnings.clone(),
            limits: self.limits,
        })
    }
}

/// Parse, check and compile a scenario from its text. `file_name` is only used in
/// diagnostics and as the scenario's name when the file gives none.
///
/// # Errors
/// [`LoadError::Invalid`] with every diagnostic of the file when it has any error.
pub fn load_str(source: &str, file_name: &str, limits: Limits) -> Result<Loaded, LoadError> {
    let (file, syntax_errors) = syntax::parse(source);
    let unparsed = unparsed_statements(source, &syntax_errors);
    let mut items: Vec<Diagnostic> = syntax_errors.into_iter().map(Diagnostic::from).collect();
    let stem = Path::new(file_name).file_stem().map_or_else(
        || file_name.to_owned(),
        |s| s.to_string_lossy().into_owned(),
    );
    // A file in which no statement parsed has its syntax errors (or `syntax::empty`);
    // the checker would only add that there is no grid.
    let (scenario, check_errors) = if file.items.is_empty() {
        (None, Vec::new())
    } else {
        check::check_errors(&file, source, &stem, limits)
    };
    // A statement that did not parse is missing from the AST: what the checker says
    // about its absence (no grid, symbols not in the legend, ...) would only repeat that.
    items.extend(
        check_errors
            .into_iter()
            .filter(|e| !follows_from(&e.kind, &unparsed))
            .map(check::CheckError::into_diagnostic),
    );
    items.sort_by_key(|d| d.span.start);
    let diagnostics = |items| Diagnostics {
        file_name: file_name.to_owned(),
        source: source.to_owned(),
        items,
    };
    match scenario {
        Some(scenario) if !items.iter().any(Diagnostic::is_error) => {
            // Refused before any of it is allocated; compiling within the budget as well
            // keeps a bound that missed a case from exhausting memory.
            let budget = outcome_budget(&scenario, limits);
            let bound = model::outcome_bound(&scenario);
            let compiled = if bound > budget {
                Err(bound)
            } else {
                model::compile_within(&scenario, budget).map_err(|e| e.outcomes)
            };
            let mdp = match compiled {
                Ok(mdp) => mdp,
                Err(outcomes) => {
                    items.push(model_too_large(&scenario, outcomes, limits));
                    return Err(LoadError::Invalid(diagnostics(items)));
                }
            };
            let too_long = check::check_steps(&scenario.learners, &mdp, limits);
            if !too_long.is_empty() {
                items.extend(too_long);
                return Err(LoadError::Invalid(diagnostics(items)));
            }
            items.extend(lint::lint(&scenario, &mdp));
            Ok(Loaded {
                scenario,
                mdp,
                warnings: diagnostics(items),
                limits,
            })
        }
        _ => {
            if !items.iter().any(Diagnostic::is_error) {
                items.push(silent_rejection(source));
            }
            Err(LoadError::Invalid(diagnostics(items)))
        }
    }
}

/// What a file rejected without an error says: a check that gives up must report why,
/// and when one does not (a bug), the user still gets a diagnostic and exit code 2
/// rather than a silent failure.
fn silent_rejection(source: &str) -> Diagnostic {
    Diagnostic::error(
        "rlgrid::check::internal",
        "the checker rejected this file without saying why",
        ast::Span::new(0, source.chars().next().map_or(0, char::len_utf8)),
    )
    .with_help("this is a bug in rlscript: please report it with the file")
}

/// How many outcomes the model may have: what the tables leave of `--max-memory`.
fn outcome_budget(scenario: &Scenario, limits: Limits) -> u64 {
    let states = (scenario.rows * scenario.cols) as u64;
    let actions = scenario.actions.len() as u64;
    let tables = check::kept_bytes(states, actions, &scenario.learners)
        .saturating_add(check::model_bytes_without_outcomes(states, actions));
    limits.max_memory.saturating_sub(tables) / model::outcome_bytes(scenario)
}

/// The `grid` keyword: where a diagnostic about the whole grid points.
pub(crate) fn grid_keyword(scenario: &Scenario) -> ast::Span {
    let start = scenario.spans.grid.start;
    ast::Span::new(start, start + "grid".len())
}

/// The model may have `outcomes` outcomes, more than the memory limit leaves room for.
fn model_too_large(scenario: &Scenario, outcomes: u64, limits: Limits) -> Diagnostic {
    let bytes = model::outcome_bytes(scenario);
    Diagnostic::error(
        "rlgrid::check::memory_limit",
        format!(
            "the model of {} cells may have {outcomes} outcomes ({} MB), more than the memory limit of {} MB leaves room for",
            scenario.rows * scenario.cols,
            outcomes.saturating_mul(bytes).div_ceil(1_000_000),
            limits.max_memory / 1_000_000
        ),
        grid_keyword(scenario),
    )
    .with_label("every cell, action, slip and gust of wind makes outcomes")
    .with_help("use a smaller grid, fewer actions, slips or stochastic winds, or raise the limit with `--max-memory`.")
}

/// The first words of the top-level statements with a syntax error (a warning is not one).
/// A bad line inside a block loses only that line: a learner setting that starts with
/// `start` says nothing about the start tiles.
fn unparsed_statements<'s>(source: &'s str, errors: &[syntax::SyntaxError]) -> BTreeSet<&'s str> {
    errors
        .iter()
        .filter(|e| !matches!(e.kind, syntax::SyntaxErrorKind::MixedLineEndings { .. }))
        .filter(|e| e.context == syntax::Context::TopLevel)
        .filter_map(|e| {
            let at = e.span.start.min(source.len());
            let line_start = source[..at].rfind('\n').map_or(0, |i| i + 1);
            source[line_start..].split_whitespace().next()
        })
        .collect()
}

/// Whether a check diagnostic only says that one of these statements is missing.
fn follows_from(kind: &check::CheckErrorKind, unparsed: &BTreeSet<&str>) -> bool {
    use check::{CheckErrorKind as Kind, ExpectError, GridError};
    let any = |words: &[&str]| words.iter().any(|w| unparsed.contains(w));
    match kind {
        Kind::Grid(GridError::NoGrid) => any(&["grid"]),
        Kind::Grid(GridError::UnknownTile { .. })
        | Kind::Expect(ExpectError::NoSuchTile { .. }) => any(&["tiles", "legend"]),
        Kind::Grid(GridError::NoStart) => any(&["start", "tiles", "legend"]),
        Kind::Expect(ExpectError::UnknownLearner { .. }) => any(&["learner"]),
        _ => false,
    }
}

/// Read, parse, check and compile a scenario file.
///
/// # Errors
/// [`LoadError::Io`] when the file cannot be read (missing, not a regular file),
/// [`LoadError::Invalid`] when it has errors (including bytes that are not UTF-8).
pub fn load_path(path: &Path, limits: Limits) -> Result<Loaded, LoadError> {
    let name = path.display().to_string();
    let io = |error| LoadError::Io {
        path: name.clone(),
        error,
    };
    // A directory, FIFO or device is refused before it is opened: reading one fails
    // differently per platform, blocks, or never ends.
    let bytes = files::read_regular(path, limits.max_input_bytes).map_err(io)?;
    load_bytes(&bytes, &name, limits)
}

/// Read up to `max + 1` bytes: enough to tell a file over the limit, never an unbounded
/// stream into memory.
///
/// # Errors
/// What reading fails with.
pub fn read_at_most(reader: impl std::io::Read, max: u64) -> std::io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    reader.take(max.saturating_add(1)).read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// The diagnostic of input longer than `--max-input-bytes`. Its source is only the start
/// of the first line (printable characters), for the snippet: the rest was not all read.
fn too_large(bytes: &[u8], file_name: &str, max: u64) -> LoadError {
    let first_line = bytes.split(|&b| b == b'\n').next().unwrap_or_default();
    let shown = String::from_utf8_lossy(&first_line[..first_line.len().min(80)]);
    let source: String = shown.chars().filter(|c| !c.is_control()).collect();
    let end = source.chars().next().map_or(0, char::len_utf8);
    LoadError::Invalid(Diagnostics {
        file_name: file_name.to_owned(),
        items: vec![
            Diagnostic::error(
                "rlgrid::syntax::too_large",
                format!("the file is larger than the limit of {max} bytes"),
                ast::Span::new(0, end),
            )
            .with_label(format!("more than {max} bytes"))
            .with_help("raise the limit with `--max-input-bytes` if you mean it."),
        ],
        source,
    })
}

/// Parse, check and compile a scenario from raw bytes, which need not be UTF-8 (the
/// first invalid byte is reported as `rlgrid::syntax::not_utf8`).
///
/// # Errors
/// As [`load_str`], and [`LoadError::Invalid`] for bytes that are not UTF-8 or more of them
/// than [`Limits::max_input_bytes`].
pub fn load_bytes(bytes: &[u8], file_name: &str, limits: Limits) -> Result<Loaded, LoadError> {
    if u64::try_from(bytes.len()).map_or(true, |n| n > limits.max_input_bytes) {
        return Err(too_large(bytes, file_name, limits.max_input_bytes));
    }
    match std::str::from_utf8(bytes) {
        Ok(source) => load_str(source, file_name, limits),
        Err(e) => {
            let at = e.valid_up_to();
            // The text up to the bad byte as it is, so the span lands on the right line;
            // the rest lossily, for the snippet.
            let mut source = String::from_utf8_lossy(&bytes[..at]).into_owned();
            let start = source.len();
            source.push_str(&String::from_utf8_lossy(&bytes[at..]));
            let end = source[start..]
                .chars()
                .next()
                .map_or(start, |c| start + c.len_utf8());
            Err(LoadError::Invalid(Diagnostics {
                file_name: file_name.to_owned(),
                source,
                items: vec![
                    Diagnostic::error(
                        "rlgrid::syntax::not_utf8",
                        "the file is not valid UTF-8",
                        ast::Span::new(start, end),
                    )
                    .with_label(format!("invalid byte at offset {at}"))
                    .with_help("save the file as UTF-8."),
                ],
            }))
        }
    }
}

impl Scenario {
    /// Parse and check a scenario from text.
    ///
    /// # Errors
    /// The diagnostics of the file when it has any error.
    pub fn from_str(source: &str, file_name: &str) -> Result<Scenario, LoadError> {
        load_str(source, file_name, Limits::default()).map(|l| l.scenario)
    }

    /// Read, parse and check a scenario file.
    ///
    /// # Errors
    /// As [`load_path`].
    pub fn from_path(path: impl AsRef<Path>) -> Result<Scenario, LoadError> {
        load_path(path.as_ref(), Limits::default()).map(|l| l.scenario)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn codes(source: &str) -> Vec<&'static str> {
        match load_str(source, "t.rlgrid", Limits::default()) {
            Err(LoadError::Invalid(d)) => d.items.iter().map(|d| d.code).collect(),
            other => panic!("expected diagnostics, got {other:?}"),
        }
    }

    #[test]
    fn a_statement_that_did_not_parse_is_not_also_reported_missing() {
        // `grid` does not parse: its syntax error stands alone, without `no_grid`.
        let broken_grid = "grid S.G\ntiles {\n  . floor\n}\n";
        let found = codes(broken_grid);
        assert!(!found.contains(&"rlgrid::check::no_grid"), "{found:?}");
        assert!(
            found.iter().any(|c| c.starts_with("rlgrid::syntax::")),
            "{found:?}"
        );
        // With no `grid` statement at all, the checker says so.
        let no_grid = "tiles {\n  . floor\n}\n";
        assert!(codes(no_grid).contains(&"rlgrid::check::no_grid"));
    }
}
