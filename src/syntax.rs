//! Syntax: source text -> [`ast::File`], the only module that touches pest.
//!
//! The grammar (`grammar/rlgrid.pest`) ends every line of the file and of every block with
//! a fallback, so a malformed line becomes a `bad_line` instead of stopping the parse. Each
//! bad line is explained here: an unknown first word gets "did you mean", a known one is
//! parsed again with the strict rule to name what was expected, in words. So all syntax
//! errors of a file are reported in one pass, and the AST holds every statement that parsed.
//! A block missing its `}` is found by `recovery` before pest runs: the file is cut where
//! the block must have ended, each part is parsed once, and the block is reported once.
//!
//! Vocabulary: `build_*` turns a pair into an AST node; `explain_*` turns a bad line into
//! a [`SyntaxError`].

use pest::Parser;
use pest::iterators::Pair;
use pest::{error::ErrorVariant, error::InputLocation};
use pest_derive::Parser;

use crate::ast::{
    Block, ClaimExpr, DynamicsExpr, ExpectStmt, ExperienceExpr, File, GridAfter, Item, ItemKind,
    LearnerBlock, Number, QEntryExpr, QuantityExpr, QuantityKind, RewardExpr, RewardExprKind, Rhs,
    ScheduleExpr, Setting, SettingValue, SnapshotOf, Span, Spanned, StartEntry, StepsExpr,
    SweepExpr, SweepValues, TileEntry, TileReward, WindExpr, WindowExpr,
};
use crate::diagnostic::{Diagnostic, backticked, suggest};
use crate::render::describe::LineIndex;
use crate::scenario::Comparison;
use crate::vocab::LearnerSetting;

mod recovery;

#[derive(Parser)]
#[grammar = "../grammar/rlgrid.pest"]
struct RlgridParser;

/// A syntax error: a span and what went wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntaxError {
    pub span: Span,
    pub kind: SyntaxErrorKind,
    /// Where the line stands: at the top level, the statement is missing from the AST; in
    /// a block, only the line is.
    pub context: Context,
}

#[derive(Debug, Clone, PartialEq)]
pub enum SyntaxErrorKind {
    /// The parser expected one of these (already in words) and found `found`.
    Expected {
        expected: Vec<String>,
        found: String,
    },
    /// A line whose first word starts no statement.
    UnknownStatement {
        word: String,
        context: Context,
        suggestion: Option<&'static str>,
    },
    /// As `Expected`, but what was found looks like what is expected, typed the way
    /// another tool or a word processor writes it (`≥`, curly quotes, `1/n`).
    Lookalike {
        expected: Vec<String>,
        found: String,
        help: &'static str,
    },
    /// The file starts with a UTF-8 byte-order mark.
    ByteOrderMark,
    /// The file is empty (or only comments).
    Empty,
    /// A block keyword whose `{` is on the next line.
    BraceOnNextLine { keyword: String },
    /// A block opened at this line (1-based) never gets its `}`; `ends` is the line before
    /// which it was taken to end, when not the end of the file.
    UnclosedBlock {
        keyword: String,
        line: usize,
        ends: Option<Span>,
    },
    /// A string whose closing quote is missing on its line.
    UnterminatedString,
    /// A line ends differently from the first line (a warning: both parse).
    MixedLineEndings {
        first: &'static str,
        this: &'static str,
        first_line: Span,
    },
}

/// Where a line stands: what kind of statement it could have been.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Context {
    TopLevel,
    Tiles,
    Start,
    /// Inside `states { }`.
    States,
    Learner,
}

impl Context {
    /// The words that start a line here.
    fn keywords(self) -> Vec<&'static str> {
        match self {
            Context::TopLevel => vec![
                "scenario",
                "description",
                "grid",
                "states",
                "policy",
                "tiles",
                "legend",
                "start",
                "step",
                "bump",
                "actions",
                "dynamics",
                "stay",
                "wind",
                "discount",
                "episode",
                // sweeps (issue #15)
                "sweep",
                "learner",
                "expect",
                // trace (issue #13)
                "Q",
                "cells",
            ],
            // A setting's first word starts its line (`step` of `step size`).
            Context::Learner => {
                let mut words: Vec<&'static str> = Vec::new();
                for setting in LearnerSetting::ALL {
                    let first = setting.name().split(' ').next().unwrap_or_default();
                    if !words.contains(&first) {
                        words.push(first);
                    }
                }
                words.extend(["Q", "experience"]);
                words
            }
            Context::Tiles | Context::Start | Context::States => Vec::new(),
        }
    }

    fn strict_rule(self) -> Rule {
        match self {
            Context::TopLevel => Rule::statement_strict,
            Context::Tiles => Rule::tile_strict,
            Context::Start => Rule::start_strict,
            Context::States => Rule::state_strict,
            Context::Learner => Rule::setting_strict,
        }
    }

    fn what(self) -> &'static str {
        match self {
            Context::TopLevel => "statement",
            Context::Tiles => "tile",
            Context::Start => "start entry",
            Context::States => "state line",
            Context::Learner => "learner setting",
        }
    }
}

