//! `rlscript play FILE [--mystery] [--against LEARNER]...`: the person is the agent, in a
//! full-screen terminal view (`tui::play`, `tui::play_view`). This file only loads, solves
//! and trains what the view compares with, then reads crossterm's key events and hands
//! them to the model until it quits; the terminal is restored however the view ends
//! (`tui::terminal`). Refused when stdout is not a terminal.

use std::path::PathBuf;

use crossterm::event::{self, Event, KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use super::context::{Ctx, show_bar};
use super::error::CliError;
use crate::learn::Parallelism;
use crate::overrides::{self, Overrides};
use crate::report::SolveOptions;
use crate::tui::play::{Key, PlayState, Rival};
use crate::tui::play_view;
use crate::tui::terminal::{OpenError, Screen};
use crate::{Loaded, ast::Span};

/// The arguments of `rlscript play`.
#[derive(Debug, clap::Args)]
pub struct PlayArgs {
    pub file: PathBuf,
    /// The lecture's Mystery Game: keys 1..N in a shuffled order, the tiles and rewards
    /// hidden until visited.
    #[arg(long)]
    pub mystery: bool,
    /// Also compare the return with this learner's (trained as `run` trains it). Repeatable.
    #[arg(long = "against", value_name = "LEARNER")]
    pub against: Vec<String>,
    /// The seed of the starts, slips and winds (and of the mystery keys); by default the
    /// first learner's seed, 0 without learners.
    #[arg(long)]
    pub seed: Option<u64>,
    /// No progress bar while the `--against` learners train.
    #[arg(long, short)]
    pub quiet: bool,
}

pub(crate) fn play(ctx: &Ctx, args: &PlayArgs) -> Result<(), CliError> {
    let loaded = ctx.load(&args.file)?;
    check_names(&loaded, &args.against)?;
    if !std::io::IsTerminal::is_terminal(&std::io::stdout()) {
        return Err(not_a_terminal());
    }
    let seed = args
        .seed
        .or_else(|| loaded.scenario.learners.first().map(|l| l.seed))
        .unwrap_or(0);
    let rivals = rivals(ctx, loaded.clone(), &args.against, args.quiet)?;
    let mut game = PlayState::new(&loaded.scenario, &loaded.mdp, seed, args.mystery, rivals);
    let mut screen = Screen::open().map_err(|e| match e {
        OpenError::NotATerminal => not_a_terminal(),
        OpenError::Io(e) => terminal_failed(&e),
    })?;
    play_loop(&mut screen, &mut game).map_err(|e| terminal_failed(&e))
}

/// Draw, read a key, hand it on, until the game quits. While the terminal is too small
/// for the grid only quitting is passed on: a move would not be seen. A key is judged by
/// the screen that was drawn when it came, not by the size the terminal has by the time it
/// is read, and the too-small screen says that it was not taken.
fn play_loop(screen: &mut Screen, game: &mut PlayState) -> std::io::Result<()> {
    let (width, height) = play_view::needed(game);
    let fits = |area: ratatui::layout::Size| area.width >= width && area.height >= height;
    loop {
        if fits(screen.terminal().size()?) && game.note == Some(play_view::KEY_NOT_TAKEN) {
            game.note = None;
        }
        let drawn = screen
            .terminal()
            .draw(|frame| play_view::draw(frame, game))?
            .area;
        if game.quit {
            return Ok(());
        }
        let fitted = fits(drawn.as_size());
        if let Event::Key(key) = event::read()? {
            match key_of(key) {
                Some(key) if fitted || key == Key::Char('q') => game.press(key),
                Some(_) => game.note = Some(play_view::KEY_NOT_TAKEN),
                None => {}
            }
        }
    }
}

/// The model's key for a key press (releases and repeats of other platforms aside);
/// Esc and Ctrl-C quit like `q`, since raw mode turns Ctrl-C into a key.
fn key_of(key: KeyEvent) -> Option<Key> {
    if key.kind != KeyEventKind::Press {
        return None;
    }
    match key.code {
        KeyCode::Char('c') if key.modifiers.contains(KeyModifiers::CONTROL) => Some(Key::Char('q')),
        KeyCode::Esc => Some(Key::Char('q')),
        KeyCode::Up => Some(Key::Up),
        KeyCode::Down => Some(Key::Down),
        KeyCode::Left => Some(Key::Left),
        KeyCode::Right => Some(Key::Right),
        KeyCode::Char(c) => Some(Key::Char(c)),
        _ => None,
    }
}

/// Every `--against` name is a learner of the file (diagnostics as `--learner`'s).
fn check_names(loaded: &Loaded, against: &[String]) -> Result<(), CliError> {
    let names: Vec<&str> = loaded
        .scenario
        .learners
        .iter()
        .map(|l| l.name.as_str())
        .collect();
    let unknown: Vec<_> = against
        .iter()
        .filter(|n| !names.contains(&n.as_str()))
        .map(|n| overrides::unknown_learner("--against", n, Span::new(0, n.len()), &names))
        .collect();
    if unknown.is_empty() {
        Ok(())
    } else {
        Err(CliError::Overrides(unknown))
    }
}

/// The optimum (value iteration's greedy policy), then each `--against` learner with
/// every run's greedy policy, trained as `rlscript run` trains it.
fn rivals(
    ctx: &Ctx,
    loaded: Loaded,
    against: &[String],
    quiet: bool,
) -> Result<Vec<Rival>, CliError> {
    let optimum = loaded
        .solve(&SolveOptions::default())
        .map_err(CliError::Solve)?;
    ctx.print_run_warnings(&loaded, &optimum.warnings);
    let mut rivals = vec![Rival {
        name: "optimum".to_string(),
        policies: vec![optimum.solution.policy],
    }];
    if against.is_empty() {
        return Ok(rivals);
    }
    let wanted = Overrides {
        learners: against.to_vec(),
        ..Overrides::default()
    };
    let applied = overrides::apply(loaded, &wanted, ctx.limits).map_err(CliError::Overrides)?;
    let l = &applied.loaded;
    let training = crate::render::progress::train(show_bar(quiet), l, Parallelism::Auto);
    ctx.print_run_warnings(l, &training.warnings);
    // In the order named, not the file's; a name given twice once.
    for (i, name) in against.iter().enumerate() {
        let report = training.learners.iter().find(|r| &r.name == name);
        if let Some(report) = report.filter(|_| !against[..i].contains(name)) {
            rivals.push(Rival {
                name: name.clone(),
                policies: report
                    .result
                    .runs
                    .iter()
                    .map(|r| r.policy.clone())
                    .collect(),
            });
        }
    }
    Ok(rivals)
}

fn not_a_terminal() -> CliError {
    CliError::Stopped(
        "`rlscript play` draws on a terminal, and stdout is not one; run it in a terminal, without a pipe or a redirection"
            .to_string(),
    )
}

fn terminal_failed(e: &std::io::Error) -> CliError {
    CliError::Stopped(format!("the terminal failed: {e}"))
}
