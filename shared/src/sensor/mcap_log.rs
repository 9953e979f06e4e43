//! The one sensor-log writer (`docs/sensor-log.md`), used by the edge
//! agent's recorder and by the simulator, so the two cannot disagree on
//! channels, schemas or times. Behind the `mcap` feature: the rest of this
//! crate does no I/O and stays light.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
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

/// An MCAP writer for JSON channels. Messages must be written in log-time
/// order for readers that stream the file (replay sorts anyway).
pub struct JsonMcapWriter<W: Write + Seek> {
    w: mcap::Writer<W>,
    sequence: u32,
}

impl<W: Write + Seek> JsonMcapWriter<W> {
    /// Chunked and indexed, uncompressed (this build has no zstd or lz4):
    /// sensor JSON is small and the `mcap` CLI compresses on demand.
    pub fn new(out: W) -> Result<Self, McapLogError> {
        let w = mcap::WriteOptions::new()
            .compression(None)
            .library(concat!("hri/", env!("CARGO_PKG_VERSION")))
            .create(out)?;
        Ok(Self { w, sequence: 0 })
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
        self.sequence = self.sequence.wrapping_add(1);
        let header = MessageHeader {
            channel_id: channel,
            sequence: self.sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        Ok(self.w.write_to_known_channel(&header, json)?)
    }

    /// Writes the summary and footer and hands back the output.
    pub fn finish(mut self) -> Result<W, McapLogError> {
        self.w.finish()?;
        Ok(self.w.into_inner())
    }
}

/// A sensor log: the four channels of the format, typed messages.
pub struct SensorLogWriter<W: Write + Seek> {
    inner: JsonMcapWriter<W>,
    channels: [u16; 4],
}

impl SensorLogWriter<BufWriter<File>> {
    /// A log in a new file at `path` (truncated if it exists).
    pub fn create(path: &Path) -> Result<Self, McapLogError> {
        let file = File::create(path).map_err(|source| McapLogError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::new(BufWriter::new(file))
    }

    /// [`Self::finish`], then flushes the file.
    pub fn close(self) -> Result<(), McapLogError> {
        let mut w = self.finish()?;
        w.flush().map_err(|e| McapLogError::Mcap(e.into()))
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
