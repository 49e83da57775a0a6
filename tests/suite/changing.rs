//! Changing environments (`grid after N steps`) and the cumulative reward over steps,
//! through the binary: JSON, `--cumulative-csv`, and the same curve on one thread or many.

use std::process::Command;

use insta_cmd::get_cargo_bin;

const CORRIDOR: &str = "tests/corpus/ok_changing_corridor.rlgrid";

fn run(args: &[&str]) -> (String, i32) {
    let out = Command::new(get_cargo_bin("rlscript"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    (stdout, out.status.code().unwrap_or(-1))
}

fn json(args: &[&str]) -> serde_json::Value {
    json_exiting(args, 0)
}

fn json_exiting(args: &[&str], want: i32) -> serde_json::Value {
    let (stdout, code) = run(args);
    assert_eq!(code, want, "{stdout}");
    serde_json::from_str(&stdout).unwrap()
}

#[test]
fn the_json_has_a_point_per_step_over_every_run() {
    let v = json(&["run", CORRIDOR, "--format", "json"]);
    let c = &v["learners"][0]["cumulative_reward"];
    assert_eq!(c["every"], 1);
    let mean = c["mean"].as_array().unwrap();
    assert_eq!(mean.len(), 1000);
    assert!(c["runs"].as_array().unwrap().iter().all(|n| n == 4));
    // The first step pays the step reward in every run.
    assert_eq!(mean[0], -0.1);
    assert_eq!(v["passed"], true);
}

#[test]
fn a_learner_without_a_step_budget_has_no_cumulative_reward() {
    // Two episodes are too few for the maze's expectations: exit 1.
    let args = [
        "run",
        "scenarios/dyna_maze.rlgrid",
        "--format",
        "json",
        "--episodes",
        "2",
        "--runs",
        "1",
    ];
    let v = json_exiting(&args, 1);
    assert!(v["learners"][0].get("cumulative_reward").is_none());
}

#[test]
fn the_cumulative_csv_has_step_zero_then_a_row_per_step() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("cumulative-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cumulative.csv");
    let (_, code) = run(&["run", CORRIDOR, "--cumulative-csv", path.to_str().unwrap()]);
    assert_eq!(code, 0);
    let csv = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "step,q_cumulative_reward");
    assert_eq!(lines[1], "0,0");
    assert_eq!(lines[2], "1,-0.1");
    assert_eq!(lines.len(), 1002);
    assert!(lines[1001].starts_with("1000,"), "{}", lines[1001]);
}

#[test]
fn one_thread_and_all_threads_give_the_same_curve() {
    let serial = json(&["run", CORRIDOR, "--format", "json", "--serial"]);
    let threads = json(&["run", CORRIDOR, "--format", "json"]);
    let curve = |v: &serde_json::Value| v["learners"][0]["cumulative_reward"].clone();
    assert_eq!(curve(&serial), curve(&threads));
    assert_eq!(
        serial["learners"][0]["mean_q"],
        threads["learners"][0]["mean_q"]
    );
}

#[test]
fn solve_map_k_solves_each_map_of_the_blocking_maze_as_if_it_never_changed() {
    let maze = "scenarios/blocking_maze.rlgrid";
    // The first map's short path on the right: 10 steps from the start to the goal. The
    // final map's long way round on the left: 16.
    let (first, code) = run(&["solve", maze, "--map", "1", "--quiet"]);
    assert_eq!(code, 0, "{first}");
    assert!(first.starts_with("blocking maze (scenarios/blocking_maze.rlgrid, map 1 of 2)\n"));
    assert!(first.contains("expected length 10.00"), "{first}");
    assert!(!first.contains("the map changes"), "{first}");
    let (last, code) = run(&["solve", maze, "--map", "2", "--quiet"]);
    assert_eq!(code, 0);
    assert!(last.contains("expected length 16.00"), "{last}");
    // The final map is what `solve` solves without `--map`: the same report but the title.
    let (plain, _) = run(&["solve", maze, "--quiet"]);
    let body = |s: &str| s.split_once('\n').unwrap().1.to_owned();
    assert_eq!(body(&plain), body(&last));
    let v = json(&["solve", maze, "--map", "1", "--format", "json", "--quiet"]);
    let w = json(&["solve", maze, "--format", "json", "--quiet"]);
    assert_ne!(v, w, "the maps' optima differ");
}

#[test]
fn solve_map_k_past_the_maps_is_a_usage_error() {
    for (file, k, says) in [
        (
            "scenarios/blocking_maze.rlgrid",
            "3",
            "the file has 2 maps; give a map from 1 to 2",
        ),
        (
            "scenarios/blocking_maze.rlgrid",
            "0",
            "give a map from 1 to 2",
        ),
        (
            "scenarios/cliff_walking.rlgrid",
            "2",
            "one map (it does not change)",
        ),
    ] {
        let out = Command::new(get_cargo_bin("rlscript"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(["solve", file, "--map", k])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains(says), "{stderr}");
        assert!(out.stdout.is_empty());
    }
}
