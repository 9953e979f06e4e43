//! The one sensor-log writer (`docs/sensor-log.md`), used by the edge
//! agent's recorder and by the simulator, so the two cannot disagree on
//! channels, schemas or times. Behind the `mcap` feature: the rest of this
//! crate does no I/O and stays light.
//!
//! Crash safety (`docs/sensor-log.md`, "Surviving a crash"): the writer
//! closes a chunk once it is [`ChunkPolicy::max_bytes`] big or spans
//! [`ChunkPolicy::max_age_ns`] of log time, and flushes (and, on a
//! [`SyncedFile`], fsyncs) each closed chunk. A kill at any instant then
//! loses at most the open chunk: every chunk before it is complete on
//! disk, which is what a recovery (`hri log recover`) rebuilds a valid
//! file from.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use mcap::records::MessageHeader;

use super::{MESSAGE_ENCODING, SCHEMA_ENCODING, SensorMessage, Topic, schema_json};

/// Writing an MCAP log failed.
#[derive(Debug, thiserror::Error)]
pub enum McapLogError {
    /// Creating or flushing the file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The log file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The MCAP writer failed (its own I/O included).
    #[error("mcap: {0}")]
    Mcap(#[from] mcap::McapError),
    /// A schema could not be serialized.
    #[error("json: {0}")]
    Json(#[from] serde_json::Error),
    /// A message time that has no `u64` nanosecond log time.
    #[error("message time {t} s cannot be an MCAP log time (negative, NaN or too large)")]
    BadTime {
        /// The time, seconds.
        t: f64,
    },
}

/// When the writer closes a chunk. Short chunks bound what a crash loses
/// (the open chunk) at the cost of a little size (one chunk header and
/// message index per chunk) and CPU (one flush, and fsync, per chunk).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChunkPolicy {
    /// Close the open chunk before a message that would start past this
    /// many bytes of message data.
    pub max_bytes: u64,
    /// Close the open chunk before a message whose log time is this many
    /// nanoseconds after the chunk's first. Log time, not the wall clock:
    /// the file's layout then depends on the data alone, and live data
    /// arrives at its own pace (a tracker at 20 Hz closes a chunk at most
    /// one frame late).
    pub max_age_ns: u64,
}

impl ChunkPolicy {
    /// The default: chunks of at most 2 s or 256 KiB.
    pub const SHORT: Self = Self {
        max_bytes: 256 * 1024,
        max_age_ns: 2_000_000_000,
    };
    /// The writer before crash safety (the `mcap` crate's 1 MiB chunks, no
    /// age limit, one flush at the end): a whole visit in one chunk. Kept
    /// to measure what short chunks cost.
    pub const WHOLE: Self = Self {
        max_bytes: mcap::WriteOptions::DEFAULT_CHUNK_SIZE,
        max_age_ns: u64::MAX,
    };

    /// A policy of `max_seconds` and `max_bytes` (both above zero).
    pub fn new(max_seconds: f64, max_bytes: u64) -> Option<Self> {
        let ns = super::seconds_to_ns(max_seconds)?;
        (ns > 0 && max_bytes > 0).then_some(Self {
            max_bytes,
            max_age_ns: ns,
        })
    }
}

impl Default for ChunkPolicy {
    fn default() -> Self {
        Self::SHORT
    }
}

/// A buffered file whose `flush` writes its buffer out and has the data
/// fsynced: the MCAP writer flushes once per closed chunk and once at the
/// end, so each complete chunk survives a power cut, not only a killed
/// process.
///
/// The fsync (milliseconds on a real disk) runs on a thread of its own so
/// that the agent's decision loop, which writes the visit log, never waits
/// for the disk; [`SyncedFile::sync`] (or dropping the file) waits for
/// every pending fsync and makes one more, so a finished file is whole on
/// disk before it is renamed. A background fsync that failed is reported
/// by the next `flush` or `sync`.
pub struct SyncedFile {
    inner: BufWriter<File>,
    syncer: Option<Syncer>,
}

struct Syncer {
    /// At most one fsync waits to start; a flush that finds one waiting
    /// needs no other (it starts after the flush's bytes were written).
    wake: std::sync::mpsc::SyncSender<()>,
    thread: std::thread::JoinHandle<()>,
    failed: std::sync::Arc<std::sync::Mutex<Option<io::Error>>>,
}

impl SyncedFile {
    /// Wraps an open file; nothing is written yet.
    pub fn new(file: File) -> Self {
        let syncer = file.try_clone().ok().and_then(|f| {
            let (wake, rx) = std::sync::mpsc::sync_channel::<()>(1);
            let failed = std::sync::Arc::new(std::sync::Mutex::new(None));
            let report = std::sync::Arc::clone(&failed);
            std::thread::Builder::new()
                .name("log-fsync".into())
                .spawn(move || {
                    while rx.recv().is_ok() {
                        if let Err(e) = f.sync_data() {
                            *report.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
                        }
                    }
                })
                .ok()
                .map(|thread| Syncer {
                    wake,
                    thread,
                    failed,
                })
        });
        Self {
            inner: BufWriter::new(file),
            syncer,
        }
    }