impl From<SyntaxError> for Diagnostic {
    fn from(error: SyntaxError) -> Diagnostic {
        let span = error.span;
        match error.kind {
            SyntaxErrorKind::Expected { expected, found } => Diagnostic::error(
                "rlgrid::syntax::expected",
                format!("expected {}, found {found}", one_of(&expected)),
                span,
            )
            .with_label(format!("expected {}", one_of(&expected))),
            SyntaxErrorKind::Lookalike {
                expected,
                found,
                help,
            } => Diagnostic::error(
                "rlgrid::syntax::expected",
                format!("expected {}, found {found}", one_of(&expected)),
                span,
            )
            .with_label(format!("expected {}", one_of(&expected)))
            .with_help(help),
            SyntaxErrorKind::UnknownStatement {
                word,
                context,
                suggestion,
            } => {
                let d = Diagnostic::error(
                    "rlgrid::syntax::unknown_statement",
                    format!("unknown {} `{word}`", context.what()),
                    span,
                )
                .with_label(format!("not a {}", context.what()));
                match suggestion {
                    Some(s) => d.with_help(format!("did you mean `{s}`?")),
                    None if context == Context::TopLevel => d.with_help(
                        "a statement starts with one of `scenario`, `grid`, `states`, `tiles`, `legend`, \
                         `start`, `step reward`, `bump reward`, `actions`, `dynamics`, `stay probability`, \
                         `wind`, `discount`, `episode limit`, `sweep windows`, `learner`, `expect`, `Q(...) =`, `cells`.",
                    ),
                    None if context == Context::Learner => d.with_help(format!(
                        "a learner setting is one of {}, or a `Q(...) =` entry or an `experience`.",
                        backticked(LearnerSetting::ALL.map(LearnerSetting::name))
                    )),
                    None => d,
                }
            }
            SyntaxErrorKind::ByteOrderMark => Diagnostic::error(
                "rlgrid::syntax::byte_order_mark",
                "the file starts with a byte-order mark",
                span,
            )
            .with_label("invisible character U+FEFF")
            .with_help("save the file as UTF-8 without a byte-order mark."),
            SyntaxErrorKind::Empty => Diagnostic::error(
                "rlgrid::syntax::empty",
                "the file declares nothing",
                span,
            )
            .with_help("a scenario needs at least a `grid { ... }` block and a `tiles { ... }` block or a `legend`."),
            SyntaxErrorKind::BraceOnNextLine { keyword } => Diagnostic::error(
                "rlgrid::syntax::brace_on_next_line",
                format!("`{{` must end the `{keyword}` line"),
                span,
            )
            .with_label("`{` expected here")
            .with_help(format!("write `{keyword} {{` on one line; a block's lines follow it, and `}}` closes it on a line of its own.")),
            SyntaxErrorKind::UnclosedBlock {
                keyword,
                line,
                ends,
            } => {
                let d = Diagnostic::error(
                    "rlgrid::syntax::unclosed_block",
                    format!("the `{keyword}` block opened at line {line} is never closed"),
                    span,
                )
                .with_label("this block is never closed")
                .with_help("close the block with `}` on a line of its own.");
                match ends {
                    Some(at) => d.with_related(at, "`}` missing before this statement"),
                    None => d,
                }
            }
            SyntaxErrorKind::UnterminatedString => Diagnostic::error(
                "rlgrid::syntax::unterminated_string",
                "this string is never closed",
                span,
            )
            .with_label("no closing `\"` on this line")
            .with_help("end the string with `\"` on the same line; write `\\\"` for a quote inside it."),
            SyntaxErrorKind::MixedLineEndings { first, this, first_line } => Diagnostic::warning(
                "rlgrid::syntax::mixed_line_endings",
                format!("this line ends with {this}, but the first line ends with {first}"),
                span,
            )
            .with_label(format!("{this} here"))
            .with_related(first_line, format!("{first} here"))
            .with_help("both are read the same; save the file with one kind of line ending so that editors and `rlscript test --update` keep it as it is."),
        }
    }
}

