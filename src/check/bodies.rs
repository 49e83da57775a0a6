//! The bodies of `values snapshot { }`, `path snapshot { }` and `metrics snapshot { }`,
//! which `rlscript test --update` writes and a human may edit.
//!
//! - A values body has one cell per grid cell: a number (it holds within one unit of its
//!   last written decimal), `?` (any value), or the tile's symbol where there is no choice.
//! - A path body is the map with the greedy path drawn on it: the action's arrow on each
//!   cell the path acts in, the tile's symbol everywhere else (`?` matches anything).
//! - A metrics body has one line per figure: `NAME VALUE ± TOLERANCE`, `NAME` as the report
//!   names it ([`Metric::name`]), `VALUE` a number or `undefined`, `+-` also read as `±`.
//!
//! As for policy snapshots ([`super::snapshot`]), a values or path body that no longer fits
//! the map is a failing expectation (a [`Misfit`]), and only a cell that can be read as
//! nothing at all is an error at that cell.

use std::collections::BTreeSet;

use super::grid::cut_rows;
use super::snapshot::{Fit, fit, readable, wrong_size};
use super::{Checker, ExpectError, Grid};
use crate::art;
use crate::ast::{Block, Span, Spanned};
use crate::scenario::{
    Action, ArtCell, Metric, MetricLine, Misfit, PolicyArt, Tile, ValueCell, ValuesArt,
};

/// How a cell of a values or path body reads on the tile it is drawn on.
enum Read<T> {
    Cell(T),
    /// It does not fit the map any more: why, for the failure.
    Stale(String),
    /// It is nothing this body can hold (reported).
    Unreadable,
}

/// The cells of a `values snapshot` body; `None` when a cell is unreadable (reported).
pub(super) fn values(cx: &mut Checker, grid: &Grid, body: &Block) -> Option<ValuesArt> {
    let symbols: BTreeSet<&str> = grid.tiles.iter().map(|t| t.symbol.as_str()).collect();
    let read = |tile: &Tile, token: &str| value_cell(&symbols, tile, token);
    let readable =
        |token: &str| art::is_any(token) || decimal(token).is_some() || symbols.contains(token);
    let unreadable = |token| ExpectError::BadValueCell { token };
    let (cells, misfit) = read_body(
        cx,
        grid,
        body,
        (read, ValueCell::Any),
        (readable, unreadable),
    )?;
    Some(ValuesArt { cells, misfit })
}

/// The cells of a `path snapshot` body; `None` when a cell is unreadable (reported).
pub(super) fn path(
    cx: &mut Checker,
    grid: &Grid,
    actions: &[Action],
    body: &Block,
) -> Option<PolicyArt> {
    let symbols: BTreeSet<&str> = grid.tiles.iter().map(|t| t.symbol.as_str()).collect();
    let read = |tile: &Tile, token: &str| path_cell(&symbols, actions, tile, token);
    let readable = |token: &str| readable(&symbols, token);
    let unreadable = |token| ExpectError::BadPathCell { token };
    let (cells, misfit) = read_body(cx, grid, body, (read, ArtCell::Any), (readable, unreadable))?;
    Some(PolicyArt { cells, misfit })
}

/// Cut a body into cells, each read on its tile. A body of the wrong size, or with stale
/// cells, comes with its [`Misfit`] (and no cells when the size is wrong); a stale cell is
/// `any`, since it fails through the misfit. A token that is not `readable` on any tile is
/// reported as `unreadable`, whatever the size.
fn read_body<T: Copy>(
    cx: &mut Checker,
    grid: &Grid,
    body: &Block,
    (read, any): (impl Fn(&Tile, &str) -> Read<T>, T),
    (readable, unreadable): (impl Fn(&str) -> bool, impl Fn(String) -> ExpectError),
) -> Option<(Vec<T>, Option<Misfit>)> {
    let rows = cut_rows(&body.lines, &mut cx.errors);
    let mut bad: Vec<&str> = Vec::new();
    for token in rows.iter().flatten() {
        if !readable(&token.value) && !bad.contains(&token.value.as_str()) {
            bad.push(&token.value);
            cx.report(unreadable(token.value.clone()), token.span);
        }
    }
    if !bad.is_empty() {
        return None;
    }
    let drawn: Vec<Vec<String>> = rows
        .iter()
        .map(|r| r.iter().map(|t| t.value.clone()).collect())
        .collect();
    if let Some(reason) = wrong_size(grid, &rows) {
        let misfit = Misfit {
            reason,
            drawn,
            cells: Vec::new(),
        };
        return Some((Vec::new(), Some(misfit)));
    }
    let (mut cells, mut stale, mut first) = (Vec::new(), Vec::new(), None);
    for (s, token) in rows.iter().flatten().enumerate() {
        match read(&grid.tiles[grid.cells[s]], &token.value) {
            Read::Cell(c) => cells.push(c),
            Read::Stale(why) => {
                let (row, col) = (s / grid.cols, s % grid.cols);
                first.get_or_insert(format!("`{}` at ({row}, {col}) {why}", token.value));
                stale.push(s);
                cells.push(any);
            }
            // Not reached for a readable token; kept failing all the same.
            Read::Unreadable => {
                stale.push(s);
                cells.push(any);
            }
        }
    }
    let misfit = first.map(|first| Misfit {
        reason: more_cells(first, stale.len()),
        drawn,
        cells: stale,
    });
    Some((cells, misfit))
}