    /// Writes out the buffer and fsyncs the file now, after every pending
    /// background fsync; an error of any of them is returned.
    pub fn sync(&mut self) -> io::Result<()> {
        self.inner.flush()?;
        if let Some(s) = self.syncer.take() {
            drop(s.wake);
            let _ = s.thread.join();
            if let Some(e) = s.failed.lock().unwrap_or_else(|p| p.into_inner()).take() {
                return Err(e);
            }
        }
        self.inner.get_ref().sync_data()
    }
}

impl Write for SyncedFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.inner.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()?;
        let Some(s) = &self.syncer else {
            return self.inner.get_ref().sync_data();
        };
        if let Some(e) = s.failed.lock().unwrap_or_else(|p| p.into_inner()).take() {
            return Err(e);
        }
        match s.wake.try_send(()) {
            Ok(()) | Err(std::sync::mpsc::TrySendError::Full(())) => Ok(()),
            // The thread is gone: fsync here.
            Err(std::sync::mpsc::TrySendError::Disconnected(())) => {
                self.inner.get_ref().sync_data()
            }
        }
    }
}

impl Drop for SyncedFile {
    /// A dropped file is synced like [`SyncedFile::sync`]; as with
    /// `File`, an error here has nobody to go to: callers that must know
    /// call `sync` first.
    fn drop(&mut self) {
        if self.syncer.is_some() {
            let _ = self.sync();
        }
    }
}

impl Seek for SyncedFile {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        self.inner.seek(pos)
    }
}

/// An MCAP writer for JSON channels. Messages must be written in log-time
/// order for readers that stream the file (replay sorts anyway).
pub struct JsonMcapWriter<W: Write + Seek> {
    w: mcap::Writer<W>,
    sequence: u32,
    policy: ChunkPolicy,
    /// Log time of the open chunk's first message, and its message bytes.
    open: Option<(u64, u64)>,
}

impl<W: Write + Seek> JsonMcapWriter<W> {
    /// Chunked, indexed and zstd-compressed: tracker JSON repeats itself
    /// frame after frame, so a visit's log shrinks several times, and every
    /// MCAP reader (Foxglove, the `mcap` CLI and libraries) decompresses
    /// zstd. Chunks as [`ChunkPolicy::SHORT`].
    pub fn new(out: W) -> Result<Self, McapLogError> {
        Self::with_policy(out, ChunkPolicy::SHORT)
    }

    /// As [`Self::new`], with chunks closed by `policy`.
    pub fn with_policy(out: W, policy: ChunkPolicy) -> Result<Self, McapLogError> {
        // The crate's own size limit stays off: it would close a chunk
        // without flushing it. `flush_chunk` does both.
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(None)
            .library(concat!("hri/", env!("CARGO_PKG_VERSION")))
            .create(out)?;
        // Before any chunk, so a reader finds the version first.
        w.write_metadata(&mcap::records::Metadata {
            name: super::LOG_METADATA.to_owned(),
            metadata: [("version".to_owned(), super::LOG_VERSION.to_string())].into(),
        })?;
        Ok(Self {
            w,
            sequence: 0,
            policy,
            open: None,
        })
    }

    /// Closes the open chunk (if any) and flushes the output, so that all
    /// written so far is in complete chunks on disk (fsynced for a
    /// [`SyncedFile`]). Channels registered before the first message are
    /// in the first chunk: closing it early makes them durable at once.
    pub fn flush_chunk(&mut self) -> Result<(), McapLogError> {
        self.w.flush()?;
        self.open = None;
        Ok(())
    }

