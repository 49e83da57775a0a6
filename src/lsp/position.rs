//! Byte offsets (the core's spans) to and from LSP positions: 0-based lines and UTF-16
//! columns. `\n`, `\r\n` and `\r` end a line, as in the grammar and in the protocol.

use lsp_types::{Position, Range};

use crate::ast::Span;

/// Where each line of a text starts.
#[derive(Debug, Clone)]
pub(crate) struct LineMap {
    starts: Vec<usize>,
    len: usize,
}

impl LineMap {
    pub fn new(text: &str) -> LineMap {
        let bytes = text.as_bytes();
        let mut starts = vec![0];
        let mut i = 0;
        while i < bytes.len() {
            match bytes[i] {
                b'\r' if bytes.get(i + 1) == Some(&b'\n') => i += 1,
                b'\n' | b'\r' => {}
                _ => {
                    i += 1;
                    continue;
                }
            }
            i += 1;
            starts.push(i);
        }
        LineMap {
            starts,
            len: text.len(),
        }
    }

    /// The 0-based line of byte `at`.
    pub fn line(&self, at: usize) -> usize {
        self.starts.partition_point(|&s| s <= at.min(self.len)) - 1
    }

    /// The bytes of line `line`, without its line end.
    pub fn line_text<'t>(&self, text: &'t str, line: usize) -> &'t str {
        let start = self.starts.get(line).copied().unwrap_or(self.len);
        let end = self.starts.get(line + 1).copied().unwrap_or(self.len);
        text.get(start..end)
            .unwrap_or("")
            .trim_end_matches(['\n', '\r'])
    }

    pub fn line_start(&self, line: usize) -> usize {
        self.starts.get(line).copied().unwrap_or(self.len)
    }

    pub fn position(&self, text: &str, at: usize) -> Position {
        let at = floor_boundary(text, at.min(self.len));
        let line = self.line(at);
        let before = &text[self.starts[line]..at];
        Position::new(to_u32(line), to_u32(before.encode_utf16().count()))
    }

    pub fn range(&self, text: &str, span: Span) -> Range {
        Range::new(
            self.position(text, span.start),
            self.position(text, span.end),
        )
    }

    /// The byte offset of a position; a column past the line's end is its end.
    pub fn offset(&self, text: &str, position: Position) -> usize {
        let line = position.line as usize;
        if line >= self.starts.len() {
            return self.len;
        }
        let line_text = self.line_text(text, line);
        let mut units = 0;
        for (i, c) in line_text.char_indices() {
            if units >= position.character as usize {
                return self.starts[line] + i;
            }
            units += c.len_utf16();
        }
        self.starts[line] + line_text.len()
    }
}

/// Counts past `u32::MAX` cannot come from a file under the input limit; saturate anyway.
fn to_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

fn floor_boundary(text: &str, mut at: usize) -> usize {
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_count_utf16_units_and_every_line_end() {
        let text = "a\r\n🙂b\rc\nd";
        let map = LineMap::new(text);
        assert_eq!(map.position(text, 7), Position::new(1, 2));
        assert_eq!(map.offset(text, Position::new(1, 2)), 7);
        assert_eq!(map.position(text, 9), Position::new(2, 0));
        assert_eq!(map.line_text(text, 1), "🙂b");
        assert_eq!(map.position(text, 12), Position::new(3, 1));
        assert_eq!(map.offset(text, Position::new(9, 0)), text.len());
    }
}
