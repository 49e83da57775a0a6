//! The checker's mistakes as data: each check reports a [`CheckError`], a kind that carries
//! what the message needs and the span it is about; [`CheckError::into_diagnostic`] renders
//! the code, message, label, related places and help, once, when checking is over.
//!
//! One kind enum per topic (the file's statements, learners, ...), each in `error/`, with
//! `code()` and the rendering of its variants next to each other, so a diagnostic is written
//! in one place. Every code is listed in `docs/diagnostics.md` (`tests/suite/docs.rs`).

mod expect;
mod grid;
mod learner;
mod phases;
mod predict;
mod settings;
mod states;
mod sweep;
mod tiles;

pub use expect::ExpectError;
pub use grid::GridError;
pub use learner::LearnerError;
pub use phases::PhaseError;
pub use predict::PredictError;
pub use settings::{DrawnMisuse, NumberError, SettingError, Sum};
pub use states::StatesError;
pub use sweep::SweepError;
pub use tiles::TileError;

use crate::ast::Span;
use crate::diagnostic::Diagnostic;

/// One mistake found by the checker.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckError {
    pub kind: CheckErrorKind,
    /// Where the label points.
    pub span: Span,
}

/// What the mistake is, by topic.
#[derive(Debug, Clone, PartialEq)]
pub enum CheckErrorKind {
    Expect(ExpectError),
    Grid(GridError),
    Learner(LearnerError),
    Phase(PhaseError),
    Predict(PredictError),
    Number(NumberError),
    Setting(SettingError),
    States(StatesError),
    Sweep(SweepError),
    Tile(TileError),
    /// A diagnostic written where it was found: the topics that have no kind enum yet.
    Written(Diagnostic),
}

/// The parts of a diagnostic that a kind renders; a topic enum implements it.
pub(crate) trait Render {
    fn code(&self) -> &'static str;
    fn message(&self) -> String;
    /// The label at the span; `here` when `None`.
    fn label(&self) -> Option<String> {
        None
    }
    fn help(&self) -> Option<String>;
    /// Other places the diagnostic shows, each with its label.
    fn related(&self) -> Vec<(Span, String)> {
        Vec::new()
    }
}

impl CheckErrorKind {
    fn rendered(&self) -> &dyn Render {
        match self {
            CheckErrorKind::Expect(e) => e,
            CheckErrorKind::Grid(e) => e,
            CheckErrorKind::Learner(e) => e,
            CheckErrorKind::Phase(e) => e,
            CheckErrorKind::Predict(e) => e,
            CheckErrorKind::Number(e) => e,
            CheckErrorKind::Setting(e) => e,
            CheckErrorKind::States(e) => e,
            CheckErrorKind::Sweep(e) => e,
            CheckErrorKind::Tile(e) => e,
            CheckErrorKind::Written(d) => d,
        }
    }

    /// The stable code, as listed in `docs/diagnostics.md`.
    #[must_use]
    pub fn code(&self) -> &'static str {
        self.rendered().code()
    }
}

impl CheckError {
    #[must_use]
    pub fn new(kind: impl Into<CheckErrorKind>, span: Span) -> CheckError {
        CheckError {
            kind: kind.into(),
            span,
        }
    }

    /// The diagnostic as the user sees it.
    #[must_use]
    pub fn into_diagnostic(self) -> Diagnostic {
        let r = self.kind.rendered();
        let mut d = Diagnostic::error(r.code(), r.message(), self.span);
        if let Some(label) = r.label() {
            d = d.with_label(label);
        }
        for (span, label) in r.related() {
            d = d.with_related(span, label);
        }
        if let Some(help) = r.help() {
            d = d.with_help(help);
        }
        d
    }
}

impl Render for Diagnostic {
    fn code(&self) -> &'static str {
        self.code
    }
    fn message(&self) -> String {
        self.message.clone()
    }
    fn label(&self) -> Option<String> {
        Some(self.label.clone())
    }
    fn help(&self) -> Option<String> {
        self.help.clone()
    }
    fn related(&self) -> Vec<(Span, String)> {
        self.related.clone()
    }
}

impl From<Diagnostic> for CheckError {
    fn from(d: Diagnostic) -> CheckError {
        CheckError {
            span: d.span,
            kind: CheckErrorKind::Written(d),
        }
    }
}

impl From<LearnerError> for CheckErrorKind {
    fn from(e: LearnerError) -> CheckErrorKind {
        CheckErrorKind::Learner(e)
    }
}

impl From<SweepError> for CheckErrorKind {
    fn from(e: SweepError) -> CheckErrorKind {
        CheckErrorKind::Sweep(e)
    }
}

impl From<PredictError> for CheckErrorKind {
    fn from(e: PredictError) -> CheckErrorKind {
        CheckErrorKind::Predict(e)
    }
}

impl From<PhaseError> for CheckErrorKind {
    fn from(e: PhaseError) -> CheckErrorKind {
        CheckErrorKind::Phase(e)
    }
}

impl From<GridError> for CheckErrorKind {
    fn from(e: GridError) -> CheckErrorKind {
        CheckErrorKind::Grid(e)
    }
}

impl From<ExpectError> for CheckErrorKind {
    fn from(e: ExpectError) -> CheckErrorKind {
        CheckErrorKind::Expect(e)
    }
}

impl From<NumberError> for CheckErrorKind {
    fn from(e: NumberError) -> CheckErrorKind {
        CheckErrorKind::Number(e)
    }
}

impl From<SettingError> for CheckErrorKind {
    fn from(e: SettingError) -> CheckErrorKind {
        CheckErrorKind::Setting(e)
    }
}

impl From<StatesError> for CheckErrorKind {
    fn from(e: StatesError) -> CheckErrorKind {
        CheckErrorKind::States(e)
    }
}

impl From<TileError> for CheckErrorKind {
    fn from(e: TileError) -> CheckErrorKind {
        CheckErrorKind::Tile(e)
    }
}
