//! `rlscript watch FILE [--learner L] [--every K] [--plot DIR]`: train one learner's first
//! run once, recording a frame every K episodes ([`crate::watch`]), then play the frames
//! back in the terminal ([`crate::tui::watch`]) and, with `--plot DIR`, write the animated
//! path and the value map ([`crate::plot::write_watch`]).
//!
//! Stdout must be a terminal, unless only `--plot DIR` is asked for: then the pictures are
//! written and nothing is drawn. Both are checked before training, as is `--every`.

use std::io::IsTerminal as _;
use std::path::PathBuf;
use std::time::Instant;

use crossterm::event::{self, Event, KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

use super::context::Ctx;
use super::error::CliError;
use crate::Loaded;
use crate::ast::Span;
use crate::diagnostic::{Diagnostic, Diagnostics};
use crate::overrides::{self, Overrides};
use crate::tui::terminal::Screen;
use crate::tui::watch::{Key, Model};
use crate::tui::watch_draw::draw;
use crate::watch::{self, MAX_FRAMES, Watched};

/// The arguments of `rlscript watch`.
#[derive(Debug, clap::Args)]
pub struct WatchArgs {
    pub file: PathBuf,
    /// The learner to watch (default: the file's first).
    #[arg(long, value_name = "NAME")]
    pub learner: Option<String>,
    /// Show a frame every K episodes (default: about 50 frames over the training).
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u64).range(1..))]
    pub every: Option<u64>,
    /// Also write the animated greedy path and the value map, as SVG, into DIR; without
    /// a terminal, only write them.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    /// Use this seed instead of the learner's.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Train for this many episodes instead of the learner's.
    #[arg(long)]
    pub episodes: Option<u64>,
}

pub(crate) fn watch(ctx: &Ctx, args: &WatchArgs) -> Result<(), CliError> {
    let loaded = ctx.load(&args.file)?;
    let first = loaded.scenario.learners.first().map(|l| l.name.clone());
    let Some(name) = args.learner.clone().or(first) else {
        return Err(CliError::Overrides(vec![no_learner(&loaded)]));
    };
    let wanted = Overrides {
        seed: args.seed,
        episodes: args.episodes,
        learners: vec![name],
        ..Overrides::default()
    };
    let applied = overrides::apply(loaded, &wanted, ctx.limits).map_err(CliError::Overrides)?;
    let l = &applied.loaded;
    // `--learner` kept exactly the one learner it names.
    let learner = &l.scenario.learners[0];
    let every = args
        .every
        .unwrap_or_else(|| watch::default_every(learner.max_episodes));
    check_frames(l, learner.max_episodes, every, ctx.limits.max_memory)?;
    let terminal = std::io::stdout().is_terminal();
    if !terminal && args.plot.is_none() {
        return Err(CliError::Overrides(vec![not_a_terminal()]));
    }
    if let Some(dir) = &args.plot {
        crate::plot::prepare_watch(dir, &learner.name, &args.file)?;
    }
    let watched = watch::watch(l, learner, every);
    if let Some(dir) = &args.plot {
        for p in crate::plot::write_watch(dir, l, &watched)? {
            super::output::errln(&format!("wrote {}", p.display()));
        }
    }
    if terminal {
        play(l, &watched).map_err(|e| CliError::Stopped(format!("cannot draw: {e}")))?;
    }
    Ok(())
}

/// Refuse an `--every` that gives more than [`MAX_FRAMES`] frames, or frames whose tables
/// do not fit in the memory limit.
fn check_frames(l: &Loaded, episodes: u64, every: u64, max_memory: u64) -> Result<(), CliError> {
    let frames = watch::frame_count(episodes, every);
    if frames <= MAX_FRAMES && watch::frames_fit(&l.mdp, frames, max_memory) {
        return Ok(());
    }
    let fewest = (1..=MAX_FRAMES)
        .rev()
        .find(|&n| watch::frames_fit(&l.mdp, n, max_memory))
        .unwrap_or(1);
    let least = episodes.div_ceil(fewest).max(every + 1);
    let arg = format!("--every {every}");
    let d = Diagnostic::error(
        "rlgrid::cli::too_many_frames",
        format!("`--every {every}` records {frames} frames of {episodes} episodes"),
        Span::new(0, arg.len()),
    )
    .with_label("too many frames")
    .with_help(format!(
        "at most {fewest} frames fit; use `--every {least}` or more."
    ));
    Err(CliError::Overrides(vec![Diagnostics {
        file_name: String::from("--every"),
        source: arg,
        items: vec![d],
    }]))
}

/// Shown at the end of the file, where a `learner` block could go.
fn no_learner(loaded: &Loaded) -> Diagnostics {
    let source = loaded.warnings.source.clone();
    let end = source.trim_end().len();
    let d = Diagnostic::error(
        "rlgrid::check::unknown_learner",
        "the file declares no learner to watch",
        Span::new(end, end),
    )
    .with_label("no `learner` block up to here")
    .with_help("add a `learner` block to the file.");
    Diagnostics {
        file_name: loaded.warnings.file_name.clone(),
        source,
        items: vec![d],
    }
}

fn not_a_terminal() -> Diagnostics {
    let command = String::from("rlscript watch");
    let d = Diagnostic::error(
        "rlgrid::cli::not_a_terminal",
        "`rlscript watch` draws on a terminal, and stdout is not one",
        Span::new(0, command.len()),
    )
    .with_label("needs a terminal")
    .with_help("run it in a terminal, or give `--plot DIR` to only write the pictures.");
    Diagnostics {
        file_name: String::from("command line"),
        source: command,
        items: vec![d],
    }
}

/// The playback loop: draw, wait for a key until the next tick, tick.
fn play(l: &Loaded, watched: &Watched) -> std::io::Result<()> {
    let mut screen = Screen::open().map_err(std::io::Error::other)?;
    let mut model = Model::new(watched);
    let mut next_tick = Instant::now() + model.interval();
    while !model.quit() {
        screen
            .terminal()
            .draw(|frame| draw(frame, l, &model.view()))?;
        let wait = next_tick.saturating_duration_since(Instant::now());
        if event::poll(wait)? {
            if let Event::Key(key) = event::read()? {
                if let Some(key) = key_of(key) {
                    model.key(key);
                    if matches!(key, Key::Faster | Key::Slower) {
                        next_tick = Instant::now() + model.interval();
                    }
                }
            }
        }
        if Instant::now() >= next_tick {
            model.tick();
            next_tick = Instant::now() + model.interval();
        }
    }
    Ok(())
}

/// The model's key for a key press (releases and repeats of terminals that report them
/// are ignored).
fn key_of(key: KeyEvent) -> Option<Key> {
    if key.kind != KeyEventKind::Press {
        return None;
    }
    match key.code {
        KeyCode::Char('c') if key.modifiers.contains(KeyModifiers::CONTROL) => Some(Key::Quit),
        KeyCode::Char(' ') => Some(Key::Pause),
        KeyCode::Char('n') => Some(Key::Step),
        KeyCode::Char('+' | '=') => Some(Key::Faster),
        KeyCode::Char('-') => Some(Key::Slower),
        KeyCode::Right => Some(Key::NextFrame),
        KeyCode::Left => Some(Key::PreviousFrame),
        KeyCode::Char('q') | KeyCode::Esc => Some(Key::Quit),
        _ => None,
    }
}
