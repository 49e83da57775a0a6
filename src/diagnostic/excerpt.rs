//! The source shown under one diagnostic: only the lines its labels need, each cut to a
//! window around what it points at, control characters escaped.
//!
//! Handed the whole file, miette draws every line in full, pads with format widths that
//! panic past column 65,535, and scans the file from its start for every label: one line
//! of a megabyte, or thousands of diagnostics on one line, cost that much each. An
//! [`Excerpt`] is a small text of the lines a diagnostic shows; it tells miette the lines'
//! numbers and the labels' columns in the file, so the header still reads `file:line:col`.

use miette::{MietteError, MietteSpanContents, SourceCode, SourceSpan, SpanContents};

use crate::ast::Span;
use crate::render::terminal::visible;

/// A line is cut to about this many characters around its label.
pub const MAX_LINE_CHARS: usize = 120;
/// Characters kept before a label that starts far into a long line.
const LEFT_CONTEXT: usize = 30;
/// A label over more lines than this is drawn on its first line only.
pub const MAX_SPAN_LINES: usize = 12;
/// Lines between two labels' snippets drawn rather than skipped (miette joins close ones).
const JOIN_GAP: usize = 40;
/// Where a line was cut.
const CUT: &str = "…";

/// Where the lines of a file start, found once for all its diagnostics.
pub struct Lines<'s> {
    source: &'s str,
    starts: Vec<usize>,
}

impl<'s> Lines<'s> {
    pub fn new(source: &'s str) -> Lines<'s> {
        let mut starts = vec![0];
        starts.extend(source.match_indices('\n').map(|(i, _)| i + 1));
        Lines { source, starts }
    }

    /// The line (from 0) holding byte `at`.
    fn line_of(&self, at: usize) -> usize {
        self.starts.partition_point(|&s| s <= at) - 1
    }

    /// The line (from 1) holding byte `at`, as a diagnostic names it.
    pub fn line_number(&self, at: usize) -> usize {
        self.line_of(at) + 1
    }

    fn last(&self) -> usize {
        self.starts.len() - 1
    }

    /// The line's start, the end of its text (before `\r\n` or `\n`) and its end (after).
    fn bounds(&self, line: usize) -> (usize, usize, usize) {
        let start = self.starts[line];
        let end = self
            .starts
            .get(line + 1)
            .copied()
            .unwrap_or(self.source.len());
        let text = self.source[start..end]
            .strip_suffix('\n')
            .map_or(end, |t| start + t.strip_suffix('\r').unwrap_or(t).len());
        (start, text, end)
    }

    /// `span` inside the source and on character boundaries.
    fn clamp(&self, span: Span) -> Span {
        let floor = |mut at: usize| {
            at = at.min(self.source.len());
            while !self.source.is_char_boundary(at) {
                at -= 1;
            }
            at
        };
        let start = floor(span.start);
        Span::new(start, floor(span.end).max(start))
    }
}

/// One line of the excerpt: where it is in the file and how it was cut.
struct Shown {
    number: usize,
    /// The last line of the run of consecutive file lines this one belongs to.
    run_end: usize,
    /// The file's line: start, end of its text, end.
    bounds: (usize, usize, usize),
    /// The part of the text shown: `window.0..window.1` of the file.
    window: (usize, usize),
    /// Where this line starts in the excerpt's text.
    at: usize,
}

/// The lines one diagnostic shows, as a [`SourceCode`] for miette.
pub struct Excerpt {
    name: String,
    text: String,
    shown: Vec<Shown>,
    /// Each label's start in `text`, with its byte column in the file.
    starts: Vec<(usize, usize)>,
}

impl Excerpt {
    /// The excerpt for labels at `spans`, and the spans moved into it (in the same order).
    pub fn new(lines: &Lines<'_>, name: &str, spans: &[Span]) -> (Excerpt, Vec<SourceSpan>) {
        let spans: Vec<Span> = spans
            .iter()
            .map(|&s| narrow(lines, lines.clamp(s)))
            .collect();
        let mut wanted: Vec<usize> = spans
            .iter()
            .flat_map(|s| {
                let first = lines.line_of(s.start).saturating_sub(1);
                let last = (lines.line_of(s.end) + 1).min(lines.last());
                first..=last
            })
            .collect();
        wanted.sort_unstable();
        wanted.dedup();
        let numbers = join_close(&wanted);
        let mut excerpt = Excerpt {
            name: visible(name).into_owned(),
            text: String::new(),
            shown: Vec::with_capacity(numbers.len()),
            starts: Vec::new(),
        };
        for (i, &number) in numbers.iter().enumerate() {
            let run_end = numbers[i..]
                .windows(2)
                .find(|w| w[1] != w[0] + 1)
                .map_or(numbers[numbers.len() - 1], |w| w[0]);
            excerpt.push_line(lines, number, run_end, &spans);
        }
        let moved: Vec<SourceSpan> = spans
            .iter()
            .map(|s| {
                let start = excerpt.offset(lines, s.start);
                let end = excerpt.offset(lines, s.end).max(start);
                let line_start = lines.bounds(lines.line_of(s.start)).0;
                excerpt.starts.push((start, s.start - line_start));
                Span::new(start, end).into()
            })
            .collect();
        (excerpt, moved)
    }

