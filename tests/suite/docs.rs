//! Every ```rlgrid block of `docs/*.md` is a complete file that loads; a block marked
//! ```rlgrid,err demonstrates a mistake and must fail with an error. Warnings are allowed
//! in neither kind unless the fence says ```rlgrid,warn. Under a heading that names a
//! diagnostic code (`docs/diagnostics.md`), the block must produce that very code.

use std::path::Path;

use rlscript::diagnostic::Style;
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
