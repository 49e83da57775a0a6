//! `rlscript test --update`: the scenario is rewritten only while it is as read, through its
//! link, never through a planted one, and never over a hard link or a read-only file.

use std::fs;
use std::io::Write;
use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::Path;
use std::time::Duration;

use super::{EMPTY_SNAPSHOT, FILLED, finish, names, rlscript, run_in, scratch, spawn};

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
    let unchanged = rlscript::internal::files::Unchanged {
        stamp: None,
        content: b"as it was read\n",
    };
    let result = rlscript::internal::files::write_atomically(&path, b"new", Some(unchanged));
    assert!(
        matches!(
            result,
            Err(rlscript::internal::files::FileError::Changed { .. })
        ),
        "{result:?}"
    );
    assert_eq!(fs::read_to_string(&path).unwrap(), "edited meanwhile\n");
    // The same content with another stamp (an earlier length and time) is refused too.
    let stamp = rlscript::internal::files::Stamp::of(&path).unwrap();
    fs::write(&path, "edited meanwhile, twice\n").unwrap();
    let unchanged = rlscript::internal::files::Unchanged {
        stamp: Some(stamp),
        content: b"edited meanwhile, twice\n",
    };
    let result = rlscript::internal::files::write_atomically(&path, b"new", Some(unchanged));
    assert!(result.is_err(), "{result:?}");
    // A file that still holds what was read is replaced whole, with no temporary file left.
    let stamp = rlscript::internal::files::Stamp::of(&path).unwrap();
    let unchanged = rlscript::internal::files::Unchanged {
        stamp: Some(stamp),
        content: b"edited meanwhile, twice\n",
    };
    rlscript::internal::files::write_atomically(&path, b"new", Some(unchanged)).unwrap();
    assert_eq!(fs::read_to_string(&path).unwrap(), "new");
    assert_eq!(names(tmp.path()), ["s.rlgrid"]);
}
