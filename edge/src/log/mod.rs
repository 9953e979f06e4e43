//! Sensor logs on disk: reading an MCAP file into time-ordered raw
//! entries; writing one is `hri_shared::sensor::SensorLogWriter`.

// `channels` (the visit log's topics) and `foxglove` (its message
// builders, `foxglove::scene`) are read as namespaces; the rest is
// re-exported here, one path per item.
pub mod channels;
pub mod foxglove;
mod live;
mod publish;
mod recover;
mod summary;
mod visit;
mod visit_writer;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use hri_shared::sensor::McapLogError;
pub use live::{LiveCounters, LiveError, LiveFeed, LiveView, QUEUE};
pub use publish::{PublishReport, publish_log, publish_to};
pub use recover::{
    RECOVERY_METADATA, RecoverError, Recovered, is_complete, rebuild, recovery_note,
};
pub use summary::{LogSummary, SessionSpan};
pub use visit::{ClosingLog, LOG_QUEUE, PART_SUFFIX, SCENE_EVERY, VisitLog, part_path};

/// Reading or writing a log failed.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The file is there but is not MCAP from its first byte.
    #[error("{}: not a readable MCAP file: {source}", path.display())]
    NotMcap {
        /// The file.
        path: PathBuf,
        /// The reader's reason.
        source: mcap::McapError,
    },
    /// The MCAP writer or reader failed mid-file.
    #[error("mcap: {0}")]
    Mcap(#[from] mcap::McapError),
    /// The sensor-log writer refused a message or a chunk.
    #[error(transparent)]
    Write(#[from] McapLogError),
    /// A message could not be turned into JSON.
    #[error("json: {0}")]
    Json(#[from] serde_json::Error),
    /// A time the MCAP format cannot hold: log times are unsigned nanoseconds.
    #[error("message time {t} s cannot be an MCAP log time (negative, NaN or too large)")]
    BadTime {
        /// Seconds, as given.
        t: f64,
    },
    /// A damaged file that could not be rebuilt.
    #[error("{}: cannot be recovered: {message}", path.display())]
    Recover {
        /// The damaged file.
        path: PathBuf,
        /// Why it could not be rebuilt.
        message: String,
    },
}

/// Rebuilds the MCAP at `input` from its complete chunks into `output`
/// (written atomically and fsynced; `output` may be `input`), with `note`
/// in its [`recover::RECOVERY_METADATA`] record. The one recovery of the
/// agent's restart and of `hri log recover`.
pub fn recover_file(
    input: &Path,
    output: &Path,
    note: &std::collections::BTreeMap<String, String>,
) -> Result<Recovered, LogError> {
    let bytes = std::fs::read(input).map_err(|source| LogError::Io {
        path: input.to_owned(),
        source,
    })?;
    let (out, rec) = rebuild(&bytes, note).map_err(|e| LogError::Recover {
        path: input.to_owned(),
        message: e.to_string(),
    })?;
    hri_shared::durable::write_atomic(output, &out).map_err(|source| LogError::Io {
        path: output.to_owned(),
        source,
    })?;
    Ok(rec)
}

/// One message of a log, not yet decoded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogEntry {
    /// The channel's topic (from the file's channel table).
    pub topic: String,
    /// Nanoseconds.
    pub log_time: u64,
    /// The message as written (JSON for every `hri` topic).
    pub data: Vec<u8>,
}

/// A log's messages in log-time order, and how reading ended.
#[derive(Debug, Default)]
pub struct LogContents {
    /// Every readable message, sorted by log time.
    pub entries: Vec<LogEntry>,
    /// Set when the file is damaged (e.g. truncated by a crash): the
    /// messages before the damage are still in `entries`.
    pub damage: Option<String>,
}

/// Reads a whole log file.
pub fn read_log(path: &Path) -> Result<LogContents, LogError> {
    let bytes = std::fs::read(path).map_err(|source| LogError::Io {
        path: path.to_owned(),
        source,
    })?;
    parse_log(&bytes).map_err(|source| LogError::NotMcap {
        path: path.to_owned(),
        source,
    })
}

/// Parses an MCAP buffer. Fails only when it is not MCAP at all; damage
/// further in ends the messages early and is reported in `damage`.
/// Entries are stably sorted by log time, so equal times keep file order.
pub fn parse_log(bytes: &[u8]) -> Result<LogContents, mcap::McapError> {
    let mut stream = mcap::read::RawMessageStream::new(bytes)?;
    let mut topics: HashMap<u16, String> = HashMap::new();
    let mut out = LogContents::default();
    while let Some(item) = stream.next() {
        let msg = match item {
            Ok(m) => m,
            Err(mcap::McapError::BadMagic) if out.entries.is_empty() => {
                return Err(mcap::McapError::BadMagic);
            }
            Err(e) => {
                out.damage = Some(format!(
                    "{e} (after {} message(s); the rest is unreadable)",
                    out.entries.len()
                ));
                break;
            }
        };
        let id = msg.header.channel_id;
        let topic = match topics.get(&id) {
            Some(t) => t.clone(),
            None => {
                // The stream checks that every message has a channel.
                let t = stream
                    .get_channel(id)
                    .map(|c| c.topic.clone())
                    .unwrap_or_default();
                topics.insert(id, t.clone());
                t
            }
        };
        let data = msg.data.into_owned();
        out.entries.push(LogEntry {
            topic,
            log_time: msg.header.log_time,
            data,
        });
    }
    out.entries.sort_by_key(|e| e.log_time);
    Ok(out)
}
