//! The formatter: source text -> the same file laid out canonically (`rlscript fmt`, the
//! language server's formatting, the playground).
//!
//! Only blanks, indentation and blank lines change; every token, comment and blank-line group
//! stays, in order, so the meaning cannot change (`tests/suite/format.rs` compares the
//! compiled model and the expectations before and after over the corpus and the scenarios).
//! - statements start at column 0, block contents are indented by two spaces;
//! - one space between tokens (none inside `(3, 0)` or `normal(-0.1, 1)`), one before a
//!   trailing comment;
//! - the rows of a grid or of policy art written as tokens are aligned in columns (rows of
//!   characters, quoted and list rows are kept as written), as are the symbols and kinds of
//!   a legend and the cells of a `start` block;
//! - the lines of a `values snapshot` or `metrics snapshot` are trimmed and indented,
//!   their inner spacing kept (`--update` right-aligns their numbers);
//! - runs of blank lines become one, none at the start or end of the file, which ends with
//!   one line end; line ends are the file's first.
//!
//! A file with a syntax error is not formatted: its errors are returned. The layout works
//! line by line, which the grammar allows: every statement, legend entry, setting and row is
//! one line, and a block's `}` starts its own line.

mod lex;

use lex::Token;

use crate::Diagnostic;
use crate::check::grid::{is_list_row, is_quoted_row, token_rows};

/// The indentation of a block's lines.
const INDENT: &str = "  ";

/// `source` laid out canonically.
///
/// # Errors
/// The syntax errors of the file (warnings do not stop it), in source order.
pub fn format(source: &str) -> Result<String, Vec<Diagnostic>> {
    let (_, errors) = crate::syntax::parse(source);
    let errors: Vec<Diagnostic> = errors
        .into_iter()
        .map(Diagnostic::from)
        .filter(Diagnostic::is_error)
        .collect();
    if !errors.is_empty() {
        return Err(errors);
    }
    let (lines, line_end) = split_lines(source);
    let mut out = Vec::new();
    let mut rest = lines.as_slice();
    while let Some((line, after)) = rest.split_first() {
        rest = after;
        let tokens = lex::tokens(line, false);
        out.push(lex::join(&tokens));
        if let Some(kind) = opens_block(&tokens) {
            let (body, close, after) = take_block(rest);
            rest = after;
            out.extend(match kind {
                Block::Raw => raw_rows(body),
                Block::Written => body
                    .iter()
                    .map(|l| indented(l.trim_matches([' ', '\t', '\r'])))
                    .collect(),
                Block::Legend => legend(body),
                Block::Start => start_entries(body),
                Block::Settings => body
                    .iter()
                    .map(|line| indented(&lex::join(&lex::tokens(line, false))))
                    .collect(),
            });
            if let Some(close) = close {
                out.push(lex::join(&lex::tokens(close, false)));
            }
        }
    }
    Ok(assemble(&out, line_end))
}

/// The lines of `source` and its first line end: `\n`, `\r\n` and `\r` end a line, as in
/// the grammar.
fn split_lines(source: &str) -> (Vec<&str>, &'static str) {
    let mut lines = Vec::new();
    let mut first_end = None;
    let mut start = 0;
    let bytes = source.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        let end = match bytes[i] {
            b'\n' => "\n",
            b'\r' if bytes.get(i + 1) == Some(&b'\n') => "\r\n",
            b'\r' => "\r",
            _ => {
                i += 1;
                continue;
            }
        };
        lines.push(&source[start..i]);
        first_end.get_or_insert(end);
        i += end.len();
        start = i;
    }
    if start < source.len() {
        lines.push(&source[start..]);
    }
    (lines, first_end.unwrap_or("\n"))
}

/// What a block holds, told by the statement that opens it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Block {
    /// `grid {` and policy art: rows taken as written.
    Raw,
    /// `tiles {`.
    Legend,
    /// `start {`.
    Start,
    /// `learner NAME {`.
    Settings,
    /// A `values snapshot` or `metrics snapshot` body: each line trimmed and indented,
    /// its inner spacing kept, since `--update` aligns numbers on their right.
    Written,
}