    fn push_line(&mut self, lines: &Lines<'_>, number: usize, run_end: usize, spans: &[Span]) {
        let source = lines.source;
        let bounds = lines.bounds(number);
        let (start, text_end, end) = bounds;
        let focus = spans
            .iter()
            .flat_map(|s| [s.start, s.end])
            .filter(|&at| at >= start && at <= text_end)
            .min()
            .unwrap_or(start);
        let window = window(&source[start..text_end], start, focus);
        let at = self.text.len();
        if window.0 > start {
            self.text.push_str(CUT);
        }
        self.text.push_str(&visible(&source[window.0..window.1]));
        if window.1 < text_end {
            self.text.push_str(CUT);
        }
        // The line end as it is (`\r\n` or `\n`), so that miette reads the lines the same.
        self.text.push_str(&source[text_end..end]);
        self.shown.push(Shown {
            number,
            run_end,
            bounds,
            window,
            at,
        });
    }

    /// Where the file's byte `at` is drawn in the excerpt (a cut part: at the cut).
    fn offset(&self, lines: &Lines<'_>, at: usize) -> usize {
        let number = lines.line_of(at);
        let Some(line) = self.shown.iter().find(|l| l.number == number) else {
            return self.text.len();
        };
        let (start, text_end, _) = line.bounds;
        let (from, to) = line.window;
        let lead = if from > start { CUT.len() } else { 0 };
        let shown = |upto: usize| visible(&lines.source[from..upto]).len();
        let tail = if to < text_end { CUT.len() } else { 0 };
        line.at
            + lead
            + if at <= from {
                0
            } else if at <= to {
                shown(at)
            } else if at <= text_end {
                shown(to)
            } else {
                shown(to) + tail + (at - text_end)
            }
    }

    /// The file's line number of the excerpt's line `index` (or past its end).
    fn number(&self, index: usize) -> usize {
        match self.shown.get(index) {
            Some(line) => line.number,
            None => self.shown.last().map_or(0, |l| l.number + 1),
        }
    }
}

/// A span over more than [`MAX_SPAN_LINES`] lines, cut to the end of its first line.
fn narrow(lines: &Lines<'_>, span: Span) -> Span {
    let first = lines.line_of(span.start);
    if lines.line_of(span.end) - first < MAX_SPAN_LINES {
        return span;
    }
    Span::new(span.start, lines.bounds(first).1.max(span.start))
}

/// The lines wanted, with the lines between two of them added where the gap is small.
fn join_close(wanted: &[usize]) -> Vec<usize> {
    let mut out: Vec<usize> = Vec::with_capacity(wanted.len());
    for &line in wanted {
        if let Some(&last) = out.last() {
            if line > last + 1 && line - last <= JOIN_GAP {
                out.extend(last + 1..line);
            }
        }
        out.push(line);
    }
    out
}

/// The part of a line's `text` (which starts at byte `start` of the file) to draw: all
/// of it when it is short, else [`MAX_LINE_CHARS`] shown characters from a little before
/// `focus`. Byte offsets in the file.
fn window(text: &str, start: usize, focus: usize) -> (usize, usize) {
    let width = |c: char| visible(c.encode_utf8(&mut [0; 4])).chars().count();
    let mut total = 0;
    let short = text.chars().all(|c| {
        total += width(c);
        total <= MAX_LINE_CHARS
    });
    if short {
        return (start, start + text.len());
    }
    let focus = focus - start;
    let from = text[..focus]
        .char_indices()
        .rev()
        .nth(LEFT_CONTEXT - 1)
        .map_or(0, |(i, _)| i);
    let mut used = 0;
    let to = text[from..]
        .char_indices()
        .find(|&(_, c)| {
            used += width(c);
            used > MAX_LINE_CHARS - 2
        })
        .map_or(text.len(), |(i, _)| from + i);
    (start + from, start + to)
}

impl SourceCode for Excerpt {
    fn read_span<'a>(
        &'a self,
        span: &SourceSpan,
        context_lines_before: usize,
        context_lines_after: usize,
    ) -> Result<Box<dyn SpanContents<'a> + 'a>, MietteError> {
        let inner =
            self.text
                .as_str()
                .read_span(span, context_lines_before, context_lines_after)?;
        let line = self.number(inner.line());
        let column = match self.starts.iter().find(|s| s.0 == span.offset()) {
            Some(&(_, column)) if context_lines_before == 0 => column,
            _ => inner.column(),
        };
        // miette joins two snippets when `line + line_count` reaches the next one; kept
        // within this run of lines, so that lines of another run are never drawn as if
        // they followed these.
        let run_end = self.shown.get(inner.line()).map_or(line, |l| l.run_end);
        let line_count = self
            .number(inner.line_count())
            .min(run_end.saturating_sub(line));
        Ok(Box::new(MietteSpanContents::new_named(
            self.name.clone(),
            inner.data(),
            *inner.span(),
            line,
            column,
            line_count,
        )))
    }
}

