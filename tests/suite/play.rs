//! `rlscript play` through its model: scripted keys into `PlayState`, screens out of
//! ratatui's `TestBackend`, snapshotted; and the binary itself in a pseudo-terminal.

use rlscript::internal::scenario::Action;
use rlscript::internal::tui::play::{Key, PlayState, Rival, mystery_key};
use rlscript::internal::tui::play_view;
use rlscript::{Limits, Loaded, Parallelism, SolveOptions, TrainOptions};

use ratatui::Terminal;
use ratatui::backend::TestBackend;

fn load(path: &str) -> Loaded {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    rlscript::load_path(&path, Limits::default()).expect("a valid scenario")
}

/// The optimum as `play` sets it against the person.
fn optimum(loaded: &Loaded) -> Rival {
    let solved = loaded.solve(&SolveOptions::default()).expect("solvable");
    Rival {
        name: "optimum".to_string(),
        policies: vec![solved.solution.policy],
    }
}

/// The screen of `game` on a terminal of `width` x `height`, as text, trailing blanks cut.
fn screen(game: &PlayState, width: u16, height: u16) -> String {
    let mut terminal = Terminal::new(TestBackend::new(width, height)).expect("a test terminal");
    terminal
        .draw(|frame| play_view::draw(frame, game))
        .expect("drawn");
    let buffer = terminal.backend().buffer();
    let mut text = String::new();
    for y in 0..buffer.area.height {
        let line: String = (0..buffer.area.width)
            .map(|x| buffer[(x, y)].symbol())
            .collect();
        text.push_str(line.trim_end());
        text.push('\n');
    }
    text
}

/// The grid's cells as drawn, row by row (the text between the box's sides).
fn grid(game: &PlayState) -> Vec<Vec<String>> {
    screen(game, 80, 24)
        .lines()
        .filter_map(|line| {
            let inner = line.strip_prefix('│')?;
            let end = inner.find('│')?;
            Some(inner[..end].split_whitespace().map(str::to_owned).collect())
        })
        .collect()
}

fn press(game: &mut PlayState, keys: &[Key]) {
    for &key in keys {
        game.press(key);
    }
}

#[test]
fn frozen_lake_the_ice_slips_and_the_end_shows_the_optimum() {
    let loaded = load("scenarios/frozen_lake_4x4.rlgrid");
    let mut game = PlayState::new(
        &loaded.scenario,
        &loaded.mdp,
        7,
        false,
        vec![optimum(&loaded)],
    );
    insta::assert_snapshot!("frozen_lake_start", screen(&game, 80, 24));
    let mut keys = 0;
    while game.ending.is_none() && keys < 200 {
        let key = [Key::Down, Key::Right, Key::Char('s'), Key::Char('d')][keys % 4];
        game.press(key);
        keys += 1;
    }
    assert!(
        game.ending.is_some(),
        "an episode of FrozenLake ends within 100 steps"
    );
    insta::assert_snapshot!("frozen_lake_end", screen(&game, 80, 24));
    // `r` starts again, with the same optimum from the same start.
    game.press(Key::Char('r'));
    assert_eq!((game.episode, game.steps, game.ret), (2, 0, 0.0));
    assert_eq!(game.state, 0);
}

