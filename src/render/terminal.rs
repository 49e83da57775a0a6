//! Text bound for a terminal: what every human-readable output goes through.
//!
//! A scenario's strings, its tile symbols and the names of files are the user's text; raw,
//! a control character in them would move the cursor, retitle the window or clear the
//! screen of whoever reads the output. [`visible`] is the one place they are made harmless;
//! every text path (reports, `show`, `test` lines, diagnostics, file names in messages)
//! calls it. [`pad_left`] and [`pad_right`] align columns without a format-string width,
//! which panics past 65,535. [`shorten`] caps a name or message at a number of characters.

use std::borrow::Cow;

/// `text` with every control character written as an escape (`\u{1b}`, `\n`), except the
/// tab, which only moves to the next column. Borrowed when there is nothing to escape.
#[must_use]
pub fn visible(text: &str) -> Cow<'_, str> {
    if !text.chars().any(needs_escape) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if needs_escape(c) {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

/// The C0 controls (but the tab), DEL and the C1 controls: what a terminal may act on.
fn needs_escape(c: char) -> bool {
    c.is_control() && c != '\t'
}

/// JSON text whose DEL and C1 control characters are written as `\u` escapes too: serde
/// escapes the C0 ones, and these can only occur inside strings, so the value is the same.
#[must_use]
pub fn json_visible(json: String) -> String {
    if !json.chars().any(|c| ('\u{7f}'..='\u{9f}').contains(&c)) {
        return json;
    }
    let mut out = String::with_capacity(json.len() + 16);
    for c in json.chars() {
        if ('\u{7f}'..='\u{9f}').contains(&c) {
            out.push_str(&format!("\\u{:04x}", u32::from(c)));
        } else {
            out.push(c);
        }
    }
    out
}

/// At most `max` characters of `text`, the last of them `…` when it was cut.
#[must_use]
pub fn shorten(text: &str, max: usize) -> Cow<'_, str> {
    match text.char_indices().nth(max) {
        None => Cow::Borrowed(text),
        Some(_) => {
            let keep = max.saturating_sub(1);
            let mut out: String = text.chars().take(keep).collect();
            out.push('…');
            Cow::Owned(out)
        }
    }
}

/// `text` followed by spaces up to `width` characters (none when it is as wide already).
#[must_use]
pub fn pad_right(text: &str, width: usize) -> String {
    let mut out = String::from(text);
    out.extend(std::iter::repeat_n(
        ' ',
        width.saturating_sub(text.chars().count()),
    ));
    out
}

/// Spaces up to `width` characters, then `text`.
#[must_use]
pub fn pad_left(text: &str, width: usize) -> String {
    let mut out: String =
        std::iter::repeat_n(' ', width.saturating_sub(text.chars().count())).collect();
    out.push_str(text);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_escaped_and_the_rest_kept() {
        assert_eq!(visible("cliff\twalk"), "cliff\twalk");
        assert!(matches!(visible("plain é ←"), Cow::Borrowed(_)));
        assert_eq!(visible("a\x1b]0;owned\x07b"), "a\\u{1b}]0;owned\\u{7}b");
        assert_eq!(visible("x\ny\r"), "x\\ny\\r");
        assert_eq!(visible("\u{7f}\u{9b}2J"), "\\u{7f}\\u{9b}2J");
    }

    #[test]
    fn json_gets_del_and_c1_as_unicode_escapes() {
        let json = serde_json::to_string("a\u{1b}b\u{9b}c\u{7f}").unwrap();
        let shown = json_visible(json);
        assert_eq!(shown, r#""a\u001bb\u009bc\u007f""#);
        let back: String = serde_json::from_str(&shown).unwrap();
        assert_eq!(back, "a\u{1b}b\u{9b}c\u{7f}");
    }

    #[test]
    fn shorten_counts_characters() {
        assert_eq!(shorten("abc", 3), "abc");
        assert_eq!(shorten("abcd", 3), "ab…");
        assert_eq!(shorten("ééééé", 4), "ééé…");
    }

    #[test]
    fn padding_needs_no_format_width() {
        let wide = "x".repeat(70_000);
        assert_eq!(pad_right(&wide, 70_001).len(), 70_001);
        assert_eq!(pad_left("ab", 4), "  ab");
        assert_eq!(pad_right("ab", 1), "ab");
        assert_eq!(pad_left(&wide, 65_536 * 2).chars().count(), 131_072);
    }
}
