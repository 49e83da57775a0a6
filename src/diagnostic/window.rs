//! A source for miette that reads only the lines around a span.
//!
//! miette's own `SourceCode` for text scans from the first byte to every span it shows, so
//! rendering n diagnostics of a long file took n times its length. [`Windowed`] finds the
//! span's line in a table of line starts built once, hands miette just the lines it can
//! show, and shifts the answer back: the same contents, lines and columns, bit for bit.

use std::sync::Arc;

use miette::{MietteError, MietteSpanContents, SourceCode, SourceSpan, SpanContents};

/// The text of a file and where each of its lines starts, as miette counts lines (after
/// `\n`, after `\r\n`, and after a lone `\r`). Cheap to clone: both are shared.
#[derive(Debug, Clone)]
pub(super) struct Windowed {
    text: Arc<str>,
    /// `line_starts[k]` is the offset of line `k` (0-based); `line_starts[0]` is 0.
    line_starts: Arc<[usize]>,
}

impl Windowed {
    pub(super) fn new(text: &str) -> Windowed {
        let bytes = text.as_bytes();
        let mut line_starts = vec![0];
        let mut i = 0;
        while i < bytes.len() {
            match bytes[i] {
                b'\r' if bytes.get(i + 1) == Some(&b'\n') => i += 1,
                b'\r' | b'\n' => {}
                _ => {
                    i += 1;
                    continue;
                }
            }
            i += 1;
            line_starts.push(i);
        }
        Windowed {
            text: Arc::from(text),
            line_starts: line_starts.into(),
        }
    }

    /// The 0-based line holding byte `at`.
    fn line(&self, at: usize) -> usize {
        self.line_starts.partition_point(|&s| s <= at) - 1
    }

    fn line_start(&self, line: usize) -> usize {
        self.line_starts
            .get(line)
            .copied()
            .unwrap_or(self.text.len())
    }
}

impl SourceCode for Windowed {
    fn read_span<'a>(
        &'a self,
        span: &SourceSpan,
        context_lines_before: usize,
        context_lines_after: usize,
    ) -> Result<Box<dyn SpanContents<'a> + 'a>, MietteError> {
        let end = span.offset() + span.len();
        if end > self.text.len() {
            return Err(MietteError::OutOfBounds);
        }
        // One line more than miette looks at on each side, so that it stops where it
        // would have stopped in the whole text.
        let first = self
            .line(span.offset())
            .saturating_sub(context_lines_before + 1);
        let last = self.line(end) + context_lines_after + 2;
        let (from, to) = (self.line_start(first), self.line_start(last));
        let window = &self.text.as_bytes()[from..to];
        let inner = window.read_span(
            &SourceSpan::new((span.offset() - from).into(), span.len()),
            context_lines_before,
            context_lines_after,
        )?;
        let shifted = SourceSpan::new((inner.span().offset() + from).into(), inner.span().len());
        // miette's line count is the number of line ends from the start of the text.
        Ok(Box::new(MietteSpanContents::new(
            inner.data(),
            shifted,
            inner.line() + first,
            inner.column(),
            inner.line_count() + first,
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every span of a few awkward texts reads the same through the window as whole.
    #[test]
    fn reads_what_miette_reads_from_the_whole_text() {
        let texts = [
            "",
            "one line",
            "a\nbb\nccc\n\ndddd\ne",
            "crlf\r\nline\r\n\r\nend\r\n",
            "lone\rcr\rlines\n\rmixed\r\n",
            "x\n\n\n\n\n\n\n\ny\n",
        ];
        for text in texts {
            let windowed = Windowed::new(text);
            for start in 0..=text.len() {
                for len in 0..=(text.len() - start).min(7) {
                    for context in [0, 1, 2] {
                        let span = SourceSpan::new(start.into(), len);
                        let whole = text.as_bytes().read_span(&span, context, context);
                        let window = windowed.read_span(&span, context, context);
                        match (whole, window) {
                            (Ok(a), Ok(b)) => {
                                let at = format!("{text:?} at {start}+{len}, context {context}");
                                assert_eq!(a.data(), b.data(), "{at}");
                                assert_eq!(a.span(), b.span(), "{at}");
                                assert_eq!(a.line(), b.line(), "{at}");
                                assert_eq!(a.column(), b.column(), "{at}");
                                assert_eq!(a.line_count(), b.line_count(), "{at}");
                            }
                            (a, b) => assert_eq!(a.is_ok(), b.is_ok(), "{text:?} {start}+{len}"),
                        }
                    }
                }
            }
        }
    }
}
