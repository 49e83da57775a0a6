//! `run --curve-csv` and `--plot`: devices and FIFOs are written, links kept, the scenario and
//! colliding names refused before training.

use std::fs;
use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use super::{mkfifo, names, rlscript, run_in, scratch, tiny};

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

/// The report of `tiny` and its curves CSV, written to a regular file: what the other
/// targets must receive.
fn report_and_csv(dir: &Path) -> (String, String) {
    let scenario = tiny();
    let out = run_in(
        dir,
        &[
            "run",
            scenario.to_str().unwrap(),
            "--curve-csv",
            "plain.csv",
        ],
    );
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let csv = fs::read_to_string(dir.join("plain.csv")).unwrap();
    fs::remove_file(dir.join("plain.csv")).unwrap();
    assert!(csv.starts_with("episode,"), "{csv}");
    (out.stdout, csv)
}

#[test]
fn curve_csv_into_a_fifo_is_written_by_opening_it() {
    let tmp = scratch();
    let dir = tmp.path();
    let (_, expected) = report_and_csv(dir);
    let fifo = dir.join("curves.csv");
    mkfifo(&fifo);
    let mut reader = Command::new("cat")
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
    // `cat` ends once the binary closes the FIFO; one that was never opened is given up on.
    let deadline = Instant::now() + Duration::from_secs(10);
    while reader.try_wait().unwrap().is_none() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(10));
    }
    let _ = reader.kill();
    let read = reader.wait_with_output().unwrap();
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    assert_eq!(String::from_utf8(read.stdout).unwrap(), expected);
    use std::os::unix::fs::FileTypeExt;
    assert!(fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
}

#[test]
fn curve_csv_on_stdout_follows_the_report() {
    let tmp = scratch();
    let (report, csv) = report_and_csv(tmp.path());
    let scenario = tiny();
    // stdout is a regular file here: `/dev/stdout` names it, and it is written, not renamed
    // over, so the report before the CSV is kept.
    for target in ["-", "/dev/stdout"] {
        let out = run_in(
            tmp.path(),
            &["run", scenario.to_str().unwrap(), "--curve-csv", target],
        );
        assert_eq!(out.code, Some(0), "{}", out.stderr);
        assert_eq!(out.stdout, format!("{report}{csv}"), "to {target}");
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
    assert_eq!(piped.status.code(), Some(0));
    assert_eq!(
        String::from_utf8(piped.stdout).unwrap(),
        format!("{report}{csv}")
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