    /// Registers a channel with its JSON schema; returns the channel id.
    pub fn add_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema: &serde_json::Value,
    ) -> Result<u16, McapLogError> {
        let data = serde_json::to_vec(schema)?;
        let schema_id = self.w.add_schema(schema_name, SCHEMA_ENCODING, &data)?;
        Ok(self
            .w
            .add_channel(schema_id, topic, MESSAGE_ENCODING, &BTreeMap::new())?)
    }

    /// Writes one JSON body; publish time is the log time.
    pub fn write(
        &mut self,
        channel: u16,
        log_time_ns: u64,
        json: &[u8],
    ) -> Result<(), McapLogError> {
        if let Some((first, bytes)) = self.open
            && (bytes + json.len() as u64 > self.policy.max_bytes
                || log_time_ns.saturating_sub(first) >= self.policy.max_age_ns)
        {
            self.flush_chunk()?;
        }
        let (_, bytes) = self.open.get_or_insert((log_time_ns, 0));
        *bytes += json.len() as u64;
        self.sequence = self.sequence.wrapping_add(1);
        let header = MessageHeader {
            channel_id: channel,
            sequence: self.sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        Ok(self.w.write_to_known_channel(&header, json)?)
    }

    /// Writes the summary and footer and hands back the output (flushed,
    /// so a [`SyncedFile`] is fsynced).
    pub fn finish(mut self) -> Result<W, McapLogError> {
        self.w.finish()?;
        let mut out = self.w.into_inner();
        out.flush().map_err(|e| McapLogError::Mcap(e.into()))?;
        Ok(out)
    }
}

/// A sensor log: the four channels of the format, typed messages.
pub struct SensorLogWriter<W: Write + Seek> {
    inner: JsonMcapWriter<W>,
    channels: [u16; 4],
}

impl SensorLogWriter<SyncedFile> {
    /// A log in a new file at `path` (truncated if it exists); each
    /// closed chunk is fsynced.
    pub fn create(path: &Path) -> Result<Self, McapLogError> {
        let file = File::create(path).map_err(|source| McapLogError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::new(SyncedFile::new(file))
    }

    /// [`Self::finish`]: summary, footer, fsync.
    pub fn close(self) -> Result<(), McapLogError> {
        self.finish()?
            .sync()
            .map_err(|e| McapLogError::Mcap(e.into()))
    }
}

impl<W: Write + Seek> SensorLogWriter<W> {
    /// A log on any seekable output; the channels are registered at once.
    pub fn new(out: W) -> Result<Self, McapLogError> {
        let mut inner = JsonMcapWriter::new(out)?;
        let mut channels = [0; 4];
        for (slot, topic) in channels.iter_mut().zip(Topic::ALL) {
            *slot = inner.add_channel(topic.name(), topic.schema_name(), &schema_json(topic))?;
        }
        inner.flush_chunk()?;
        Ok(Self { inner, channels })
    }

    /// Writes a message at its own time (an utterance at its end). A time
    /// that is negative, NaN or past 2554 is refused, never clamped: a
    /// clamped time would reorder the log silently.
    pub fn write(&mut self, msg: &SensorMessage) -> Result<(), McapLogError> {
        let t = msg.time();
        let ns = msg.log_time_ns().ok_or(McapLogError::BadTime { t })?;
        self.write_raw(msg.topic(), ns, &msg.to_json())
    }

    /// Writes any bytes on a topic's channel: what a recorder does with a
    /// message it could not decode (its log time is then the arrival time).
    pub fn write_raw(
        &mut self,
        topic: Topic,
        log_time_ns: u64,
        body: &[u8],
    ) -> Result<(), McapLogError> {
        let channel = self.channels[topic as usize];
        self.inner.write(channel, log_time_ns, body)
    }

    /// Writes the summary; flush errors of a buffered file surface here.
    pub fn finish(self) -> Result<W, McapLogError> {
        self.inner.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flush_writes_out_at_once_and_sync_waits_for_the_disk() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("log.bin");
        let mut f = SyncedFile::new(File::create(&path).unwrap());
        f.write_all(b"first chunk").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"", "still buffered");
        // What a killed process leaves: the flushed bytes are in the file
        // as soon as flush returns, whatever the fsync thread is doing.
        f.flush().unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"first chunk");
        f.write_all(b", second").unwrap();
        f.flush().unwrap();
        f.flush().unwrap();
        f.sync().unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"first chunk, second");
        // After `sync` the thread is gone: a flush fsyncs in place.
        f.write_all(b"!").unwrap();
        f.flush().unwrap();
        drop(f);
        assert_eq!(std::fs::read(&path).unwrap(), b"first chunk, second!");
    }
}
