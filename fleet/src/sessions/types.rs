//! What the session store takes, answers and reports: the index entry of
//! a stored session and its filter, a record to store and the outcome of
//! storing it, what opening the store repaired, and its errors.

use std::path::{Path, PathBuf};

use hri_shared::record::{Session, Source};
use serde::{Deserialize, Serialize};

use super::journal;

/// What the index knows about one stored session.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionEntry {
    /// The session id (the index's key).
    pub session: String,
    /// Relative to the sessions folder ([`SessionStore::sessions_dir`]).
    pub path: PathBuf,
    /// The shop's store id, from the record's header.
    pub store: String,
    /// The robot (edge) that sent it: the key's robot chunk.
    pub robot: String,
    /// Human clerk or robot (the learner trains on human sessions unless configured otherwise).
    pub source: Source,
    /// The visit's start, record seconds (the training window orders by it).
    pub started: f64,
    /// Actions in the record.
    pub actions: u64,
    /// Seconds since the Unix epoch (for rebuilt entries: the file's mtime).
    pub ingested_at: f64,
}

/// Which sessions [`SessionStore::list`] returns; `None` matches all.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SessionFilter {
    /// Only this shop.
    pub store: Option<String>,
    /// Only this robot.
    pub robot: Option<String>,
    /// Only human or only robot sessions.
    pub source: Option<Source>,
}

impl SessionFilter {
    /// Whether `e` passes every set condition.
    pub fn matches(&self, e: &SessionEntry) -> bool {
        self.store.as_ref().is_none_or(|s| *s == e.store)
            && self.robot.as_ref().is_none_or(|r| *r == e.robot)
            && self.source.is_none_or(|s| s == e.source)
    }
}

/// A record to store and the robot that sent it.
#[derive(Debug, Clone)]
pub struct Incoming {
    /// The robot chunk of the record's key.
    pub robot: String,
    /// The record itself.
    pub session: Session,
}

/// The outcome for one record of a batch.
#[derive(Debug, Clone, PartialEq)]
pub enum PutOutcome {
    /// Written; the entry as indexed.
    Stored(SessionEntry),
    /// The same record from the same robot was already stored (or came
    /// earlier in the same batch); nothing was written.
    Duplicate,
    /// A different record (or the same from another robot) under a stored
    /// session id: the stored one is untouched, this one is kept at
    /// `kept` (below `<data_dir>/conflicts/`) for the operator.
    Conflict {
        /// Where the second record is kept.
        kept: PathBuf,
        /// How the two differ, for the edge and the operator.
        reason: String,
    },
}

/// What opening the store found and repaired.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recovery {
    /// Files found that the index did not list, now indexed.
    pub indexed: usize,
    /// Index entries whose file is gone, now removed.
    pub forgotten: usize,
    /// Leftover temporary files (never acknowledged), deleted.
    pub temporaries: usize,
    /// Files that are not valid records, with the reason; left in place.
    pub unreadable: Vec<(PathBuf, String)>,
    /// What the journal of the last run held (rewritten before indexing).
    pub replayed: journal::Replayed,
}

/// Why the session store failed; the path or session says where.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// A file or folder of the store could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The redb index failed (it is rebuilt from the files on the next open).
    #[error("session index: {0}")]
    Index(String),
    /// The record's ids cannot name a file (a bad store, robot or session chunk).
    #[error("session {session:?} cannot be stored: {reason}")]
    BadIds {
        /// The record's session id.
        session: String,
        /// Which id is wrong and why.
        reason: String,
    },
    /// Another process has the store open (a running learner).
    #[error(transparent)]
    Locked(#[from] hri_shared::dir_lock::LockError),
}

pub(super) fn io_at(path: &Path) -> impl FnOnce(std::io::Error) -> StoreError + '_ {
    move |source| StoreError::Io {
        path: path.to_owned(),
        source,
    }
}