fn one_of(expected: &[String]) -> String {
    match expected {
        // Every statement rule ends with the line end, which pest names as a built-in.
        [] => String::from("the end of the line"),
        [one] => one.clone(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

/// Parse a whole file. Returns the AST of everything that parsed and the errors of the rest.
#[must_use]
pub fn parse(source: &str) -> (File, Vec<SyntaxError>) {
    let mut errors = Vec::new();
    let mut offset = 0;
    if source.starts_with('\u{feff}') {
        errors.push(SyntaxError {
            span: Span::new(0, 3),
            kind: SyntaxErrorKind::ByteOrderMark,
            context: Context::TopLevel,
        });
        offset = 3;
    }
    let text = &source[offset..];
    let mut builder = Builder {
        source,
        offset,
        end: source.len(),
        lines: LineIndex::new(source),
        errors,
        skip: Skip::Nothing,
    };
    // Each part ends where a block missing its `}` ends (see `recovery`).
    let mut items = Vec::new();
    let mut start = 0;
    for end in recovery::cuts(text).into_iter().chain([text.len()]) {
        builder.offset = offset + start;
        builder.end = offset + end;
        builder.parse_part(&text[start..end], &mut items);
        start = end;
    }
    let file = File { items };
    if file.items.is_empty() && builder.errors.is_empty() {
        builder.errors.push(SyntaxError {
            span: Span::new(0, source.len().min(1)),
            kind: SyntaxErrorKind::Empty,
            context: Context::TopLevel,
        });
    }
    builder.errors.extend(mixed_line_endings(source));
    (file, builder.errors)
}

struct Builder<'s> {
    source: &'s str,
    /// Where the part of the source that pest is parsing starts (after a byte-order mark).
    offset: usize,
    /// Where that part ends: a block still open there is unclosed.
    end: usize,
    lines: LineIndex,
    errors: Vec<SyntaxError>,
    /// Top-level bad lines that belong to a block already reported.
    skip: Skip,
}

/// Lines not to explain again after a block error.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Skip {
    Nothing,
    /// A block whose `{` was on its own line: up to its `}`.
    ToClosingBrace,
}

impl Builder<'_> {
    fn span(&self, pair: &Pair<'_, Rule>) -> Span {
        let s = pair.as_span();
        Span::new(s.start() + self.offset, s.end() + self.offset)
    }

    /// Parse one part of the file, adding its statements to `items`.
    fn parse_part(&mut self, part: &str, items: &mut Vec<Item>) {
        match RlgridParser::parse(Rule::file, part) {
            Ok(mut pairs) => {
                if let Some(file) = pairs.next() {
                    self.build_file(file, items);
                }
            }
            // The file rule accepts any text (every line has a fallback), so this is only
            // reached on pest's own limits; report it where pest stopped.
            Err(e) => {
                let span = self.error_span(&e);
                self.errors.push(SyntaxError {
                    span,
                    kind: SyntaxErrorKind::Expected {
                        expected: vec![String::from("a statement")],
                        found: describe_found(&self.source[span.start.min(self.end)..self.end]),
                    },
                    context: Context::TopLevel,
                });
            }
        }
    }

    fn build_file(&mut self, file: Pair<'_, Rule>, items: &mut Vec<Item>) {
        for pair in file.into_inner() {
            match pair.as_rule() {
                Rule::bad_line => match self.skip {
                    Skip::Nothing => self.explain(&pair, Context::TopLevel),
                    Skip::ToClosingBrace => {
                        if pair.as_str().trim() == "}" {
                            self.skip = Skip::Nothing;
                        }
                    }
                },
                Rule::EOI => {}
                _ => {
                    let span = self.span(&pair);
                    // Only the last statement of a part can run to its end unclosed.
                    if span.end == self.end
                        && pair
                            .clone()
                            .into_inner()
                            .flatten()
                            .any(|p| p.as_rule() == Rule::unclosed)
                    {
                        self.unclosed(span);
                    }
                    items.push(self.build_item(pair));
                }
            }
        }
    }

    /// Report the block at `span` as never closed, once, at the line that opens it.
    fn unclosed(&mut self, span: Span) {
        let text = &self.source[span.start..span.end];
        let first_line = text.split(['\n', '\r']).next().unwrap_or_default();
        let keyword = first_line.split_whitespace().next().unwrap_or_default();
        let ends = (self.end < self.source.len()).then(|| {
            let rest = &self.source[self.end..];
            let at = self.end + rest.len() - rest.trim_start_matches([' ', '\t']).len();
            self.keyword_span(Span::new(at, self.source.len()))
        });
        self.errors.push(SyntaxError {
            span: Span::new(span.start, span.start + first_line.trim_end().len()),
            kind: SyntaxErrorKind::UnclosedBlock {
                keyword: keyword.to_owned(),
                line: self.lines.line(span.start),
                ends,
            },
            context: Context::TopLevel,
        });
    }

    fn build_item(&mut self, pair: Pair<'_, Rule>) -> Item {
        let span = self.span(&pair);
        let keyword = self.keyword_span(span);
        let rule = pair.as_rule();
        let mut inner = pair.into_inner();
        let mut next = || inner.next();
        let kind = match rule {
            Rule::scenario_stmt => ItemKind::Scenario(self.build_string(need(next()))),
            Rule::description_stmt => ItemKind::Description(self.build_string(need(next()))),
            Rule::grid_block => {
                // Diagnostics about the whole grid point from `grid` on.
                let mut block = self.build_raw_block(need(next()));
                block.span = span;
                ItemKind::Grid(block)
            }
            Rule::grid_after_block => {
                let after = self.build_number(&need(next()));
                let mut block = self.build_raw_block(need(next()));
                block.span = span;
                ItemKind::GridAfter(GridAfter { after, block })
            }
            Rule::policy_block => {
                let name = self.build_word(&need(next()));
                let art = self.build_raw_block(need(next()));
                ItemKind::Policy(crate::ast::PolicyBlock { name, art })
            }
            Rule::tiles_block => ItemKind::Tiles(self.build_tiles(inner)),
            Rule::states_block => ItemKind::States(crate::ast::StatesBlock {
                lines: self.build_states(inner),
                span,
            }),
            Rule::legend_stmt => ItemKind::Legend(self.build_word(&need(next()))),
            Rule::start_block => ItemKind::Start(self.build_starts(inner)),
            Rule::step_reward_stmt => ItemKind::StepReward(self.build_reward(need(next()))),
            Rule::bump_reward_stmt => ItemKind::BumpReward(self.build_reward(need(next()))),
            Rule::actions_stmt => ItemKind::Actions(inner.map(|p| self.build_word(&p)).collect()),
            Rule::dynamics_stmt => ItemKind::Dynamics(self.build_dynamics(need(next()))),
            Rule::stay_stmt => ItemKind::StayProbability(self.build_number(&need(next()))),
            Rule::wind_stmt => ItemKind::Wind(self.build_wind(inner)),
            Rule::discount_stmt => ItemKind::Discount(self.build_number(&need(next()))),
            Rule::limit_stmt => ItemKind::EpisodeLimit(self.build_number(&need(next()))),
            Rule::sweep_windows_stmt => ItemKind::SweepWindows(self.build_sweep_windows(inner)),
            Rule::learner_block => ItemKind::Learner(self.build_learner(inner)),
            Rule::expect_stmt => ItemKind::Expect(self.build_expect(span, inner)),
            Rule::q_entry => ItemKind::QEntry(self.build_q_entry(span, inner)),
            Rule::cells_stmt => ItemKind::Cells(inner.map(|p| self.build_word(&p)).collect()),
            other => unreachable_rule(other),
        };
        Item {
            keyword,
            span,
            kind,
        }
    }

    /// `first K` and `last K` of `sweep windows`, each a rule around its number.
    fn build_sweep_windows(
        &self,
        parts: pest::iterators::Pairs<'_, Rule>,
    ) -> crate::ast::SweepWindowsExpr {
        let mut windows = crate::ast::SweepWindowsExpr {
            first: None,
            last: None,
        };
        for part in parts {
            let rule = part.as_rule();
            let n = self.build_number(&need(part.into_inner().next()));
            match rule {
                Rule::sweep_first => windows.first = Some(n),
                Rule::sweep_last => windows.last = Some(n),
                other => unreachable_rule(other),
            }
        }
        windows
    }

    /// The first word of a statement: what its diagnostics point at.
    fn keyword_span(&self, span: Span) -> Span {
        let text = &self.source[span.start..span.end];
        let len = text
            .find(|c: char| !(c.is_alphanumeric() || c == '-' || c == '_'))
            .unwrap_or(text.len());
        Span::new(span.start, span.start + len.max(1).min(text.len()))
    }

    fn build_string(&self, pair: Pair<'_, Rule>) -> Spanned<String> {
        let span = self.span(&pair);
        let inner = pair.into_inner().next().map_or("", |p| p.as_str());
        let mut value = String::with_capacity(inner.len());
        let mut chars = inner.chars();
        while let Some(c) = chars.next() {
            if c == '\\' {
                value.extend(chars.next());
            } else {
                value.push(c);
            }
        }
        Spanned::new(value, span)
    }

    fn build_word(&self, pair: &Pair<'_, Rule>) -> Spanned<String> {
        Spanned::new(pair.as_str().to_owned(), self.span(pair))
    }

    fn build_number(&self, pair: &Pair<'_, Rule>) -> Number {
        Spanned::new(parse_number(pair.as_str()), self.span(pair))
    }

    fn build_cell(&self, pair: Pair<'_, Rule>) -> Spanned<(Number, Number)> {
        let span = self.span(&pair);
        let mut inner = pair.into_inner();
        let row = self.build_number(&need(inner.next()));
        let col = self.build_number(&need(inner.next()));
        Spanned::new((row, col), span)
    }

    fn build_symbol(&self, pair: Pair<'_, Rule>) -> Spanned<String> {
        let inner = need(pair.into_inner().next());
        match inner.as_rule() {
            Rule::string => self.build_string(inner),
            _ => self.build_word(&inner),
        }
    }

    fn build_raw_block(&self, pair: Pair<'_, Rule>) -> Block {
        let span = self.span(&pair);
        let mut lines = Vec::new();
        for line in pair.into_inner() {
            let raw = line.as_str();
            let trimmed = raw.trim_matches(|c| c == ' ' || c == '\t' || c == '\r');
            if trimmed.is_empty() {
                continue;
            }
            let lead = raw.len() - raw.trim_start_matches([' ', '\t']).len();
            let start = self.span(&line).start + lead;
            lines.push(Spanned::new(
                trimmed.to_owned(),
                Span::new(start, start + trimmed.len()),
            ));
        }
        Block { lines, span }
    }

    fn build_tiles(&mut self, pairs: pest::iterators::Pairs<'_, Rule>) -> Vec<TileEntry> {
        let mut tiles = Vec::new();
        for pair in pairs {
            match pair.as_rule() {
                Rule::bad_inner_line => {
                    self.explain(&pair, Context::Tiles);
                    continue;
                }
                // Reported with the whole block (`Builder::unclosed`).
                Rule::unclosed => continue,
                _ => {}
            }
            let span = self.span(&pair);
            let mut inner = pair.into_inner();
            let symbol = self.build_symbol(need(inner.next()));
            let kind = self.build_word(&need(inner.next()));
            let mut entry = TileEntry {
                span,
                symbol,
                kind,
                to: None,
                reward: None,
                back_to_start: None,
            };
            for part in inner {
                match part.as_rule() {
                    Rule::teleport_target => {
                        entry.to = Some(self.build_cell(need(part.into_inner().next())));
                    }
                    Rule::tile_reward => {
                        let mut parts = part.into_inner();
                        let value = self.build_reward(need(parts.next()));
                        let plus_step = parts.next().map(|p| self.span(&p));
                        entry.reward = Some(TileReward { value, plus_step });
                    }
                    Rule::back_to_start => entry.back_to_start = Some(self.span(&part)),
                    other => unreachable_rule(other),
                }
            }
            tiles.push(entry);
        }
        tiles
    }

    fn build_place(&self, pair: Pair<'_, Rule>) -> crate::ast::Place {
        let inner = need(pair.into_inner().next());
        match inner.as_rule() {
            Rule::cell => crate::ast::Place::Cell(self.build_cell(inner)),
            _ => crate::ast::Place::Name(self.build_word(&inner)),
        }
    }

    fn build_states(
        &mut self,
        pairs: pest::iterators::Pairs<'_, Rule>,
    ) -> Vec<crate::ast::StateLine> {
        let mut lines = Vec::new();
        for pair in pairs {
            let span = self.span(&pair);
            match pair.as_rule() {
                Rule::bad_inner_line => self.explain(&pair, Context::States),
                // Reported with the whole block (`Builder::unclosed`).
                Rule::unclosed => {}
                Rule::state_move => {
                    let mut inner = pair.into_inner();
                    let state = self.build_word(&need(inner.next()));
                    let action = self.build_word(&need(inner.next()));
                    let outcomes = inner.map(|o| self.build_outcome(o)).collect();
                    lines.push(crate::ast::StateLine::Move {
                        span,
                        state,
                        action,
                        outcomes,
                    });
                }
                Rule::state_decl => {
                    let mut inner = pair.into_inner();
                    let name = self.build_word(&need(inner.next()));
                    let flags = inner
                        .map(|flag| {
                            let flag = need(flag.into_inner().next());
                            let at = self.span(&flag);
                            match flag.as_rule() {
                                Rule::state_start => crate::ast::StateFlag::Start(
                                    at,
                                    flag.into_inner().next().map(|p| self.build_number(&p)),
                                ),
                                Rule::state_terminal => crate::ast::StateFlag::Terminal(at),
                                _ => crate::ast::StateFlag::Goal(at),
                            }
                        })
                        .collect();
                    lines.push(crate::ast::StateLine::Declare { span, name, flags });
                }
                other => unreachable_rule(other),
            }
        }
        lines
    }

    fn build_outcome(&self, pair: Pair<'_, Rule>) -> crate::ast::OutcomeExpr {
        let span = self.span(&pair);
        let mut probability = None;
        let mut next = None;
        let mut reward = None;
        for part in pair.into_inner() {
            match part.as_rule() {
                Rule::number => probability = Some(self.build_number(&part)),
                Rule::ident => next = Some(self.build_word(&part)),
                _ => reward = Some(self.build_reward(part)),
            }
        }
        crate::ast::OutcomeExpr {
            span,
            probability,
            // The grammar requires the next state's name.
            next: next.unwrap_or_else(|| Spanned::new(String::new(), span)),
            reward,
        }
    }

    fn build_starts(&mut self, pairs: pest::iterators::Pairs<'_, Rule>) -> Vec<StartEntry> {
        let mut starts = Vec::new();
        for pair in pairs {
            match pair.as_rule() {
                Rule::bad_inner_line => {
                    self.explain(&pair, Context::Start);
                    continue;
                }
                // Reported with the whole block (`Builder::unclosed`).
                Rule::unclosed => continue,
                _ => {}
            }
            let span = self.span(&pair);
            let mut inner = pair.into_inner();
            let cell = self.build_cell(need(inner.next()));
            let probability = self.build_number(&need(inner.next()));
            starts.push(StartEntry {
                span,
                cell,
                probability,
            });
        }
        starts
    }

    fn build_reward(&self, pair: Pair<'_, Rule>) -> RewardExpr {
        let span = self.span(&pair);
        let inner = need(pair.into_inner().next());
        let kind = match inner.as_rule() {
            Rule::number => RewardExprKind::Constant(parse_number(inner.as_str())),
            Rule::reward_normal => {
                let mut parts = inner.into_inner();
                let first = need(parts.next());
                let sd = self.build_number(&need(parts.next()));
                if first.as_rule() == Rule::drawn_mean {
                    let span = self.span(&first);
                    let drawn = self.build_reward(need(first.into_inner().next()));
                    let mean = Box::new(RewardExpr { span, ..drawn });
                    RewardExprKind::DrawnNormal { mean, sd }
                } else {
                    let mean = self.build_number(&first);
                    RewardExprKind::Normal { mean, sd }
                }
            }
            Rule::reward_choice => RewardExprKind::Choice(
                inner
                    .into_inner()
                    .map(|item| {
                        let mut parts = item.into_inner();
                        let value = self.build_number(&need(parts.next()));
                        let prob = self.build_number(&need(parts.next()));
                        (value, prob)
                    })
                    .collect(),
            ),
            other => unreachable_rule(other),
        };
        RewardExpr { span, kind }
    }

    fn build_dynamics(&self, pair: Pair<'_, Rule>) -> DynamicsExpr {
        let span = self.span(&pair);
        match pair.as_rule() {
            Rule::dyn_deterministic => DynamicsExpr::Deterministic(span),
            Rule::dyn_noise => {
                DynamicsExpr::Noise(self.build_number(&need(pair.into_inner().next())))
            }
            Rule::dyn_slippery => DynamicsExpr::Slippery {
                span,
                success_rate: pair.into_inner().next().map(|p| self.build_number(&p)),
            },
            Rule::dyn_table => DynamicsExpr::Table(
                pair.into_inner()
                    .map(|entry| {
                        let mut parts = entry.into_inner();
                        let slip = self.build_word(&need(parts.next()));
                        let prob = self.build_number(&need(parts.next()));
                        (slip, prob)
                    })
                    .collect(),
            ),
            other => unreachable_rule(other),
        }
    }

    fn build_wind(&self, mut inner: pest::iterators::Pairs<'_, Rule>) -> WindExpr {
        let direction = self.build_word(&need(inner.next()));
        let per = self.build_word(&need(inner.next()));
        let mut strengths = Vec::new();
        let mut stochastic = None;
        for part in inner {
            match part.as_rule() {
                Rule::number => strengths.push(self.build_number(&part)),
                _ => stochastic = Some(self.span(&part)),
            }
        }
        WindExpr {
            direction,
            per,
            strengths,
            stochastic,
        }
    }

    fn build_learner(&mut self, mut inner: pest::iterators::Pairs<'_, Rule>) -> LearnerBlock {
        let name = self.build_word(&need(inner.next()));
        let mut block = LearnerBlock {
            name,
            settings: Vec::new(),
            entries: Vec::new(),
            experiences: Vec::new(),
        };
        for pair in inner {
            match pair.as_rule() {
                Rule::bad_inner_line => {
                    self.explain(&pair, Context::Learner);
                    continue;
                }
                // Reported with the whole block (`Builder::unclosed`).
                Rule::unclosed => continue,
                Rule::q_entry => {
                    let span = self.span(&pair);
                    block
                        .entries
                        .push(self.build_q_entry(span, pair.into_inner()));
                    continue;
                }
                Rule::experience => {
                    block.experiences.push(self.build_experience(pair));
                    continue;
                }
                _ => {}
            }
            block.settings.push(self.build_setting(pair));
        }
        block
    }

    /// `Q((r, c), action) = v`.
    fn build_q_entry(&self, span: Span, mut inner: pest::iterators::Pairs<'_, Rule>) -> QEntryExpr {
        QEntryExpr {
            span,
            cell: self.build_cell(need(inner.next())),
            action: self.build_word(&need(inner.next())),
            value: self.build_number(&need(inner.next())),
        }
    }

    /// `experience (r, c) action reward R to (r, c)`.
    fn build_experience(&self, pair: Pair<'_, Rule>) -> ExperienceExpr {
        let span = self.span(&pair);
        let mut inner = pair.into_inner();
        ExperienceExpr {
            span,
            state: self.build_cell(need(inner.next())),
            action: self.build_word(&need(inner.next())),
            reward: self.build_number(&need(inner.next())),
            next: self.build_cell(need(inner.next())),
        }
    }

    fn build_setting<'i>(&self, pair: Pair<'i, Rule>) -> Setting {
        let span = self.span(&pair);
        let rule = pair.as_rule();
        let key = match rule {
            Rule::algorithm_set => LearnerSetting::Algorithm,
            Rule::exploration_set => LearnerSetting::Exploration,
            Rule::policy_step_set => LearnerSetting::PolicyStepSize,
            Rule::step_size_set => LearnerSetting::StepSize,
            Rule::learner_discount_set => LearnerSetting::Discount,
            Rule::initial_set => LearnerSetting::InitialValues,
            Rule::episodes_set => LearnerSetting::Episodes,
            Rule::runs_set => LearnerSetting::Runs,
            Rule::seed_set => LearnerSetting::Seed,
            Rule::until_set => LearnerSetting::Until,
            Rule::steps_set => LearnerSetting::Steps,
            Rule::lambda_set => LearnerSetting::Lambda,
            Rule::traces_set => LearnerSetting::Traces,
            Rule::planning_set => LearnerSetting::PlanningSteps,
            Rule::kappa_set => LearnerSetting::Kappa,
            Rule::theta_set => LearnerSetting::Theta,
            Rule::predict_set => LearnerSetting::Predict,
            other => unreachable_rule(other),
        };
        let words = key.name().split(' ').count();
        let key_len = self.source[span.start..span.end]
            .split_whitespace()
            .take(words)
            .map(str::len)
            .sum::<usize>()
            + words
            - 1;
        let key = Spanned::new(key, Span::new(span.start, span.start + key_len));
        let mut sweep = None;
        // A swept setting reads as its first value; the sweep is kept beside it.
        let mut first_of = |p: Pair<'i, Rule>| -> Pair<'i, Rule> {
            if p.as_rule() != Rule::sweep_values {
                return p;
            }
            let s = self.build_sweep(p.clone());
            let first = need(p.into_inner().next().and_then(|v| v.into_inner().next()));
            sweep = Some(s);
            first
        };
        let mut inner = pair.into_inner();
        let value = match rule {
            Rule::algorithm_set | Rule::traces_set => {
                SettingValue::Words(inner.map(|p| self.build_word(&p)).collect())
            }
            Rule::exploration_set => {
                let name = self.build_word(&need(inner.next()));
                match inner.next() {
                    Some(p) if p.as_rule() == Rule::explore_tries => {
                        let mut numbers = p.into_inner().map(|n| self.build_number(&n));
                        let reward = need(numbers.next());
                        SettingValue::NamedTries(name, reward, need(numbers.next()))
                    }
                    Some(p) if p.as_rule() == Rule::sweep_values => {
                        let n = self.build_number(&first_of(p));
                        SettingValue::NamedSchedule(name, Some(ScheduleExpr::Constant(n)))
                    }
                    value => {
                        SettingValue::NamedSchedule(name, value.map(|p| self.build_schedule(p)))
                    }
                }
            }
            Rule::policy_step_set => {
                SettingValue::Schedule(self.build_schedule(need(inner.next())))
            }
            Rule::step_size_set => {
                let value = need(inner.next());
                match value.as_rule() {
                    Rule::sample_average => SettingValue::SampleAverage(self.span(&value)),
                    Rule::count_step | Rule::power_step => self.build_count_step(value),
                    Rule::sweep_values => SettingValue::Schedule(ScheduleExpr::Constant(
                        self.build_number(&first_of(value)),
                    )),
                    _ => SettingValue::Schedule(self.build_schedule(value)),
                }
            }
            Rule::initial_set => {
                let value = need(inner.next());
                if value.as_rule() == Rule::uniform_values {
                    let mut parts = value.into_inner();
                    let low = self.build_number(&need(parts.next()));
                    let high = self.build_number(&need(parts.next()));
                    SettingValue::Uniform(low, high)
                } else {
                    SettingValue::Schedule(ScheduleExpr::Constant(self.build_number(&value)))
                }
            }
            Rule::until_set => self.build_until(need(inner.next())),
            Rule::predict_set => SettingValue::Predict {
                policy: self.build_word(&need(inner.next())),
                epsilon_soft: inner
                    .next()
                    .and_then(|p| p.into_inner().next())
                    .map(|n| self.build_number(&n)),
            },
            _ => SettingValue::Schedule(ScheduleExpr::Constant(
                self.build_number(&first_of(need(inner.next()))),
            )),
        };
        Setting {
            key,
            span,
            value,
            sweep,
        }
    }

    /// `FROM to TO by STEP` or `a, b, c`.
    fn build_sweep(&self, pair: Pair<'_, Rule>) -> SweepExpr {
        let span = self.span(&pair);
        let inner = need(pair.into_inner().next());
        let range = inner.as_rule() == Rule::sweep_range;
        let numbers: Vec<Spanned<(f64, String)>> = inner
            .into_inner()
            .map(|p| {
                let n = self.build_number(&p);
                Spanned::new((n.value, p.as_str().to_owned()), n.span)
            })
            .collect();
        let values = if range {
            let mut it = numbers.into_iter();
            SweepValues::Range {
                from: need(it.next()),
                to: need(it.next()),
                by: need(it.next()),
            }
        } else {
            SweepValues::List(numbers)
        };
        SweepExpr { span, values }
    }

    /// `A/(B + N)` or `1/N^W`.
    fn build_count_step(&self, pair: Pair<'_, Rule>) -> SettingValue {
        let span = self.span(&pair);
        let power = pair.as_rule() == Rule::power_step;
        let mut numbers = pair.into_inner().map(|p| self.build_number(&p));
        let first = need(numbers.next());
        if power {
            SettingValue::PowerStep(span, first)
        } else {
            SettingValue::CountStep(span, first, need(numbers.next()))
        }
    }

    fn build_until(&self, pair: Pair<'_, Rule>) -> SettingValue {
        let rule = pair.as_rule();
        let mut parts = pair.into_inner();
        let mut number = || parts.next().map(|p| self.build_number(&p));
        match rule {
            Rule::until_converged => SettingValue::Converged {
                tolerance: need(number()),
                episodes: need(number()),
            },
            Rule::until_success => SettingValue::GoodEnough {
                level: need(number()),
                every: number(),
            },
            Rule::until_steps => SettingValue::StepBudget(need(number())),
            other => unreachable_rule(other),
        }
    }

    fn build_schedule(&self, pair: Pair<'_, Rule>) -> ScheduleExpr {
        let span = self.span(&pair);
        let inner = need(pair.into_inner().next());
        let rule = inner.as_rule();
        if rule == Rule::number {
            return ScheduleExpr::Constant(self.build_number(&inner));
        }
        let numbers: Vec<Number> = inner.into_inner().map(|p| self.build_number(&p)).collect();
        let n = |i: usize| numbers.get(i).cloned();
        match rule {
            Rule::linear_schedule => ScheduleExpr::Linear {
                span,
                from: need(n(0)),
                to: need(n(1)),
                episodes: need(n(2)),
            },
            Rule::exponential_schedule => ScheduleExpr::Exponential {
                span,
                from: need(n(0)),
                rate: need(n(1)),
                floor: n(2),
            },
            other => unreachable_rule(other),
        }
    }

    fn build_expect(&self, span: Span, mut inner: pest::iterators::Pairs<'_, Rule>) -> ExpectStmt {
        let subject = self.build_word(&need(inner.next()));
        let claim = self.build_claim(need(inner.next()));
        let in_runs = inner.next().map(|p| {
            let percent = need(p.into_inner().next());
            self.build_number(&need(percent.into_inner().next()))
        });
        ExpectStmt {
            span,
            subject,
            claim,
            in_runs,
        }
    }

    fn build_claim(&self, pair: Pair<'_, Rule>) -> ClaimExpr {
        let span = self.span(&pair);
        let rule = pair.as_rule();
        let mut inner = pair.into_inner();
        match rule {
            Rule::policy_optimal => ClaimExpr::Optimal(span),
            Rule::policy_art => {
                let first = need(inner.next());
                let snapshot = first.as_rule() == Rule::snapshot;
                let block = if snapshot { need(inner.next()) } else { first };
                ClaimExpr::Policy {
                    snapshot,
                    art: self.build_raw_block(block),
                }
            }
            Rule::snapshot_claim => {
                let kind = match need(inner.next()).as_str() {
                    "values" => SnapshotOf::Values,
                    "path" => SnapshotOf::Path,
                    _ => SnapshotOf::Metrics,
                };
                ClaimExpr::Snapshot {
                    kind,
                    body: self.build_raw_block(need(inner.next())),
                }
            }
            Rule::action_at => ClaimExpr::ActionAt {
                cell: self.build_place(need(inner.next())),
                action: self.build_word(&need(inner.next())),
            },
            Rule::path_reaches => ClaimExpr::PathReachesGoal(span),
            Rule::path_length => {
                let cmp = self.build_cmp(&need(inner.next()));
                ClaimExpr::PathLength(cmp, self.build_number(&need(inner.next())))
            }
            Rule::path_avoids => ClaimExpr::PathAvoids(self.build_symbol(need(inner.next()))),
            Rule::path_is => ClaimExpr::PathIs(self.build_string(need(inner.next()))),
            Rule::number_claim => {
                let quantity = self.build_quantity(need(inner.next()));
                let cmp = self.build_cmp(&need(inner.next()));
                let rhs = need(inner.next());
                let rhs = if rhs.as_rule() == Rule::rhs_value {
                    let mut parts = rhs.into_inner();
                    Rhs::Value {
                        value: self.build_number(&need(parts.next())),
                        tolerance: parts.next().map(|p| self.build_number(&p)),
                    }
                } else {
                    let mut parts = rhs.into_inner();
                    Rhs::Other {
                        subject: self.build_word(&need(parts.next())),
                        quantity: self.build_quantity(need(parts.next())),
                    }
                };
                ClaimExpr::Number { quantity, cmp, rhs }
            }
            Rule::sweep_beats => ClaimExpr::SweepBeats {
                other: self.build_word(&need(inner.next())),
                setting: {
                    let p = need(inner.next());
                    let words = p.as_str().split_whitespace().collect::<Vec<_>>().join(" ");
                    Spanned::new(words, self.span(&p))
                },
                window: self.build_window(need(inner.next())),
            },
            other => unreachable_rule(other),
        }
    }

    fn build_cmp(&self, pair: &Pair<'_, Rule>) -> Spanned<Comparison> {
        // The grammar admits only the six symbols; `>=` is the one left.
        let cmp = Comparison::from_symbol(pair.as_str()).unwrap_or(Comparison::Ge);
        Spanned::new(cmp, self.span(pair))
    }

    fn build_quantity(&self, pair: Pair<'_, Rule>) -> QuantityExpr {
        let span = self.span(&pair);
        let inner = need(pair.into_inner().next());
        let rule = inner.as_rule();
        let mut parts = inner.into_inner();
        let kind = match rule {
            Rule::q_mean_return => QuantityKind::MeanReturn(self.build_window(need(parts.next()))),
            Rule::q_mean_length => QuantityKind::MeanLength(self.build_window(need(parts.next()))),
            Rule::q_success_rate => {
                QuantityKind::SuccessRate(self.build_window(need(parts.next())))
            }
            Rule::q_success_probability => QuantityKind::SuccessProbability,
            Rule::q_expected_return => QuantityKind::ExpectedReturn,
            Rule::q_value => QuantityKind::Value(self.build_place(need(parts.next()))),
            Rule::q_episodes_to_converge => QuantityKind::EpisodesToConverge,
            Rule::q_gap => QuantityKind::GapToOptimum,
            Rule::q_rms_error => QuantityKind::RmsError(self.build_window(need(parts.next()))),
            Rule::q_cumulative_reward => {
                QuantityKind::CumulativeReward(self.build_steps(need(parts.next())))
            }
            Rule::q_action_rate => QuantityKind::ActionRate {
                action: self.build_word(&need(parts.next())),
                at: self.build_place(need(parts.next())),
                window: self.build_window(need(parts.next())),
            },
            Rule::q_optimal_action_rate => {
                QuantityKind::OptimalActionRate(self.build_window(need(parts.next())))
            }
            other => unreachable_rule(other),
        };
        QuantityExpr { span, kind }
    }

    fn build_window(&self, pair: Pair<'_, Rule>) -> Spanned<WindowExpr> {
        let span = self.span(&pair);
        let inner = need(pair.into_inner().next());
        let rule = inner.as_rule();
        let numbers: Vec<Number> = inner.into_inner().map(|p| self.build_number(&p)).collect();
        let n = |i: usize| need(numbers.get(i).cloned());
        let window = match rule {
            Rule::window_last => WindowExpr::Last(n(0)),
            Rule::window_first => WindowExpr::First(n(0)),
            _ => WindowExpr::Range(n(0), n(1)),
        };
        Spanned::new(window, span)
    }

    fn build_steps(&self, pair: Pair<'_, Rule>) -> Spanned<StepsExpr> {
        let span = self.span(&pair);
        let rule = pair.as_rule();
        let numbers: Vec<Number> = pair.into_inner().map(|p| self.build_number(&p)).collect();
        let n = |i: usize| need(numbers.get(i).cloned());
        let steps = match rule {
            Rule::step_at => StepsExpr::At(n(0)),
            _ => StepsExpr::Range(n(0), n(1)),
        };
        Spanned::new(steps, span)
    }

    /// Say what is wrong with a line that no statement matched.
    fn explain(&mut self, pair: &Pair<'_, Rule>, context: Context) {
        let span = self.span(pair);
        let text = pair.as_str();
        let word_len = text
            .find(|c: char| c.is_whitespace() || c == '#')
            .unwrap_or(text.len());
        let word = &text[..word_len];
        let keywords = context.keywords();
        // `Q((0, 0), up) = 1` has no blank after its keyword.
        let head = word.split('(').next().unwrap_or(word);
        let known = keywords.contains(&word) || keywords.contains(&head) || keywords.is_empty();
        if !known {
            let suggestion =
                alias(text, word, context).or_else(|| suggest(word, keywords.iter().copied()));
            self.errors.push(SyntaxError {
                span: Span::new(span.start, span.start + word_len.max(1)),
                kind: SyntaxErrorKind::UnknownStatement {
                    word: word.to_owned(),
                    context,
                    suggestion,
                },
                context,
            });
            return;
        }
        // Parse again from the start of the line with the strict rule, which must fill
        // the line: pest's furthest failure says what was expected there. Only this part
        // of the file, which pest saw on its own.
        let rest = &self.source[span.start..self.end];
        pest::set_error_detail(true);
        let result = RlgridParser::parse(context.strict_rule(), rest);
        pest::set_error_detail(false);
        let error = match result {
            Err(e) => {
                let at = span.start + location(&e).min(rest.len());
                let mut expected = expected_words(&e);
                if let Some(error) = self.explain_block(span, text, at, &expected, context) {
                    self.errors.push(error);
                    return;
                }
                // Right after a number, its continuations (`.5`, `e-3`, `/2`) are noise.
                if self.source[..at].ends_with(|c: char| c.is_ascii_digit()) {
                    let continuation = ["`.`", "`/`", "`E`", "`e`", "`+`", "`-`", "a number"];
                    if expected.iter().any(|w| !continuation.contains(&w.as_str())) {
                        expected.retain(|w| !continuation.contains(&w.as_str()));
                    }
                }
                let found = describe_found(&self.source[at..]);
                let kind = match lookalike(&self.source[..at], &self.source[at..]) {
                    Some(help) => SyntaxErrorKind::Lookalike {
                        expected,
                        found,
                        help,
                    },
                    None => SyntaxErrorKind::Expected { expected, found },
                };
                SyntaxError {
                    span: Span::new(at, at + found_len(&self.source[at..self.end])),
                    kind,
                    context,
                }
            }
            // The strict parse succeeded where the lenient one did not: the line is fine
            // but what follows it is not; point at the line.
            Ok(_) => SyntaxError {
                span,
                kind: SyntaxErrorKind::Expected {
                    expected: vec![String::from("a line end")],
                    found: describe_found(text),
                },
                context,
            },
        };
        self.errors.push(error);
    }

    /// The errors of a line that are about its block or string, not a token: `{` on the
    /// next line, a string never closed.
    fn explain_block(
        &mut self,
        line: Span,
        text: &str,
        at: usize,
        expected: &[String],
        context: Context,
    ) -> Option<SyntaxError> {
        let keyword = text
            .split_whitespace()
            .next()
            .unwrap_or_default()
            .to_owned();
        let rest = &self.source[at..self.end];
        let at_line_end = rest.is_empty() || rest.starts_with(['\n', '\r']);
        if at_line_end
            && expected
                .iter()
                .any(|w| w.starts_with("the rest of the string"))
        {
            let open = self.source[line.start..at]
                .rfind('"')
                .map_or(at, |i| line.start + i);
            return Some(SyntaxError {
                span: Span::new(open, at),
                kind: SyntaxErrorKind::UnterminatedString,
                context,
            });
        }
        let brace = expected
            .iter()
            .any(|w| w == "`{`" || w.starts_with("`{` at"));
        let next_line = rest.trim_start_matches(['\r', '\n', ' ', '\t']);
        if context == Context::TopLevel && at_line_end && brace && next_line.starts_with('{') {
            self.skip = Skip::ToClosingBrace;
            return Some(SyntaxError {
                span: Span::new(at, at + found_len(rest)),
                kind: SyntaxErrorKind::BraceOnNextLine { keyword },
                context,
            });
        }
        None
    }

    fn error_span(&self, e: &pest::error::Error<Rule>) -> Span {
        let at = self.offset + location(e);
        Span::new(
            at,
            at + found_len(&self.source[at.min(self.source.len())..]),
        )
    }
}

