//! `rlscript watch`: the recorded run is the run `rlscript run` trains, the terminal view
//! driven by scripted keys and ticks on ratatui's `TestBackend` (screens snapshotted), the
//! command line's refusals, and the `--plot` pictures.

use std::path::{Path, PathBuf};
use std::process::Command;

use insta_cmd::{assert_cmd_snapshot, get_cargo_bin};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use rlscript::internal::tui::watch::{Key, Model, SPEEDS};
use rlscript::internal::tui::watch_draw::draw;
use rlscript::internal::watch::{self, Watched};
use rlscript::{Limits, Loaded, Parallelism, TrainOptions};

const CLIFF: &str = "scenarios/cliff_walking.rlgrid";

fn rlscript() -> Command {
    let mut cmd = Command::new(get_cargo_bin("rlscript"));
    cmd.current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("NO_COLOR");
    cmd
}

fn cliff(runs: u32, episodes: u64) -> Loaded {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(CLIFF);
    let source = std::fs::read_to_string(path).expect("read");
    let mut loaded =
        rlscript::load_str(&source, "cliff_walking.rlgrid", Limits::default()).expect("loads");
    for l in &mut loaded.scenario.learners {
        l.runs = runs;
        l.max_episodes = episodes;
    }
    loaded
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rlscript-watch-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn watching_trains_the_first_run_of_run_bit_for_bit() {
    let loaded = cliff(3, 200);
    let training = loaded.train(&TrainOptions::new(Parallelism::Auto));
    for (learner, trained) in loaded.scenario.learners.iter().zip(&training.learners) {
        let watched = watch::watch(&loaded, learner, 7);
        let first = &trained.result.runs[0];
        // The watched run is replicate 0 of the same training: same episodes, same final
        // greedy policy and values, bit for bit.
        assert_eq!(&watched.result.runs[0], first, "{}", learner.name);
        assert_eq!(watched.episodes, first.episodes);
        let last = watched.frames.last().expect("a last frame");
        assert_eq!(last.episode, 200);
        assert_eq!(last.policy, first.policy);
        assert_eq!(last.v, first.v);
        // Its one table is what `run --runs 1` reports as the mean table.
        let mut one = loaded.scenario.clone();
        one.learners.iter_mut().for_each(|l| l.runs = 1);
        let alone = rlscript::internal::learn::train_with(
            &loaded.mdp,
            learner_of(&one, &learner.name),
            Parallelism::Serial,
        );
        assert_eq!(watched.result.mean_q, alone.mean_q, "{}", learner.name);
        let episodes: Vec<u64> = watched.frames.iter().map(|f| f.episode).collect();
        let expected: Vec<u64> = (0..=28).map(|k| k * 7).chain([200]).collect();
        assert_eq!(episodes, expected);
    }
}

/// The multi-step and planning learners are recorded as the others are: the watched
/// run is their replicate 0, bit for bit, with a frame every `every` episodes.
#[test]
fn watching_records_the_multi_step_and_planning_learners() {
    use rlscript::internal::scenario::{Algorithm, Traces};
    let loaded = cliff(1, 20);
    let algorithms = [
        Algorithm::NStepSarsa { steps: 3 },
        Algorithm::SarsaLambda {
            lambda: 0.9,
            traces: Traces::Replacing,
        },
        Algorithm::WatkinsQ {
            lambda: 0.9,
            traces: Traces::Accumulating,
        },
        Algorithm::DynaQ { planning: 5 },
        Algorithm::PrioritizedSweeping {
            planning: 5,
            theta: 0.0001,
        },
    ];
    for algorithm in algorithms {
        let mut learner = loaded.scenario.learners[0].clone();
        learner.algorithm = algorithm.clone();
        let watched = watch::watch(&loaded, &learner, 5);
        let trained =
            rlscript::internal::learn::train_with(&loaded.mdp, &learner, Parallelism::Serial);
        assert_eq!(watched.result.runs[0], trained.runs[0], "{algorithm:?}");
        let bits = |q: &[f64]| q.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&watched.result.mean_q),
            bits(&trained.mean_q),
            "{algorithm:?}"
        );
        let episodes: Vec<u64> = watched.frames.iter().map(|f| f.episode).collect();
        assert_eq!(episodes, vec![0, 5, 10, 15, 20], "{algorithm:?}");
        let last = watched.frames.last().expect("a last frame");
        assert_eq!(last.policy, trained.runs[0].policy, "{algorithm:?}");
    }
}

fn learner_of<'a>(
    scenario: &'a rlscript::Scenario,
    name: &str,
) -> &'a rlscript::internal::scenario::Learner {
    scenario
        .learners
        .iter()
        .find(|l| l.name == name)
        .expect("the learner")
}

fn watched() -> (Loaded, Watched) {
    let loaded = cliff(1, 60);
    let watched = watch::watch(&loaded, &loaded.scenario.learners[0], 20);
    (loaded, watched)
}

