//! Every ```rlgrid block of `docs/*.md` is a complete file that loads; a block marked
//! ```rlgrid,err demonstrates a mistake and must fail with an error. Warnings are allowed
//! in neither kind unless the fence says ```rlgrid,warn. Under a heading that names a
//! diagnostic code (`docs/diagnostics.md`), the block must produce that very code.
//!
//! A ```text block of README.md or `docs/` marked `<!-- output of: rlscript ARGS -->` on the
//! line above is an excerpt of what the binary prints for those arguments: its lines must
//! be lines of the real output, in order (a line ending in `...` is the start of one).

use std::path::Path;

use rlscript::internal::diagnostic::Style;
use rlscript::{Limits, LoadError};

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Ok,
    Warn,
    Err,
}

/// A block: the line of its fence, its kind, its body and the diagnostic code named by
/// the heading above it, if any.
type Block = (usize, Kind, String, Option<String>);

/// Every rlgrid block of a markdown text.
fn blocks(text: &str) -> Vec<Block> {
    let mut out = Vec::new();
    let mut current: Option<Block> = None;
    let mut code: Option<String> = None;
    for (i, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        if current.is_none() && trimmed.starts_with('#') {
            code = trimmed
                .split('`')
                .nth(1)
                .filter(|c| c.starts_with("rlgrid::"))
                .map(str::to_owned);
        }
        match &mut current {
            Some((_, _, body, _)) => {
                if trimmed.starts_with("```") {
                    out.push(current.take().unwrap());
                } else {
                    body.push_str(line);
                    body.push('\n');
                }
            }
            None => {
                if let Some(info) = trimmed.strip_prefix("```rlgrid") {
                    let kind = match info.trim() {
                        "" => Kind::Ok,
                        ",err" => Kind::Err,
                        ",warn" => Kind::Warn,
                        other => panic!("line {}: unknown fence `rlgrid{other}`", i + 1),
                    };
                    current = Some((i + 1, kind, String::new(), code.clone()));
                }
            }
        }
    }
    assert!(current.is_none(), "an rlgrid block is not closed");
    out
}

#[test]
fn every_rlgrid_block_in_docs_loads() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    files.sort();
    let mut count = 0;
    let mut failures = Vec::new();
    for path in files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let text = std::fs::read_to_string(&path).unwrap();
        for (line, kind, body, code) in blocks(&text) {
            count += 1;
            let label = format!("docs/{name}:{line}");
            let has_code = |d: &rlscript::Diagnostics| {
                code.as_ref()
                    .is_none_or(|c| d.items.iter().any(|i| i.code == c))
            };
            match (kind, rlscript::load_str(&body, &label, Limits::default())) {
                (Kind::Ok, Ok(l)) if l.warnings.items.is_empty() => {}
                (Kind::Warn, Ok(l)) if !l.warnings.items.is_empty() && has_code(&l.warnings) => {}
                (Kind::Err, Err(LoadError::Invalid(d))) if d.has_errors() && has_code(&d) => {}
                (Kind::Ok | Kind::Warn, Ok(l)) => failures.push(format!(
                    "{label}: expected {kind:?} ({code:?}), got warnings:\n{}",
                    l.warnings.render(Style::Plain)
                )),
                (_, Ok(_)) => failures.push(format!("{label}: expected an error, it loads")),
                (_, Err(e)) => {
                    failures.push(format!("{label}: expected {kind:?} ({code:?}), got:\n{e}"));
                }
            }
        }
    }
    assert!(count >= 20, "only {count} rlgrid blocks in docs/");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A ```text block of README.md or docs/*.md marked `<!-- output of: rlscript ARGS -->` on
/// the line before its fence: the arguments, where it is, and its lines.
type Excerpt = (Vec<String>, String, Vec<String>);

fn excerpts(name: &str, text: &str) -> Vec<Excerpt> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let Some(command) = line
            .trim()
            .strip_prefix("<!-- output of: rlscript ")
            .and_then(|c| c.strip_suffix("-->"))
        else {
            continue;
        };
        assert_eq!(
            lines.get(i + 1).map(|l| l.trim()),
            Some("```text"),
            "{name}:{}: the marker must stand right above a ```text fence",
            i + 1
        );
        let body: Vec<String> = lines[i + 2..]
            .iter()
            .take_while(|l| l.trim() != "```")
            .map(|l| (*l).to_owned())
            .collect();
        let args = command.split_whitespace().map(str::to_owned).collect();
        out.push((args, format!("{name}:{}", i + 1), body));
    }
    out
}