#[cfg(test)]
mod tests {
    use crate::ast::Span;
    use crate::diagnostic::{Diagnostic, Style, render};

    fn drawn(source: &str, span: Span, related: Option<Span>) -> String {
        let mut d = Diagnostic::error("rlgrid::test", "a message", span);
        if let Some(r) = related {
            d = d.with_related(r, "first here");
        }
        render(&[d], "f.rlgrid", source, Style::Plain)
    }

    #[test]
    fn a_label_far_into_a_line_of_wide_characters_keeps_its_column() {
        let source = format!("{}x{}\n", "é".repeat(70_000), "ü".repeat(70_000));
        let at = "é".len() * 70_000;
        let shown = drawn(&source, Span::new(at, at + 1), None);
        assert!(shown.contains("[f.rlgrid:1:140001]"), "{shown}");
        assert!(shown.contains("…éééé"), "{shown}");
        assert!(shown.contains("éx"), "{shown}");
        assert!(shown.lines().all(|l| l.chars().count() < 140), "{shown}");
    }

    #[test]
    fn labels_far_apart_keep_their_own_line_numbers() {
        let source: String = (1..=500).map(|i| format!("line {i}\n")).collect();
        let first = source.find("line 3\n").unwrap();
        let last = source.find("line 490\n").unwrap();
        let shown = drawn(
            &source,
            Span::new(last, last + 4),
            Some(Span::new(first, first + 4)),
        );
        assert!(shown.contains(" 3 │ line 3\n"), "{shown}");
        assert!(shown.contains(" 490 │ line 490\n"), "{shown}");
        assert!(shown.contains("[f.rlgrid:490:1]"), "{shown}");
        assert!(!shown.contains("line 200"), "{shown}");
        assert!(shown.lines().count() < 20, "{shown}");
    }

    #[test]
    fn a_label_at_the_very_end_or_past_it_renders() {
        for source in ["grid {", "grid {\n", "a\r\nb\r\n", ""] {
            let end = source.len();
            let shown = drawn(source, Span::new(end, end + 10), None);
            assert!(shown.contains("a message"), "{source:?}: {shown}");
        }
    }

    #[test]
    fn a_span_inside_a_character_is_moved_to_its_start() {
        let source = "ab→cd\n";
        let shown = drawn(source, Span::new(3, 4), None);
        assert!(shown.contains("f.rlgrid:1:3"), "{shown}");
    }

    #[test]
    fn control_characters_in_the_line_are_escaped_and_the_label_follows() {
        let source = "scenario \"\x1b[2J\x07\" bad\n";
        let at = source.find("bad").unwrap();
        let shown = drawn(source, Span::new(at, at + 3), None);
        assert!(
            !shown.contains('\x1b') && !shown.contains('\x07'),
            "{shown:?}"
        );
        assert!(
            shown.contains(r#"scenario "\u{1b}[2J\u{7}" bad"#),
            "{shown}"
        );
        let line = shown.lines().find(|l| l.contains("bad")).unwrap();
        let under = shown.lines().find(|l| l.contains('┬')).unwrap();
        let column = |l: &str, s: &str| l[..l.find(s).unwrap()].chars().count();
        assert_eq!(column(line, "bad"), column(under, "─┬─"), "{shown}");
    }
}