/// The screen as text: one line per row, trailing blanks cut.
fn screen(loaded: &Loaded, model: &Model<'_>) -> String {
    screen_of(loaded, model, 14)
}

fn screen_of(loaded: &Loaded, model: &Model<'_>, rows: u16) -> String {
    screen_sized(loaded, model, 100, rows)
}

fn screen_sized(loaded: &Loaded, model: &Model<'_>, cols: u16, rows: u16) -> String {
    let mut terminal = Terminal::new(TestBackend::new(cols, rows)).expect("a test terminal");
    terminal
        .draw(|frame| draw(frame, loaded, &model.view()))
        .expect("draws");
    let buffer = terminal.backend().buffer();
    let width = usize::from(buffer.area.width);
    let symbols: Vec<&str> = buffer.content.iter().map(|c| c.symbol()).collect();
    symbols
        .chunks(width)
        .map(|row| row.concat().trim_end().to_owned())
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_view_plays_the_frames_as_scripted() {
    let (loaded, watched) = watched();
    let mut model = Model::new(&watched);
    insta::assert_snapshot!("before_training", screen(&loaded, &model));
    // Three ticks: the agent walks three cells of the untrained greedy path.
    for _ in 0..3 {
        model.tick();
    }
    insta::assert_snapshot!("three_ticks", screen(&loaded, &model));
    // To the second frame (20 episodes), paused, then one step.
    model.key(Key::NextFrame);
    model.key(Key::Pause);
    model.tick();
    model.tick();
    model.key(Key::Step);
    insta::assert_snapshot!("frame_20_paused_one_step", screen(&loaded, &model));
    // The last frame, played to the end of its walk, faster.
    model.key(Key::NextFrame);
    model.key(Key::NextFrame);
    model.key(Key::Faster);
    model.key(Key::Pause);
    for _ in 0..100 {
        model.tick();
    }
    insta::assert_snapshot!("finished", screen(&loaded, &model));
}

#[test]
fn ticks_walk_the_path_then_move_to_the_next_frame() {
    let (_, watched) = watched();
    let mut model = Model::new(&watched);
    let first = watched.frames[0].path.cells.len();
    for step in 1..first {
        model.tick();
        assert_eq!(model.view().step, step);
        assert_eq!(model.view().agent, watched.frames[0].path.cells[step]);
    }
    model.tick();
    assert_eq!((model.view().frame_index, model.view().step), (1, 0));
    // Paused, ticks do nothing; `n` steps once and stays paused.
    model.key(Key::Pause);
    let before = (model.view().frame_index, model.view().step);
    model.tick();
    assert_eq!((model.view().frame_index, model.view().step), before);
    model.key(Key::Step);
    assert_eq!(model.view().step, 1);
    assert!(model.view().paused);
    // Frames stop at both ends; so do the speeds.
    for _ in 0..10 {
        model.key(Key::PreviousFrame);
    }
    assert_eq!(model.view().frame_index, 0);
    for _ in 0..10 {
        model.key(Key::NextFrame);
    }
    assert_eq!(model.view().frame_index, watched.frames.len() - 1);
    for _ in 0..10 {
        model.key(Key::Slower);
    }
    assert_eq!(model.view().speed, SPEEDS[0]);
    assert_eq!(model.interval().as_millis(), 1000);
    for _ in 0..10 {
        model.key(Key::Faster);
    }
    assert_eq!(model.view().speed, SPEEDS[SPEEDS.len() - 1]);
    assert!(!model.quit());
    model.key(Key::Quit);
    assert!(model.quit());
}

#[test]
fn any_window_draws_the_top_left_of_the_grid() {
    let (loaded, watched) = watched();
    let model = Model::new(&watched);
    for (cols, rows) in [(12, 2), (20, 5), (1, 1)] {
        let screen = screen_sized(&loaded, &model, cols, rows);
        assert!(screen.lines().count() <= usize::from(rows), "{screen}");
        let widest = screen.lines().map(|l| l.chars().count()).max();
        assert!(widest <= Some(usize::from(cols)), "{screen}");
    }
    // Twelve rows of 20 columns: five cells of each grid row, cut at the right.
    let small = screen_sized(&loaded, &model, 20, 12);
    let grid = |row: usize| -> String {
        let line = small.lines().nth(2 + row).unwrap_or_default();
        let cut: String = line.chars().take(17).collect();
        cut.trim_end().to_string()
    };
    assert_eq!(grid(0), "   ^  ^  ^  ^  ^", "{small}");
    assert_eq!(grid(3), "   @  c  c  c  c", "{small}");
    // Beside a grid cut that narrow, the key would wrap a word a line: it is left out.
    assert!(!small.contains("values"), "{small}");
    // At 80 columns the key wraps beside the cliff instead of being cut.
    let wide = screen_sized(&loaded, &model, 80, 24);
    assert!(
        wide.contains("reaches the goal") || wide.contains("loop") || wide.contains("without"),
        "{wide}"
    );
    assert!(wide.lines().all(|l| l.chars().count() <= 80), "{wide}");
}

#[test]
fn without_a_terminal_watch_refuses_unless_only_pictures_are_asked_for() {
    // The test's stdout is a pipe.
    assert_cmd_snapshot!(rlscript().args(["watch", CLIFF]));
}

#[test]
fn too_many_frames_are_refused_before_training() {
    assert_cmd_snapshot!(rlscript().args(["watch", CLIFF, "--every", "1", "--episodes", "100000"]));
}

#[test]
fn a_file_without_a_learner_is_refused_at_its_end() {
    assert_cmd_snapshot!(rlscript().args(["watch", "tests/corpus/ok_minimal.rlgrid"]));
}

#[test]
fn an_unknown_learner_is_refused() {
    let out = rlscript()
        .args(["watch", CLIFF, "--learner", "sarsaa"])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("rlgrid::check::unknown_learner"),
        "{stderr}"
    );
    assert!(stderr.contains("did you mean `sarsa`?"), "{stderr}");
}