/// The first line whose ending differs from the first line's, as a warning.
fn mixed_line_endings(source: &str) -> Option<SyntaxError> {
    let bytes = source.as_bytes();
    let mut first: Option<(&'static str, Span)> = None;
    let mut i = 0;
    while i < bytes.len() {
        let (kind, len) = match bytes[i] {
            b'\r' if bytes.get(i + 1) == Some(&b'\n') => ("CRLF (`\\r\\n`)", 2),
            b'\r' => ("a lone CR (`\\r`)", 1),
            b'\n' => ("LF (`\\n`)", 1),
            _ => {
                i += 1;
                continue;
            }
        };
        let span = Span::new(i, i + len);
        match first {
            None => first = Some((kind, span)),
            Some((first_kind, first_line)) if first_kind != kind => {
                return Some(SyntaxError {
                    span,
                    kind: SyntaxErrorKind::MixedLineEndings {
                        first: first_kind,
                        this: kind,
                        first_line,
                    },
                    context: Context::TopLevel,
                });
            }
            Some(_) => {}
        }
        i += len;
    }
    None
}

/// Words from other tools (CS188, Gymnasium, textbooks) that mean one of ours, as ours
/// are written; `line` is the whole line from `word`.
fn alias(line: &str, word: &str, context: Context) -> Option<&'static str> {
    // `trace decay λ` is λ of TD(λ), which is `lambda`, not `traces`.
    let second = line.split_whitespace().nth(1);
    if context == Context::Learner && word == "trace" && second == Some("decay") {
        return Some(LearnerSetting::Lambda.name());
    }
    match (context, word) {
        (Context::TopLevel, "gamma") | (Context::Learner, "gamma") => Some("discount"),
        (Context::TopLevel, "map" | "layout") => Some("grid"),
        (Context::TopLevel, "legend" | "tile") => Some("tiles"),
        (Context::TopLevel, "agent" | "algorithm") => Some("learner"),
        (Context::TopLevel, "noise") => Some("dynamics noise"),
        (Context::TopLevel, "living" | "reward") => Some("step reward"),
        (Context::Learner, "alpha" | "learning" | "lr") => Some(LearnerSetting::StepSize.name()),
        (Context::Learner, "epsilon" | "temperature") => Some(LearnerSetting::Exploration.name()),
        (Context::Learner, "n" | "nsteps" | "n-steps") => Some(LearnerSetting::Steps.name()),
        (Context::Learner, "trace" | "eligibility") => Some(LearnerSetting::Traces.name()),
        _ => None,
    }
}

