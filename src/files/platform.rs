//! What only some systems have: file types, hard-link counts, file identity, the
//! standard streams' files, owners and directory sync. On Unix they are real; elsewhere
//! the fallbacks keep the portable behaviour (no devices, one link, paths as identity).

/// The standard stream a regular file already receives.
// Only Unix can tell (the fallback's `stdio_of` is always `None`).
#[cfg_attr(not(unix), allow(dead_code))]
pub(super) enum Stdio {
    Out,
    Err,
}

#[cfg(unix)]
mod imp {
    use std::fs::{File, Metadata};
    use std::os::fd::AsFd;
    use std::os::unix::fs::{FileTypeExt, MetadataExt};
    use std::path::Path;

    use super::Stdio;

    pub(in crate::files) fn is_device_or_fifo(meta: &Metadata) -> bool {
        let t = meta.file_type();
        t.is_char_device() || t.is_fifo()
    }

    pub(in crate::files) fn hard_links(meta: &Metadata) -> u64 {
        meta.nlink()
    }

    pub(in crate::files) type Id = (u64, u64);

    pub(in crate::files) fn identity(path: &Path) -> Option<Id> {
        std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
    }

    /// Whether a regular file is where stdout or stderr already writes (`/dev/stdout` of a
    /// redirected run): writing there keeps the stream instead of renaming over its file.
    pub(in crate::files) fn stdio_of(meta: &Metadata) -> Option<Stdio> {
        let same = |fd: std::io::Result<std::os::fd::OwnedFd>| {
            fd.and_then(|fd| File::from(fd).metadata())
                .is_ok_and(|s| s.dev() == meta.dev() && s.ino() == meta.ino())
        };
        if same(std::io::stdout().as_fd().try_clone_to_owned()) {
            Some(Stdio::Out)
        } else if same(std::io::stderr().as_fd().try_clone_to_owned()) {
            Some(Stdio::Err)
        } else {
            None
        }
    }

    /// Keep the file's owner and group where the process may (root may; a user may keep
    /// a group they are in); otherwise the new file is the updater's, as with an editor.
    pub(in crate::files) fn keep_owner(file: &File, meta: &Metadata) {
        let Ok(now) = file.metadata() else { return };
        if (now.uid(), now.gid()) != (meta.uid(), meta.gid())
            && std::os::unix::fs::fchown(file, Some(meta.uid()), Some(meta.gid())).is_err()
        {
            let _ = std::os::unix::fs::fchown(file, None, Some(meta.gid()));
        }
    }

    /// Make the rename durable; a directory that cannot be synced is no reason to fail.
    pub(in crate::files) fn sync_dir(dir: &Path) {
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
    }
}

#[cfg(not(unix))]
mod imp {
    use std::fs::{File, Metadata};
    use std::path::{Path, PathBuf};

    use super::Stdio;

    pub(in crate::files) fn is_device_or_fifo(_: &Metadata) -> bool {
        false
    }

    pub(in crate::files) fn hard_links(_: &Metadata) -> u64 {
        1
    }

    pub(in crate::files) type Id = PathBuf;

    pub(in crate::files) fn identity(path: &Path) -> Option<Id> {
        std::fs::canonicalize(path).ok()
    }

    pub(in crate::files) fn stdio_of(_: &Metadata) -> Option<Stdio> {
        None
    }

    pub(in crate::files) fn keep_owner(_: &File, _: &Metadata) {}

    pub(in crate::files) fn sync_dir(_: &Path) {}
}

pub(super) use imp::{hard_links, identity, is_device_or_fifo, keep_owner, stdio_of, sync_dir};
