//! Diagnostics: what every phase reports about a file, and the one renderer for them.
//!
//! Each phase has its own error type (a span and a flat kind); they all turn into a
//! [`Diagnostic`] here, which carries byte-offset spans only. Lines and columns are computed
//! when [`render`] hands the diagnostics to miette, for the CLI and the snapshot tests alike.

mod window;

use std::fmt;

use miette::{GraphicalReportHandler, GraphicalTheme, LabeledSpan, NamedSource, SourceCode};

use crate::ast::Span;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    Warning,
    Error,
}

/// One message about a file, at a place in it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    pub severity: Severity,
    /// Stable, documented in `docs/diagnostics.md`: `rlgrid::check::unknown_tile`.
    pub code: &'static str,
    /// Lower case, names in backticks.
    pub message: String,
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
    pub fn warning(code: &'static str, message: impl Into<String>, span: Span) -> Diagnostic {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(code, message, span)
        }
    }

    #[must_use]
    pub fn with_label(mut self, label: impl Into<String>) -> Diagnostic {
        self.label = label.into();
        self
    }

    #[must_use]
    pub fn with_help(mut self, help: impl Into<String>) -> Diagnostic {
        self.help = Some(help.into());
        self
    }

    #[must_use]
    pub fn with_related(mut self, span: Span, label: impl Into<String>) -> Diagnostic {
        self.related.push((span, label.into()));
        self
    }

    #[must_use]
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

/// All the diagnostics of one file, with what is needed to render them.
#[derive(Debug, Clone)]
pub struct Diagnostics {
    pub file_name: String,
    pub source: String,
    pub items: Vec<Diagnostic>,
}

impl Diagnostics {
    #[must_use]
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

/// Render diagnostics with miette, each with the file name and its labelled span.
#[must_use]
pub fn render(items: &[Diagnostic], file_name: &str, source: &str, style: Style) -> String {
    Renderer::new(file_name, source, style).render(items)
}

/// Renders the diagnostics of one file, a few at a time if need be, from its source indexed
/// once: n diagnostics cost n log n, not n times the length of the file.
pub struct Renderer {
    handler: GraphicalReportHandler,
    file_name: String,
    source: window::Windowed,
    source_len: usize,
}

impl Renderer {
    #[must_use]
    pub fn new(file_name: &str, source: &str, style: Style) -> Renderer {
        let theme = match style {
            Style::Plain => GraphicalTheme::unicode_nocolor(),
            Style::Color => GraphicalTheme::unicode(),
        };
        Renderer {
            handler: GraphicalReportHandler::new_themed(theme)
                .with_width(100)
                .with_links(false),
            file_name: file_name.to_owned(),
            source: window::Windowed::new(source),
            source_len: source.len(),
        }
    }

    /// The diagnostics as text, one after another.
    #[must_use]
    pub fn render(&self, items: &[Diagnostic]) -> String {
        let mut out = String::new();
        for item in items {
            let shown = Shown {
                diagnostic: item,
                source: NamedSource::new(&self.file_name, self.source.clone()),
                source_len: self.source_len,
            };
            // Writing into a String cannot fail.
            let _ = self.handler.render_report(&mut out, &shown);
            out.push('\n');
        }
        out
    }
}

/// A diagnostic bound to its source for miette.
struct Shown<'a> {
    diagnostic: &'a Diagnostic,
    source: NamedSource<window::Windowed>,
    source_len: usize,
}

impl Shown<'_> {
    fn clamp(&self, span: Span) -> miette::SourceSpan {
        let start = span.start.min(self.source_len);
        let end = span.end.clamp(start, self.source_len);
        Span::new(start, end).into()
    }
}

impl fmt::Debug for Shown<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.diagnostic, f)
    }
}

impl fmt::Display for Shown<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.diagnostic.message)
    }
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
            .map(|h| Box::new(h) as Box<dyn fmt::Display>)
    }

    fn source_code(&self) -> Option<&dyn SourceCode> {
        Some(&self.source)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        let d = self.diagnostic;
        let primary = LabeledSpan::new_primary_with_span(Some(d.label.clone()), self.clamp(d.span));
        let related = d.related.iter().map(|(span, label)| {
            LabeledSpan::new_with_span(Some(label.clone()), self.clamp(*span))
        });
        Some(Box::new(std::iter::once(primary).chain(related)))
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
