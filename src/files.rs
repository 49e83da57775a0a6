//! Users' files: reading a scenario, and the one writer of `--update`, `--curve-csv` and
//! `--plot`.
//!
//! [`read_regular`] refuses anything that is not a regular file before opening it, so a FIFO
//! or a device never blocks or streams forever.
//!
//! [`write_atomically`] never damages what the path names:
//! - a regular file is replaced through a temporary file created with `O_EXCL` under an
//!   unpredictable name in its own directory (so a planted link cannot be followed), with the
//!   file's mode from the start and, where the process may, its owner; flushed, then renamed
//!   over it. A symlink is followed: its target is replaced and the link stays;
//! - a file with more than one hard link is refused (a rename would split the links), and so
//!   is one without write permission bits (0444), as an editor would;
//! - a character device or FIFO (`/dev/null`, a named pipe) is opened and written, never
//!   renamed over; `-`, or a path that names this process's stdout or stderr, writes there;
//! - a block device, socket, directory or dangling link is refused;
//! - with [`Unchanged`], the file must still hold what was read (length, modification time and
//!   content), checked just before the rename, or nothing is written.
//!
//! [`prepare`] makes the same refusals before any work is done, and also refuses the scenario
//! being run and a directory it cannot create files in.
//!
//! - `error.rs`: [`FileError`], the diagnostics (`rlgrid::file::*`);
//! - `platform.rs`: file types, link counts, identity, owners: Unix, and a portable fallback.

use std::fs::{File, Metadata};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::time::SystemTime;

mod error;
mod platform;

pub(crate) use error::reason;
pub(crate) use error::shown;
pub use error::{FileError, render_unplaced};
use platform::{Stdio, hard_links, identity, is_device_or_fifo, keep_owner, stdio_of, sync_dir};

/// A file's length and modification time, taken before it is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stamp {
    len: u64,
    modified: Option<SystemTime>,
}

impl Stamp {
    /// The stamp of the file `path` names (following links).
    ///
    /// # Errors
    /// When it cannot be looked up.
    pub fn of(path: &Path) -> io::Result<Stamp> {
        std::fs::metadata(path).map(|m| Stamp::from_metadata(&m))
    }

    fn from_metadata(meta: &Metadata) -> Stamp {
        Stamp {
            len: meta.len(),
            modified: meta.modified().ok(),
        }
    }
}

/// What a file held when it was read: it is replaced only while it still does.
#[derive(Debug, Clone, Copy)]
pub struct Unchanged<'a> {
    /// Taken before the file was read, so a change during the read counts as a change.
    pub stamp: Option<Stamp>,
    pub content: &'a [u8],
}

/// Read a regular file, at most `max + 1` bytes of it ([`crate::load::read_at_most`]: enough to
/// tell a file over the limit); anything else is refused before it is opened.
///
/// # Errors
/// The I/O error, or one saying what the path is when it is not a regular file.
pub fn read_regular(path: &Path, max: u64) -> io::Result<Vec<u8>> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(not_regular(&meta));
    }
    let file = File::open(path)?;
    // The path may have been swapped since it was looked up.
    let opened = file.metadata()?;
    if !opened.is_file() {
        return Err(not_regular(&opened));
    }
    crate::load::read_at_most(file, max)
}

fn not_regular(meta: &Metadata) -> io::Error {
    if meta.is_dir() {
        io::Error::new(
            io::ErrorKind::IsADirectory,
            "it is a directory, not a scenario file",
        )
    } else {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("it is {}, not a regular file", kind(meta)),
        )
    }
}

/// What a file that is not a regular file is, in words.
fn kind(meta: &Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "a special file"
}

/// Where the bytes for a path go.
enum Target {
    Stdout,
    Stderr,
    /// A character device or FIFO, opened and written.
    Device(PathBuf),
    /// A regular file (a link's target), replaced through a temporary file.
    Replace {
        file: PathBuf,
        meta: Metadata,
    },
    /// Nothing there yet: created through a temporary file, never over one made meanwhile.
    Create(PathBuf),
}

fn target(path: &Path) -> Result<Target, FileError> {
    if path.as_os_str() == "-" {
        return Ok(Target::Stdout);
    }
    match std::fs::metadata(path) {
        Ok(meta) if meta.is_file() => regular(path, meta),
        Ok(meta) if meta.is_dir() => Err(FileError::not_writable(
            path,
            "it is a directory",
            "name a file inside it.",
        )),
        Ok(meta) if is_device_or_fifo(&meta) => Ok(Target::Device(path.to_path_buf())),
        Ok(meta) => Err(FileError::not_writable(
            path,
            format!("it is {}", kind(&meta)),
            "name a regular file, a character device or a FIFO.",
        )),
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            if std::fs::symlink_metadata(path).is_ok() {
                return Err(FileError::not_writable(
                    path,
                    "it is a link to a file that does not exist",
                    "point the link at a file, or remove it.",
                ));
            }
            let dir = parent(path);
            if dir.is_dir() {
                Ok(Target::Create(path.to_path_buf()))
            } else {
                Err(FileError::not_writable(
                    path,
                    format!("no directory `{}`", dir.display()),
                    "create the directory first.",
                ))
            }
        }
        Err(e) => Err(FileError::io(path, e)),
    }
}

fn regular(path: &Path, meta: Metadata) -> Result<Target, FileError> {
    match stdio_of(&meta) {
        Some(Stdio::Out) => return Ok(Target::Stdout),
        Some(Stdio::Err) => return Ok(Target::Stderr),
        None => {}
    }
    let shown = shown(path);
    // Root may write anyway; the mode bits say what the owner wants.
    if meta.permissions().readonly() {
        return Err(FileError::ReadOnly { path: shown });
    }
    let links = hard_links(&meta);
    if links > 1 {
        return Err(FileError::HardLinks { path: shown, links });
    }
    let file = std::fs::canonicalize(path).map_err(|e| FileError::io(path, e))?;
    Ok(Target::Replace { file, meta })
}

