//! Group commit for the session store: the records of one batch are
//! appended to one journal file and made durable with one `fdatasync`, so
//! fifty edges sending at once pay for one disk flush instead of fifty
//! file, folder and index flushes. The session files and the index are
//! written without waiting for the disk and are flushed together at a
//! checkpoint (every [`CHECKPOINT_AFTER`], or when the journal grows past
//! [`CHECKPOINT_BYTES`]); only then is the journal emptied.
//!
//! After a crash, [`replay`] rewrites every file of every complete frame
//! (an acknowledged record is always in a complete frame); a frame cut
//! short by the crash was never acknowledged and is dropped. The format
//! is `docs/session-journal.md`.

use std::collections::BTreeSet;
use std::fs::{File, OpenOptions};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use hri_shared::{bundle::sha256_hex, durable};
use serde::{Deserialize, Serialize};

/// First word of every frame header; the number is the format version.
const MAGIC: &str = "hri.journal/1";
/// Longest the session files may stay unflushed (the journal holds them).
pub const CHECKPOINT_AFTER: Duration = Duration::from_secs(30);
/// A journal this large is checkpointed at the next batch.
pub const CHECKPOINT_BYTES: u64 = 256 << 20;
/// Files flushed at once by a checkpoint: concurrent fsyncs share the
/// file system's journal commits.
const FLUSHERS: usize = 8;

/// One session file of a frame: its path below the sessions folder and
/// its whole text.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JournalEntry {
    /// Relative to the sessions folder.
    pub path: PathBuf,
    /// The file's JSONL text, exactly as written.
    pub text: String,
}

#[derive(Serialize, Deserialize)]
struct Frame {
    entries: Vec<JournalEntry>,
}

/// The open journal and what the next checkpoint must flush.
pub(super) struct Journal {
    path: PathBuf,
    file: File,
    len: u64,
    /// Session files written since the last checkpoint.
    files: Vec<PathBuf>,
    /// Their folders and every folder above them up to the sessions root.
    dirs: BTreeSet<PathBuf>,
    since: Instant,
    /// A checkpoint is flushing outside the writers' lock (see
    /// [`Self::take_pending`]): no other starts meanwhile.
    flushing: bool,
}

/// The files and folders a checkpoint flushes outside the writers' lock.
pub(super) struct Pending {
    files: Vec<PathBuf>,
    dirs: Vec<PathBuf>,
}

impl Pending {
    /// Fsyncs them; returns how many files.
    pub(super) fn flush(&self) -> io::Result<usize> {
        flush_all(&self.files)?;
        flush_all(&self.dirs)?;
        Ok(self.files.len())
    }
}

impl Journal {
    /// Opens the journal for appending; call after [`replay`] emptied it.
    pub(super) fn open(path: &Path) -> io::Result<Self> {
        let new = !path.exists();
        let file = OpenOptions::new().create(true).append(true).open(path)?;
        if new {
            file.sync_all()?;
            if let Some(d) = path.parent() {
                durable::sync_dir(d)?;
            }
        }
        let len = file.metadata()?.len();
        Ok(Self {
            path: path.to_owned(),
            file,
            len,
            files: Vec::new(),
            dirs: BTreeSet::new(),
            since: Instant::now(),
            flushing: false,
        })
    }

    /// Appends one frame and flushes it: when this returns, every entry
    /// survives a crash (through [`replay`]).
    pub(super) fn append(&mut self, entries: Vec<JournalEntry>) -> io::Result<()> {
        let payload = hri_shared::encode::json(&Frame { entries });
        let header = format!("{MAGIC} {} {}\n", payload.len(), sha256_hex(&payload));
        let mut frame = Vec::with_capacity(header.len() + payload.len());
        frame.extend_from_slice(header.as_bytes());
        frame.extend_from_slice(&payload);
        self.file.write_all(&frame)?;
        self.file.sync_data()?;
        self.len += frame.len() as u64;
        Ok(())
    }