/// The block a statement line opens: when its last token before a comment is `{`.
fn opens_block(tokens: &[Token<'_>]) -> Option<Block> {
    let code: Vec<_> = tokens
        .iter()
        .filter(|t| !matches!(t, Token::Comment(_)))
        .collect();
    if code.last() != Some(&&Token::Punct('{')) {
        return None;
    }
    let words: Vec<&str> = code
        .iter()
        .filter_map(|t| match t {
            Token::Word(w) => Some(*w),
            _ => None,
        })
        .collect();
    if let [.., "values" | "metrics", "snapshot"] = words.as_slice() {
        return Some(Block::Written);
    }
    Some(match code.first() {
        // A `states` line's words are its own: kept as written, trimmed and indented.
        Some(Token::Word("states")) => Block::Written,
        Some(Token::Word("tiles")) => Block::Legend,
        Some(Token::Word("start")) => Block::Start,
        Some(Token::Word("learner")) => Block::Settings,
        _ => Block::Raw,
    })
}

/// A block's lines up to its closing line (`None` at the end of the file, which a file
/// without syntax errors does not reach), and the lines after it. The closing line starts
/// with `}` after blanks; in a raw block a row cannot, and in the others no entry can.
fn take_block<'a, 's>(lines: &'a [&'s str]) -> (&'a [&'s str], Option<&'s str>, &'a [&'s str]) {
    match lines
        .iter()
        .position(|l| l.trim_start_matches([' ', '\t']).starts_with('}'))
    {
        Some(at) => (&lines[..at], Some(lines[at]), &lines[at + 1..]),
        None => (lines, None, &[]),
    }
}

fn indented(text: &str) -> String {
    if text.is_empty() {
        String::new()
    } else {
        format!("{INDENT}{text}")
    }
}

/// The rows of a grid or of policy art: trimmed as the parser trims them, and when the
/// block is cut into tokens, its token rows aligned in columns. A row with a tab is kept as
/// written, so that its `rlgrid::check::tab_in_grid` stays.
fn raw_rows(lines: &[&str]) -> Vec<String> {
    let rows: Vec<&str> = lines
        .iter()
        .map(|l| l.trim_matches([' ', '\t', '\r']))
        .collect();
    if !token_rows(rows.iter().copied()) {
        return rows.iter().map(|row| indented(row)).collect();
    }
    let aligned = |row: &&str| !row.contains('\t') && !is_list_row(row) && !is_quoted_row(row);
    let cells: Vec<Vec<&str>> = rows
        .iter()
        .map(|row| {
            if aligned(row) {
                row.split_whitespace().collect()
            } else {
                Vec::new()
            }
        })
        .collect();
    let widths = column_widths(cells.iter().map(Vec::as_slice));
    rows.iter()
        .zip(&cells)
        .map(|(row, cells)| {
            if aligned(row) {
                indented(&padded(cells, &widths))
            } else {
                indented(row)
            }
        })
        .collect()
}

/// The widest entry of each column, in characters.
fn column_widths<'a, S: AsRef<str> + 'a>(rows: impl Iterator<Item = &'a [S]>) -> Vec<usize> {
    let mut widths = Vec::new();
    for row in rows {
        for (i, cell) in row.iter().enumerate() {
            if widths.len() <= i {
                widths.push(0);
            }
            widths[i] = widths[i].max(cell.as_ref().chars().count());
        }
    }
    widths
}

/// Cells joined by one space, each but the last padded to its column's width.
fn padded(cells: &[&str], widths: &[usize]) -> String {
    let mut out = String::new();
    for (i, cell) in cells.iter().enumerate() {
        if i > 0 {
            out.push(' ');
        }
        out.push_str(cell);
        if i + 1 < cells.len() {
            let width = widths.get(i).copied().unwrap_or(0);
            out.extend(std::iter::repeat_n(
                ' ',
                width.saturating_sub(cell.chars().count()),
            ));
        }
    }
    out
}

/// A line of a block cut in columns: the leading columns padded, then the rest of its
/// tokens. Comment lines and blank lines have no columns.
struct Columns<'s> {
    columns: Vec<String>,
    rest: Vec<Token<'s>>,
}

