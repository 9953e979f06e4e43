//! The edge's durable outbox: every finished record waits here, one file
//! each, until the learner has answered for it. A shop can run offline for
//! hours; a crash or power cut loses nothing that [`Outbox::push`]
//! accepted.
//!
//! Layout: `<dir>/<seq>.rec` (an envelope-encoded
//! [`OutboxEntry`]: key and payload), sent oldest (lowest `seq`) first.
//! An entry leaves only on `Stored` or `Duplicate`; a `Rejected` one moves
//! to `<dir>/rejected/<seq>.rec` with the reason beside it in
//! `<seq>.reason.txt`, for a person to look at.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard};

use hri_shared::durable;
use hri_shared::envelope;
use hri_shared::keys::Keys;
use hri_shared::record::Session;
use hri_shared::wire::OutboxEntry;
use tokio::sync::Notify;

const EXT: &str = "rec";
const REJECTED: &str = "rejected";

/// Why the outbox could not queue or drop a record; the path says where.
#[derive(Debug, thiserror::Error)]
pub enum OutboxError {
    /// A file or folder of the outbox could not be read, written or synced.
    #[error("outbox {}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The record's ids do not make a key.
    #[error("cannot make a record key: {0}")]
    Key(#[from] hri_shared::ids::IdError),
    /// Another process has the outbox open (a second agent on this folder).
    #[error("outbox: {0}")]
    Locked(#[from] hri_shared::dir_lock::LockError),
}

fn io_at(path: &Path) -> impl FnOnce(std::io::Error) -> OutboxError + '_ {
    move |source| OutboxError::Io {
        path: path.to_owned(),
        source,
    }
}

/// An entry waiting to be sent.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pending {
    /// Its position in the queue (the file name); lowest first.
    pub seq: u64,
    /// The record key it is sent on.
    pub key: String,
    /// The exact bytes to send (the enveloped record).
    pub payload: Vec<u8>,
}

/// A rejected entry and the learner's reason.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RejectedEntry {
    /// Its position in the queue when rejected.
    pub seq: u64,
    /// The record key it was sent on.
    pub key: String,
    /// The learner's reason.
    pub reason: String,
}

struct State {
    waiting: BTreeSet<u64>,
    next_seq: u64,
}

struct Inner {
    dir: PathBuf,
    state: Mutex<State>,
    changed: Notify,
    /// Held while any clone lives: a second process numbering from the
    /// same files would overwrite queued records and delete pushes in
    /// flight ([`hri_shared::dir_lock`]).
    _lock: hri_shared::dir_lock::DirLock,
}

/// A handle on one outbox folder; clones share it (the record writer
/// pushes, the uplink drains).
#[derive(Clone)]
pub struct Outbox {
    inner: Arc<Inner>,
}

impl Outbox {
    /// Opens (or creates) the outbox in `dir`, deleting temporary files of
    /// pushes that never returned. Refused while another process has it open.
    pub fn open(dir: &Path) -> Result<Self, OutboxError> {
        let rejected = dir.join(REJECTED);
        durable::create_dir_all_durable(&rejected).map_err(io_at(&rejected))?;
        let lock = hri_shared::dir_lock::DirLock::acquire(dir)?;
        let mut waiting = BTreeSet::new();
        let mut max_seq = 0;
        for (folder, is_queue) in [(dir, true), (rejected.as_path(), false)] {
            for entry in std::fs::read_dir(folder).map_err(io_at(folder))? {
                let path = entry.map_err(io_at(folder))?.path();
                if durable::is_tmp(&path) {
                    std::fs::remove_file(&path).map_err(io_at(&path))?;
                    continue;
                }
                let Some(seq) = seq_of(&path) else { continue };
                max_seq = max_seq.max(seq);
                if is_queue {
                    waiting.insert(seq);
                }
            }
        }
        Ok(Self {
            inner: Arc::new(Inner {
                dir: dir.to_owned(),
                state: Mutex::new(State {
                    waiting,
                    next_seq: max_seq + 1,
                }),
                changed: Notify::new(),
                _lock: lock,
            }),
        })
    }

