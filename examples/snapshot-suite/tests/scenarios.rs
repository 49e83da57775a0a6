//! Every `scenarios/*.rlgrid` of this crate: loaded, trained and judged through rlscript's
//! public API, its expectations asserted, then its policies and its report snapshotted,
//! one pair of snapshots a file (`insta::glob!`).

use rlscript::{Limits, Parallelism, RunReport, TrainOptions};

#[test]
fn every_scenario_keeps_its_policies_and_report() {
    insta::glob!("../scenarios", "*.rlgrid", |path| {
        let source = std::fs::read_to_string(path).expect("a scenario file");
        // The file's name, not its absolute path, goes into the report.
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .expect("a UTF-8 file name");
        let loaded = match rlscript::load_str(&source, name, Limits::default()) {
            Ok(loaded) => loaded,
            Err(rlscript::LoadError::Invalid(d)) => {
                panic!("{}", d.render(rlscript::Style::Plain))
            }
            Err(e) => panic!("{e}"),
        };
        // Serial or on threads, a seed gives the same numbers bit for bit.
        let training = loaded.train(&TrainOptions::new(Parallelism::Serial));
        let report = RunReport::new(&loaded, training);
        let text = rlscript::run_text(&loaded.scenario, &loaded.mdp, &source, &report);
        // The file's own `expect` statements say what is right; the snapshots catch changes.
        assert!(report.passed(), "{text}");
        insta::assert_snapshot!("policies", snapshot_suite::policies(&loaded, &report));
        insta::assert_snapshot!("report", text);
    });
}
