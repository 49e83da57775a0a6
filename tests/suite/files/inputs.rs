//! `check` and `test DIR`: only regular files are read, and an unreadable directory does not
//! hide the rest.

use std::fs;
use std::os::unix::fs::PermissionsExt;
use std::process::Command;

use insta_cmd::get_cargo_bin;

use super::{EMPTY_SNAPSHOT, finish, mkfifo, rlscript, run_in, scratch, spawn};

#[test]
fn check_refuses_a_fifo_and_a_device_without_blocking() {
    let tmp = scratch();
    let dir = tmp.path();
    mkfifo(&dir.join("fifo.rlgrid"));
    std::os::unix::fs::symlink("/dev/zero", dir.join("zero.rlgrid")).unwrap();
    let out = run_in(dir, &["check", "fifo.rlgrid"]);
    assert_eq!(out.code, Some(2));
    assert!(
        out.stderr
            .contains("cannot read `fifo.rlgrid`: it is a FIFO, not a regular file"),
        "{}",
        out.stderr
    );
    let out = run_in(dir, &["check", "zero.rlgrid"]);
    assert_eq!(out.code, Some(2));
    assert!(
        out.stderr
            .contains("cannot read `zero.rlgrid`: it is a character device, not a regular file"),
        "{}",
        out.stderr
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
    assert!(
        out.stderr.contains("cannot read `b`: permission denied"),
        "{}",
        out.stderr
    );
    assert_eq!(out.stderr.lines().count(), 1, "only `b`: {}", out.stderr);
    assert!(out.stdout.contains("PASS a/s.rlgrid:19"), "{}", out.stdout);
    assert!(out.stdout.contains("PASS c/s.rlgrid:19"), "{}", out.stdout);
    assert!(out.stdout.contains("2 passed, 1 failed"), "{}", out.stdout);
}
