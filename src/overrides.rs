//! Command-line overrides of learner settings (`--seed`, `--episodes`, `--runs`,
//! `--set LEARNER.SETTING=VALUE`) and the choice of learners (`--learner NAME`): a loaded
//! scenario in, the scenario to run out.
//!
//! An override is checked exactly like the file: it is written as a setting line into the
//! learner's block of an in-memory copy of the source (replacing the line with the same
//! key, or added before the block's `}`), and the copy goes through the normal load. A bad
//! value therefore gets the checker's own diagnostic, shown against the edited copy (named
//! `FILE (with overrides)`) at the line the override wrote; that includes what a setting
//! does to the rest of the file, such as an expectation's window that no longer fits in
//! `--episodes`. Such an expectation does not make the file invalid: it is skipped, with
//! the checker's message as the reason, and so is every expectation about a learner not
//! picked with `--learner` ([`Scenario::skipped`](crate::Scenario)). Only the copy's
//! learners are kept: the scenario, the model and the expectations (with their spans and
//! lines) stay those of the file as it is on disk, so the report's line numbers are the
//! file's even when an override added a line.
//!
//! A learner name that does not exist, or a `--set` that is not `LEARNER.SETTING=VALUE`, is
//! reported against the argument itself, shown as a one-line source named after the flag.

use crate::ast::{ItemKind, Span};
use crate::diagnostic::{Diagnostic, Diagnostics, did_you_mean_or_list};
use crate::scenario::{Claim, Expectation, Skipped, Subject};
use crate::{Limits, LoadError, Loaded};

/// What the command line asks to change.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Overrides {
    pub seed: Option<u64>,
    pub episodes: Option<u64>,
    pub runs: Option<u64>,
    /// `LEARNER.SETTING=VALUE`, in the order given; a later one for the same setting wins.
    pub set: Vec<String>,
    /// Run only these learners (all when empty).
    pub learners: Vec<String>,
}

impl Overrides {
    #[must_use]
    pub fn is_empty(&self) -> bool {
        *self == Overrides::default()
    }
}

/// The scenario to run; the expectations it leaves out are in `loaded.scenario.skipped`.
#[derive(Debug)]
pub struct Applied {
    pub loaded: Loaded,
}

/// One setting line to write: `(learner block's name, key, value)`. A sweep's points share
/// their block, so an edit of it applies to every point.
type Edit = (String, String, String);

