//! The charts `run --plot` writes beside the learning curves, through the binary: one per
//! swept setting (Figure 6.3), the % optimal action of a `states` file (Figure 2.2), and
//! learner pictures moved aside when a name would take a chart's file.

use std::path::Path;
use std::process::Command;

use insta_cmd::get_cargo_bin;

/// `run FILE --plot DIR ARGS`: the exit code and the file names written, sorted.
fn plot(file: &str, dir: &Path, args: &[&str]) -> (Option<i32>, Vec<String>) {
    let out = Command::new(get_cargo_bin("rlscript"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["run", file, "--quiet", "--plot"])
        .arg(dir)
        .args(args)
        .output()
        .unwrap();
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    (out.status.code(), names)
}

/// The contents of the `<text>` elements, trimmed.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text ")
        .skip(1)
        .filter_map(|t| {
            let body = t.split_once('>')?.1;
            Some(body.split_once("</text>")?.0.trim().to_owned())
        })
        .collect()
}

#[test]
fn a_sweep_chart_names_the_declared_windows() {
    let dir = tempfile::tempdir().unwrap();
    let (code, names) = plot("tests/corpus/ok_sweep_windows.rlgrid", dir.path(), &[]);
    assert_eq!(code, Some(0));
    let svg = std::fs::read_to_string(dir.path().join("sweep-step-size.svg")).unwrap();
    let texts = texts(&svg);
    // `sweep windows first 5 last 10`; the default note says "the last half".
    let note = "mean return per episode at each step size: over the last 10 episodes (solid) and the first 5 episodes (dashed), averaged over runs";
    assert!(texts.iter().any(|t| t == note), "{names:?} {texts:?}");
    assert!(
        texts.iter().any(|t| t == "sarsa interim (first 5)"),
        "{texts:?}"
    );
}

#[test]
fn a_sweep_gets_a_chart_per_setting_with_a_solid_and_a_dashed_line_per_learner() {
    let dir = tempfile::tempdir().unwrap();
    let (code, names) = plot("tests/corpus/ok_sweep_step_sizes.rlgrid", dir.path(), &[]);
    assert_eq!(code, Some(0));
    assert!(
        names.contains(&"sweep-step-size.svg".to_owned()),
        "{names:?}"
    );
    assert!(names.contains(&"sweep-epsilon.svg".to_owned()), "{names:?}");
    assert!(
        !names.contains(&"optimal-action.svg".to_owned()),
        "a grid has none"
    );
    let svg = std::fs::read_to_string(dir.path().join("sweep-step-size.svg")).unwrap();
    let texts = texts(&svg);
    for expected in [
        "sarsa asymptotic",
        "sarsa interim (first 30)",
        // No `sweep windows`: the default windows, named as before they could be declared.
        "mean return per episode at each step size: over the last half of the episodes (solid) and the first ones (dashed), averaged over runs",
        "step size",
        "0.50",
        "1.00",
    ] {
        assert!(texts.iter().any(|t| t == expected), "{expected}: {texts:?}");
    }
    assert!(
        texts.iter().any(|t| t.ends_with("sweep of step size")),
        "{texts:?}"
    );
    // Two lines per learner and their two legend marks: the dashed one is drawn as
    // many short segments, the solid one as one polyline through the four values.
    let solid = svg
        .split("<polyline ")
        .skip(1)
        .filter(|p| {
            p.split("points=\"").nth(1).is_some_and(|pts| {
                pts.split('"')
                    .next()
                    .unwrap_or("")
                    .split_whitespace()
                    .count()
                    == 4
            })
        })
        .count();
    assert!(solid >= 1, "no line through the 4 swept values");
}

#[test]
fn a_states_file_gets_the_percent_optimal_action_chart_with_a_line_per_learner() {
    let dir = tempfile::tempdir().unwrap();
    let args = ["--runs", "5", "--episodes", "120"];
    let (_, names) = plot("scenarios/ten_armed_testbed.rlgrid", dir.path(), &args);
    assert!(
        names.contains(&"optimal-action.svg".to_owned()),
        "{names:?}"
    );
    let svg = std::fs::read_to_string(dir.path().join("optimal-action.svg")).unwrap();
    let texts = texts(&svg);
    for expected in [
        "greedy",
        "epsilon-001",
        "epsilon-01",
        "% optimal action",
        "100",
    ] {
        assert!(texts.iter().any(|t| t == expected), "{expected}: {texts:?}");
    }
    assert!(
        texts.iter().any(|t| t.ends_with("— % optimal action")),
        "{texts:?}"
    );
}

#[test]
fn a_learner_named_like_a_chart_is_drawn_beside_it() {
    let scratch = tempfile::tempdir().unwrap();
    let source = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus/ok_sweep_step_sizes.rlgrid"),
    )
    .unwrap();
    let renamed = ["learner sarsa {", "expect sarsa[", "beats sarsa "]
        .iter()
        .fold(source.clone(), |text, name| {
            text.replace(name, &name.replace("sarsa", "sweep-step-size"))
        });
    assert_ne!(renamed, source, "the corpus file names a learner `sarsa`");
    let file = scratch.path().join("renamed.rlgrid");
    std::fs::write(&file, renamed).unwrap();
    let dir = scratch.path().join("plots");
    let (code, names) = plot(file.to_str().unwrap(), &dir, &[]);
    assert_eq!(code, Some(0), "{names:?}");
    assert!(
        names.contains(&"sweep-step-size.svg".to_owned()),
        "{names:?}"
    );
    assert!(
        names.contains(&"learner-sweep-step-size[step size=0.25].svg".to_owned()),
        "{names:?}"
    );
}