    /// Notes a session file written (not flushed) under `root`.
    pub(super) fn written(&mut self, root: &Path, file: PathBuf) {
        let mut d = file.parent();
        while let Some(dir) = d.filter(|d| d.starts_with(root)) {
            if !self.dirs.insert(dir.to_owned()) {
                break;
            }
            d = dir.parent();
        }
        // The root's own parent holds the root's entry.
        if let Some(p) = root.parent() {
            self.dirs.insert(p.to_owned());
        }
        self.files.push(file);
    }

    /// True when the files written since the last checkpoint should be
    /// flushed now.
    pub(super) fn due(&self) -> bool {
        !self.flushing
            && !self.files.is_empty()
            && (self.since.elapsed() >= CHECKPOINT_AFTER || self.len >= CHECKPOINT_BYTES)
    }

    /// The files and folders written since the last checkpoint, to be
    /// flushed without the lock: the journal keeps every frame (and the
    /// batches that arrive meanwhile append theirs) until
    /// [`Self::finish`]. `None` while another checkpoint is flushing.
    pub(super) fn take_pending(&mut self) -> Option<Pending> {
        if self.flushing {
            return None;
        }
        self.flushing = true;
        Some(self.take())
    }

    fn take(&mut self) -> Pending {
        Pending {
            files: std::mem::take(&mut self.files),
            dirs: std::mem::take(&mut self.dirs).into_iter().collect(),
        }
    }

    /// Ends a checkpoint, under the lock again: flushes what the batches
    /// written during the first flush left (a few files), then empties
    /// the journal, whose every frame now has its file on disk. `index`
    /// makes the index durable before the journal goes. Returns the
    /// files flushed here.
    pub(super) fn finish(&mut self, index: impl FnOnce() -> io::Result<()>) -> io::Result<usize> {
        self.flushing = false;
        let late = self.take().flush()?;
        index()?;
        if self.len > 0 {
            self.file.set_len(0)?;
            self.file.sync_all()?;
            self.len = 0;
        }
        self.since = Instant::now();
        Ok(late)
    }

    /// A checkpoint that failed between [`Self::take_pending`] and
    /// [`Self::finish`]: its files go back on the list (the journal still
    /// holds them), so the next one flushes them again.
    pub(super) fn abandon(&mut self, p: Pending) {
        self.flushing = false;
        self.files.extend(p.files);
        self.dirs.extend(p.dirs);
    }

    pub(super) fn path(&self) -> &Path {
        &self.path
    }
}

/// Fsyncs `paths`, [`FLUSHERS`] at a time.
fn flush_all(paths: &[PathBuf]) -> io::Result<()> {
    if paths.is_empty() {
        return Ok(());
    }
    let per = paths.len().div_ceil(FLUSHERS);
    std::thread::scope(|s| {
        let workers: Vec<_> = paths
            .chunks(per)
            .map(|chunk| {
                s.spawn(move || {
                    for p in chunk {
                        File::open(p).and_then(|f| f.sync_all()).map_err(|e| {
                            io::Error::new(e.kind(), format!("{}: {e}", p.display()))
                        })?;
                    }
                    Ok(())
                })
            })
            .collect();
        workers.into_iter().try_for_each(|w| {
            w.join()
                .unwrap_or_else(|_| Err(io::Error::other("flush thread panicked")))
        })
    })
}

/// What [`replay`] found in a journal left by the last run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Replayed {
    /// Complete frames read.
    pub frames: usize,
    /// Session files rewritten from them.
    pub files: usize,
    /// Bytes after the last complete frame (a frame cut by a crash,
    /// never acknowledged), dropped.
    pub torn_bytes: u64,
}

