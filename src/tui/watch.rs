//! The model of `rlscript watch`: the recorded frames of a [`Watched`] run and where the
//! playback is. Keys and ticks go in ([`Model::key`], [`Model::tick`]); what to draw
//! comes out ([`Model::view`], drawn by [`super::watch_draw`]). No terminal, no clock:
//! the command line turns crossterm events into [`Key`]s and calls `tick` every
//! [`Model::interval`], and the tests script both.
//!
//! Playback: in each frame the agent walks the frame's greedy path one cell a tick; at
//! its end the next frame (K episodes later) is shown and the walk starts again. After
//! the last frame the agent stays where its walk ended. Space pauses and resumes, `n`
//! steps once (and pauses), `+` and `-` change the speed, `←` and `→` go to the
//! previous or next frame, `q` or Esc quits.

use std::time::Duration;

use crate::watch::{Frame, Watched};

/// What a person can ask of the view.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Key {
    /// Pause, or resume.
    Pause,
    /// Walk one step (pausing first).
    Step,
    Faster,
    Slower,
    NextFrame,
    PreviousFrame,
    Quit,
}

/// The speeds, in steps of the walk a second.
pub const SPEEDS: [u32; 7] = [1, 2, 4, 8, 16, 32, 64];
/// The speed at the start: 8 steps a second.
const START_SPEED: usize = 3;

/// The playback of a watched run.
#[derive(Debug, Clone)]
pub struct Model<'a> {
    watched: &'a Watched,
    frame: usize,
    /// Index into the frame's path cells: where the agent is.
    step: usize,
    paused: bool,
    speed: usize,
    quit: bool,
}

/// One screen's worth of the model.
#[derive(Debug, Clone, Copy)]
pub struct View<'a> {
    pub watched: &'a Watched,
    pub frame: &'a Frame,
    /// Which frame, from 0, of how many.
    pub frame_index: usize,
    pub frames: usize,
    /// The state the agent is in, and its step of the walk (0 at the start).
    pub agent: usize,
    pub step: usize,
    pub paused: bool,
    /// Steps a second.
    pub speed: u32,
    /// The last frame's walk has ended: training is over.
    pub finished: bool,
}

impl<'a> Model<'a> {
    /// The first frame (before training), the agent at the start, playing.
    #[must_use]
    pub fn new(watched: &'a Watched) -> Model<'a> {
        Model {
            watched,
            frame: 0,
            step: 0,
            paused: false,
            speed: START_SPEED,
            quit: false,
        }
    }

    /// Take a key.
    pub fn key(&mut self, key: Key) {
        match key {
            Key::Pause => self.paused = !self.paused,
            Key::Step => {
                self.paused = true;
                self.advance();
            }
            Key::Faster => self.speed = (self.speed + 1).min(SPEEDS.len() - 1),
            Key::Slower => self.speed = self.speed.saturating_sub(1),
            Key::NextFrame => self.go_to(self.frame + 1),
            Key::PreviousFrame => self.go_to(self.frame.saturating_sub(1)),
            Key::Quit => self.quit = true,
        }
    }

    /// One tick of the clock: a step of the walk unless paused.
    pub fn tick(&mut self) {
        if !self.paused {
            self.advance();
        }
    }

    /// The time between ticks at the current speed.
    #[must_use]
    pub fn interval(&self) -> Duration {
        Duration::from_millis(1000 / u64::from(SPEEDS[self.speed]))
    }

    /// The person asked to quit.
    #[must_use]
    pub fn quit(&self) -> bool {
        self.quit
    }

    #[must_use]
    pub fn view(&self) -> View<'a> {
        let frame = self.current();
        View {
            watched: self.watched,
            frame,
            frame_index: self.frame,
            frames: self.watched.frames.len(),
            agent: frame.path.cells.get(self.step).copied().unwrap_or(0),
            step: self.step,
            paused: self.paused,
            speed: SPEEDS[self.speed],
            finished: self.at_last_frame() && self.walk_over(),
        }
    }

    fn current(&self) -> &'a Frame {
        // `watch` always records the frame before training, so there is a first one; the
        // index stays below the count (`go_to`).
        &self.watched.frames[self.frame]
    }

    fn at_last_frame(&self) -> bool {
        self.frame + 1 >= self.watched.frames.len()
    }

    fn walk_over(&self) -> bool {
        self.step + 1 >= self.current().path.cells.len()
    }

    /// The next cell of the walk, or the next frame's start when the walk is over.
    fn advance(&mut self) {
        if !self.walk_over() {
            self.step += 1;
        } else if !self.at_last_frame() {
            self.go_to(self.frame + 1);
        }
    }

    fn go_to(&mut self, frame: usize) {
        self.frame = frame.min(self.watched.frames.len().saturating_sub(1));
        self.step = 0;
    }
}
