//! The file system under `--update`, `--curve-csv` and `--plot`, and the files `check` and
//! `test DIR` read: symlinks, planted links, hard links, read-only files, a file edited while
//! the binary runs, FIFOs, devices, name collisions and unreadable directories. Every test
//! works in a temporary directory of its own and runs the real binary with a time limit, so a
//! file that blocks fails the test instead of hanging it.
//!
//! - `update`: `test --update` (symlinks, planted links, hard links, 0444, edits during the run);
//! - `outputs`: `run --curve-csv` and `--plot` (devices, FIFOs, stdout, the scenario, collisions);
//! - `inputs`: `check` and `test DIR` (FIFOs, devices, unreadable directories).

#![cfg(unix)]

mod inputs;
mod outputs;
mod update;

use std::fs;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use insta_cmd::get_cargo_bin;

/// A scenario whose one snapshot `--update` fills in.
pub(super) const EMPTY_SNAPSHOT: &str = "\
grid {
  S.G
}
tiles {
  S start
  . floor
  G goal reward 1
}
actions up right down left
dynamics deterministic
discount 0.9
learner q {
  algorithm q-learning
  exploration epsilon-greedy 0.3
  step size 0.5
  episodes 40
  seed 1
}
expect q policy snapshot {
}
";

/// What `--update` writes into `EMPTY_SNAPSHOT`.
pub(super) const FILLED: &str = "expect q policy snapshot {\n  > > G\n}\n";

const TINY: &str = "tests/cli/tiny.rlgrid";

/// The outcome of one run of the binary.
pub(super) struct Outcome {
    pub(super) code: Option<i32>,
    pub(super) stdout: String,
    pub(super) stderr: String,
}

pub(super) fn rlscript(dir: &Path) -> Command {
    let mut cmd = Command::new(get_cargo_bin("rlscript"));
    cmd.current_dir(dir)
        .env_remove("CI")
        .env_remove("NO_COLOR")
        .args(["--color", "never"]);
    cmd
}

/// Spawn with stdout and stderr in files (a pipe could fill up and block the binary).
pub(super) fn spawn(cmd: &mut Command, dir: &Path) -> Child {
    let out = fs::File::create(dir.join(".stdout")).unwrap();
    let err = fs::File::create(dir.join(".stderr")).unwrap();
    cmd.stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        .spawn()
        .expect("the binary runs")
}

/// Wait for the binary, killing it (and failing) when it takes more than a minute.
pub(super) fn finish(mut child: Child, dir: &Path) -> Outcome {
    let deadline = Instant::now() + Duration::from_secs(60);
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("the binary was still running after a minute");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let read = |name| fs::read_to_string(dir.join(name)).unwrap();
    let outcome = Outcome {
        code: status.code(),
        stdout: read(".stdout"),
        stderr: read(".stderr"),
    };
    fs::remove_file(dir.join(".stdout")).unwrap();
    fs::remove_file(dir.join(".stderr")).unwrap();
    outcome
}

pub(super) fn run_in(dir: &Path, args: &[&str]) -> Outcome {
    let child = spawn(rlscript(dir).args(args), dir);
    finish(child, dir)
}

/// A fresh directory of its own, readable by everyone (one test runs the binary as `nobody`).
pub(super) fn scratch() -> tempfile::TempDir {
    let dir = tempfile::Builder::new()
        .prefix("rlscript-files-")
        .tempdir_in(env!("CARGO_TARGET_TMPDIR"))
        .unwrap();
    fs::set_permissions(dir.path(), fs::Permissions::from_mode(0o755)).unwrap();
    dir
}

pub(super) fn tiny() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(TINY)
}

/// The names in `dir`, sorted.
pub(super) fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

pub(super) fn mkfifo(path: &Path) {
    let status = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(status.success(), "mkfifo {}", path.display());
}
