//! Where a block missing its `}` ends: one pass over the lines, before pest sees the text.
//!
//! The grammar lets a block run to the end of its input. Left at that, a block missing its
//! `}` swallows the rest of the file, or borrows the next block's `}` and turns every line
//! in between into an error. So the lines are first matched like brackets: a block opened
//! by a line ending in `{` whose `}` never comes is unclosed, and it ends before its first
//! line that starts a top-level statement and is not one of its own lines. The file is cut
//! there, and [`cuts`] returns where; each part is parsed on its own, so every line is
//! parsed a bounded number of times and recovery stays linear in the file's size.

use pest::Parser;

use super::{Context, RlgridParser};

/// The byte offsets (into `text`) of the lines before which the file is cut, in order.
pub(super) fn cuts(text: &str) -> Vec<usize> {
    let lines = lines(text);
    let unmatched = unmatched_openers(&lines);
    let mut cuts = Vec::new();
    let mut open: Option<Open> = None;
    let mut next_unmatched = unmatched.iter().peekable();
    for (i, line) in lines.iter().enumerate() {
        if let Some(block) = open {
            if closes(line.text) {
                open = None;
                continue;
            }
            if !(block.unmatched && ends_block(block.context, line.text)) {
                continue;
            }
            cuts.push(line.start);
            open = None;
        }
        if let Some(context) = opens_block(line.text) {
            while next_unmatched.next_if(|&&u| u < i).is_some() {}
            let unmatched = next_unmatched.next_if(|&&u| u == i).is_some();
            open = Some(Open { context, unmatched });
        }
    }
    cuts
}

/// A block being read: what its lines are, and whether its `}` never comes.
#[derive(Clone, Copy)]
struct Open {
    /// `None` for the raw blocks (grid rows, policy art), whose lines can be anything.
    context: Option<Context>,
    unmatched: bool,
}

struct Line<'s> {
    start: usize,
    /// Without its line end.
    text: &'s str,
}

/// The lines of `text`, ended by `\n` (a `\r` before it stays in the text, as in pest).
fn lines(text: &str) -> Vec<Line<'_>> {
    let mut start = 0;
    text.split_inclusive('\n')
        .map(|raw| {
            let line = Line {
                start,
                text: raw.trim_end_matches(['\n', '\r']),
            };
            start += raw.len();
            line
        })
        .collect()
}

/// The indices of the lines that open a block whose `}` never comes, matching `{` lines
/// and `}` lines like brackets (so that a missing `}` is found even where a later block's
/// `}` would close the block in the grammar's eyes).
fn unmatched_openers(lines: &[Line<'_>]) -> Vec<usize> {
    let mut stack = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        if closes(line.text) {
            stack.pop();
        } else if opens_block(line.text).is_some() {
            stack.push(i);
        }
    }
    stack
}

/// `Some` when the line opens a block at the top level: the kind of lines it holds.
fn opens_block(line: &str) -> Option<Option<Context>> {
    let code = line.split('#').next().unwrap_or_default().trim_end();
    if !(code.ends_with('{') || line.trim_end().ends_with('{')) {
        return None;
    }
    match first_word(line) {
        "tiles" => Some(Some(Context::Tiles)),
        "start" => Some(Some(Context::Start)),
        "states" => Some(Some(Context::States)),
        "learner" => Some(Some(Context::Learner)),
        "grid" | "policy" | "expect" => Some(None),
        _ => None,
    }
}

/// A line that closes the block it is in, as the grammar's blocks see it.
fn closes(line: &str) -> bool {
    line.trim_start().starts_with('}')
}

/// Whether an unclosed block ends before this line: it starts a top-level statement and
/// is not a line of the block (`discount 0.9` is a learner setting too, and stays).
fn ends_block(context: Option<Context>, line: &str) -> bool {
    if !Context::TopLevel.keywords().contains(&first_word(line)) {
        return false;
    }
    let Some(context) = context else {
        return true;
    };
    // The line alone, so that this parse is bounded by its length.
    RlgridParser::parse(context.strict_rule(), line).is_err()
}

fn first_word(line: &str) -> &str {
    line.split(|c: char| c.is_whitespace() || c == '{' || c == '#')
        .find(|w| !w.is_empty())
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::cuts;

    #[test]
    fn a_block_missing_its_brace_ends_before_the_next_statement() {
        let text = "tiles {\n  S start\nstep reward -1\nlearner q {\n  seed 1\n}\n";
        assert_eq!(cuts(text), vec![text.find("step").unwrap()]);
    }

    #[test]
    fn closed_and_nested_blocks_are_not_cut() {
        assert!(cuts("tiles {\n  S start\n}\nlearner q {\n  seed 1\n}\n").is_empty());
        assert!(cuts("learner a {\n  learner b {\n  }\n}\n").is_empty());
    }

    #[test]
    fn a_setting_that_is_also_a_statement_stays_in_the_learner() {
        let text = "learner q {\n  discount 0.9\nexpect q path reaches goal\n";
        assert_eq!(cuts(text), vec![text.find("expect").unwrap()]);
    }

    #[test]
    fn every_unclosed_opener_is_its_own_part() {
        let text = "learner a {\nlearner b {\nlearner c {\n";
        assert_eq!(cuts(text), vec![12, 24]);
    }
}
