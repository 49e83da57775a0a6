//! Every shipped scenario, run as `rlscript run` runs it: its expectations must hold, and
//! its report (policies, values, figures, expectation results) is snapshotted.

use rlscript::internal::learn::Parallelism;
use rlscript::internal::render::text;

#[test]
fn shipped_scenarios() {
    insta::glob!("../../scenarios", "*.rlgrid", |path| {
        let name = format!("scenarios/{}", path.file_name().unwrap().to_string_lossy());
        let source = std::fs::read_to_string(path).unwrap();
        let loaded = match rlscript::load_str(&source, &name, rlscript::Limits::default()) {
            Ok(loaded) => loaded,
            Err(e) => panic!("{name} does not load:\n{e}"),
        };
        assert!(
            loaded.warnings.items.is_empty(),
            "{name} has warnings:\n{}",
            loaded.warnings
        );
        let report = loaded.run(&rlscript::internal::report::TrainOptions::new(
            Parallelism::Auto,
        ));
        let rendered = text::run_report(&loaded.scenario, &loaded.mdp, &source, &report);
        assert!(
            report.passed(),
            "{name}: an expectation failed:\n{rendered}"
        );
        insta::assert_snapshot!(rendered);
    });
}

#[test]
fn one_thread_and_all_threads_give_the_same_report() {
    let name = "scenarios/cliff_walking.rlgrid";
    let source = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/cliff_walking.rlgrid"
    ))
    .unwrap();
    let loaded = rlscript::load_str(&source, name, rlscript::Limits::default()).unwrap();
    let serial = loaded.run(&rlscript::internal::report::TrainOptions::new(
        Parallelism::Serial,
    ));
    let parallel = loaded.run(&rlscript::internal::report::TrainOptions::new(
        Parallelism::Threads(4),
    ));
    let text = |r| text::run_report(&loaded.scenario, &loaded.mdp, &source, r);
    assert_eq!(text(&serial), text(&parallel));
    for (a, b) in serial
        .training
        .learners
        .iter()
        .zip(&parallel.training.learners)
    {
        let bits = |q: &[f64]| q.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.result.mean_q), bits(&b.result.mean_q), "{}", a.name);
        assert_eq!(a.result.curves, b.result.curves, "{}", a.name);
    }
}

/// The report drawn for a terminal of `width` columns, with or without colour.
fn cliff_report(width: usize, color: bool) -> String {
    let name = "scenarios/cliff_walking.rlgrid";
    let source = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/cliff_walking.rlgrid"
    ))
    .unwrap();
    let loaded = rlscript::load_str(&source, name, rlscript::Limits::default()).unwrap();
    let report = loaded.run(&rlscript::internal::report::TrainOptions::new(
        Parallelism::Auto,
    ));
    let options = text::Options {
        width: Some(width),
        color,
    };
    text::run_report_with(&loaded.scenario, &loaded.mdp, &source, &report, &options)
}

/// Columns a line takes on a terminal: its characters, ANSI escapes not counted.
fn columns(line: &str) -> usize {
    let mut n = 0;
    let mut escape = false;
    for c in line.chars() {
        match (escape, c) {
            (false, '\x1b') => escape = true,
            (true, c) if c.is_ascii_alphabetic() => escape = false,
            (true, _) => {}
            (false, _) => n += 1,
        }
    }
    n
}

#[test]
fn the_cliff_report_fits_an_80_column_terminal() {
    for color in [false, true] {
        let text = cliff_report(80, color);
        for line in text.lines() {
            assert!(
                columns(line) <= 80,
                "{} columns (colour {color}):\n{line}",
                columns(line)
            );
        }
        // Nothing is left out to fit: both learners, their values and the expectations.
        assert!(text.contains("\nq-learning (") && text.contains("\nsarsa ("));
        assert!(text.contains("7 passed, 0 failed"), "{text}");
        // Without colour the values fit below the arrows with one decimal.
        assert!(
            color || text.contains("\n  -12.3 -11.7 -11.0 -10.2"),
            "{text}"
        );
    }
    // Wide enough, the values stay beside the arrows with two decimals, and the two
    // learners go side by side only when both fit.
    let wide = cliff_report(120, false);
    assert!(
        wide.contains("? > > > > > > > > > > v    -12.32 -11.74"),
        "{wide}"
    );
    assert!(
        !wide
            .lines()
            .any(|l| l.starts_with("q-learning (") && l.contains("sarsa ("))
    );
    let both = cliff_report(240, false);
    assert!(
        both.contains("q-learning (q-learning, ε-greedy 0.1, α 0.5, 50 runs)")
            && both
                .lines()
                .any(|l| l.starts_with("q-learning (") && l.contains("sarsa (")),
        "{both}"
    );
}
