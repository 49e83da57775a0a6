//! Every shipped scenario, run as `rlscript run` runs it: its expectations must hold, and
//! its report (policies, values, figures, expectation results) is snapshotted.

use rlscript::learn::Parallelism;
use rlscript::render::text;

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
        let report = rlscript::report::run(&loaded, &name, Parallelism::Auto);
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
    let serial = rlscript::report::run(&loaded, name, Parallelism::Serial);
    let parallel = rlscript::report::run(&loaded, name, Parallelism::Threads(4));
    let text = |r| text::run_report(&loaded.scenario, &loaded.mdp, &source, r);
    assert_eq!(text(&serial), text(&parallel));
    for (a, b) in serial.learners.iter().zip(&parallel.learners) {
        let bits = |q: &[f64]| q.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.result.mean_q), bits(&b.result.mean_q), "{}", a.name);
        assert_eq!(a.result.curves, b.result.curves, "{}", a.name);
    }
}
