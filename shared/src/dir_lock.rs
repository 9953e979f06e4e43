//! One process per data folder. The outbox numbers its files from what it
//! found at open and deletes temporary files it did not write; the session
//! store replays and truncates its journal at open. A second process on the
//! same folder (two agents started at once, `hri fleet sessions` beside a
//! running learner) would overwrite records under the same number, delete a
//! write in flight or cut a batch out of the live journal. So whoever opens
//! a folder takes an exclusive lock on `<folder>/LOCK` first and holds it as
//! long as it uses the folder.
//!
//! The lock is the operating system's (`flock` on Unix, `LockFileEx` on
//! Windows): it dies with its process, so a crash never leaves a stale lock
//! behind and the next start needs no clean-up. The file holds the holder's
//! process id, for the error message only.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{self, Read, Seek, Write};
use std::path::{Path, PathBuf};

/// The lock file's name inside a locked folder.
pub const LOCK_FILE: &str = "LOCK";

/// Why a folder could not be locked.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another process holds the folder.
    #[error(
        "{} is in use by another process{}: stop it first (one process per folder)",
        dir.display(),
        holder.map(|p| format!(" (pid {p})")).unwrap_or_default()
    )]
    Held {
        /// The locked folder.
        dir: PathBuf,
        /// The holder's process id, as it wrote it, when readable.
        holder: Option<u32>,
    },
    /// The lock file could not be opened or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The lock file.
        path: PathBuf,
        /// Why.
        source: io::Error,
    },
}

/// An exclusive hold on a folder, released when dropped (or when the
/// process ends, however it ends).
#[derive(Debug)]
pub struct DirLock {
    _file: File,
}

impl DirLock {
    /// Locks `dir` (which must exist) for this process, or says who holds it.
    /// A file system without locks (some network mounts) is let through: a
    /// lock that cannot be taken anywhere protects nothing, and refusing
    /// would make the folder unusable.
    pub fn acquire(dir: &Path) -> Result<Self, LockError> {
        let path = dir.join(LOCK_FILE);
        let io_err = |source| LockError::Io {
            path: path.clone(),
            source,
        };
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(io_err)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                return Err(LockError::Held {
                    dir: dir.to_owned(),
                    holder: holder(&mut file),
                });
            }
            Err(TryLockError::Error(e)) if e.kind() == io::ErrorKind::Unsupported => {
                return Ok(Self { _file: file });
            }
            Err(TryLockError::Error(e)) => return Err(io_err(e)),
        }
        // Only the holder writes, so the id is never torn for a reader
        // that got the lock refused; it is a hint, not synced.
        file.set_len(0).map_err(io_err)?;
        file.rewind().map_err(io_err)?;
        writeln!(file, "{}", std::process::id()).map_err(io_err)?;
        Ok(Self { _file: file })
    }
}

fn holder(file: &mut File) -> Option<u32> {
    let mut s = String::new();
    file.read_to_string(&mut s).ok()?;
    s.trim().parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_folder_is_refused_with_the_holder_and_free_again_after_drop() {
        let dir = tempfile::tempdir().unwrap();
        let first = DirLock::acquire(dir.path()).unwrap();
        // A second open of the same file is a second lock owner, as a
        // second process would be.
        let err = DirLock::acquire(dir.path()).unwrap_err();
        let LockError::Held { holder, .. } = &err else {
            panic!("expected Held, got {err}");
        };
        assert_eq!(*holder, Some(std::process::id()));
        assert!(err.to_string().contains("in use by another process"));
        drop(first);
        DirLock::acquire(dir.path()).expect("free after the holder let go");
    }
}
