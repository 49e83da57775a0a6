//! Sweeps through the binary: the JSON carries the sweep table as data, one learner per
//! point in file order; a failing whole-sweep claim names the values and exits 1.

use std::process::Command;

use insta_cmd::get_cargo_bin;

fn run(args: &[&str]) -> (Option<i32>, String) {
    let out = Command::new(get_cargo_bin("rlscript"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}

#[test]
fn the_json_has_every_point_and_the_sweep_table() {
    let file = "tests/corpus/ok_sweep_step_sizes.rlgrid";
    let (code, stdout) = run(&["run", file, "--format", "json"]);
    assert_eq!(code, Some(0), "{stdout}");
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let names: Vec<&str> = json["learners"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["name"].as_str().unwrap())
        .collect();
    assert_eq!(names.len(), 10);
    assert_eq!(names[0], "sarsa[step size=0.25]");
    assert_eq!(names[3], "sarsa[step size=1]");
    assert_eq!(names[9], "explorer[epsilon=0.2]");
    let sweeps = json["sweeps"].as_array().unwrap();
    assert_eq!(sweeps.len(), 2, "step size, then epsilon");
    assert_eq!(sweeps[0]["setting"], "step size");
    assert_eq!(
        sweeps[0]["values"],
        serde_json::json!([0.25, 0.5, 0.75, 1.0])
    );
    let sarsa = &sweeps[0]["learners"][0];
    assert_eq!(sarsa["name"], "sarsa");
    assert_eq!(
        sarsa["interim_episodes"],
        serde_json::json!([30, 30, 30, 30])
    );
    assert_eq!(
        sarsa["asymptotic_episodes"],
        serde_json::json!([15, 15, 15, 15])
    );
    // The asymptotic figure is the mean over the last 15 episodes of the mean curve.
    let curve: Vec<f64> = json["learners"][1]["curve"]["return_mean"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let last: f64 = curve[15..].iter().sum::<f64>() / 15.0;
    let reported = sarsa["asymptotic"][1].as_f64().unwrap();
    assert!((last - reported).abs() < 1e-9, "{last} vs {reported}");
    assert_eq!(sweeps[1]["setting"], "epsilon");
}

#[test]
fn a_whole_sweep_claim_that_fails_names_the_values_and_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("sweep.rlgrid");
    let source = std::fs::read_to_string("tests/corpus/ok_sweep_step_sizes.rlgrid").unwrap();
    // The opposite of the file's own claim cannot hold at every value too.
    let flipped = source.replace(
        "expect q beats sarsa at every step size",
        "expect sarsa beats q at every step size",
    );
    assert_ne!(source, flipped);
    std::fs::write(&file, flipped).unwrap();
    let (code, stdout) = run(&["run", file.to_str().unwrap()]);
    assert_eq!(code, Some(1), "{stdout}");
    let line = stdout
        .lines()
        .find(|l| l.contains("FAIL") && l.contains("beats"))
        .unwrap_or_else(|| panic!("no failing sweep claim in:\n{stdout}"));
    assert!(line.contains("values of step size: "), "{line}");
}
