//! The learner's durable session store: one JSONL file per session (the
//! spec's on-disk form) under `data_dir/sessions/<store>/<robot>/...`, and
//! a redb index of them for listing without reading every file.
//!
//! Invariant: a record is acknowledged only after it is durable: its batch
//! is fsynced in the journal (group commit, [`journal`]) and its file is
//! written. The files, with the journal replayed over them, are the truth;
//! the index is checked against them on every open and repaired when a
//! crash left it behind.

mod index;
mod journal;
mod layout;
mod types;

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{SystemTime, UNIX_EPOCH};

use hri_shared::durable;
use hri_shared::record::{self, Session};

pub use layout::relative_path;
use types::io_at;
pub use types::{Incoming, PutOutcome, Recovery, SessionEntry, SessionFilter, StoreError};

/// The learner's session store: one JSONL file per session (the truth), a
/// group-commit journal, and a redb index rebuilt from the files when behind
/// (`docs/session-journal.md`).
pub struct SessionStore {
    root: PathBuf,
    /// Second, different records under a stored id; never indexed.
    conflicts: PathBuf,
    index: index::Index,
    /// Serializes writers (the duplicate check and the write must not
    /// interleave with another batch's) and holds the group-commit journal.
    write: Mutex<journal::Journal>,
    recovery: Recovery,
    /// Held while the store is open: a second process replaying the
    /// journal or removing temporaries under a live learner would lose
    /// acknowledged records ([`hri_shared::dir_lock`]).
    _lock: hri_shared::dir_lock::DirLock,
}

impl SessionStore {
    /// Opens (or creates) the store in `data_dir` and brings the index in
    /// line with the files. Refused while another process has it open.
    pub fn open(data_dir: &Path) -> Result<Self, StoreError> {
        let root = data_dir.join("sessions");
        durable::create_dir_all_durable(&root).map_err(io_at(&root))?;
        let lock = hri_shared::dir_lock::DirLock::acquire(data_dir)?;
        let jpath = data_dir.join(JOURNAL);
        let replayed = journal::replay(&jpath, &root).map_err(io_at(&jpath))?;
        if replayed.files > 0 || replayed.torn_bytes > 0 {
            tracing::info!(
                "session journal replayed: {} file(s) from {} frame(s), {} torn byte(s) dropped",
                replayed.files,
                replayed.frames,
                replayed.torn_bytes
            );
        }
        let index = index::Index::open(&data_dir.join("sessions.redb"))?;
        let journal = journal::Journal::open(&jpath).map_err(io_at(&jpath))?;
        let mut store = Self {
            conflicts: data_dir.join("conflicts"),
            root,
            index,
            write: Mutex::new(journal),
            recovery: Recovery::default(),
            _lock: lock,
        };
        store.recovery = store.reconcile()?;
        store.recovery.replayed = replayed;
        Ok(store)
    }

    /// What the last open repaired.
    pub fn recovery(&self) -> &Recovery {
        &self.recovery
    }

    /// The folder the session files live in; [`SessionEntry::path`] is relative to it.
    pub fn sessions_dir(&self) -> &Path {
        &self.root
    }

    fn reconcile(&self) -> Result<Recovery, StoreError> {
        let mut rec = Recovery::default();
        let (files, tmps) = layout::scan(&self.root).map_err(io_at(&self.root))?;
        for t in &tmps {
            tracing::warn!("removing unacknowledged temporary file {}", t.display());
            std::fs::remove_file(t).map_err(io_at(t))?;
        }
        rec.temporaries = tmps.len();
        let known: HashMap<PathBuf, String> = self
            .index
            .all()?
            .into_iter()
            .map(|e| (e.path, e.session))
            .collect();
        let on_disk: HashSet<&PathBuf> = files.iter().collect();
        let forgotten: Vec<String> = known
            .iter()
            .filter(|(p, _)| !on_disk.contains(p))
            .map(|(_, id)| id.clone())
            .collect();
        let mut put = Vec::new();
        for rel in files.iter().filter(|p| !known.contains_key(*p)) {
            match self.entry_from_file(rel) {
                Ok(e) => put.push(e),
                Err(reason) => {
                    tracing::warn!("not indexing {}: {reason}", rel.display());
                    rec.unreadable.push((rel.clone(), reason));
                }
            }
        }
        rec.indexed = put.len();
        rec.forgotten = forgotten.len();
        if rec.indexed > 0 || rec.forgotten > 0 {
            tracing::info!(
                "session index repaired: {} file(s) indexed, {} missing file(s) forgotten",
                rec.indexed,
                rec.forgotten
            );
        }
        self.index.apply(&put, &forgotten, true)?;
        Ok(rec)
    }