/// Whether the excerpt's lines appear in the output in order; a line ending in `...` is
/// the start of an output line.
fn is_excerpt_of(excerpt: &[String], output: &str) -> Result<(), String> {
    let mut lines = output.lines();
    for wanted in excerpt {
        let matches = |line: &str| match wanted.strip_suffix("...") {
            Some(start) => line.starts_with(start),
            None => line == wanted,
        };
        if !lines.any(matches) {
            return Err(format!(
                "this line is not in the output (in this order):\n{wanted}"
            ));
        }
    }
    Ok(())
}

#[test]
fn marked_output_excerpts_match_the_binary() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md")];
    let mut docs: Vec<_> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    let mut checked = 0;
    let mut failures = Vec::new();
    for path in files {
        let name = path.strip_prefix(root).unwrap().display().to_string();
        let text = std::fs::read_to_string(&path).unwrap();
        for (args, place, body) in excerpts(&name, &text) {
            // As a user's pipe sees it: no colour, no terminal width.
            let out = std::process::Command::new(env!("CARGO_BIN_EXE_rlscript"))
                .current_dir(root)
                .env_remove("COLUMNS")
                .env("NO_COLOR", "1")
                .args(&args)
                .output()
                .unwrap();
            let stdout = String::from_utf8_lossy(&out.stdout);
            if let Err(why) = is_excerpt_of(&body, &stdout) {
                failures.push(format!("{place} (rlscript {}): {why}", args.join(" ")));
            }
            checked += 1;
        }
    }
    assert!(checked >= 2, "only {checked} marked excerpts");
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn an_excerpt_must_match_line_for_line() {
    let output = "a\n  b c d\ne\n";
    let lines = |ls: &[&str]| ls.iter().map(|l| (*l).to_owned()).collect::<Vec<_>>();
    assert!(is_excerpt_of(&lines(&["a", "e"]), output).is_ok());
    assert!(is_excerpt_of(&lines(&["  b c ..."]), output).is_ok());
    assert!(is_excerpt_of(&lines(&["e", "a"]), output).is_err());
    assert!(is_excerpt_of(&lines(&["  b c"]), output).is_err());
    assert!(is_excerpt_of(&lines(&["x ..."]), output).is_err());
}

/// Every diagnostic code the crate's source can produce (each is written as a string
/// literal `"rlgrid::TOPIC::NAME"`), sorted, each once.
fn codes_in_source(dir: &Path, out: &mut std::collections::BTreeSet<String>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            codes_in_source(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let text = std::fs::read_to_string(&path).unwrap();
            for (at, _) in text.match_indices("\"rlgrid::") {
                let rest = &text[at + 1..];
                let code: String = rest
                    .chars()
                    .take_while(|c| c.is_ascii_lowercase() || *c == '_' || *c == ':')
                    .collect();
                // Unit tests' placeholder `rlgrid::test` and prefixes such as
                // `rlgrid::syntax::` are no codes.
                let whole = code.matches("::").count() == 2 && !code.ends_with(':');
                if rest[code.len()..].starts_with('"') && whole {
                    out.insert(code);
                }
            }
        }
    }
}

#[test]
fn every_code_in_the_source_has_its_section_in_the_diagnostics_reference() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut codes = std::collections::BTreeSet::new();
    codes_in_source(&root.join("src"), &mut codes);
    let reference = std::fs::read_to_string(root.join("docs/diagnostics.md")).unwrap();
    let headed = |code: &str| {
        reference
            .lines()
            .any(|l| l.starts_with("### `") && l.split('`').nth(1) == Some(code))
    };
    // The checker alone has over 40; fewer means the scan missed them.
    assert!(codes.len() > 60, "only {} codes found", codes.len());
    assert!(codes.contains("rlgrid::expect::failed"));
    let missing: Vec<&String> = codes.iter().filter(|c| !headed(c)).collect();
    assert!(
        missing.is_empty(),
        "not in docs/diagnostics.md: {missing:?}"
    );
}