#[test]
fn a_seed_replays_the_same_episode_from_the_same_keys() {
    let loaded = load("scenarios/frozen_lake_4x4.rlgrid");
    let keys = [
        Key::Right,
        Key::Down,
        Key::Right,
        Key::Down,
        Key::Down,
        Key::Right,
    ];
    let run = |seed| {
        let mut game = PlayState::new(&loaded.scenario, &loaded.mdp, seed, false, Vec::new());
        keys.iter()
            .map(|&k| {
                game.press(k);
                game.state
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(run(11), run(11));
    // The ice slips: some seed takes another path from the same keys.
    assert!((0..20).any(|seed| run(seed) != run(11)));
}

#[test]
fn the_corridor_is_won_in_two_steps_against_the_optimum_and_a_learner() {
    let mut loaded = load("tests/cli/corridor.rlgrid");
    loaded.scenario.learners[0].runs = 2;
    let training = loaded.train(&TrainOptions::new(Parallelism::Serial));
    let learner = Rival {
        name: "q".to_string(),
        policies: training.learners[0]
            .result
            .runs
            .iter()
            .map(|r| r.policy.clone())
            .collect(),
    };
    let rivals = vec![optimum(&loaded), learner];
    let mut game = PlayState::new(&loaded.scenario, &loaded.mdp, 0, false, rivals);
    press(&mut game, &[Key::Right, Key::Char('d')]);
    let ending = game.ending.clone().expect("the goal ends the episode");
    assert!(ending.won);
    // γ = 0.9 and the goal pays 1 on the second step: 0.9 for the person and the optimum.
    assert!((game.ret - 0.9).abs() < 1e-12, "{}", game.ret);
    assert_eq!(ending.rivals[0].expected_return, Some(0.9));
    assert_eq!(ending.rivals[0].expected_length, Some(2.0));
    assert_eq!(ending.rivals[1].name, "q");
    let shown = screen(&game, 80, 24);
    assert!(shown.contains("You win"), "{shown}");
    insta::assert_snapshot!("corridor_won", shown);
    // Moves after the end change nothing.
    game.press(Key::Right);
    assert_eq!(game.steps, 2);
}

#[test]
fn the_help_line_lists_the_declared_actions_keys() {
    let loaded = load("scenarios/windy_kings_moves.rlgrid");
    let game = PlayState::new(&loaded.scenario, &loaded.mdp, 0, false, Vec::new());
    let shown = screen(&game, 80, 24);
    let help = shown
        .lines()
        .rev()
        .find(|l| !l.is_empty())
        .unwrap_or_default();
    for (key, action) in [
        ("y", "up-left"),
        ("u", "up-right"),
        ("b", "down-left"),
        ("n", "down-right"),
    ] {
        assert!(shown.contains(&format!("{key} {action}")), "{help}");
    }
    assert!(help.contains("q quit"), "{help}");
}

#[test]
fn a_terminal_too_small_for_the_grid_gets_a_message() {
    let loaded = load("scenarios/frozen_lake_8x8.rlgrid");
    let game = PlayState::new(&loaded.scenario, &loaded.mdp, 0, false, Vec::new());
    let (width, height) = play_view::needed(&game);
    assert!(width <= 80 && height <= 24, "the 8x8 lake fits 80x24");
    let small = screen(&game, 40, 12);
    assert!(!small.contains('┌'), "no grid is drawn: {small}");
    insta::assert_snapshot!("too_small", small);
    // A key refused there (the loop sets the note) is said to be refused.
    let mut refused = game;
    refused.note = Some(play_view::KEY_NOT_TAKEN);
    let small = screen(&refused, 40, 12);
    assert!(small.contains("That key was not taken"), "{small}");
}

/// The mystery key of `action`.
fn key_of(game: &PlayState, action: Action) -> Key {
    let slots = game.mystery.as_ref().expect("mystery mode");
    let a = game
        .mdp
        .actions
        .iter()
        .position(|&x| x == action)
        .expect("declared");
    let slot = slots
        .iter()
        .position(|&s| s == a)
        .expect("every action has a key");
    Key::Char(mystery_key(slot))
}

#[test]
fn mystery_tiles_stay_hidden_until_visited() {
    let loaded = load("tests/cli/mystery.rlgrid");
    let mut game = PlayState::new(
        &loaded.scenario,
        &loaded.mdp,
        5,
        true,
        vec![optimum(&loaded)],
    );
    let start = screen(&game, 80, 24);
    insta::assert_snapshot!("mystery_start", start);
    assert_eq!(grid(&game), [["@", "·", "·"], ["·", "·", "·"]]);
    for hidden in ["G", "H", "10", "-7", "goal", "hole"] {
        assert!(
            !start.contains(hidden),
            "`{hidden}` shows before it is found: {start}"
        );
    }
    let (right, down) = (key_of(&game, Action::Right), key_of(&game, Action::Down));
    game.press(right);
    assert_eq!(grid(&game), [["o", "@", "·"], ["·", "·", "·"]]);
    game.press(down);
    assert_eq!(grid(&game), [["o", "-1", "·"], ["·", "@", "·"]]);
    assert!(screen(&game, 80, 24).contains("not won"));
    // What was found stays found in the next game; the goal is still hidden.
    game.press(Key::Char('r'));
    assert_eq!(grid(&game), [["@", "-1", "·"], ["·", "x", "·"]]);
    press(&mut game, &[right, right]);
    assert_eq!(grid(&game), [["o", "-1", "@"], ["·", "x", "·"]]);
    let won = screen(&game, 80, 24);
    assert!(won.contains("You win :)"), "{won}");
    assert!(
        won.contains("You needed 2 steps, the optimum 2.0 on average."),
        "{won}"
    );
    assert!(won.contains("What assumptions did you use?"), "{won}");
    insta::assert_snapshot!("mystery_won", won);
}

#[test]
fn mystery_keys_are_shuffled_by_the_seed() {
    let loaded = load("tests/cli/mystery.rlgrid");
    let order = |seed| {
        PlayState::new(&loaded.scenario, &loaded.mdp, seed, true, Vec::new())
            .mystery
            .expect("mystery mode")
    };
    assert_eq!(order(1), order(1));
    let mut sorted = order(1);
    sorted.sort_unstable();
    assert_eq!(sorted, [0, 1, 2, 3], "every action has one key");
    assert!((2..20).any(|seed| order(seed) != order(1)));
    // Only the digits act; the arrows do nothing in mystery mode.
    let mut game = PlayState::new(&loaded.scenario, &loaded.mdp, 1, true, Vec::new());
    game.press(Key::Right);
    assert_eq!((game.steps, game.state), (0, 0));
}

/// `rlscript play` running in a pseudo-terminal, its screen's bytes collected as drawn.
struct Played {
    master: Box<dyn portable_pty::MasterPty + Send>,
    child: Box<dyn portable_pty::Child + Send + Sync>,
    keys: Box<dyn std::io::Write + Send>,
    output: std::sync::Arc<std::sync::Mutex<Vec<u8>>>,
    reader: std::thread::JoinHandle<()>,
}

fn pty_size(cols: u16, rows: u16) -> portable_pty::PtySize {
    portable_pty::PtySize {
        rows,
        cols,
        pixel_width: 0,
        pixel_height: 0,
    }
}

impl Played {
    fn start(file: &str, cols: u16, rows: u16) -> Played {
        use std::io::Read as _;
        let pair = portable_pty::native_pty_system()
            .openpty(pty_size(cols, rows))
            .expect("a pseudo-terminal");
        let mut command = portable_pty::CommandBuilder::new(env!("CARGO_BIN_EXE_rlscript"));
        command.args(["play", file]);
        command.cwd(env!("CARGO_MANIFEST_DIR"));
        let child = pair.slave.spawn_command(command).expect("started");
        drop(pair.slave);
        let mut reader = pair.master.try_clone_reader().expect("a reader");
        let keys = pair.master.take_writer().expect("a writer");
        let output = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
        let sink = std::sync::Arc::clone(&output);
        // The screen must be read as it is drawn, or the program blocks writing it.
        let reader = std::thread::spawn(move || {
            let mut chunk = [0u8; 4096];
            while let Ok(n) = reader.read(&mut chunk) {
                if n == 0 {
                    break;
                }
                if let Ok(mut o) = sink.lock() {
                    o.extend_from_slice(&chunk[..n]);
                }
            }
        });
        Played {
            master: pair.master,
            child,
            keys,
            output,
            reader,
        }
    }

    fn shown(&self) -> String {
        String::from_utf8_lossy(&self.output.lock().expect("not poisoned")).into_owned()
    }

    /// Wait until the screen's bytes since `from` hold `text`, at most 60 s (a slow
    /// machine builds while it tests). ratatui moves the cursor between the words it
    /// draws: `text` is one word.
    fn wait_for(&self, text: &str, from: usize) {
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
        while !self.shown().get(from..).unwrap_or("").contains(text) {
            assert!(
                std::time::Instant::now() < deadline,
                "no `{text}`: {}",
                self.shown()
            );
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
    }

    fn press(&mut self, keys: &[u8]) {
        self.keys.write_all(keys).expect("keys");
        self.keys.flush().expect("sent");
    }

    /// Quit with `q`, wait for the exit and for the last of the screen, at most 60 s
    /// each: the exit status and everything drawn.
    fn quit(mut self) -> (portable_pty::ExitStatus, String) {
        self.press(b"q");
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
        let status = loop {
            if let Some(status) = self.child.try_wait().expect("a status") {
                break status;
            }
            assert!(
                std::time::Instant::now() < deadline,
                "play did not quit on `q`"
            );
            std::thread::sleep(std::time::Duration::from_millis(50));
        };
        // The reader ends when the terminal's other side is closed with the program.
        drop(self.master);
        while !self.reader.is_finished() && std::time::Instant::now() < deadline {
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
        let shown =
            String::from_utf8_lossy(&self.output.lock().expect("not poisoned")).into_owned();
        (status, shown)
    }
}

const RIGHT: &[u8] = b"\x1b[C";

#[test]
fn the_binary_is_played_in_a_pseudo_terminal_to_the_win_screen() {
    let mut played = Played::start("tests/cli/corridor.rlgrid", 80, 24);
    played.wait_for("quit", 0);
    played.press(&[RIGHT, RIGHT].concat());
    played.wait_for(":)", 0);
    let (status, shown) = played.quit();
    assert!(shown.contains("You") && shown.contains("win"), "{shown}");
    assert!(status.success(), "exit {status:?}: {shown}");
}

#[test]
fn a_key_pressed_while_the_terminal_is_too_small_does_not_move() {
    let mut played = Played::start("tests/cli/corridor.rlgrid", 40, 24);
    played.wait_for("larger", 0);
    played.press(RIGHT);
    // The key is read (and refused) before the window grows: resizing sooner would race
    // the program's read of it.
    played.wait_for("taken:", 0);
    let before = played.shown().len();
    played.master.resize(pty_size(80, 24)).expect("resized");
    played.wait_for("quit", before);
    played.press(RIGHT);
    let (status, shown) = played.quit();
    assert!(status.success(), "exit {status:?}: {shown}");
    // One move counted of the two: had the first, the second would have won.
    assert!(shown.contains("(right)"), "{shown}");
    assert!(!shown.contains(":)"), "{shown}");
}

/// `rlscript play ARGS` with stdout and stderr captured (so stdout is not a terminal).
fn play_piped(args: &[&str]) -> (Option<i32>, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_rlscript"))
        .arg("play")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("NO_COLOR", "1")
        .output()
        .expect("ran");
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (out.status.code(), text(&out.stdout), text(&out.stderr))
}

#[test]
fn play_refuses_a_stdout_that_is_not_a_terminal() {
    let (code, stdout, stderr) = play_piped(&["tests/cli/corridor.rlgrid"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert_eq!(stdout, "", "nothing is drawn into a pipe");
    insta::assert_snapshot!(stderr, @"error: `rlscript play` draws on a terminal, and stdout is not one; run it in a terminal, without a pipe or a redirection");
}

#[test]
fn play_against_a_learner_the_file_lacks_suggests_one() {
    let (code, _, stderr) = play_piped(&["tests/cli/tiny.rlgrid", "--against", "sarsaa"]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("did you mean `sarsa`?"), "{stderr}");
    insta::assert_snapshot!(stderr);
}

#[test]
fn the_cliff_sends_the_person_back_to_the_start_and_says_so() {
    let loaded = load("scenarios/cliff_walking.rlgrid");
    let mut game = PlayState::new(&loaded.scenario, &loaded.mdp, 0, false, Vec::new());
    let start = game.state;
    press(&mut game, &[Key::Up, Key::Right, Key::Down]);
    assert_eq!((game.state, game.steps), (start, 3));
    assert_eq!(game.ret, -102.0, "two steps of -1 and the cliff's -100");
    assert!(game.ending.is_none(), "the cliff does not end the episode");
    let shown = screen(&game, 80, 24);
    assert!(
        shown.contains("-100  (down, a cliff: back to start)"),
        "{shown}"
    );
}