/// Help for a token that another tool or a word processor writes differently; `before`
/// is the source up to it and `rest` the source from it.
fn lookalike(before: &str, rest: &str) -> Option<&'static str> {
    let c = rest.chars().next()?;
    Some(match c {
        '≥' => "write `>=`: comparisons are typed in ASCII.",
        '≤' => "write `<=`: comparisons are typed in ASCII.",
        '≠' => "write `!=`: comparisons are typed in ASCII.",
        '“' | '”' | '„' | '‘' | '’' => {
            "write straight quotes `\"`: curly quotes come from word processors and do not delimit a string."
        }
        'n' if before.ends_with("1/") => {
            "write `1/N` (capital N) for the sample-average step size 1/N(s, a)."
        }
        _ => return None,
    })
}

fn location(e: &pest::error::Error<Rule>) -> usize {
    if let Some(attempts) = e.parse_attempts() {
        return attempts.max_position;
    }
    match e.location {
        InputLocation::Pos(p) | InputLocation::Span((p, _)) => p,
    }
}

/// What pest expected, in words: literal tokens in backticks, rules by what they are.
fn expected_words(e: &pest::error::Error<Rule>) -> Vec<String> {
    let mut words: Vec<String> = Vec::new();
    if let Some(attempts) = e.parse_attempts() {
        for token in attempts.expected_tokens() {
            // pest does not export the token type; its Display is the literal itself,
            // `BUILTIN_RULE` for built-ins and `a..z` for ranges, which we leave out.
            let token = token.to_string();
            let is_range =
                token.chars().count() == 4 && token.chars().skip(1).take(2).all(|c| c == '.');
            if token != "BUILTIN_RULE" && !is_range && !token.trim().is_empty() {
                words.push(format!("`{token}`"));
            }
        }
        for stack in attempts.call_stacks() {
            if let Some(rule) = stack.deepest.get_rule() {
                words.extend(rule_in_words(*rule).map(String::from));
            }
        }
    }
    if let ErrorVariant::ParsingError { positives, .. } = &e.variant {
        words.extend(
            positives
                .iter()
                .filter_map(|r| rule_in_words(*r))
                .map(String::from),
        );
    }
    words.sort();
    words.dedup();
    // `#` would start a comment and `+`/`-` a number: noise next to "a number".
    words.retain(|w| w != "`#`");
    if words.iter().any(|w| w == "a number") {
        words.retain(|w| w != "`+`" && w != "`-`");
    }
    if words.iter().any(|w| w.starts_with("a comparison")) {
        words.retain(|w| !["`==`", "`!=`", "`<`", "`<=`", "`>`", "`>=`"].contains(&w.as_str()));
    }
    if words.iter().any(|w| w.starts_with("`{` at")) {
        words.retain(|w| w != "`{`");
    }
    if words
        .iter()
        .any(|w| w.starts_with("the rest of the string"))
    {
        words.retain(|w| w != "`\"`" && w != "a quoted string");
    }
    if words.iter().any(|w| w == "`normal`") {
        words.retain(|w| w != "a reward");
    }
    words
}