    fn entry_from_file(&self, rel: &Path) -> Result<SessionEntry, String> {
        let (store, robot, id) = layout::parse_relative(rel)
            .ok_or_else(|| "not a <store>/<robot>/<session>.jsonl path".to_owned())?;
        let path = self.root.join(rel);
        let s = record::read_session(&path).map_err(|e| e.to_string())?;
        if s.header.session != id || s.header.store != store {
            return Err(format!(
                "header names session {:?} of store {:?}, the path says {id:?} of {store:?}",
                s.header.session, s.header.store
            ));
        }
        let ingested_at = std::fs::metadata(&path)
            .and_then(|m| m.modified())
            .map(unix_secs)
            .unwrap_or(0.0);
        Ok(entry(&s, robot, rel.to_owned(), ingested_at))
    }

    /// Stores a batch durably with one flush: the new records go to the
    /// journal as one frame (one `fdatasync`), then their files and one
    /// index transaction are written without waiting for the disk (the
    /// next checkpoint flushes them). When this returns `Ok`, every
    /// `Stored` outcome survives a crash.
    pub fn put_batch(&self, items: &[Incoming]) -> Result<Vec<PutOutcome>, StoreError> {
        let texts: Vec<String> = items
            .iter()
            .map(|it| record::write_session(&it.session))
            .collect();
        self.put_rendered(items, &texts)
    }