/// "`v` at (2, 1) is not ... (and 2 more cells)".
fn more_cells(first: String, stale: usize) -> String {
    match stale {
        0 | 1 => first,
        2 => format!("{first} (and 1 more cell)"),
        n => format!("{first} (and {} more cells)", n - 1),
    }
}

fn value_cell(symbols: &BTreeSet<&str>, tile: &Tile, token: &str) -> Read<ValueCell> {
    if art::is_any(token) {
        return Read::Cell(ValueCell::Any);
    }
    let kind = tile.kind.kind_name().with_article();
    let no_choice = tile.kind.has_no_choice();
    match (decimal(token), no_choice) {
        _ if no_choice && token == tile.symbol => Read::Cell(ValueCell::Tile),
        (Some((value, decimals)), false) => Read::Cell(ValueCell::Value { value, decimals }),
        (Some(_), true) => Read::Stale(format!("is a value, but the cell is now {kind}")),
        (None, _) if !symbols.contains(token) => Read::Unreadable,
        (None, true) => Read::Stale(format!("is not the tile there, {kind}")),
        (None, false) => Read::Stale(format!(
            "is a tile, but the cell is now {kind} with a value"
        )),
    }
}

fn path_cell(
    symbols: &BTreeSet<&str>,
    actions: &[Action],
    tile: &Tile,
    token: &str,
) -> Read<ArtCell> {
    if !readable(symbols, token) {
        return Read::Unreadable;
    }
    // Off the path a cell is drawn as its tile, a cell with a choice included.
    if token == tile.symbol {
        return Read::Cell(ArtCell::Tile);
    }
    match fit(tile, actions, token) {
        Fit::Stale(why) => Read::Stale(why),
        Fit::Fits => Read::Cell(match Action::from_glyph(token) {
            Some(a) if !art::is_any(token) => ArtCell::Action(a),
            _ => ArtCell::Any,
        }),
    }
}

/// A plain decimal, `-13`, `0.8100`, and the decimals it has; `None` for anything else.
pub(crate) fn decimal(token: &str) -> Option<(f64, u32)> {
    let digits = token.strip_prefix(['-', '+']).unwrap_or(token);
    let (whole, fraction) = digits.split_once('.').unwrap_or((digits, ""));
    let all_digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if !all_digits(whole) || (digits.contains('.') && !all_digits(fraction)) {
        return None;
    }
    let value: f64 = token.parse().ok()?;
    let decimals = u32::try_from(fraction.len()).ok()?;
    value.is_finite().then_some((value, decimals))
}

/// The lines of a `metrics snapshot` body; `None` when one is not a metric (reported).
pub(super) fn metrics(cx: &mut Checker, body: &Block) -> Option<Vec<MetricLine>> {
    let mut lines: Vec<MetricLine> = Vec::new();
    let mut ok = true;
    for line in &body.lines {
        match metric_line(line) {
            Ok((m, name_span)) if lines.iter().any(|l| l.metric == m.metric) => {
                let name = m.metric.name().to_owned();
                cx.report(ExpectError::DuplicateMetric { name }, name_span);
                ok = false;
            }
            Ok((m, _)) => lines.push(m),
            Err((e, span)) => {
                cx.report(e, span);
                ok = false;
            }
        }
    }
    ok.then_some(lines)
}