/// The name of a token rule in words, for "expected ..."; `None` for structural rules.
fn rule_in_words(rule: Rule) -> Option<&'static str> {
    Some(match rule {
        Rule::number => "a number",
        Rule::percent => "a percentage like `90%`",
        Rule::ident | Rule::subject => "a name",
        Rule::swept_setting => "a swept setting such as `step size`",
        Rule::string => "a quoted string",
        Rule::string_inner => "the rest of the string and `\"`",
        Rule::symbol | Rule::bare_symbol => "a tile symbol",
        Rule::cell => "a cell `(row, col)`",
        Rule::cmp => "a comparison (`==`, `!=`, `<`, `<=`, `>`, `>=`)",
        Rule::reward | Rule::reward_normal | Rule::reward_choice => "a reward",
        Rule::drawn_mean => "a drawn mean such as `drawn normal(0, 1)`",
        Rule::schedule => "a value or a schedule",
        Rule::raw_block => "`{` at the end of the line",
        Rule::raw_line => "a row",
        Rule::quantity => "a quantity such as `mean return over last 100 episodes`",
        Rule::window => "`over`",
        _ => return None,
    })
}

fn describe_found(rest: &str) -> String {
    let len = found_len(rest);
    if len == 0 {
        return String::from("the end of the file");
    }
    let token = &rest[..len];
    match token {
        "\n" | "\r\n" | "\r" => String::from("the end of the line"),
        // A long word is cut: the snippet shows it whole.
        _ if token.chars().count() > 24 => {
            format!("`{}…`", token.chars().take(20).collect::<String>())
        }
        _ => format!("`{token}`"),
    }
}

