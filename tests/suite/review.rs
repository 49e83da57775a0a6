//! `rlscript test --review` as a person at a terminal uses it: the real binary in a
//! pseudo-terminal, its screens read and keys typed; and its refusals without a terminal
//! and under `CI`.

use std::io::{Read, Write};
use std::path::Path;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use portable_pty::{CommandBuilder, PtySize, native_pty_system};

use crate::test_command::{rlscript, run, scratch, text};

/// Two optimal-policy snapshots of a corridor: one drawn wrong, one empty.
const SCENARIO: &str = "scenario \"corridor\"
grid {
  S..G
}
tiles {
  S start
  . floor
  G goal reward 1
}
actions up right down left
dynamics deterministic
discount 0.9

expect optimal policy snapshot {
  > < > G
}
expect optimal success probability == 1
expect optimal policy snapshot {
}
";

/// The first snapshot as `--update` writes it.
const FIXED: &str = "expect optimal policy snapshot {
  > > > G
}";

/// How long any one screen may take: a debug build trains and draws well within it.
const PATIENCE: Duration = Duration::from_secs(120);

/// The binary in a pseudo-terminal: what it has drawn so far, and a way to type.
struct Terminal {
    output: mpsc::Receiver<Vec<u8>>,
    seen: String,
    keys: Box<dyn Write + Send>,
    child: Box<dyn portable_pty::Child + Send + Sync>,
    /// Kept open while the child's output is read.
    _master: Box<dyn portable_pty::MasterPty + Send>,
}

impl Terminal {
    /// Start the binary with `args` in `dir`, with `CI` set to `ci` or unset.
    fn start(dir: &Path, args: &[&str], ci: Option<&str>) -> Terminal {
        let pty = native_pty_system()
            .openpty(PtySize {
                rows: 50,
                cols: 120,
                pixel_width: 0,
                pixel_height: 0,
            })
            .expect("a pseudo-terminal");
        let mut cmd = CommandBuilder::new(insta_cmd::get_cargo_bin("rlscript"));
        cmd.args(args);
        cmd.cwd(dir);
        match ci {
            Some(value) => cmd.env("CI", value),
            None => cmd.env_remove("CI"),
        }
        cmd.env_remove("NO_COLOR");
        let child = pty.slave.spawn_command(cmd).expect("the binary starts");
        drop(pty.slave);
        let mut reader = pty.master.try_clone_reader().expect("reader");
        let keys = pty.master.take_writer().expect("writer");
        let (send, output) = mpsc::channel();
        std::thread::spawn(move || {
            let mut buf = [0; 4096];
            while let Ok(n) = reader.read(&mut buf) {
                if n == 0 || send.send(buf[..n].to_vec()).is_err() {
                    break;
                }
            }
        });
        Terminal {
            output,
            seen: String::new(),
            keys,
            child,
            _master: pty.master,
        }
    }

    /// Wait until the output holds `text` (after what earlier waits consumed).
    fn wait_for(&mut self, text: &str) {
        let deadline = Instant::now() + PATIENCE;
        while !self.seen.contains(text) {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.output.recv_timeout(left) {
                Ok(bytes) => self.seen.push_str(&String::from_utf8_lossy(&bytes)),
                Err(_) => {
                    let _ = self.child.kill();
                    panic!(
                        "no `{text}` within {PATIENCE:?}; the terminal shows:\n{}",
                        self.seen
                    );
                }
            }
        }
        let at = self.seen.find(text).expect("just seen") + text.len();
        self.seen.drain(..at);
    }

    fn type_key(&mut self, key: char) {
        // The binary puts the terminal in raw mode once the screen is drawn.
        std::thread::sleep(Duration::from_millis(300));
        write!(self.keys, "{key}").expect("a key typed");
        self.keys.flush().expect("flushed");
    }