/// Rewrites, durably, every session file of every complete frame of the
/// journal at `path` below `root`, then empties the journal. A missing
/// journal is an empty one.
pub fn replay(path: &Path, root: &Path) -> io::Result<Replayed> {
    let mut bytes = Vec::new();
    match File::open(path) {
        Ok(mut f) => {
            f.read_to_end(&mut bytes)?;
        }
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Replayed::default()),
        Err(e) => return Err(e),
    }
    let (frames, used) = parse(&bytes);
    let mut out = Replayed {
        frames: frames.len(),
        torn_bytes: (bytes.len() - used) as u64,
        ..Replayed::default()
    };
    let mut dirs = BTreeSet::new();
    for e in frames.into_iter().flat_map(|f| f.entries) {
        let full = root.join(&e.path);
        durable::write_synced(&full, e.text.as_bytes())?;
        if let Some(d) = full.parent() {
            dirs.insert(d.to_owned());
        }
        out.files += 1;
    }
    for d in &dirs {
        durable::sync_dir(d)?;
    }
    if !bytes.is_empty() {
        let f = OpenOptions::new().write(true).open(path)?;
        f.set_len(0)?;
        f.sync_all()?;
    }
    Ok(out)
}

/// The complete frames at the start of `bytes`, and how many bytes they
/// take; parsing stops at the first frame that is cut short or whose
/// checksum does not match.
fn parse(bytes: &[u8]) -> (Vec<Frame>, usize) {
    let mut frames = Vec::new();
    let mut at = 0;
    while let Some(nl) = bytes[at..].iter().position(|b| *b == b'\n') {
        let Ok(header) = std::str::from_utf8(&bytes[at..at + nl]) else {
            break;
        };
        let mut words = header.split(' ');
        let (Some(MAGIC), Some(len), Some(sum), None) =
            (words.next(), words.next(), words.next(), words.next())
        else {
            break;
        };
        let Ok(len) = len.parse::<usize>() else {
            break;
        };
        let start = at + nl + 1;
        let Some(payload) = bytes.get(start..start + len) else {
            break;
        };
        if sha256_hex(payload) != sum {
            break;
        }
        let Ok(frame) = serde_json::from_slice::<Frame>(payload) else {
            break;
        };
        frames.push(frame);
        at = start + len;
    }
    (frames, at)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(n: usize) -> JournalEntry {
        JournalEntry {
            path: PathBuf::from(format!("s/r/{n}.jsonl")),
            text: format!("{{\"n\":{n}}}\nline two\n"),
        }
    }

    #[test]
    fn replay_rewrites_complete_frames_and_drops_a_torn_tail() {
        let dir = tempfile::tempdir().unwrap();
        let (jpath, root) = (dir.path().join("j"), dir.path().join("sessions"));
        let mut j = Journal::open(&jpath).unwrap();
        j.append(vec![entry(1), entry(2)]).unwrap();
        j.append(vec![entry(3)]).unwrap();
        let whole = std::fs::read(&jpath).unwrap();
        assert_eq!(whole.len() as u64, j.len);
        drop(j);
        // A third frame cut in the middle, as a crash during append leaves it.
        let mut torn = whole.clone();
        torn.extend_from_slice(&whole[..whole.len() / 3]);
        std::fs::write(&jpath, &torn).unwrap();

        let r = replay(&jpath, &root).unwrap();
        assert_eq!(r.frames, 2);
        assert_eq!(r.files, 3);
        assert_eq!(r.torn_bytes, (whole.len() / 3) as u64);
        for n in 1..=3 {
            let text = std::fs::read_to_string(root.join(entry(n).path)).unwrap();
            assert_eq!(text, entry(n).text);
        }
        assert_eq!(std::fs::metadata(&jpath).unwrap().len(), 0, "emptied");
        assert_eq!(replay(&jpath, &root).unwrap(), Replayed::default());
    }

    #[test]
    fn a_frame_with_a_wrong_checksum_ends_the_journal() {
        let dir = tempfile::tempdir().unwrap();
        let jpath = dir.path().join("j");
        let mut j = Journal::open(&jpath).unwrap();
        j.append(vec![entry(1)]).unwrap();
        j.append(vec![entry(2)]).unwrap();
        let mut bytes = std::fs::read(&jpath).unwrap();
        let last = bytes.len() - 3;
        bytes[last] ^= 1;
        let (frames, used) = parse(&bytes);
        assert_eq!(frames.len(), 1);
        assert!(used < bytes.len());
        assert_eq!(frames[0].entries, vec![entry(1)]);
    }
}