/// Apply `overrides` to a loaded file.
///
/// # Errors
/// The diagnostics of a bad argument, or those of the edited copy of the file.
pub fn apply(
    loaded: Loaded,
    overrides: &Overrides,
    limits: Limits,
) -> Result<Applied, Vec<Diagnostics>> {
    let names: Vec<&str> = loaded
        .scenario
        .learners
        .iter()
        .map(|l| l.name.as_str())
        .collect();
    let mut errors = Vec::new();
    let mut selected: Vec<usize> = Vec::new();
    for name in &overrides.learners {
        match names.iter().position(|n| n == name) {
            Some(i) if !selected.contains(&i) => selected.push(i),
            Some(_) => {}
            None => errors.push(unknown_learner(
                "--learner",
                name,
                Span::new(0, name.len()),
                &names,
            )),
        }
    }
    selected.sort_unstable();
    if overrides.learners.is_empty() {
        selected = (0..names.len()).collect();
    }
    let mut edits: Vec<Edit> = Vec::new();
    for &i in &selected {
        let block = block_name(&loaded.scenario.learners[i]);
        for (key, value) in [
            ("seed", overrides.seed),
            ("episodes", overrides.episodes),
            ("runs", overrides.runs),
        ] {
            if let Some(v) = value {
                edits.push((block.to_owned(), key.to_owned(), v.to_string()));
            }
        }
    }
    let mut blocks: Vec<&str> = Vec::new();
    for learner in &loaded.scenario.learners {
        let block = block_name(learner);
        if !blocks.contains(&block) {
            blocks.push(block);
        }
    }
    for arg in &overrides.set {
        match parse_set(arg, &blocks) {
            Ok(edit) => edits.push(edit),
            Err(d) => errors.push(d),
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let mut loaded = if edits.is_empty() {
        loaded
    } else {
        with_edits(loaded, &edits, limits)?
    };
    select(&mut loaded, &selected);
    Ok(Applied { loaded })
}

/// Parse `LEARNER.SETTING=VALUE`; the setting's words may be joined by `_` or `-`.
fn parse_set(arg: &str, blocks: &[&str]) -> Result<Edit, Diagnostics> {
    let whole = Span::new(0, arg.len());
    let bad = |message: &str| {
        one(
            "--set",
            arg,
            Diagnostic::error("rlgrid::cli::bad_override", message.to_owned(), whole)
                .with_label("not `LEARNER.SETTING=VALUE`")
                .with_help("write e.g. `--set \"sarsa.step size=0.3\"` or `--set q-learning.exploration=epsilon-greedy 0.2`."),
        )
    };
    // A sweep point's name, `sarsa[step size=0.1]`, has its own `=` and `.`: the
    // separators are looked for after its `]`.
    let skip = arg.find(']').map_or(0, |i| i + 1);
    let (target, value) = arg[skip..]
        .find('=')
        .map(|i| (&arg[..skip + i], &arg[skip + i + 1..]))
        .ok_or_else(|| bad("`--set` needs `=` between the setting and its value"))?;
    let (name, key) = target[skip..]
        .find('.')
        .map(|i| (&target[..skip + i], &target[skip + i + 1..]))
        .ok_or_else(|| bad("`--set` needs the learner's name, a `.`, then the setting"))?;
    if value.contains(['\n', '\r']) {
        return Err(bad("the value of `--set` must be on one line"));
    }
    let key = key
        .split(|c: char| c.is_whitespace() || c == '_' || c == '-')
        .filter(|w| !w.is_empty())
        .collect::<Vec<_>>()
        .join(" ");
    if key.is_empty() || value.trim().is_empty() {
        return Err(bad("`--set` needs a setting and a value"));
    }
    let Some(block) = blocks.iter().find(|b| **b == name) else {
        let span = Span::new(0, name.len());
        if let Some((of, _)) = name.split_once('[').filter(|(of, _)| blocks.contains(of)) {
            return Err(one(
                "--set",
                arg,
                Diagnostic::error(
                    "rlgrid::cli::bad_override",
                    format!(
                        "`{name}` is a point of the sweep `{of}`: its settings are the block's"
                    ),
                    span,
                )
                .with_label("a sweep point")
                .with_help(format!(
                    "set it on the block, for every point: `--set \"{of}.{key}={}\"`.",
                    value.trim()
                )),
            ));
        }
        return Err(unknown_learner("--set", arg, span, blocks));
    };
    Ok(((*block).to_owned(), key, value.trim().to_owned()))
}

fn one(flag: &str, arg: &str, d: Diagnostic) -> Diagnostics {
    Diagnostics {
        file_name: flag.to_owned(),
        source: arg.to_owned(),
        items: vec![d],
    }
}

pub(crate) fn unknown_learner(flag: &str, arg: &str, span: Span, names: &[&str]) -> Diagnostics {
    let name = &arg[span.start..span.end];
    let d = Diagnostic::error(
        "rlgrid::check::unknown_learner",
        format!("no learner is called `{name}`"),
        span,
    )
    .with_label("unknown learner");
    let d = if names.is_empty() {
        d.with_help("the file declares no learner.")
    } else {
        d.with_help(did_you_mean_or_list(name, names, "the learners are"))
    };
    one(flag, arg, d)
}

/// Write the edits into a copy of the source, load it, and take its learners. The
/// expectations that the edits make invalid are skipped.
fn with_edits(
    mut loaded: Loaded,
    edits: &[Edit],
    limits: Limits,
) -> Result<Loaded, Vec<Diagnostics>> {
    let source = &loaded.warnings.source;
    let mut edited = edit_source(source, edits);
    let name = format!("{} (with overrides)", loaded.warnings.file_name);
    let mut result = crate::load_str(&edited, &name, limits);
    if let Err(LoadError::Invalid(d)) = &result {
        if let Some(reasons) = expectation_errors(&edited, d) {
            blank_expectations(&mut edited, &reasons);
            skip(&mut loaded, &reasons);
            result = crate::load_str(&edited, &name, limits);
        }
    }
    match result {
        Ok(copy) if !same_learners(&loaded, &copy) => Err(vec![changed_learners(&loaded, edits)]),
        Ok(copy) => {
            for (learner, new) in loaded
                .scenario
                .learners
                .iter_mut()
                .zip(copy.scenario.learners)
            {
                // Spans stay those of the file on disk.
                let name_span = learner.name_span;
                *learner = new;
                learner.name_span = name_span;
            }
            Ok(loaded)
        }
        Err(LoadError::Invalid(mut d)) => {
            d.items.retain(Diagnostic::is_error);
            Err(vec![d])
        }
        // load_str reads nothing.
        Err(e @ LoadError::Io { .. }) => Err(vec![Diagnostics {
            file_name: name,
            source: String::new(),
            items: vec![Diagnostic::error(
                "rlgrid::cli::bad_override",
                e.to_string(),
                Span::new(0, 0),
            )],
        }]),
    }
}

/// The block a learner is written in: its own name, or for a sweep's point the sweep's.
fn block_name(learner: &crate::scenario::Learner) -> &str {
    learner
        .point
        .as_ref()
        .map_or(learner.name.as_str(), |p| p.of.as_str())
}

/// Whether the edited copy has the file's learners, by name and in order: an override
/// may change a setting, not which learners (or sweep points) there are.
fn same_learners(loaded: &Loaded, copy: &Loaded) -> bool {
    let names = |l: &Loaded| -> Vec<String> {
        l.scenario.learners.iter().map(|x| x.name.clone()).collect()
    };
    names(loaded) == names(copy)
}

/// A `--set` that made or unmade a sweep: the points the expectations and the report
/// name would no longer be the file's.
fn changed_learners(loaded: &Loaded, edits: &[Edit]) -> Diagnostics {
    let squash = |k: &str| k.replace(' ', "");
    let sweeps = loaded.scenario.sweeps();
    // The edit of a swept setting, else the last `--set` (`--seed` and the like cannot
    // make a sweep).
    let culprit = edits
        .iter()
        .find(|(block, key, _)| {
            sweeps
                .iter()
                .any(|w| w.of == *block && squash(w.setting) == squash(key))
        })
        .or_else(|| {
            edits
                .iter()
                .rev()
                .find(|(_, key, _)| !["seed", "episodes", "runs"].contains(&key.as_str()))
        });
    let arg = culprit.map_or_else(
        || String::from("--set"),
        |(block, key, value)| format!("{block}.{key}={value}"),
    );
    let d = Diagnostic::error(
        "rlgrid::cli::bad_override",
        "this override changes which learners the file has (a sweep made or undone)",
        Span::new(0, arg.len()),
    )
    .with_label("changes the learners")
    .with_help("an override changes a setting of each learner as it is; to sweep, or to stop sweeping, edit the file.");
    one("--set", &arg, d)
}

/// When every error of the edited copy lies in `expect` statements: for each of those
/// statements (by its place among the file's expectations) its span in the copy and the
/// first error's message. `None` when an error lies elsewhere.
fn expectation_errors(edited: &str, d: &Diagnostics) -> Option<Vec<(usize, Span, String)>> {
    let (file, _) = crate::syntax::parse(edited);
    let statements: Vec<Span> = file
        .items
        .iter()
        .filter(|item| matches!(item.kind, ItemKind::Expect(_)))
        .map(|item| item.span)
        .collect();
    let mut out: Vec<(usize, Span, String)> = Vec::new();
    for error in d.items.iter().filter(|d| d.is_error()) {
        let at = statements
            .iter()
            .position(|s| s.start <= error.span.start && error.span.end <= s.end)?;
        if !out.iter().any(|(i, _, _)| *i == at) {
            out.push((at, statements[at], error.message.clone()));
        }
    }
    (!out.is_empty()).then_some(out)
}

/// Replace the statements by spaces, byte for byte and keeping line breaks, so every other
/// span holds.
fn blank_expectations(edited: &mut String, reasons: &[(usize, Span, String)]) {
    for (_, span, _) in reasons {
        let blank: String = edited.as_bytes()[span.start..span.end]
            .iter()
            .map(|&b| {
                if b == b'\n' || b == b'\r' {
                    char::from(b)
                } else {
                    ' '
                }
            })
            .collect();
        edited.replace_range(span.start..span.end, &blank);
    }
}

/// Move the file's expectations at these places to `skipped`, with their reasons.
fn skip(loaded: &mut Loaded, reasons: &[(usize, Span, String)]) {
    let scenario = &mut loaded.scenario;
    let all = std::mem::take(&mut scenario.expectations);
    for (i, e) in all.into_iter().enumerate() {
        match reasons.iter().find(|(at, _, _)| *at == i) {
            Some((_, _, reason)) => scenario.skipped.push(Skipped {
                span: e.span,
                text: e.text,
                reason: reason.clone(),
            }),
            None => scenario.expectations.push(e),
        }
    }
}

/// The source with every edit written into its learner's block; the last edit of a
/// `(block, key)` wins, so the points of a sweep add one line to their block, not one each.
fn edit_source(source: &str, edits: &[Edit]) -> String {
    let (file, _) = crate::syntax::parse(source);
    let blocks: Vec<_> = file
        .items
        .iter()
        .filter_map(|item| match &item.kind {
            ItemKind::Learner(block) => Some((item.span, block)),
            _ => None,
        })
        .collect();
    // (offset, bytes replaced, text), applied from the end so offsets stay valid.
    let mut patches: Vec<(usize, usize, String)> = Vec::new();
    for (n, (i, key, value)) in edits.iter().enumerate() {
        if edits[n + 1..].iter().any(|(j, k, _)| j == i && k == key) {
            continue;
        }
        let Some((span, block)) = blocks.iter().find(|(_, b)| &b.name.value == i) else {
            continue;
        };
        let line = format!("{key} {value}");
        // `stepsize` and `step size` are the same setting to the parser.
        let squash = |k: &str| k.replace(' ', "");
        match block
            .settings
            .iter()
            .find(|s| squash(s.key.value.name()) == squash(key))
        {
            Some(s) => patches.push((s.span.start, s.span.end - s.span.start, line)),
            None => {
                // The block ends with `}` on its own line: add the setting just above it.
                let close = span.end.saturating_sub(1);
                let at = source[..close].rfind('\n').map_or(close, |i| i + 1);
                patches.push((at, 0, format!("  {line}\n")));
            }
        }
    }
    patches.sort_by_key(|p| std::cmp::Reverse(p.0));
    let mut out = source.to_owned();
    for (at, len, text) in patches {
        out.replace_range(at..at + len, &text);
    }
    out
}

/// Keep the `selected` learners (indices in file order) and the expectations about them
/// or the optimum; the others are skipped.
fn select(loaded: &mut Loaded, selected: &[usize]) {
    let scenario = &mut loaded.scenario;
    if selected.len() == scenario.learners.len() {
        return;
    }
    let remap = |s: Subject| match s {
        Subject::Optimal => Ok(Subject::Optimal),
        Subject::Learner(i) => selected
            .iter()
            .position(|&k| k == i)
            .map(Subject::Learner)
            .ok_or(i),
    };
    let mut kept: Vec<Expectation> = Vec::new();
    for mut e in std::mem::take(&mut scenario.expectations) {
        let mapped = remap(e.subject).and_then(|subject| {
            e.subject = subject;
            if let Claim::Versus { other, .. } = &mut e.claim {
                *other = remap(*other)?;
            }
            Ok(())
        });
        match mapped {
            Ok(()) => kept.push(e),
            Err(i) => scenario.skipped.push(Skipped {
                span: e.span,
                text: e.text,
                reason: format!(
                    "`{}` does not run: it is not picked with `--learner`",
                    scenario.learners[i].name
                ),
            }),
        }
    }
    scenario.skipped.sort_by_key(|s| s.span.start);
    scenario.expectations = kept;
    let learners = std::mem::take(&mut scenario.learners);
    scenario.learners = learners
        .into_iter()
        .enumerate()
        .filter(|(i, _)| selected.contains(i))
        .map(|(_, l)| l)
        .collect();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blanking_keeps_every_byte_offset() {
        let mut text = String::from("a\nexpect q … ≥ 1  # ü\r\nb");
        let span = Span::new(2, text.find('\r').unwrap());
        blank_expectations(&mut text, &[(0, span, String::new())]);
        assert_eq!(text.len(), "a\nexpect q … ≥ 1  # ü\r\nb".len());
        assert!(text.ends_with("\r\nb") && text.starts_with("a\n "));
        assert!(text[2..span.end].bytes().all(|b| b == b' '));
    }
}
