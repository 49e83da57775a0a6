//! The JUnit XML of `rlscript test --format junit`, in the layout nextest and pytest write,
//! which GitHub Actions, GitLab and Jenkins read: one `testsuite` per file and one
//! `testcase` per expectation (`classname` the file), a `failure` carrying the diagnostic
//! text without colour, `skipped` for a skipped expectation, and a file that cannot be
//! loaded as one testcase whose `error` carries its diagnostics.
//!
//! Written by hand: the layout is small, and every text goes through [`escape`] (or
//! [`escape_text`] for element content), which escapes `& < > " '` and drops the control
//! characters (XML 1.0 forbids most).

use std::fmt::Write as _;

/// One file of the run.
#[derive(Debug, Clone, PartialEq)]
pub struct Suite {
    pub name: String,
    pub cases: Vec<Case>,
}

/// One expectation (or, for a file that cannot be loaded, the attempt to load it).
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// `line 12: expect q success probability >= 0.6`.
    pub name: String,
    pub outcome: Outcome,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Passed,
    /// The expectation does not hold: a one-line message and the diagnostic.
    Failed {
        message: String,
        text: String,
    },
    /// The expectation was not measured, with the reason.
    Skipped(String),
    /// The file cannot be loaded: its diagnostics.
    Error(String),
}

/// The name of the testcase of a file that cannot be loaded.
pub const LOAD_CASE: &str = "the file loads";

impl Suite {
    /// A file that cannot be loaded, as one testcase in error.
    #[must_use]
    pub fn invalid(file: &str, diagnostics: String) -> Suite {
        Suite {
            name: file.to_owned(),
            cases: vec![Case {
                name: LOAD_CASE.to_owned(),
                outcome: Outcome::Error(diagnostics),
            }],
        }
    }
}

/// Counts of the `tests`, `failures`, `errors` and `skipped` attributes.
#[derive(Debug, Default, Clone, Copy)]
struct Counts {
    tests: usize,
    failures: usize,
    errors: usize,
    skipped: usize,
}

impl Counts {
    fn of<'a>(cases: impl IntoIterator<Item = &'a Case>) -> Counts {
        let mut c = Counts::default();
        for case in cases {
            c.tests += 1;
            match case.outcome {
                Outcome::Passed => {}
                Outcome::Failed { .. } => c.failures += 1,
                Outcome::Skipped(_) => c.skipped += 1,
                Outcome::Error(_) => c.errors += 1,
            }
        }
        c
    }

    fn attributes(self) -> String {
        format!(
            "tests=\"{}\" failures=\"{}\" errors=\"{}\" skipped=\"{}\"",
            self.tests, self.failures, self.errors, self.skipped
        )
    }
}

/// The whole document, ending with a newline.
#[must_use]
pub fn render(suites: &[Suite]) -> String {
    let all = Counts::of(suites.iter().flat_map(|s| &s.cases));
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(out, "<testsuites name=\"rlscript\" {}>", all.attributes());
    for suite in suites {
        let name = escape(&suite.name);
        let _ = writeln!(
            out,
            "  <testsuite name=\"{name}\" {}>",
            Counts::of(&suite.cases).attributes()
        );
        for case in &suite.cases {
            let head = format!(
                "    <testcase name=\"{}\" classname=\"{name}\"",
                escape(&case.name)
            );
            match &case.outcome {
                Outcome::Passed => {
                    let _ = writeln!(out, "{head}/>");
                }
                Outcome::Failed { message, text } => {
                    let _ = writeln!(
                        out,
                        "{head}>\n      <failure message=\"{}\" type=\"rlgrid::expect::failed\">{}</failure>\n    </testcase>",
                        escape(message),
                        escape_text(text)
                    );
                }
                Outcome::Skipped(reason) => {
                    let _ = writeln!(
                        out,
                        "{head}>\n      <skipped message=\"{}\"/>\n    </testcase>",
                        escape(reason)
                    );
                }
                Outcome::Error(text) => {
                    let _ = writeln!(
                        out,
                        "{head}>\n      <error message=\"the file cannot be loaded\" type=\"invalid file\">{}</error>\n    </testcase>",
                        escape_text(text)
                    );
                }
            }
        }
        out.push_str("  </testsuite>\n");
    }
    out.push_str("</testsuites>\n");
    out
}

/// Text for an attribute value: `& < > " '` escaped, line breaks and tabs as character
/// references (a parser would otherwise fold them to spaces), and the other control
/// characters, U+FFFE and U+FFFF dropped (a `str` holds no surrogates).
#[must_use]
pub fn escape(text: &str) -> String {
    escape_with(text, true)
}

/// Text for element content: as [`escape`], but line breaks and tabs kept as they are.
#[must_use]
pub fn escape_text(text: &str) -> String {
    escape_with(text, false)
}

fn escape_with(text: &str, attribute: bool) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // A parser reads a raw `\r\n` as `\n` even in content: kept as a reference.
            '\r' => out.push_str("&#13;"),
            '\n' if attribute => out.push_str("&#10;"),
            '\t' if attribute => out.push_str("&#9;"),
            '\n' | '\t' => out.push(c),
            c if allowed(c) => out.push(c),
            _ => {}
        }
    }
    out
}

/// XML 1.0's `Char` production without its control characters (tab and line breaks are
/// handled before): C0 is forbidden, C1 and DEL are discouraged and mean nothing in a report.
fn allowed(c: char) -> bool {
    !c.is_control() && c != '\u{FFFE}' && c != '\u{FFFF}'
}

#[cfg(test)]
mod tests {
    use super::{Case, Outcome, Suite, escape, escape_text, render};

    #[test]
    fn escapes_markup_and_drops_forbidden_characters() {
        assert_eq!(
            escape("a<b & \"c\" 'd'>\u{1}\u{1b}[31m\u{FFFF}\n"),
            "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;[31m&#10;"
        );
        assert_eq!(
            escape_text("a\tb\r\n<c>\u{7f}\u{85}"),
            "a\tb&#13;\n&lt;c&gt;"
        );
    }

    #[test]
    fn counts_every_outcome() {
        let case = |outcome| Case {
            name: String::from("line 1: expect"),
            outcome,
        };
        let xml = render(&[
            Suite {
                name: String::from("a.rlgrid"),
                cases: vec![
                    case(Outcome::Passed),
                    case(Outcome::Skipped(String::from("not run"))),
                    case(Outcome::Failed {
                        message: String::from("m"),
                        text: String::from("t"),
                    }),
                ],
            },
            Suite::invalid("b.rlgrid", String::from("bad")),
        ]);
        assert!(
            xml.contains(
                "<testsuites name=\"rlscript\" tests=\"4\" failures=\"1\" errors=\"1\" skipped=\"1\">"
            ),
            "{xml}"
        );
        assert!(xml.contains("<skipped message=\"not run\"/>"), "{xml}");
        assert!(
            xml.contains("<testsuite name=\"b.rlgrid\" tests=\"1\" failures=\"0\" errors=\"1\" skipped=\"0\">"),
            "{xml}"
        );
    }
}
