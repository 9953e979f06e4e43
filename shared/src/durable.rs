//! Crash-safe file writes: a reader (or a restarted process) sees either
//! the old state or the whole new file, never half of one, and a write that
//! returned survives a power cut.
//!
//! The pattern is the usual one: write `<name>.tmp`, fsync it, rename it
//! over the final name, fsync the folder so the rename itself is durable.
//! Folders created on the way are fsynced in their parents too, otherwise a
//! crash could forget the folder that holds a synced file.

use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Suffix of the temporary file beside its target. Scanners skip (and may
/// delete) files ending with it: they were never acknowledged.
pub const TMP_SUFFIX: &str = ".tmp";

/// The temporary name used while `path` is being written.
pub fn tmp_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(TMP_SUFFIX);
    PathBuf::from(s)
}

/// True for a leftover temporary file of [`write_atomic`].
pub fn is_tmp(path: &Path) -> bool {
    path.file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.ends_with(TMP_SUFFIX))
}

/// Writes `bytes` to `path` atomically and durably (file and folder fsynced).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_synced(path, bytes)?;
    sync_parent(path)
}

/// Like [`write_atomic`] but leaves the final folder fsync to the caller,
/// so a batch of files in one folder pays for it once (call [`sync_dir`]
/// before acknowledging any of them).
pub fn write_synced(path: &Path, bytes: &[u8]) -> io::Result<()> {
    if let Some(dir) = path.parent() {
        create_dir_all_durable(dir)?;
    }
    let tmp = tmp_path(path);
    let mut f = File::create(&tmp)?;
    f.write_all(bytes)?;
    f.sync_all()?;
    drop(f);
    fs::rename(&tmp, path)
}

/// Renames and fsyncs both folders, so the move survives a crash.
pub fn rename_durable(from: &Path, to: &Path) -> io::Result<()> {
    if let Some(dir) = to.parent() {
        create_dir_all_durable(dir)?;
    }
    fs::rename(from, to)?;
    sync_parent(to)?;
    match (from.parent(), to.parent()) {
        (Some(a), Some(b)) if a != b => sync_dir(a),
        _ => Ok(()),
    }
}

/// Removes a file and fsyncs its folder, so the removal survives a
/// crash. A file already gone is not an error (a retry after a crash).
pub fn remove_durable(path: &Path) -> io::Result<()> {
    match fs::remove_file(path) {
        Ok(()) => {}
        Err(e) if e.kind() == io::ErrorKind::NotFound => {}
        Err(e) => return Err(e),
    }
    sync_parent(path)
}

/// Fsyncs a folder: makes creations, renames and removals in it durable.
pub fn sync_dir(dir: &Path) -> io::Result<()> {
    File::open(dir)?.sync_all()
}

fn sync_parent(path: &Path) -> io::Result<()> {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => sync_dir(dir),
        _ => sync_dir(Path::new(".")),
    }
}

/// `create_dir_all`, fsyncing the parent of every folder it creates.
pub fn create_dir_all_durable(dir: &Path) -> io::Result<()> {
    if dir.as_os_str().is_empty() || dir.is_dir() {
        return Ok(());
    }
    if let Some(parent) = dir.parent() {
        create_dir_all_durable(parent)?;
    }
    match fs::create_dir(dir) {
        Ok(()) => sync_parent(dir),
        Err(e) if e.kind() == io::ErrorKind::AlreadyExists && dir.is_dir() => Ok(()),
        Err(e) => Err(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_whole_files_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a/b/c.jsonl");
        write_atomic(&path, b"one").unwrap();
        write_atomic(&path, b"two").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"two");
        assert!(!tmp_path(&path).exists());
        assert!(is_tmp(&tmp_path(&path)));
        assert!(!is_tmp(&path));
        let moved = dir.path().join("d/c.jsonl");
        rename_durable(&path, &moved).unwrap();
        assert!(!path.exists());
        assert_eq!(fs::read(&moved).unwrap(), b"two");
        remove_durable(&moved).unwrap();
        assert!(!moved.exists());
        remove_durable(&moved).expect("removing twice is a retry, not an error");
    }
}
