//! Diagnostics: what every phase reports about a file, and the one renderer for them.
//!
//! Each phase has its own error type (a span and a flat kind); they all turn into a
//! [`Diagnostic`] here, which carries byte-offset spans only. Lines and columns are computed
//! when [`render`] hands the diagnostics to miette, for the CLI and the snapshot tests alike,
//! or when [`json`] turns them into data for editors and tools.

use std::collections::HashMap;
use std::fmt;

use miette::{GraphicalReportHandler, GraphicalTheme, LabeledSpan, SourceCode};

use crate::ast::Span;
use crate::render::terminal::{shorten, visible};

mod excerpt;
#[doc(hidden)]
pub mod json;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
/// Whether a diagnostic stops the file from loading.
pub enum Severity {
    /// Reported, but the file still loads and runs.
    Warning,
    /// The file does not load.
    Error,
}

/// One message about a file, at a place in it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    /// An error or a warning.
    pub severity: Severity,
    /// Stable, documented in `docs/diagnostics.md`: `rlgrid::check::unknown_tile`.
    pub code: &'static str,
    /// Lower case, names in backticks.
    pub message: String,
    /// Where in the source it points: byte offsets.
    pub span: Span,
    /// What the label at `span` says.
    pub label: String,
    /// A full sentence that helps fix it.
    pub help: Option<String>,
    /// Secondary places (e.g. where a setting was first given).
    pub related: Vec<(Span, String)>,
}

impl Diagnostic {
    #[must_use]
    /// An error with its stable `code` (`rlgrid::...`), a lower-case message and its span.
    pub fn error(code: &'static str, message: impl Into<String>, span: Span) -> Diagnostic {
        Diagnostic {
            severity: Severity::Error,
            code,
            message: message.into(),
            span,
            label: String::from("here"),
            help: None,
            related: Vec::new(),
        }
    }

    #[must_use]
    /// A warning with its stable `code`, a lower-case message and its span.
    pub fn warning(code: &'static str, message: impl Into<String>, span: Span) -> Diagnostic {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(code, message, span)
        }
    }

    #[must_use]
    /// The label written under the span.
    pub fn with_label(mut self, label: impl Into<String>) -> Diagnostic {
        self.label = label.into();
        self
    }

    #[must_use]
    /// The help line: a full sentence saying what to do.
    pub fn with_help(mut self, help: impl Into<String>) -> Diagnostic {
        self.help = Some(help.into());
        self
    }

    #[must_use]
    /// A second span with its own label (e.g. where a name was first declared).
    pub fn with_related(mut self, span: Span, label: impl Into<String>) -> Diagnostic {
        self.related.push((span, label.into()));
        self
    }

    #[must_use]
    /// Whether this is an error (not a warning).
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// All the diagnostics of one file, with what is needed to render them.
#[derive(Debug, Clone)]
pub struct Diagnostics {
    /// The file name as given: shown in the rendering, never made absolute.
    pub file_name: String,
    /// The text the spans point into.
    pub source: String,
    /// In source order.
    pub items: Vec<Diagnostic>,
}

impl Diagnostics {
    #[must_use]
    /// Whether any of the items is an error.
    pub fn has_errors(&self) -> bool {
        self.items.iter().any(Diagnostic::is_error)
    }

    /// Rendered as text, one diagnostic after another.
    #[must_use]
    pub fn render(&self, style: Style) -> String {
        render(&self.items, &self.file_name, &self.source, style)
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.render(Style::Plain))
    }
}

impl std::error::Error for Diagnostics {}

/// How diagnostics are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// No colour, unicode box drawing, 100 columns: stable enough to snapshot.
    Plain,
    /// Colour for a terminal.
    Color,
}

/// At most this many diagnostics of a file are drawn; the rest are counted in one line.
pub const MAX_SHOWN: usize = 50;
/// A message, label or help is cut to this many characters.
pub const MAX_TEXT_CHARS: usize = 300;
/// At most this many secondary labels are drawn under one diagnostic.
const MAX_RELATED: usize = 8;
/// Lines named in the note under a diagnostic reported once for several places.
const NAMED_LINES: usize = 5;

/// Render diagnostics with miette, each with the file name and its labelled span.
///
/// Bounded whatever the file: a diagnostic that repeats (same code, message, label and
/// help) is drawn once with a count of the other places, at most [`MAX_SHOWN`] are drawn,
/// each shows only an [`excerpt::Excerpt`] of the source, and every text in it has its
/// control characters escaped.
#[must_use]
pub fn render(items: &[Diagnostic], file_name: &str, source: &str, style: Style) -> String {
    let renderer = Renderer::new(file_name, source, style);
    let groups = group_repeats(items);
    let mut out = String::new();
    for group in groups.iter().take(MAX_SHOWN) {
        let item = &items[group[0]];
        out.push_str(&renderer.one(item));
        if group.len() > 1 {
            // In place of the blank line that ends the diagnostic.
            out.pop();
            out.push_str(&repeats_note(&renderer.lines, items, group));
            out.push('\n');
        }
    }
    let hidden: usize = groups.iter().skip(MAX_SHOWN).map(Vec::len).sum();
    out.push_str(&not_shown(hidden, file_name));
    out
}

/// `and 950 more diagnostics in `FILE`, not shown` and a line end; nothing for none.
#[must_use]
pub fn not_shown(hidden: usize, file_name: &str) -> String {
    if hidden == 0 {
        return String::new();
    }
    format!(
        "and {hidden} more diagnostic{} in `{}`, not shown\n",
        if hidden == 1 { "" } else { "s" },
        visible(file_name)
    )
}