    /// The exit code, waiting at most [`PATIENCE`].
    fn exit_code(&mut self) -> u32 {
        let deadline = Instant::now() + PATIENCE;
        loop {
            if let Some(status) = self.child.try_wait().expect("status") {
                return status.exit_code();
            }
            if Instant::now() > deadline {
                let _ = self.child.kill();
                panic!("the binary did not end; the terminal shows:\n{}", self.seen);
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

fn scenario_in(name: &str) -> std::path::PathBuf {
    let dir = scratch(name);
    std::fs::write(dir.join("corridor.rlgrid"), SCENARIO).expect("written");
    dir
}

const REVIEW: &[&str] = &[
    "--color",
    "never",
    "test",
    "--review",
    "--quiet",
    "corridor.rlgrid",
];

#[test]
fn review_accepts_one_snapshot_and_rejects_the_other() {
    let dir = scenario_in("review-accept");
    let mut term = Terminal::start(&dir, REVIEW, None);
    term.wait_for("snapshot 1 of 2: corridor.rlgrid:14: expect optimal policy snapshot");
    term.wait_for("old | new: 1 cell marked `*` change");
    term.wait_for(">  <* >  G  | >  >* >  G");
    term.wait_for("q quit");
    term.type_key('a');
    term.wait_for("snapshot 2 of 2: corridor.rlgrid:18: expect optimal policy snapshot");
    term.wait_for("the snapshot is empty; new:");
    term.wait_for("q quit");
    term.type_key('r');
    term.wait_for("review: 1 accepted, 1 rejected, 0 skipped");
    term.wait_for("updated corridor.rlgrid:14: expect optimal policy snapshot");
    // The rejected empty snapshot still fails.
    term.wait_for("2 passed, 1 failed");
    assert_eq!(term.exit_code(), 1);
    let after = std::fs::read_to_string(dir.join("corridor.rlgrid")).expect("read");
    assert_eq!(
        after,
        SCENARIO.replace("expect optimal policy snapshot {\n  > < > G\n}", FIXED)
    );
}

#[test]
fn quitting_writes_nothing_that_was_not_accepted() {
    let dir = scenario_in("review-quit");
    let mut term = Terminal::start(&dir, REVIEW, None);
    term.wait_for("q quit");
    term.type_key('s');
    term.wait_for("snapshot 2 of 2");
    term.type_key('q');
    term.wait_for("review: 0 accepted, 0 rejected, 2 skipped");
    assert_eq!(term.exit_code(), 1);
    let after = std::fs::read_to_string(dir.join("corridor.rlgrid")).expect("read");
    assert_eq!(after, SCENARIO);
}

#[test]
fn ctrl_c_stops_the_review_and_writes_nothing_even_if_accepted() {
    let dir = scenario_in("review-ctrl-c");
    let mut term = Terminal::start(&dir, REVIEW, None);
    term.wait_for("q quit");
    term.type_key('a');
    term.wait_for("snapshot 2 of 2");
    term.type_key('\u{3}');
    assert_ne!(term.exit_code(), 0);
    let after = std::fs::read_to_string(dir.join("corridor.rlgrid")).expect("read");
    assert_eq!(after, SCENARIO);
}

#[test]
fn an_edit_made_during_the_review_is_never_overwritten() {
    let dir = scenario_in("review-edited");
    let mut term = Terminal::start(&dir, REVIEW, None);
    term.wait_for("q quit");
    let edited = SCENARIO.replace("corridor", "my corridor");
    std::fs::write(dir.join("corridor.rlgrid"), &edited).expect("edited");
    term.type_key('A');
    term.wait_for("rlgrid::file::changed");
    assert_eq!(term.exit_code(), 1);
    let after = std::fs::read_to_string(dir.join("corridor.rlgrid")).expect("read");
    assert_eq!(after, edited);
}

#[test]
fn review_without_a_terminal_is_refused() {
    let dir = scenario_in("review-no-terminal");
    let out = run(rlscript()
        .current_dir(&dir)
        .args(["test", "--review", "corridor.rlgrid"])
        .stdin(std::process::Stdio::null()));
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        text(&out.stderr),
        "error: `--review` needs a terminal on stdin and stderr to ask about each snapshot; \
         run it in a terminal, or use `--update` to accept every snapshot\n"
    );
    assert!(out.stdout.is_empty());
}

#[test]
fn review_is_refused_in_ci_even_on_a_terminal() {
    let dir = scenario_in("review-ci");
    let mut term = Terminal::start(&dir, REVIEW, Some("true"));
    term.wait_for(
        "error: `--review` is refused because `CI` is set: snapshots are never written in CI",
    );
    assert_eq!(term.exit_code(), 2);
    let after = std::fs::read_to_string(dir.join("corridor.rlgrid")).expect("read");
    assert_eq!(after, SCENARIO);
}

#[test]
fn review_with_nothing_to_review_says_so_and_passes() {
    let dir = scratch("review-nothing");
    let fixed = SCENARIO
        .replace("expect optimal policy snapshot {\n  > < > G\n}", FIXED)
        .replace("expect optimal policy snapshot {\n}\n", "");
    std::fs::write(dir.join("corridor.rlgrid"), &fixed).expect("written");
    let mut term = Terminal::start(&dir, REVIEW, None);
    term.wait_for("review: no snapshot to review");
    term.wait_for("2 passed, 0 failed");
    assert_eq!(term.exit_code(), 0);
    let after = std::fs::read_to_string(dir.join("corridor.rlgrid")).expect("read");
    assert_eq!(after, fixed);
}
