//! `rlscript test --watch DIR` as a teacher uses it: started as a child process, a scenario
//! edited under it, and only what changed printed. Every wait is bounded, so a watcher that
//! never reports fails the test instead of hanging it.

use std::io::{BufRead, BufReader};
use std::process::{Child, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use crate::test_command::{rlscript, scratch};

const SCENARIO: &str = "scenario \"corridor\"
grid {
  S..G
}
tiles {
  S start
  . floor
  G goal reward 1
}
discount 0.9

expect optimal path length == 3
expect optimal success probability == 1
";

const PATIENCE: Duration = Duration::from_secs(120);

/// The child's lines, stdout and stderr, as they come.
struct Watching {
    child: Child,
    lines: mpsc::Receiver<String>,
}

impl Drop for Watching {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Watching {
    /// The lines up to and including the first that `done` accepts. stdout and stderr are
    /// read apart, so the order of lines of the two is not the child's.
    fn until(&self, done: impl Fn(&str) -> bool) -> Vec<String> {
        let deadline = Instant::now() + PATIENCE;
        let mut seen = Vec::new();
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(line) => {
                    let last = done(&line);
                    seen.push(line);
                    if last {
                        return seen;
                    }
                }
                Err(e) => panic!("{e:?} after {seen:#?}"),
            }
        }
    }
}

fn start(dir: &std::path::Path) -> Watching {
    let mut child = rlscript()
        .current_dir(dir)
        .args(["test", "--watch", "."])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let (send, lines) = mpsc::channel();
    let out = child.stdout.take().expect("stdout");
    let errs = child.stderr.take().expect("stderr");
    for (stream, tag) in [
        (Box::new(out) as Box<dyn std::io::Read + Send>, "out"),
        (Box::new(errs), "err"),
    ] {
        let send = send.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(stream).lines().map_while(Result::ok) {
                if send.send(format!("{tag}: {line}")).is_err() {
                    break;
                }
            }
        });
    }
    Watching { child, lines }
}

/// Save as editors do: a new file renamed over the old, so no run reads half a file.
fn save(dir: &std::path::Path, text: &str) {
    let temporary = dir.join("corridor.rlgrid.saving");
    std::fs::write(&temporary, text).expect("written");
    std::fs::rename(&temporary, dir.join("corridor.rlgrid")).expect("renamed");
}

#[test]
fn a_save_reruns_the_file_and_prints_only_what_changed() {
    let dir = scratch("watch");
    save(&dir, SCENARIO);
    let watching = start(&dir);
    let mut first = watching.until(|l| l == "out: 2 passed, 0 failed");
    // Only once it watches may the file change.
    let watching_line = "err: watching for changes (Ctrl-C to stop)";
    if !first.iter().any(|l| l == watching_line) {
        first.extend(watching.until(|l| l == watching_line));
    }
    let stdout: Vec<&String> = first.iter().filter(|l| l.starts_with("out: ")).collect();
    assert_eq!(
        stdout,
        [
            "out: PASS corridor.rlgrid:12: expect optimal path length == 3",
            "out: PASS corridor.rlgrid:13: expect optimal success probability == 1",
            "out: 2 passed, 0 failed",
        ]
    );
    assert_eq!(first.len(), 4, "nothing else is printed: {first:#?}");
    // The teacher breaks one claim and adds a line above both: only the broken one is news.
    let edited = SCENARIO.replace(
        "expect optimal path length == 3\n",
        "# the shortest way\nexpect optimal path length == 4\n",
    );
    save(&dir, &edited);
    let rerun = watching.until(|l| l.starts_with("out: ") && l.contains("passed"));
    let stdout: Vec<&String> = rerun.iter().filter(|l| l.starts_with("out: ")).collect();
    assert_eq!(
        stdout,
        [
            "out: FAIL corridor.rlgrid:13: expect optimal path length == 4",
            "out: 1 passed, 1 failed",
        ]
    );
    // Its explanation goes to stderr with it (whose lines may come after stdout's).
    let explained = |l: &str| l.starts_with("err: ") && l.contains("the greedy path is `>>>`");
    if !rerun.iter().any(|l| explained(l)) {
        watching.until(explained);
    }
    // A comment above the failure moves it, and changes nothing else: only the totals.
    let moved = edited.replace(
        "# the shortest way\n",
        "# the shortest way\n# is three moves\n",
    );
    save(&dir, &moved);
    let again = watching.until(|l| l.starts_with("out: ") && l.contains("passed"));
    let stdout: Vec<&String> = again.iter().filter(|l| l.starts_with("out: ")).collect();
    assert_eq!(stdout, ["out: 1 passed, 1 failed"], "{again:#?}");
    // Fixed again: the fix is the only line.
    save(&dir, SCENARIO);
    let fixed = watching.until(|l| l.starts_with("out: ") && l.contains("passed"));
    let stdout: Vec<&String> = fixed.iter().filter(|l| l.starts_with("out: ")).collect();
    assert_eq!(
        stdout,
        [
            "out: PASS corridor.rlgrid:12: expect optimal path length == 3",
            "out: 2 passed, 0 failed",
        ]
    );
}

#[test]
fn a_path_that_does_not_exist_cannot_be_watched() {
    let dir = scratch("watch-missing");
    let out = crate::test_command::run(rlscript().current_dir(&dir).args([
        "test",
        "--watch",
        "no_such.rlgrid",
    ]));
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        crate::test_command::text(&out.stderr),
        "error: cannot watch `no_such.rlgrid`: no such file or directory\n"
    );
}
