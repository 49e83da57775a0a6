//! Cutting one line of code (not a grid row or policy art) into the tokens the formatter
//! spaces, and joining them again with canonical blanks.
//!
//! A token is kept as written; only the blanks between tokens change. A word is a maximal
//! run of characters that are not blanks or punctuation, so a word is never split or two
//! words joined: `401..500` and `length<=13` stay one word each. Strings and tile symbols
//! are taken whole, so a `#`, `,` or `(` inside them is text.

/// One token of a line of code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Token<'a> {
    /// A keyword, name, number or comparison, as written.
    Word(&'a str),
    /// A string with its quotes, or a tile symbol.
    Text(&'a str),
    /// `(`, `)`, `,`, `{` or `}`.
    Punct(char),
    /// `#` to the end of the line, its trailing blanks cut.
    Comment(&'a str),
}

/// Whether a character is a blank between tokens (the grammar's `WHITESPACE`).
fn is_blank(c: char) -> bool {
    c == ' ' || c == '\t'
}

fn is_punct(c: char) -> bool {
    matches!(c, '(' | ')' | ',' | '{' | '}')
}

/// The tokens of `line`. With `symbol_first`, the first token is a tile symbol (a legend
/// entry); a symbol also follows the word `avoids` (`path avoids H`).
pub(super) fn tokens(line: &str, symbol_first: bool) -> Vec<Token<'_>> {
    let mut out = Vec::new();
    let mut rest = line.trim_start_matches(is_blank);
    let mut symbol_next = symbol_first;
    while let Some(c) = rest.chars().next() {
        let (token, len) = if c == '#' {
            (Token::Comment(rest.trim_end_matches(is_blank)), rest.len())
        } else if c == '"' {
            let len = string_len(rest);
            (Token::Text(&rest[..len]), len)
        } else if symbol_next {
            let len = rest
                .find(|c: char| is_blank(c) || matches!(c, '#' | '"' | '{' | '}'))
                .unwrap_or(rest.len())
                .max(c.len_utf8());
            (Token::Text(&rest[..len]), len)
        } else if is_punct(c) {
            (Token::Punct(c), 1)
        } else {
            let len = rest
                .find(|c: char| is_blank(c) || is_punct(c) || c == '#' || c == '"')
                .unwrap_or(rest.len());
            (Token::Word(&rest[..len]), len)
        };
        symbol_next = token == Token::Word("avoids");
        out.push(token);
        rest = rest[len..].trim_start_matches(is_blank);
    }
    out
}

/// The length of the string at the start of `text` (which starts with `"`), up to and
/// including its closing quote, `\"` and `\\` being escapes; the rest of the line when
/// it is not closed.
fn string_len(text: &str) -> usize {
    let mut chars = text.char_indices().skip(1);
    while let Some((i, c)) = chars.next() {
        match c {
            '\\' => {
                chars.next();
            }
            '"' => return i + 1,
            _ => {}
        }
    }
    text.len()
}

/// The tokens joined with one space where the grammar allows blanks, and none inside a
/// cell's or a reward's parentheses, before a comma or around a window's `..`.
pub(super) fn join(tokens: &[Token<'_>]) -> String {
    let mut out = String::new();
    for (i, token) in tokens.iter().enumerate() {
        if i > 0 && spaced(tokens[i - 1], *token) {
            out.push(' ');
        }
        out.push_str(match token {
            Token::Word(s) | Token::Text(s) | Token::Comment(s) => s,
            Token::Punct('(') => "(",
            Token::Punct(')') => ")",
            Token::Punct(',') => ",",
            Token::Punct('{') => "{",
            Token::Punct(_) => "}",
        });
    }
    out
}

/// Whether a space goes between two tokens.
fn spaced(before: Token<'_>, after: Token<'_>) -> bool {
    match (before, after) {
        (_, Token::Comment(_)) => true,
        (_, Token::Punct(')' | ',')) | (Token::Punct('('), _) => false,
        // `normal(-0.1, 1)`, `choice(10 with 0.5, ...)`, but `at (3, 0)`.
        (Token::Word("normal" | "choice"), Token::Punct('(')) => false,
        // `Q((2, 2), north) = 0.79`, a declared Q entry.
        (Token::Word("Q"), Token::Punct('(')) => false,
        (Token::Word(w), _) if w.ends_with("..") => false,
        // A counted step size, `60/(59 + N)`: tight around its `/`.
        (Token::Word(w), _) if w.ends_with('/') => false,
        (_, Token::Word(w)) if w.starts_with('/') => false,
        (_, Token::Word(w)) if w.starts_with("..") => false,
        _ => true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn canonical(line: &str, symbol_first: bool) -> String {
        join(&tokens(line, symbol_first))
    }

    #[test]
    fn blanks_become_one_space_and_cells_are_tight() {
        assert_eq!(
            canonical("expect  optimal value at( 3 ,0 )==-13", false),
            "expect optimal value at (3, 0) ==-13"
        );
        assert_eq!(
            canonical("step reward normal ( -0.1,1 )   # noisy", false),
            "step reward normal(-0.1, 1) # noisy"
        );
        assert_eq!(
            canonical("Q ( ( 2,2 ),north )  =  0.79", false),
            "Q((2, 2), north) = 0.79"
        );
        assert_eq!(
            canonical("step size 60 / ( 59 + N )", false),
            "step size 60/(59 + N)"
        );
        assert_eq!(
            canonical("step size 60/(59 + N)", false),
            "step size 60/(59 + N)"
        );
        assert_eq!(
            canonical("expect a mean return over episodes 401 .. 500 > 1", false),
            "expect a mean return over episodes 401..500 > 1"
        );
    }

    #[test]
    fn strings_symbols_and_comments_are_kept_whole() {
        assert_eq!(
            canonical(r##"scenario   "a  \"#\"  (b" #  c  "##, false),
            r##"scenario "a  \"#\"  (b" #  c"##
        );
        assert_eq!(canonical("(,   wall", true), "(, wall");
        assert_eq!(
            canonical("expect q path avoids a,b   in at least 9% of runs", false),
            "expect q path avoids a,b in at least 9% of runs"
        );
    }
}