/// The directory a file is in (`.` for a bare name).
fn parent(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// Whether two paths name one file (or would, once written): the same directory and names
/// that differ at most in case, as on a case-insensitive file system.
#[must_use]
pub fn same_place(a: &Path, b: &Path) -> bool {
    let dir = |p: &Path| std::fs::canonicalize(parent(p)).ok();
    let name = |p: &Path| p.file_name().map(|n| n.to_string_lossy().to_lowercase());
    name(a).is_some() && name(a) == name(b) && dir(a).is_some() && dir(a) == dir(b)
}

/// Check, before any work is done, that `path` can be written as [`write_atomically`] would,
/// and that it is not the scenario file.
///
/// # Errors
/// The [`FileError`] that writing would meet, as far as can be known without writing.
pub fn prepare(path: &Path, scenario: Option<&Path>) -> Result<(), FileError> {
    if let Some(scenario) = scenario {
        if identity(path).is_some_and(|id| identity(scenario) == Some(id)) {
            return Err(FileError::Scenario { path: shown(path) });
        }
    }
    let target = target(path)?;
    let dir = match &target {
        Target::Replace { file, .. } => parent(file),
        Target::Create(file) => parent(file),
        Target::Stdout | Target::Stderr | Target::Device(_) => return Ok(()),
    };
    // The rename needs a new file in the directory: try to make one.
    tempfile::Builder::new()
        .prefix(".rlscript-probe.")
        .tempfile_in(dir)
        .map(drop)
        .map_err(|e| {
            FileError::not_writable(
                path,
                format!(
                    "cannot create a file in `{}`: {}",
                    dir.display(),
                    reason(&e)
                ),
                "choose a directory you may write in.",
            )
        })
}

/// Write `contents` to `path` as the module's header says: a regular file is replaced
/// atomically, a device or FIFO written directly. With `unchanged`, the file must still hold
/// what was read.
///
/// # Errors
/// [`FileError`]: refused, changed meanwhile, or an I/O error on the way. A file replaced
/// through a temporary file is then untouched, and the temporary file removed.
pub fn write_atomically(
    path: &Path,
    contents: &[u8],
    unchanged: Option<Unchanged>,
) -> Result<(), FileError> {
    let target = target(path)?;
    if unchanged.is_some() && !matches!(target, Target::Replace { .. }) {
        return Err(FileError::Changed { path: shown(path) });
    }
    let put = |out: &mut dyn Write| out.write_all(contents).and_then(|()| out.flush());
    match target {
        Target::Stdout => put(&mut io::stdout().lock()),
        Target::Stderr => put(&mut io::stderr().lock()),
        // The device may be where stdout goes (`/dev/stdout` on a pipe): what was printed
        // comes first.
        Target::Device(p) => io::stdout()
            .flush()
            .and_then(|()| std::fs::OpenOptions::new().write(true).open(p))
            .and_then(|mut f| put(&mut f)),
        Target::Replace { file, meta } => {
            return replace(path, &file, Some(&meta), contents, unchanged);
        }
        Target::Create(file) => return replace(path, &file, None, contents, None),
    }
    .map_err(|e| FileError::io(path, e))
}

/// Replace (or create) `file` through a temporary file beside it.
fn replace(
    named: &Path,
    file: &Path,
    meta: Option<&Metadata>,
    contents: &[u8],
    unchanged: Option<Unchanged>,
) -> Result<(), FileError> {
    let io = |e| FileError::io(named, e);
    let dir = parent(file);
    // The name is shortened so that the temporary name (`.NAME.XXXXXX.rlscript-tmp`) stays
    // within the 255 bytes a file name may have.
    let name: String = file
        .file_name()
        .map(|n| n.to_string_lossy().chars().take(64).collect())
        .unwrap_or_default();
    let prefix = format!(".{name}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".rlscript-tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // Created with the final mode (narrowed by the umask, widened below), never wider.
        builder.permissions(meta.map_or_else(
            || std::fs::Permissions::from_mode(0o666),
            Metadata::permissions,
        ));
    }
    let mut tmp = builder.tempfile_in(dir).map_err(io)?;
    if let Some(meta) = meta {
        keep_owner(tmp.as_file(), meta);
        tmp.as_file()
            .set_permissions(meta.permissions())
            .map_err(io)?;
    }
    tmp.write_all(contents).map_err(io)?;
    tmp.as_file().sync_all().map_err(io)?;
    if let Some(unchanged) = unchanged {
        if !still(file, unchanged).map_err(io)? {
            return Err(FileError::Changed { path: shown(named) });
        }
    }
    if meta.is_some() {
        tmp.persist(file).map_err(|e| io(e.error))?;
    } else {
        tmp.persist_noclobber(file).map_err(|e| io(e.error))?;
    }
    sync_dir(dir);
    Ok(())
}

/// Whether `file` still holds what was read.
fn still(file: &Path, unchanged: Unchanged) -> io::Result<bool> {
    let meta = match std::fs::metadata(file) {
        Ok(meta) => meta,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(false),
        Err(e) => return Err(e),
    };
    let len = unchanged.content.len() as u64;
    if !meta.is_file()
        || meta.len() != len
        || unchanged
            .stamp
            .is_some_and(|s| s != Stamp::from_metadata(&meta))
    {
        return Ok(false);
    }
    let mut now = Vec::new();
    File::open(file)?.take(len + 1).read_to_end(&mut now)?;
    Ok(now == unchanged.content)
}
