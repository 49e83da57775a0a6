//! The file system under `--update`, `--curve-csv` and `--plot`, and the files `check` and
//! `test DIR` read: symlinks, planted links, hard links, read-only files, a file edited while
//! the binary runs, FIFOs, devices, name collisions and unreadable directories. Every test
//! works in a temporary directory of its own and runs the real binary with a time limit, so a
//! file that blocks fails the test instead of hanging it.

#![cfg(unix)]

use std::fs;
use std::io::Write;
use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use insta_cmd::get_cargo_bin;

/// A scenario whose one snapshot `--update` fills in.
const EMPTY_SNAPSHOT: &str = "\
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
const FILLED: &str = "expect q policy snapshot {\n  > > G\n}\n";

const TINY: &str = "tests/cli/tiny.rlgrid";

/// The outcome of one run of the binary.
struct Outcome {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

fn rlscript(dir: &Path) -> Command {
    let mut cmd = Command::new(get_cargo_bin("rlscript"));
    cmd.current_dir(dir)
        .env_remove("CI")
        .env_remove("NO_COLOR")
        .args(["--color", "never"]);
    cmd
}

/// Spawn with stdout and stderr in files (a pipe could fill up and block the binary).
fn spawn(cmd: &mut Command, dir: &Path) -> Child {
    let out = fs::File::create(dir.join(".stdout")).unwrap();
    let err = fs::File::create(dir.join(".stderr")).unwrap();
    cmd.stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        .spawn()
        .expect("the binary runs")
}

/// Wait for the binary, killing it (and failing) when it takes more than a minute.
fn finish(mut child: Child, dir: &Path) -> Outcome {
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

fn run_in(dir: &Path, args: &[&str]) -> Outcome {
    let child = spawn(rlscript(dir).args(args), dir);
    finish(child, dir)
}

/// A fresh directory of its own, readable by everyone (one test runs the binary as `nobody`).
fn scratch() -> tempfile::TempDir {
    let dir = tempfile::Builder::new()
        .prefix("rlscript-files-")
        .tempdir_in(env!("CARGO_TARGET_TMPDIR"))
        .unwrap();
    fs::set_permissions(dir.path(), fs::Permissions::from_mode(0o755)).unwrap();
    dir
}

fn tiny() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(TINY)
}

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn mkfifo(path: &Path) {
    let status = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(status.success(), "mkfifo {}", path.display());
}

#[test]
fn update_through_a_symlink_updates_the_target_and_keeps_the_link_owner_and_mode() {
    let tmp = scratch();
    let dir = tmp.path();
    fs::create_dir(dir.join("real")).unwrap();
    let real = dir.join("real/s.rlgrid");
    fs::write(&real, EMPTY_SNAPSHOT).unwrap();
    fs::set_permissions(&real, fs::Permissions::from_mode(0o640)).unwrap();
    // Giving the file away needs root; where it works, the update must keep the owner.
    let given = std::os::unix::fs::chown(&real, Some(1234), Some(5678)).is_ok();
    std::os::unix::fs::symlink("real/s.rlgrid", dir.join("link.rlgrid")).unwrap();

    let out = run_in(dir, &["test", "--update", "link.rlgrid"]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    assert!(
        out.stdout.contains("updated link.rlgrid:19"),
        "{}",
        out.stdout
    );
    let link = fs::symlink_metadata(dir.join("link.rlgrid")).unwrap();
    assert!(link.file_type().is_symlink());
    assert_eq!(
        fs::read_link(dir.join("link.rlgrid")).unwrap(),
        Path::new("real/s.rlgrid")
    );
    let content = fs::read_to_string(&real).unwrap();
    assert!(content.ends_with(FILLED), "{content}");
    let meta = fs::metadata(&real).unwrap();
    assert_eq!(meta.mode() & 0o7777, 0o640);
    if given {
        assert_eq!((meta.uid(), meta.gid()), (1234, 5678));
    }
    assert_eq!(
        names(&dir.join("real")),
        ["s.rlgrid"],
        "no temporary file is left"
    );
}

/// The PIDs the next processes are likely to get: the last one given out, and after it.
#[cfg(target_os = "linux")]
fn next_pids() -> std::ops::Range<u32> {
    let last: u32 = fs::read_to_string("/proc/sys/kernel/ns_last_pid")
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .or_else(|| {
            // `/proc/loadavg` ends with the last PID given out.
            let loadavg = fs::read_to_string("/proc/loadavg").ok()?;
            loadavg.split_whitespace().last()?.parse().ok()
        })
        .expect("the last PID");
    last + 1..last + 2001
}

#[cfg(target_os = "linux")]
#[test]
fn a_link_planted_at_the_old_predictable_temporary_name_is_not_followed() {
    let tmp = scratch();
    let dir = tmp.path();
    let scenario = dir.join("s.rlgrid");
    fs::write(&scenario, EMPTY_SNAPSHOT).unwrap();
    let victim = dir.join("victim.txt");
    fs::write(&victim, "precious\n").unwrap();
    // The names the writer used to take: `.NAME.PID.rlscript-update`, for the next PIDs.
    for pid in next_pids() {
        let planted = dir.join(format!(".s.rlgrid.{pid}.rlscript-update"));
        std::os::unix::fs::symlink(&victim, planted).unwrap();
    }
    let out = run_in(dir, &["test", "--update", "s.rlgrid"]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    assert_eq!(fs::read_to_string(&victim).unwrap(), "precious\n");
    let meta = fs::symlink_metadata(&scenario).unwrap();
    assert!(meta.file_type().is_file(), "the scenario is still a file");
    assert!(fs::read_to_string(&scenario).unwrap().ends_with(FILLED));
    let left = names(dir).len();
    assert_eq!(
        left,
        2 + 2000,
        "only the planted links and the two files are there"
    );
}

#[test]
fn update_of_a_file_with_a_long_name_uses_a_temporary_name_that_fits() {
    let tmp = scratch();
    let dir = tmp.path();
    let name = format!("{}.rlgrid", "x".repeat(240));
    fs::write(dir.join(&name), EMPTY_SNAPSHOT).unwrap();
    let out = run_in(dir, &["test", "--update", &name]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    assert!(
        fs::read_to_string(dir.join(&name))
            .unwrap()
            .ends_with(FILLED)
    );
}

#[test]
fn update_refuses_a_hard_linked_file_and_keeps_both_names() {
    let tmp = scratch();
    let dir = tmp.path();
    fs::write(dir.join("s.rlgrid"), EMPTY_SNAPSHOT).unwrap();
    fs::hard_link(dir.join("s.rlgrid"), dir.join("other.rlgrid")).unwrap();
    let out = run_in(dir, &["test", "--update", "s.rlgrid"]);
    assert_eq!(
        out.code,
        Some(1),
        "the snapshot still fails: {}",
        out.stderr
    );
    assert!(
        out.stderr.contains("rlgrid::file::hard_link"),
        "{}",
        out.stderr
    );
    assert!(
        out.stderr.contains("`s.rlgrid` has 2 hard links"),
        "{}",
        out.stderr
    );
    assert!(!out.stdout.contains("updated"), "{}", out.stdout);
    let (a, b) = (
        fs::metadata(dir.join("s.rlgrid")).unwrap(),
        fs::metadata(dir.join("other.rlgrid")).unwrap(),
    );
    assert_eq!((a.ino(), a.nlink()), (b.ino(), 2));
    assert_eq!(
        fs::read_to_string(dir.join("s.rlgrid")).unwrap(),
        EMPTY_SNAPSHOT
    );
}

#[test]
fn update_refuses_a_read_only_file() {
    let tmp = scratch();
    let dir = tmp.path();
    let scenario = dir.join("s.rlgrid");
    fs::write(&scenario, EMPTY_SNAPSHOT).unwrap();
    fs::set_permissions(&scenario, fs::Permissions::from_mode(0o444)).unwrap();
    let out = run_in(dir, &["test", "--update", "s.rlgrid"]);
    assert_eq!(out.code, Some(1), "{}", out.stderr);
    assert!(
        out.stderr.contains("rlgrid::file::read_only"),
        "{}",
        out.stderr
    );
    assert!(
        out.stderr.contains("`s.rlgrid` is read-only"),
        "{}",
        out.stderr
    );
    // Root could have written it: the mode bits and the content say nothing did.
    let meta = fs::metadata(&scenario).unwrap();
    assert_eq!(meta.mode() & 0o7777, 0o444);
    assert_eq!(fs::read_to_string(&scenario).unwrap(), EMPTY_SNAPSHOT);
}

/// A scenario that trains for about a second in a debug build (8000 episodes of up to 200
/// steps, 10 runs): long enough for the test to edit it while the binary runs.
fn slow_scenario() -> String {
    EMPTY_SNAPSHOT
        .replace("S.G", "S..............................G")
        .replace("up right down left", "right left")
        .replace("discount 0.9", "discount 0.9\nepisode limit 200 steps")
        .replace("episodes 40", "episodes 8000\n  runs 10")
}

#[test]
fn an_edit_made_while_update_runs_is_kept_and_nothing_is_written() {
    let tmp = scratch();
    let dir = tmp.path();
    let scenario = dir.join("slow.rlgrid");
    let original = slow_scenario();
    fs::write(&scenario, &original).unwrap();
    let mut child = spawn(rlscript(dir).args(["test", "--update", "slow.rlgrid"]), dir);
    // Append a line every 20 ms until the binary is done: whenever it read the file, a later
    // line changes it before training ends.
    let mut appended = String::new();
    for n in 0..3000 {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        let line = format!("# edit {n}\n");
        let mut file = fs::OpenOptions::new().append(true).open(&scenario).unwrap();
        file.write_all(line.as_bytes()).unwrap();
        appended.push_str(&line);
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = finish(child, dir);
    assert!(
        appended.lines().count() >= 3,
        "the run was too short to edit during it"
    );
    assert!(
        out.stderr.contains("rlgrid::file::changed"),
        "{}",
        out.stderr
    );
    assert!(
        out.stderr
            .contains("`slow.rlgrid` changed while rlscript was running, so it was not updated"),
        "{}",
        out.stderr
    );
    assert!(!out.stdout.contains("updated"), "{}", out.stdout);
    assert_eq!(out.code, Some(1), "the snapshot still fails");
    assert_eq!(
        fs::read_to_string(&scenario).unwrap(),
        format!("{original}{appended}"),
        "every edit is kept and the snapshot is not written"
    );
    assert_eq!(names(dir), ["slow.rlgrid"], "no temporary file is left");
}

#[test]
fn the_writer_refuses_a_file_that_no_longer_holds_what_was_read() {
    let tmp = scratch();
    let path = tmp.path().join("s.rlgrid");
    fs::write(&path, "edited meanwhile\n").unwrap();
    let unchanged = rlscript::files::Unchanged {
        stamp: None,
        content: b"as it was read\n",
    };
    let result = rlscript::files::write_atomically(&path, b"new", Some(unchanged));
    assert!(
        matches!(result, Err(rlscript::files::FileError::Changed { .. })),
        "{result:?}"
    );
    assert_eq!(fs::read_to_string(&path).unwrap(), "edited meanwhile\n");
    // The same content with another stamp (an earlier length and time) is refused too.
    let stamp = rlscript::files::Stamp::of(&path).unwrap();
    fs::write(&path, "edited meanwhile, twice\n").unwrap();
    let unchanged = rlscript::files::Unchanged {
        stamp: Some(stamp),
        content: b"edited meanwhile, twice\n",
    };
    let result = rlscript::files::write_atomically(&path, b"new", Some(unchanged));
    assert!(result.is_err(), "{result:?}");
    // A file that still holds what was read is replaced whole, with no temporary file left.
    let stamp = rlscript::files::Stamp::of(&path).unwrap();
    let unchanged = rlscript::files::Unchanged {
        stamp: Some(stamp),
        content: b"edited meanwhile, twice\n",
    };
    rlscript::files::write_atomically(&path, b"new", Some(unchanged)).unwrap();
    assert_eq!(fs::read_to_string(&path).unwrap(), "new");
    assert_eq!(names(tmp.path()), ["s.rlgrid"]);
}

#[test]
fn curve_csv_through_a_link_to_dev_full_fails_and_keeps_the_link() {
    let tmp = scratch();
    let dir = tmp.path();
    std::os::unix::fs::symlink("/dev/full", dir.join("full.csv")).unwrap();
    let scenario = tiny();
    let out = run_in(
        dir,
        &["run", scenario.to_str().unwrap(), "--curve-csv", "full.csv"],
    );
    assert_eq!(out.code, Some(2), "{}", out.stderr);
    assert!(
        out.stderr.contains("rlgrid::file::write_failed"),
        "{}",
        out.stderr
    );
    assert!(
        out.stderr
            .contains("cannot write `full.csv`: no space left on device"),
        "{}",
        out.stderr
    );
    assert_eq!(
        fs::read_link(dir.join("full.csv")).unwrap(),
        Path::new("/dev/full")
    );
    assert_eq!(names(dir), ["full.csv"]);
}

#[test]
fn plot_through_a_link_to_dev_full_fails_and_keeps_the_link() {
    let tmp = scratch();
    let dir = tmp.path();
    fs::create_dir(dir.join("plots")).unwrap();
    std::os::unix::fs::symlink("/dev/full", dir.join("plots/optimal.svg")).unwrap();
    let scenario = tiny();
    let out = run_in(dir, &["plot", scenario.to_str().unwrap(), "--out", "plots"]);
    assert_eq!(out.code, Some(2), "{}", out.stderr);
    assert!(
        out.stderr
            .contains("cannot write `plots/optimal.svg`: no space left on device"),
        "{}",
        out.stderr
    );
    assert_eq!(
        fs::read_link(dir.join("plots/optimal.svg")).unwrap(),
        Path::new("/dev/full")
    );
}

#[test]
fn curve_csv_into_a_fifo_is_written_by_opening_it() {
    let tmp = scratch();
    let dir = tmp.path();
    let fifo = dir.join("curves.csv");
    mkfifo(&fifo);
    let reader = Command::new("cat")
        .arg(&fifo)
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let scenario = tiny();
    let out = run_in(
        dir,
        &[
            "run",
            scenario.to_str().unwrap(),
            "--curve-csv",
            "curves.csv",
        ],
    );
    // `cat` ends once the binary closes the FIFO; if it never opened it, unblock `cat`.
    let deadline = Instant::now() + Duration::from_secs(10);
    let mut reader = reader;
    while reader.try_wait().unwrap().is_none() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(10));
    }
    if reader.try_wait().unwrap().is_none() {
        let _ = fs::OpenOptions::new().write(true).open(&fifo);
    }
    let read = reader.wait_with_output().unwrap();
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let csv = String::from_utf8(read.stdout).unwrap();
    assert!(
        csv.starts_with("episode,q_return_mean,q_return_sd,sarsa_return_mean,sarsa_return_sd\n"),
        "{csv}"
    );
    assert_eq!(csv.lines().count(), 7, "a header and six episodes: {csv}");
    use std::os::unix::fs::FileTypeExt;
    assert!(fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
}

#[test]
fn curve_csv_on_stdout_follows_the_report() {
    let tmp = scratch();
    let scenario = tiny();
    for target in ["-", "/dev/stdout"] {
        let out = run_in(
            tmp.path(),
            &["run", scenario.to_str().unwrap(), "--curve-csv", target],
        );
        assert_eq!(out.code, Some(0), "{}", out.stderr);
        // stdout is a regular file here: `/dev/stdout` names it, and it is written, not
        // renamed over, so the report before the CSV is kept.
        assert!(out.stdout.starts_with("tiny ("), "{}", out.stdout);
        assert!(
            out.stdout.ends_with("6,1,0,0.5,0.7071067811865476\n"),
            "{}",
            out.stdout
        );
    }
    // On a pipe, `/dev/stdout` is a FIFO: opened and written after what was printed.
    let piped = rlscript(tmp.path())
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--curve-csv",
            "/dev/stdout",
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8(piped.stdout).unwrap();
    assert_eq!(piped.status.code(), Some(0));
    assert!(stdout.starts_with("tiny ("), "{stdout}");
    assert!(
        stdout.ends_with("6,1,0,0.5,0.7071067811865476\n"),
        "{stdout}"
    );
}

#[test]
fn curve_csv_refuses_the_scenario_before_training() {
    let tmp = scratch();
    let dir = tmp.path();
    fs::copy(tiny(), dir.join("tiny.rlgrid")).unwrap();
    fs::create_dir(dir.join("sub")).unwrap();
    for csv in ["tiny.rlgrid", "sub/../tiny.rlgrid"] {
        let out = run_in(dir, &["run", "tiny.rlgrid", "--curve-csv", csv]);
        assert_eq!(out.code, Some(2), "{}", out.stderr);
        assert!(
            out.stdout.is_empty(),
            "refused before training: {}",
            out.stdout
        );
        assert!(
            out.stderr.contains("rlgrid::file::scenario"),
            "{}",
            out.stderr
        );
    }
    // A read-only scenario is still named as the scenario, the reason that matters.
    fs::set_permissions(dir.join("tiny.rlgrid"), fs::Permissions::from_mode(0o444)).unwrap();
    let out = run_in(dir, &["run", "tiny.rlgrid", "--curve-csv", "tiny.rlgrid"]);
    assert!(
        out.stderr
            .contains("`tiny.rlgrid` is the scenario being run"),
        "{}",
        out.stderr
    );
    assert_eq!(
        fs::read(dir.join("tiny.rlgrid")).unwrap(),
        fs::read(tiny()).unwrap()
    );
}

#[test]
fn curve_csv_refuses_read_only_and_hard_linked_files_before_training() {
    let tmp = scratch();
    let dir = tmp.path();
    fs::write(dir.join("ro.csv"), "old\n").unwrap();
    fs::set_permissions(dir.join("ro.csv"), fs::Permissions::from_mode(0o444)).unwrap();
    fs::write(dir.join("a.csv"), "old\n").unwrap();
    fs::hard_link(dir.join("a.csv"), dir.join("b.csv")).unwrap();
    let scenario = tiny();
    for (csv, code) in [
        ("ro.csv", "rlgrid::file::read_only"),
        ("b.csv", "rlgrid::file::hard_link"),
    ] {
        let out = run_in(
            dir,
            &["run", scenario.to_str().unwrap(), "--curve-csv", csv],
        );
        assert_eq!(out.code, Some(2), "{}", out.stderr);
        assert!(
            out.stdout.is_empty(),
            "refused before training: {}",
            out.stdout
        );
        assert!(out.stderr.contains(code), "{}", out.stderr);
        assert_eq!(fs::read_to_string(dir.join(csv)).unwrap(), "old\n");
    }
}

#[test]
fn plot_writes_through_a_symlinked_picture_and_refuses_a_hard_linked_one() {
    let tmp = scratch();
    let dir = tmp.path();
    fs::create_dir_all(dir.join("plots")).unwrap();
    fs::create_dir_all(dir.join("elsewhere")).unwrap();
    fs::write(dir.join("elsewhere/q.svg"), "old").unwrap();
    std::os::unix::fs::symlink("../elsewhere/q.svg", dir.join("plots/q.svg")).unwrap();
    let scenario = tiny();
    let out = run_in(dir, &["plot", scenario.to_str().unwrap(), "--out", "plots"]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    assert!(
        fs::symlink_metadata(dir.join("plots/q.svg"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        fs::read_to_string(dir.join("elsewhere/q.svg"))
            .unwrap()
            .starts_with("<svg")
    );

    fs::hard_link(dir.join("plots/sarsa.svg"), dir.join("sarsa-copy.svg")).unwrap();
    fs::remove_file(dir.join("plots/curves.svg")).unwrap();
    let out = run_in(dir, &["plot", scenario.to_str().unwrap(), "--out", "plots"]);
    assert_eq!(out.code, Some(2), "{}", out.stderr);
    assert!(
        out.stderr.contains("`plots/sarsa.svg` has 2 hard links"),
        "{}",
        out.stderr
    );
    assert!(
        !dir.join("plots/curves.svg").exists(),
        "refused before anything was drawn"
    );
}

#[test]
fn plot_refuses_learners_whose_pictures_would_share_a_file() {
    let tmp = scratch();
    let dir = tmp.path();
    let source = fs::read_to_string(tiny())
        .unwrap()
        .replace("learner q {", "learner curves {")
        .replace("learner sarsa {", "learner learner-curves {")
        .replace("expect q path", "expect curves path")
        .replace("expect sarsa", "expect learner-curves");
    fs::write(dir.join("s.rlgrid"), source).unwrap();
    let out = run_in(dir, &["plot", "s.rlgrid", "--out", "plots"]);
    assert_eq!(out.code, Some(2), "{}", out.stderr);
    assert!(
        out.stderr.contains("rlgrid::file::name_collision"),
        "{}",
        out.stderr
    );
    assert!(
        out.stderr.contains(
            "learner `curves` and learner `learner-curves` would both be written to `learner-curves.svg`"
        ),
        "{}",
        out.stderr
    );
    assert!(names(&dir.join("plots")).is_empty(), "nothing was written");
    // Names that differ only in case are one file on macOS and Windows.
    let source = fs::read_to_string(tiny())
        .unwrap()
        .replace("learner q {", "learner Q {")
        .replace("expect q path", "expect Q path")
        .replace("learner sarsa {", "learner q {")
        .replace("expect sarsa", "expect q");
    fs::write(dir.join("s.rlgrid"), source).unwrap();
    let out = run_in(dir, &["plot", "s.rlgrid", "--out", "plots"]);
    assert_eq!(out.code, Some(2), "{}", out.stderr);
    assert!(
        out.stderr
            .contains("learner `Q` and learner `q` would both be written to `q.svg`")
            && out
                .stderr
                .contains("`Q.svg` and `q.svg` are one file where case is ignored"),
        "{}",
        out.stderr
    );
}

#[test]
fn run_refuses_a_curves_csv_that_is_one_of_the_pictures() {
    let tmp = scratch();
    let dir = tmp.path();
    let scenario = tiny();
    let out = run_in(
        dir,
        &[
            "run",
            scenario.to_str().unwrap(),
            "--plot",
            "plots",
            "--curve-csv",
            "plots/Curves.svg",
        ],
    );
    assert_eq!(out.code, Some(2), "{}", out.stderr);
    assert!(
        out.stdout.is_empty(),
        "refused before training: {}",
        out.stdout
    );
    assert!(
        out.stderr.contains(
            "the curves CSV and the learning curves would both be written to `plots/curves.svg`"
        ),
        "{}",
        out.stderr
    );
}

#[test]
fn check_refuses_a_fifo_and_a_device_without_blocking() {
    let tmp = scratch();
    let dir = tmp.path();
    mkfifo(&dir.join("fifo.rlgrid"));
    std::os::unix::fs::symlink("/dev/zero", dir.join("zero.rlgrid")).unwrap();
    let out = run_in(dir, &["check", "fifo.rlgrid"]);
    assert_eq!(out.code, Some(2));
    assert_eq!(
        out.stderr,
        "error: cannot read `fifo.rlgrid`: it is a FIFO, not a regular file\n"
    );
    let out = run_in(dir, &["check", "zero.rlgrid"]);
    assert_eq!(out.code, Some(2));
    assert_eq!(
        out.stderr,
        "error: cannot read `zero.rlgrid`: it is a character device, not a regular file\n"
    );
}

#[test]
fn test_dir_reports_a_fifo_and_runs_the_other_files() {
    let tmp = scratch();
    let dir = tmp.path();
    fs::write(
        dir.join("a.rlgrid"),
        EMPTY_SNAPSHOT.replace("{\n}\n", "{\n  > > G\n}\n"),
    )
    .unwrap();
    mkfifo(&dir.join("b.rlgrid"));
    let out = run_in(dir, &["test", "."]);
    assert_eq!(out.code, Some(2), "{}", out.stderr);
    assert!(out.stdout.contains("PASS a.rlgrid:19"), "{}", out.stdout);
    assert!(
        out.stdout
            .contains("FAIL b.rlgrid: the file cannot be loaded"),
        "{}",
        out.stdout
    );
    assert!(
        out.stderr.contains("it is a FIFO, not a regular file"),
        "{}",
        out.stderr
    );
}

#[test]
fn test_dir_reports_an_unreadable_subdirectory_and_runs_the_rest() {
    let tmp = scratch();
    let dir = tmp.path();
    let passing = EMPTY_SNAPSHOT.replace("{\n}\n", "{\n  > > G\n}\n");
    for sub in ["a", "b", "c"] {
        fs::create_dir(dir.join(sub)).unwrap();
        fs::write(dir.join(sub).join("s.rlgrid"), &passing).unwrap();
    }
    fs::set_permissions(dir.join("b"), fs::Permissions::from_mode(0o000)).unwrap();
    let mut cmd = if fs::read_dir(dir.join("b")).is_ok() {
        // Root reads any directory: run the binary as `nobody`, who cannot read `b`.
        let mut cmd = Command::new("setpriv");
        cmd.args(["--reuid=65534", "--regid=65534", "--clear-groups"])
            .arg(get_cargo_bin("rlscript"))
            .current_dir(dir)
            .env_remove("CI");
        cmd
    } else {
        rlscript(dir)
    };
    let child = spawn(cmd.args(["test", "."]), dir);
    let out = finish(child, dir);
    fs::set_permissions(dir.join("b"), fs::Permissions::from_mode(0o755)).unwrap();
    assert_eq!(out.code, Some(2), "{}", out.stderr);
    assert_eq!(
        out.stderr, "error: cannot read `b`: permission denied\n",
        "the entry, not the top directory"
    );
    assert!(out.stdout.contains("PASS a/s.rlgrid:19"), "{}", out.stdout);
    assert!(out.stdout.contains("PASS c/s.rlgrid:19"), "{}", out.stdout);
    assert!(
        out.stdout.ends_with("2 passed, 1 failed\n"),
        "{}",
        out.stdout
    );
}
