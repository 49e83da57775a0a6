//! The scenario files that `rlscript test PATH...` and `rlscript fmt PATH...` take: a file
//! as named, or every `*.rlgrid` under a directory, sorted, with the entries that could not
//! be read.

use std::path::{Path, PathBuf};

/// The scenario files named by `path`: itself, or every `*.rlgrid` below it, sorted; and
/// the entries that could not be read (a directory that cannot be listed is reported and
/// the walk goes on with the rest). Links to directories are not followed, so a walk ends.
pub(crate) fn collect(path: &Path) -> (Vec<PathBuf>, Vec<(PathBuf, std::io::Error)>) {
    let mut out = Vec::new();
    let mut unreadable = Vec::new();
    match std::fs::metadata(path) {
        Ok(meta) if meta.is_dir() => {}
        Ok(_) => return (vec![path.to_path_buf()], unreadable),
        Err(e) => return (out, vec![(path.to_path_buf(), e)]),
    }
    let mut stack = vec![path.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let entries = match std::fs::read_dir(&dir) {
            Ok(entries) => entries,
            Err(e) => {
                unreadable.push((relative(dir), e));
                continue;
            }
        };
        for entry in entries {
            let entry = match entry {
                Ok(entry) => entry,
                Err(e) => {
                    unreadable.push((relative(dir.clone()), e));
                    continue;
                }
            };
            let p = entry.path();
            match entry.file_type() {
                Ok(t) if t.is_dir() => stack.push(p),
                Ok(_) if p.extension().is_some_and(|e| e == "rlgrid") => out.push(relative(p)),
                Ok(_) => {}
                Err(e) => unreadable.push((relative(p), e)),
            }
        }
    }
    out.sort();
    unreadable.sort_by(|a, b| a.0.cmp(&b.0));
    (out, unreadable)
}

/// `./a.rlgrid` reads better as `a.rlgrid`; the path stays relative.
fn relative(p: PathBuf) -> PathBuf {
    p.strip_prefix("./").map(Path::to_path_buf).unwrap_or(p)
}