/// Lines of a block cut by `columns`, then laid out with their columns aligned.
fn aligned_block<'s>(
    lines: &[&'s str],
    symbol_first: bool,
    columns: impl Fn(&[Token<'s>]) -> usize,
) -> Vec<String> {
    let cut: Vec<Option<Columns<'s>>> = lines
        .iter()
        .map(|line| {
            let tokens = lex::tokens(line, symbol_first);
            match tokens.first() {
                None | Some(Token::Comment(_)) => None,
                Some(_) => {
                    let n = columns(&tokens).min(tokens.len());
                    Some(Columns {
                        columns: split_columns(&tokens[..n]),
                        rest: tokens[n..].to_vec(),
                    })
                }
            }
        })
        .collect();
    // A column is padded only where something follows it, so one long kind with a reward
    // does not push the kinds of the entries without one apart.
    let widths = column_widths(cut.iter().flatten().map(Columns::followed));
    lines
        .iter()
        .zip(&cut)
        .map(|(line, cut)| match cut {
            None => indented(&lex::join(&lex::tokens(line, symbol_first))),
            Some(c) => {
                let mut cells: Vec<&str> = c.columns.iter().map(String::as_str).collect();
                let rest = lex::join(&c.rest);
                if !rest.is_empty() {
                    cells.push(&rest);
                }
                let followed = c.followed().len().min(widths.len());
                indented(&padded(&cells, &widths[..followed]))
            }
        })
        .collect()
}

impl Columns<'_> {
    /// The columns that a token other than a comment follows.
    fn followed(&self) -> &[String] {
        if self.rest.iter().all(|t| matches!(t, Token::Comment(_))) {
            &self.columns[..self.columns.len().saturating_sub(1)]
        } else {
            &self.columns
        }
    }
}

/// Each leading token a column, but a cell `(r, c)` one column.
fn split_columns(tokens: &[Token<'_>]) -> Vec<String> {
    if tokens.first() == Some(&Token::Punct('(')) {
        vec![lex::join(tokens)]
    } else {
        tokens.iter().map(|t| lex::join(&[*t])).collect()
    }
}

/// A legend: its symbols and tile kinds in columns.
fn legend(lines: &[&str]) -> Vec<String> {
    aligned_block(lines, true, |_| 2)
}

/// A start block: its cells in a column, the probabilities beside them.
fn start_entries(lines: &[&str]) -> Vec<String> {
    aligned_block(lines, false, |tokens| {
        tokens
            .iter()
            .position(|t| *t == Token::Punct(')'))
            .map_or(0, |i| i + 1)
    })
}

/// The lines joined: runs of blank lines become one, none at either end, one line end at
/// the end of the file.
fn assemble(lines: &[String], line_end: &str) -> String {
    let mut out = String::new();
    let mut blank = false;
    for line in lines {
        if line.is_empty() {
            blank = !out.is_empty();
            continue;
        }
        if blank {
            out.push_str(line_end);
            blank = false;
        }
        out.push_str(line);
        out.push_str(line_end);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lays_out_blocks_and_keeps_comments_and_blank_groups() {
        let source = "\n\n# top\nscenario   \"x\"\n\n\n\ngrid {\n S  .  G\n  start . .\n}\ntiles { # legend\n. floor\n  S start\n# a comment\n   G goal   reward 1\n   start start\n}\nstart {\n(0,0)   0.5 # half\n  (10, 2) 0.5\n}\nlearner q {\n      episodes   10\n}\n\n\n";
        let expected = "# top\nscenario \"x\"\n\ngrid {\n  S     . G\n  start . .\n}\ntiles { # legend\n  .     floor\n  S     start\n  # a comment\n  G     goal reward 1\n  start start\n}\nstart {\n  (0, 0)  0.5 # half\n  (10, 2) 0.5\n}\nlearner q {\n  episodes 10\n}\n";
        assert_eq!(format(source).unwrap(), expected);
        assert_eq!(format(expected).unwrap(), expected);
    }

    #[test]
    fn keeps_character_list_and_quoted_rows_and_line_ends() {
        let source = "grid {\r\n   [' ', 'S'],\r\n\t\"SG\",\r\n}\r\ngrid {\r\n S.G  \r\n}";
        assert_eq!(
            format(source).unwrap(),
            "grid {\r\n  [' ', 'S'],\r\n  \"SG\",\r\n}\r\ngrid {\r\n  S.G\r\n}\r\n"
        );
    }

    #[test]
    fn spaces_the_sweep_windows_as_every_statement_and_keeps_their_order() {
        let source = "sweep   windows\tlast 500  first   100   # the table\n";
        let expected = "sweep windows last 500 first 100 # the table\n";
        assert_eq!(format(source).unwrap(), expected);
        assert_eq!(format(expected).unwrap(), expected);
    }

    #[test]
    fn refuses_a_file_with_syntax_errors() {
        let errors = format("scenario \"x\"\ngird {\n}\n").unwrap_err();
        assert_eq!(errors[0].code, "rlgrid::syntax::unknown_statement");
    }
}