    fn state(&self) -> MutexGuard<'_, State> {
        self.inner.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The outbox folder.
    pub fn dir(&self) -> &Path {
        &self.inner.dir
    }

    fn path(&self, seq: u64) -> PathBuf {
        self.inner.dir.join(file_name(seq))
    }

    /// Queues a payload for `key`; it is on disk (file and folder fsynced)
    /// when this returns. Blocking file I/O: call it from a blocking
    /// context or accept a few milliseconds on the async one.
    pub fn push(&self, key: &str, payload: Vec<u8>) -> Result<u64, OutboxError> {
        let entry = OutboxEntry {
            key: key.to_owned(),
            payload,
        };
        let bytes = envelope::encode(&entry);
        // The sequence number is taken under the lock, the slow write is
        // done outside it; the entry joins the queue only once it is durable.
        let seq = {
            let mut st = self.state();
            st.next_seq += 1;
            st.next_seq - 1
        };
        let path = self.path(seq);
        durable::write_atomic(&path, &bytes).map_err(io_at(&path))?;
        self.state().waiting.insert(seq);
        self.inner.changed.notify_one();
        Ok(seq)
    }

    /// Queues a finished record from this edge (`robot`), keyed by its
    /// header's store and session.
    pub fn push_session(
        &self,
        keys: &Keys,
        robot: &str,
        session: &Session,
    ) -> Result<u64, OutboxError> {
        let key = keys.record(&session.header.store, robot, &session.header.session)?;
        self.push(&key, envelope::encode(session))
    }

    /// Entries waiting to be sent.
    pub fn depth(&self) -> usize {
        self.state().waiting.len()
    }

    /// The oldest waiting entry. A file that cannot be read as an entry is
    /// set aside as rejected (with why), so one bad file cannot stop the
    /// queue.
    pub fn oldest(&self) -> Result<Option<Pending>, OutboxError> {
        self.oldest_except(&BTreeSet::new())
    }

    /// [`Self::oldest`] among the entries not in `flying` (those sent and
    /// not answered yet), for an uplink with several sends in flight.
    pub fn oldest_except(&self, flying: &BTreeSet<u64>) -> Result<Option<Pending>, OutboxError> {
        loop {
            let next = self
                .state()
                .waiting
                .iter()
                .find(|s| !flying.contains(s))
                .copied();
            let Some(seq) = next else {
                return Ok(None);
            };
            let path = self.path(seq);
            let bytes = std::fs::read(&path).map_err(io_at(&path))?;
            match envelope::decode::<OutboxEntry>(&bytes) {
                Ok(e) => {
                    return Ok(Some(Pending {
                        seq,
                        key: e.key,
                        payload: e.payload,
                    }));
                }
                Err(e) => self.reject(seq, &format!("unreadable outbox entry: {e}"))?,
            }
        }
    }

    /// Forgets an entry the learner has stored (or already had): the file
    /// is removed, without flushing the folder. Why no flush: the learner
    /// stores each session id once, so a removal a power cut undoes only
    /// sends the record again and hears `Duplicate`; a folder fsync per
    /// record would cost every acknowledgement a disk flush on the edge.
    pub fn remove(&self, seq: u64) -> Result<(), OutboxError> {
        let path = self.path(seq);
        match std::fs::remove_file(&path) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(io_at(&path)(e)),
        }
        self.state().waiting.remove(&seq);
        Ok(())
    }

    /// Moves an entry to `rejected/`, the reason written beside it first.
    pub fn reject(&self, seq: u64, reason: &str) -> Result<(), OutboxError> {
        let dir = self.inner.dir.join(REJECTED);
        let why = dir.join(format!("{seq:020}.reason.txt"));
        durable::write_atomic(&why, format!("{reason}\n").as_bytes()).map_err(io_at(&why))?;
        let from = self.path(seq);
        durable::rename_durable(&from, &dir.join(file_name(seq))).map_err(io_at(&from))?;
        self.state().waiting.remove(&seq);
        Ok(())
    }

    /// Every rejected entry with its reason, oldest first.
    pub fn rejected(&self) -> Result<Vec<RejectedEntry>, OutboxError> {
        let dir = self.inner.dir.join(REJECTED);
        let mut seqs: Vec<u64> = std::fs::read_dir(&dir)
            .map_err(io_at(&dir))?
            .filter_map(|e| e.ok().and_then(|e| seq_of(&e.path())))
            .collect();
        seqs.sort_unstable();
        seqs.into_iter()
            .map(|seq| {
                let path = dir.join(file_name(seq));
                let bytes = std::fs::read(&path).map_err(io_at(&path))?;
                let key = envelope::decode::<OutboxEntry>(&bytes)
                    .map(|e| e.key)
                    .unwrap_or_default();
                let why = dir.join(format!("{seq:020}.reason.txt"));
                let reason = std::fs::read_to_string(&why).map_err(io_at(&why))?;
                Ok(RejectedEntry {
                    seq,
                    key,
                    reason: reason.trim_end().to_owned(),
                })
            })
            .collect()
    }

    /// Resolves when something was pushed since the last call (a push
    /// before the call is not missed).
    pub async fn changed(&self) {
        self.inner.changed.notified().await;
    }
}