/// The words of a line with their spans.
fn words(line: &Spanned<String>) -> Vec<Spanned<&str>> {
    let mut out = Vec::new();
    let mut rest = line.value.as_str();
    let mut at = line.span.start;
    while let Some(lead) = rest.find(|c: char| !c.is_whitespace()) {
        let word = &rest[lead..];
        let len = word.find(char::is_whitespace).unwrap_or(word.len());
        let start = at + lead;
        out.push(Spanned::new(&word[..len], Span::new(start, start + len)));
        rest = &word[len..];
        at = start + len;
    }
    out
}

type LineError = (ExpectError, Span);

fn metric_line(line: &Spanned<String>) -> Result<(MetricLine, Span), LineError> {
    let words = words(line);
    let found = Metric::ALL.into_iter().find(|m| {
        let name: Vec<&str> = m.name().split(' ').collect();
        words.len() >= name.len() && words.iter().zip(&name).all(|(w, n)| w.value == *n)
    });
    let Some(metric) = found else {
        // The name is the words before the first figure (or the first word, if a figure).
        let mut name: Vec<&Spanned<&str>> = words
            .iter()
            .take_while(|w| decimal(w.value).is_none() && !is_plus_minus(w.value))
            .collect();
        if name.is_empty() {
            name.extend(words.first());
        }
        let span = match (name.first(), name.last()) {
            (Some(a), Some(b)) => Span::new(a.span.start, b.span.end),
            _ => line.span,
        };
        let name = name.iter().map(|w| w.value).collect::<Vec<_>>().join(" ");
        let known = Metric::ALL.iter().map(|m| m.name().to_owned()).collect();
        return Err((ExpectError::UnknownMetric { name, known }, span));
    };
    let n = metric.name().split(' ').count();
    let name_span = Span::new(words[0].span.start, words[n - 1].span.end);
    let end = Span::new(line.span.end, line.span.end);
    let rest = &words[n..];
    let at = |i: usize| rest.get(i).map_or(end, |w| w.span);
    let bad = |expected, i| Err((ExpectError::BadMetricLine { expected }, at(i)));
    let (value, decimals) = match rest.first().map(|w| w.value) {
        Some("undefined") => (None, 0),
        Some(w) => match decimal(w) {
            Some((v, d)) => (Some(v), d),
            None => return bad("a number or `undefined`", 0),
        },
        None => return bad("a number or `undefined`", 0),
    };
    if !rest.get(1).is_some_and(|w| is_plus_minus(w.value)) {
        return bad("`±` and a tolerance", 1);
    }
    let Some((tolerance, _)) = rest.get(2).and_then(|w| decimal(w.value)) else {
        return bad("a tolerance, a number not below 0", 2);
    };
    if tolerance < 0.0 {
        return bad("a tolerance, a number not below 0", 2);
    }
    if rest.len() > 3 {
        return bad("the end of the line", 3);
    }
    let line = MetricLine {
        metric,
        value,
        decimals,
        tolerance,
        tolerance_text: rest[2].value.to_owned(),
    };
    Ok((line, name_span))
}

fn is_plus_minus(word: &str) -> bool {
    word == "±" || word == "+-"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_decimal_keeps_the_decimals_it_was_written_with() {
        assert_eq!(decimal("0.8100"), Some((0.81, 4)));
        assert_eq!(decimal("-13"), Some((-13.0, 0)));
        assert_eq!(decimal("+1.5"), Some((1.5, 1)));
        for not in ["1e-3", "1/3", ".5", "5.", "-", "G", "nan", "inf", "1.2.3"] {
            assert_eq!(decimal(not), None, "{not}");
        }
    }

    #[test]
    fn a_metric_line_is_its_name_a_figure_and_a_tolerance() {
        let line = Spanned::new(
            String::from("expected return  -13.0000 ± 0.01"),
            Span::new(10, 42),
        );
        let (m, name) = metric_line(&line).expect("a metric line");
        assert_eq!(m.metric, Metric::ExpectedReturn);
        assert_eq!((m.value, m.decimals, m.tolerance), (Some(-13.0), 4, 0.01));
        assert_eq!(name, Span::new(10, 25));
        let bad = Spanned::new(String::from("gap to optimum 0 +- x"), Span::new(0, 21));
        let (e, span) = metric_line(&bad).expect_err("no tolerance");
        assert!(matches!(e, ExpectError::BadMetricLine { .. }));
        assert_eq!(span, Span::new(20, 21));
        let nameless = Spanned::new(String::from("0.5 ± 0.1"), Span::new(0, 10));
        let (e, span) = metric_line(&nameless).expect_err("no name");
        assert!(matches!(e, ExpectError::UnknownMetric { name, .. } if name == "0.5"));
        assert_eq!(span, Span::new(0, 3));
    }
}