#[test]
fn plot_writes_the_animated_path_and_the_value_map() {
    let dir = scratch("plot");
    let out = rlscript()
        .args([
            "watch",
            CLIFF,
            "--learner",
            "sarsa",
            "--every",
            "25",
            "--plot",
        ])
        .arg(&dir)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    assert!(out.stdout.is_empty());
    let animated = std::fs::read_to_string(dir.join("sarsa-training.svg")).expect("written");
    let map = std::fs::read_to_string(dir.join("sarsa.svg")).expect("written");
    let doc = roxmltree::Document::parse(&animated).expect("well-formed SVG");
    let groups: Vec<_> = doc.descendants().filter(|n| n.has_tag_name("g")).collect();
    // Before training, and every 25th of 500 episodes.
    assert_eq!(groups.len(), 21);
    let visible: Vec<usize> = (0..groups.len())
        .filter(|&i| groups[i].attribute("visibility") == Some("visible"))
        .collect();
    assert_eq!(
        visible,
        [20],
        "a viewer that does not animate shows the last frame"
    );
    let mut previous = 0.0;
    for (i, g) in groups.iter().enumerate() {
        let animate = g
            .children()
            .find(|n| n.has_tag_name("animate"))
            .expect("each frame is animated");
        assert_eq!(animate.attribute("calcMode"), Some("discrete"));
        let times: Vec<f64> = animate
            .attribute("keyTimes")
            .expect("key times")
            .split(';')
            .map(|t| t.parse().expect("a number"))
            .collect();
        assert_eq!(times[0], 0.0);
        // Each frame comes on after the one before it.
        let on = if i == 0 { 0.0 } else { times[1] };
        assert!(on >= previous, "frame {i}: {times:?}");
        previous = on;
        let caption = g
            .children()
            .find(|n| n.has_tag_name("text"))
            .expect("a caption");
        assert!(
            caption
                .text()
                .is_some_and(|t| t.starts_with(&format!("after {} episodes", i * 25))),
            "{:?}",
            caption.text()
        );
    }
    assert!(animated.contains("reaches the goal"));
    assert!(!animated.contains("<script"));
    // The value map has the greedy path and says so.
    assert!(map.contains("sarsa after 500 episodes"), "{map}");
    assert!(map.contains("line: greedy path from each start"));
    // The same seed draws the same bytes.
    let again = rlscript()
        .args([
            "watch",
            CLIFF,
            "--learner",
            "sarsa",
            "--every",
            "25",
            "--plot",
        ])
        .arg(&dir)
        .output()
        .expect("runs");
    assert_eq!(again.status.code(), Some(0));
    let animated_again = std::fs::read_to_string(dir.join("sarsa-training.svg")).expect("written");
    assert_eq!(animated, animated_again);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_screen_in_the_teaching_guide_is_the_programs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let guide = std::fs::read_to_string(root.join("docs/teaching.md")).expect("read");
    let (_, after) = guide
        .split_once("A screen from that first command")
        .expect("the screen's paragraph");
    let (_, block) = after.split_once("```text\n").expect("a text block");
    let (shown, _) = block.split_once("\n```").expect("its end");
    // `rlscript watch scenarios/cliff_walking.rlgrid`: the file's learners as they are,
    // the default `--every`, then frame 6 and eleven steps (which pause).
    let path = root.join(CLIFF);
    let source = std::fs::read_to_string(path).expect("read");
    let loaded =
        rlscript::load_str(&source, "cliff_walking.rlgrid", Limits::default()).expect("loads");
    let learner = &loaded.scenario.learners[0];
    let watched = watch::watch(&loaded, learner, watch::default_every(learner.max_episodes));
    let mut model = Model::new(&watched);
    for _ in 0..5 {
        model.key(Key::NextFrame);
    }
    for _ in 0..11 {
        model.key(Key::Step);
    }
    let rows = u16::try_from(shown.lines().count()).expect("a few lines");
    assert_eq!(screen_of(&loaded, &model, rows), shown);
}