    /// [`Self::put_batch`] with each record's text already rendered
    /// (`texts[i]` is `record::write_session` of `items[i]`), so that
    /// ingest renders them outside the writers' lock.
    pub fn put_rendered(
        &self,
        items: &[Incoming],
        texts: &[String],
    ) -> Result<Vec<PutOutcome>, StoreError> {
        assert_eq!(items.len(), texts.len(), "one text per record");
        let mut journal = self.write.lock().unwrap_or_else(|p| p.into_inner());
        let now = unix_secs(SystemTime::now());
        let mut outcomes = Vec::with_capacity(items.len());
        // Session id -> (robot, text) of what this batch stores.
        let mut seen: std::collections::HashMap<&str, (&str, String)> =
            std::collections::HashMap::new();
        let mut put = Vec::new();
        let mut files = Vec::new();
        // Every path first, so that bad ids fail the batch before any write.
        let rels = items
            .iter()
            .map(|it| {
                let h = &it.session.header;
                relative_path(&h.store, &it.robot, &h.session).map_err(|reason| {
                    StoreError::BadIds {
                        session: h.session.clone(),
                        reason,
                    }
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        for ((it, rel), text) in items.iter().zip(rels).zip(texts) {
            let h = &it.session.header;
            let text = text.clone();
            let earlier = match seen.get(h.session.as_str()) {
                Some((robot, t)) => Some((robot.to_string(), t.clone())),
                None => match self.index.get(&h.session)? {
                    Some(e) => {
                        let p = self.root.join(&e.path);
                        Some((e.robot, std::fs::read_to_string(&p).map_err(io_at(&p))?))
                    }
                    None => None,
                },
            };
            if let Some((robot, stored)) = earlier {
                outcomes.push(if robot == it.robot && stored == text {
                    PutOutcome::Duplicate
                } else {
                    self.keep_conflict(&rel, &text, &robot, &it.robot)?
                });
                continue;
            }
            seen.insert(h.session.as_str(), (it.robot.as_str(), text.clone()));
            let e = entry(&it.session, it.robot.clone(), rel.clone(), now);
            put.push(e.clone());
            files.push(journal::JournalEntry { path: rel, text });
            outcomes.push(PutOutcome::Stored(e));
        }
        if files.is_empty() {
            return Ok(outcomes);
        }
        let jpath = journal.path().to_owned();
        let texts: Vec<(PathBuf, String)> = files
            .iter()
            .map(|f| (self.root.join(&f.path), f.text.clone()))
            .collect();
        journal.append(files).map_err(io_at(&jpath))?;
        for (path, text) in texts {
            write_unsynced(&path, text.as_bytes()).map_err(io_at(&path))?;
            journal.written(&self.root, path);
        }
        self.index.apply(&put, &[], false)?;
        Ok(outcomes)
    }

    /// Checkpoints when one is due (every `journal::CHECKPOINT_AFTER`,
    /// or past `journal::CHECKPOINT_BYTES` of journal); `None` when
    /// none was. Ingest calls it after a batch's replies are sent, so no
    /// acknowledgement waits for the flush.
    pub fn checkpoint_if_due(&self) -> Result<Option<usize>, StoreError> {
        let due = self.write.lock().unwrap_or_else(|p| p.into_inner()).due();
        if due {
            self.checkpoint().map(Some)
        } else {
            Ok(None)
        }
    }

    /// Flushes every session file, folder and index entry written since
    /// the last checkpoint, then empties the journal; returns how many
    /// files it flushed. The flush runs outside the writers' lock, so
    /// batches keep being journaled and acknowledged meanwhile; the
    /// journal is emptied only once every file it holds a frame of is on
    /// disk (the few written during the flush are flushed under the lock
    /// at the end). A clean shutdown or a benchmark may call it to leave
    /// no journal; a second caller while one flushes returns 0.
    pub fn checkpoint(&self) -> Result<usize, StoreError> {
        let lock = || self.write.lock().unwrap_or_else(|p| p.into_inner());
        let Some(pending) = lock().take_pending() else {
            return Ok(0);
        };
        let first = pending
            .flush()
            .map_err(io_at(&self.root))
            .and_then(|n| self.index.apply(&[], &[], true).map(|()| n));
        let mut journal = lock();
        let n = match first {
            Ok(n) => n,
            Err(e) => {
                journal.abandon(pending);
                return Err(e);
            }
        };
        let jpath = journal.path().to_owned();
        let index = || {
            self.index
                .apply(&[], &[], true)
                .map_err(|e| std::io::Error::other(e.to_string()))
        };
        let late = journal.finish(index).map_err(io_at(&jpath))?;
        Ok(n + late)
    }

    /// Writes a conflicting record beside the others of its kind, named by
    /// its content hash (so a resent copy is kept once).
    fn keep_conflict(
        &self,
        rel: &Path,
        text: &str,
        stored_robot: &str,
        robot: &str,
    ) -> Result<PutOutcome, StoreError> {
        let hash = hri_shared::bundle::sha256_hex(text.as_bytes());
        let stem = rel.with_extension("");
        let name = format!(
            "{}.{}.jsonl",
            stem.file_name().unwrap_or_default().to_string_lossy(),
            &hash[..16]
        );
        let kept = self.conflicts.join(stem.with_file_name(name));
        if let Some(d) = kept.parent() {
            durable::create_dir_all_durable(d).map_err(io_at(d))?;
        }
        durable::write_atomic(&kept, text.as_bytes()).map_err(io_at(&kept))?;
        let reason = format!(
            "a different record is already stored under this session id (sent by robot {stored_robot:?}, this one by {robot:?}); it was not replaced, this copy is kept at the learner as {}",
            kept.display()
        );
        Ok(PutOutcome::Conflict { kept, reason })
    }

    /// Stores one record (a batch of one): durable when this returns.
    pub fn put(&self, robot: &str, session: &Session) -> Result<PutOutcome, StoreError> {
        let item = Incoming {
            robot: robot.to_owned(),
            session: session.clone(),
        };
        let mut out = self.put_batch(std::slice::from_ref(&item))?;
        self.checkpoint_if_due()?;
        Ok(out.pop().unwrap_or(PutOutcome::Duplicate))
    }

    /// The index entry of `session`, `None` when not stored.
    pub fn get(&self, session: &str) -> Result<Option<SessionEntry>, StoreError> {
        self.index.get(session)
    }

    /// Entries matching `filter`, ordered by session id.
    pub fn list(&self, filter: &SessionFilter) -> Result<Vec<SessionEntry>, StoreError> {
        let mut all = self.index.all()?;
        all.retain(|e| filter.matches(e));
        Ok(all)
    }

    /// Sessions stored.
    pub fn len(&self) -> Result<u64, StoreError> {
        self.index.len()
    }

    /// No session stored yet.
    pub fn is_empty(&self) -> Result<bool, StoreError> {
        Ok(self.len()? == 0)
    }

    /// Reads a stored record back from its file.
    pub fn read(&self, entry: &SessionEntry) -> Result<Session, record::RecordError> {
        record::read_session(&self.root.join(&entry.path))
    }
}

impl Drop for SessionStore {
    /// A clean close leaves no journal to replay.
    fn drop(&mut self) {
        if let Err(e) = self.checkpoint() {
            tracing::warn!(
                "session store checkpoint at close failed (the journal will be replayed): {e}"
            );
        }
    }
}

/// The journal's file name in the data folder (`docs/session-journal.md`).
pub const JOURNAL: &str = "sessions.journal";

/// Writes `path` whole (temporary file, then rename) without flushing:
/// the journal already holds these bytes durably.
fn write_unsynced(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = durable::tmp_path(path);
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path)
}

fn entry(s: &Session, robot: String, path: PathBuf, ingested_at: f64) -> SessionEntry {
    SessionEntry {
        session: s.header.session.clone(),
        path,
        store: s.header.store.clone(),
        robot,
        source: s.header.source,
        started: s.header.started,
        actions: s.actions.len() as u64,
        ingested_at,
    }
}

fn unix_secs(t: SystemTime) -> f64 {
    t.duration_since(UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
}

#[cfg(test)]
mod tests;
