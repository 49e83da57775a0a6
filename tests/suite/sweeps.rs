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

/// `(interim, asymptotic)` of `learners[i]`'s mean-return curve, by hand: the mean over its
/// first `first` episodes and over its last `last`.
fn by_hand(json: &serde_json::Value, i: usize, first: usize, last: usize) -> (f64, f64) {
    let curve: Vec<f64> = json["learners"][i]["curve"]["return_mean"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let mean = |xs: &[f64]| xs.iter().sum::<f64>() / xs.len() as f64;
    (mean(&curve[..first]), mean(&curve[curve.len() - last..]))
}

#[test]
fn declared_sweep_windows_are_what_the_table_averages() {
    // `sweep windows first 5 last 10`, 30 episodes: by default the first 30 and the last 15.
    let file = "tests/corpus/ok_sweep_windows.rlgrid";
    let source = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(file)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let undeclared = dir.path().join("undeclared.rlgrid");
    let without = source.replace("sweep windows first 5 last 10\n", "");
    assert_ne!(without, source);
    std::fs::write(&undeclared, &without).unwrap();
    for (path, first, last) in [(file, 5, 10), (undeclared.to_str().unwrap(), 30, 15)] {
        let (code, stdout) = run(&["run", path, "--format", "json", "-q"]);
        assert_eq!(code, Some(0), "{stdout}");
        let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        let line = &json["sweeps"][0]["learners"][0];
        assert_eq!(line["interim_episodes"], serde_json::json!([first, first]));
        assert_eq!(line["asymptotic_episodes"], serde_json::json!([last, last]));
        let (code, text) = run(&["run", path, "-q"]);
        assert_eq!(code, Some(0), "{text}");
        let header = format!("  interim: first {first} episodes; asymptotic: last {last} episodes");
        assert!(text.lines().any(|l| l == header), "{header}\n{text}");
        for (k, value) in ["0.5", "1"].iter().enumerate() {
            let (interim, asymptotic) = by_hand(&json, k, first, last);
            let reported = (
                line["interim"][k].as_f64().unwrap(),
                line["asymptotic"][k].as_f64().unwrap(),
            );
            assert!(
                (interim - reported.0).abs() < 1e-9,
                "{interim} vs {reported:?}"
            );
            assert!(
                (asymptotic - reported.1).abs() < 1e-9,
                "{asymptotic} vs {reported:?}"
            );
            // The text table's row of that value, its figures to two decimals.
            let row: Vec<&str> = text
                .lines()
                .skip_while(|l| *l != header)
                .find(|l| l.split_whitespace().next() == Some(value))
                .unwrap_or_else(|| panic!("no row {value}:\n{text}"))
                .split_whitespace()
                .collect();
            assert_eq!(
                row[1..],
                [format!("{interim:.2}"), format!("{asymptotic:.2}")],
                "{path}"
            );
        }
    }
    // Fewer episodes than a window (`--episodes 8`): the table averages all of them.
    let (code, stdout) = run(&["run", file, "--episodes", "8", "--format", "json", "-q"]);
    assert_eq!(code, Some(0), "{stdout}");
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let line = &json["sweeps"][0]["learners"][0];
    assert_eq!(line["interim_episodes"], serde_json::json!([5, 5]));
    assert_eq!(line["asymptotic_episodes"], serde_json::json!([8, 8]));
    let (_, asymptotic) = by_hand(&json, 0, 5, 8);
    assert!((line["asymptotic"][0].as_f64().unwrap() - asymptotic).abs() < 1e-9);
}