fn file_name(seq: u64) -> String {
    format!("{seq:020}.{EXT}")
}

fn seq_of(path: &Path) -> Option<u64> {
    let name = path.file_name()?.to_str()?;
    name.strip_suffix(&format!(".{EXT}"))?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use hri_shared::record::sample_session;

    #[test]
    fn entries_survive_reopening_in_order_and_rejections_keep_their_reason() {
        let dir = tempfile::tempdir().unwrap();
        let keys = Keys::default();
        let ob = Outbox::open(dir.path()).unwrap();
        for n in 0..3 {
            let s = sample_session("store-a", &format!("store-a/{n}"), 1.0, 2);
            ob.push_session(&keys, "r1", &s).unwrap();
        }
        // A half-written push from a crash.
        std::fs::write(dir.path().join("00000000000000000099.rec.tmp"), b"x").unwrap();
        drop(ob);

        let ob = Outbox::open(dir.path()).unwrap();
        assert_eq!(ob.depth(), 3);
        assert!(!dir.path().join("00000000000000000099.rec.tmp").exists());
        let first = ob.oldest().unwrap().unwrap();
        assert_eq!(first.key, "hri/store-a/r1/record/store-a/0");
        let s: Session = envelope::decode(&first.payload).unwrap();
        assert_eq!(s.header.session, "store-a/0");
        ob.remove(first.seq).unwrap();
        let second = ob.oldest().unwrap().unwrap();
        ob.reject(
            second.seq,
            "invalid record: line 3: `t`: time goes backwards",
        )
        .unwrap();
        assert_eq!(ob.depth(), 1);
        // Garbage in the queue folder is set aside, not sent, not lost.
        std::fs::write(dir.path().join(file_name(50)), b"garbage").unwrap();
        drop(ob);

        let ob = Outbox::open(dir.path()).unwrap();
        assert_eq!(ob.depth(), 2);
        assert_eq!(
            ob.oldest().unwrap().unwrap().key,
            "hri/store-a/r1/record/store-a/2"
        );
        let seq = ob.push("hri/s/r/record/x", b"raw".to_vec()).unwrap();
        assert!(seq > 50, "sequence numbers never reuse a rejected one");
        let rej = ob.rejected().unwrap();
        assert_eq!(rej.len(), 1);
        assert_eq!(rej[0].key, "hri/store-a/r1/record/store-a/1");
        assert!(rej[0].reason.contains("time goes backwards"));
    }

    #[test]
    fn unreadable_entries_are_rejected_not_sent() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join(file_name(1)), b"garbage").unwrap();
        let ob = Outbox::open(dir.path()).unwrap();
        ob.push("hri/s/r/record/x", vec![1, 2]).unwrap();
        let p = ob.oldest().unwrap().unwrap();
        assert_eq!((p.seq, p.payload), (2, vec![1, 2]));
        let rej = ob.rejected().unwrap();
        assert_eq!(rej.len(), 1);
        assert!(rej[0].reason.contains("unreadable outbox entry"));
    }
}