/// The length of the token at the start of `rest`: a word, a line end, or one character.
fn found_len(rest: &str) -> usize {
    if rest.starts_with("\r\n") {
        return 2;
    }
    let Some(first) = rest.chars().next() else {
        return 0;
    };
    if first.is_alphanumeric() || first == '-' || first == '.' {
        rest.find(|c: char| !(c.is_alphanumeric() || c == '-' || c == '_' || c == '.'))
            .unwrap_or(rest.len())
    } else {
        first.len_utf8()
    }
}

/// Parse a number token: a decimal, or a fraction `a/b`. Overflow gives infinity, which the
/// checker rejects with a span.
fn parse_number(text: &str) -> f64 {
    let text = text.strip_prefix('+').unwrap_or(text);
    match text.split_once('/') {
        Some((num, den)) => {
            let n: f64 = num.parse().unwrap_or(f64::NAN);
            let d: f64 = den.parse().unwrap_or(f64::NAN);
            n / d
        }
        None => text.parse().unwrap_or(f64::NAN),
    }
}

/// The grammar guarantees the child exists; a missing one is a bug in this module.
fn need<T>(value: Option<T>) -> T {
    match value {
        Some(v) => v,
        None => unreachable!("the grammar guarantees this child"),
    }
}

fn unreachable_rule(rule: Rule) -> ! {
    unreachable!("rule {rule:?} cannot appear here by the grammar")
}
