//! Sweeps through the binary: the JSON carries the sweep table as data, one learner per
//! point in file order; a failing whole-sweep claim names the values and exits 1.

use std::path::Path;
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

/// The JSON of `rlscript run FILE ARGS --format json` with its timings taken out.
fn json_without_timings(file: &str, args: &[&str]) -> serde_json::Value {
    let mut all = vec!["run", file, "--format", "json", "--quiet"];
    all.extend_from_slice(args);
    let (code, stdout) = run(&all);
    assert!(matches!(code, Some(0 | 1)), "{stdout}");
    let mut json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for l in json["learners"].as_array_mut().unwrap() {
        l.as_object_mut().unwrap().remove("train_seconds");
        // The lines of the expectations: the edited copy below has two lines more.
        for e in l["expectations"].as_array_mut().unwrap() {
            e.as_object_mut().unwrap().remove("line");
        }
    }
    json
}

#[test]
fn overrides_reach_every_point_of_a_sweep_as_if_its_block_said_so() {
    let file = "tests/corpus/ok_sweep_step_sizes.rlgrid";
    let overridden = json_without_timings(
        file,
        &[
            "--episodes",
            "12",
            "--runs",
            "2",
            "--seed",
            "9",
            "--set",
            "sarsa.exploration=epsilon-greedy 0.3",
        ],
    );
    // The same file with the blocks edited by hand.
    let source = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(file)).unwrap();
    let edited = source
        .replace(
            "  episodes 30\n  runs 3\n  seed 2\n",
            "  episodes 12\n  runs 2\n  seed 9\n",
        )
        .replace(
            "  episodes 30\n}\nexpect",
            "  episodes 12\n  runs 2\n  seed 9\n}\nexpect",
        )
        .replacen(
            "exploration epsilon-greedy 0.1",
            "exploration epsilon-greedy 0.3",
            1,
        );
    assert_eq!(edited.matches("seed 9").count(), 3, "{edited}");
    let dir = tempfile::tempdir().unwrap();
    let copy = dir.path().join("edited.rlgrid");
    std::fs::write(&copy, edited).unwrap();
    let by_hand = json_without_timings(copy.to_str().unwrap(), &[]);
    let learners = |j: &serde_json::Value| j["learners"].clone();
    assert_eq!(learners(&overridden), learners(&by_hand));
    assert_eq!(overridden["sweeps"], by_hand["sweeps"]);
    // Every point took them: 12 episodes of 2 runs, seed 9.
    for l in overridden["learners"].as_array().unwrap() {
        assert_eq!(l["settings"]["episodes"], "12", "{}", l["name"]);
        assert_eq!(l["settings"]["seed"], "9", "{}", l["name"]);
        assert_eq!(l["runs"].as_array().unwrap().len(), 2, "{}", l["name"]);
    }
    assert_eq!(
        overridden["learners"][0]["settings"]["exploration"],
        "epsilon-greedy 0.3"
    );
    assert_eq!(
        overridden["learners"][4]["settings"]["exploration"],
        "epsilon-greedy 0.1"
    );
}

#[test]
fn a_set_on_a_point_or_on_the_swept_setting_is_refused_with_what_to_write() {
    let file = "tests/corpus/ok_sweep_step_sizes.rlgrid";
    for (set, says) in [
        (
            "sarsa[step size=0.5].episodes=7",
            "set it on the block, for every point: `--set \"sarsa.episodes=7\"`",
        ),
        ("sarsa.step size=0.3", "changes which learners the file has"),
        (
            "explorer.exploration=epsilon-greedy 0.1",
            "changes which learners the file has",
        ),
    ] {
        let out = Command::new(get_cargo_bin("rlscript"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(["run", file, "--set", set])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{set}: {stderr}");
        assert!(stderr.contains(says), "{set}: {stderr}");
    }
}