/// Draws diagnostics of one file one at a time (for callers that interleave them with
/// other text, such as `rlscript test`); the file's lines are found once.
pub struct Renderer<'s> {
    file_name: &'s str,
    lines: excerpt::Lines<'s>,
    handler: GraphicalReportHandler,
}

impl<'s> Renderer<'s> {
    #[must_use]
    /// A renderer of diagnostics in `source`, shown as from `file_name`.
    pub fn new(file_name: &'s str, source: &'s str, style: Style) -> Renderer<'s> {
        let theme = match style {
            Style::Plain => GraphicalTheme::unicode_nocolor(),
            Style::Color => GraphicalTheme::unicode(),
        };
        let handler = GraphicalReportHandler::new_themed(theme)
            .with_width(100)
            .with_links(false);
        Renderer {
            file_name,
            lines: excerpt::Lines::new(source),
            handler,
        }
    }

    /// One diagnostic, then a blank line.
    #[must_use]
    pub fn one(&self, item: &Diagnostic) -> String {
        let spans: Vec<Span> = std::iter::once(item.span)
            .chain(item.related.iter().take(MAX_RELATED).map(|(s, _)| *s))
            .collect();
        let (excerpt, spans) = excerpt::Excerpt::new(&self.lines, self.file_name, &spans);
        let shown = Shown {
            diagnostic: item,
            excerpt,
            spans,
        };
        let mut out = String::new();
        // Writing into a String cannot fail.
        let _ = self.handler.render_report(&mut out, &shown);
        out.push('\n');
        out
    }
}

/// The indices of `items`, the repeats of one diagnostic together, in order of first place.
fn group_repeats(items: &[Diagnostic]) -> Vec<Vec<usize>> {
    type Key<'a> = (Severity, &'a str, &'a str, &'a str, Option<&'a str>);
    let mut first: HashMap<Key<'_>, usize> = HashMap::new();
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (i, d) in items.iter().enumerate() {
        let key = (
            d.severity,
            d.code,
            &*d.message,
            &*d.label,
            d.help.as_deref(),
        );
        // The map only finds a group; the output follows `groups`, in the items' order.
        let at = *first.entry(key).or_insert_with(|| {
            groups.push(Vec::new());
            groups.len() - 1
        });
        groups[at].push(i);
    }
    groups
}

/// `  = and 3 more like this one, on lines 4, 9, 12`.
fn repeats_note(lines: &excerpt::Lines<'_>, items: &[Diagnostic], group: &[usize]) -> String {
    let mut numbers: Vec<usize> = group[1..]
        .iter()
        .map(|&i| lines.line_number(items[i].span.start))
        .collect();
    numbers.dedup();
    let named: Vec<String> = numbers
        .iter()
        .take(NAMED_LINES)
        .map(ToString::to_string)
        .collect();
    let more = if numbers.len() > NAMED_LINES {
        ", …"
    } else {
        ""
    };
    let places = group.len() - 1;
    format!(
        "  = and {places} more like this one, on line{} {}{more}\n",
        if numbers.len() == 1 { "" } else { "s" },
        named.join(", ")
    )
}

/// A diagnostic bound to its excerpt of the source for miette.
struct Shown<'a> {
    diagnostic: &'a Diagnostic,
    excerpt: excerpt::Excerpt,
    /// The primary span, then the related ones, in the excerpt.
    spans: Vec<miette::SourceSpan>,
}

impl fmt::Debug for Shown<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.diagnostic, f)
    }
}

impl fmt::Display for Shown<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&shown_text(&self.diagnostic.message))
    }
}

/// A message, label or help as drawn: control characters escaped, length capped.
fn shown_text(text: &str) -> String {
    shorten(&visible(text), MAX_TEXT_CHARS).into_owned()
}

impl std::error::Error for Shown<'_> {}

impl miette::Diagnostic for Shown<'_> {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new(self.diagnostic.code))
    }

    fn severity(&self) -> Option<miette::Severity> {
        Some(match self.diagnostic.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
        })
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.diagnostic
            .help
            .as_ref()
            .map(|h| Box::new(shown_text(h)) as Box<dyn fmt::Display>)
    }

    fn source_code(&self) -> Option<&dyn SourceCode> {
        Some(&self.excerpt)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        let d = self.diagnostic;
        let labels = std::iter::once(&d.label)
            .chain(d.related.iter().map(|(_, label)| label))
            .zip(&self.spans)
            .enumerate()
            .map(|(i, (label, span))| {
                let text = Some(shown_text(label));
                if i == 0 {
                    LabeledSpan::new_primary_with_span(text, *span)
                } else {
                    LabeledSpan::new_with_span(text, *span)
                }
            });
        Some(Box::new(labels))
    }
}

/// The closest of `candidates` to `word`, if it is close enough to suggest.
#[must_use]
pub fn suggest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (strsim::jaro_winkler(word, c), c))
        .filter(|(score, _)| *score > 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, c)| c)
}

/// Names in backticks, separated by commas: `` `a`, `b`, `c` ``.
#[must_use]
pub fn backticked<'a>(names: impl IntoIterator<Item = &'a str>) -> String {
    names
        .into_iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The help for an unknown name: "did you mean `x`?" when a candidate is close, otherwise
/// `"{listed} `a`, `b`."` (e.g. `listed` = "the algorithms are").
#[must_use]
pub fn did_you_mean_or_list(word: &str, candidates: &[&str], listed: &str) -> String {
    match suggest(word, candidates.iter().copied()) {
        Some(s) => format!("did you mean `{s}`?"),
        None => format!("{listed} {}.", backticked(candidates.iter().copied())),
    }
}
