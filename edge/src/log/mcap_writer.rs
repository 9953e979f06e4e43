//! Writing JSON messages into MCAP with a JSON schema per channel: the
//! generic writer, and the sensor-log writer that registers the four
//! `spec/sensor-log.md` channels and stamps log time = message time.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::Path;

use hri_shared::sensor::{self, MESSAGE_ENCODING, SCHEMA_ENCODING, SensorMessage, Topic};
use mcap::records::MessageHeader;

use super::LogError;

/// An MCAP writer for JSON channels. Messages must be written in log-time
/// order for readers that stream the file (replay sorts anyway).
pub struct JsonMcapWriter<W: Write + Seek> {
    w: mcap::Writer<W>,
    sequence: u32,
}

impl<W: Write + Seek> JsonMcapWriter<W> {
    /// Chunked and indexed, uncompressed (this build has no zstd or lz4):
    /// sensor JSON is small and the `mcap` CLI compresses on demand.
    pub fn new(out: W) -> Result<Self, LogError> {
        let w = mcap::WriteOptions::new()
            .compression(None)
            .profile("")
            .library(concat!("hri-edge/", env!("CARGO_PKG_VERSION")))
            .create(out)?;
        Ok(Self { w, sequence: 0 })
    }

    /// Registers a channel with its JSON schema; returns the channel id.
    pub fn add_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema: &serde_json::Value,
    ) -> Result<u16, LogError> {
        let data = serde_json::to_vec(schema)?;
        let schema_id = self.w.add_schema(schema_name, SCHEMA_ENCODING, &data)?;
        Ok(self
            .w
            .add_channel(schema_id, topic, MESSAGE_ENCODING, &BTreeMap::new())?)
    }

    /// Writes one JSON body; publish time is the log time.
    pub fn write(&mut self, channel: u16, log_time_ns: u64, json: &[u8]) -> Result<(), LogError> {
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
    pub fn finish(mut self) -> Result<W, LogError> {
        self.w.finish()?;
        Ok(self.w.into_inner())
    }
}

/// A sensor log: the four channels of the spec, typed messages.
pub struct SensorLogWriter<W: Write + Seek> {
    inner: JsonMcapWriter<W>,
    channels: [u16; 4],
}

impl SensorLogWriter<BufWriter<File>> {
    pub fn create(path: &Path) -> Result<Self, LogError> {
        let file = File::create(path).map_err(|source| LogError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::new(BufWriter::new(file))
    }
}

impl<W: Write + Seek> SensorLogWriter<W> {
    pub fn new(out: W) -> Result<Self, LogError> {
        let mut inner = JsonMcapWriter::new(out)?;
        let mut channels = [0; 4];
        for (slot, topic) in channels.iter_mut().zip(Topic::ALL) {
            *slot = inner.add_channel(
                topic.name(),
                topic.schema_name(),
                &sensor::schema_json(topic),
            )?;
        }
        Ok(Self { inner, channels })
    }

    /// Writes a message at its own time (an utterance at its end).
    pub fn write(&mut self, msg: &SensorMessage) -> Result<(), LogError> {
        let t = msg.time();
        let ns = msg.log_time_ns().ok_or(LogError::BadTime { t })?;
        self.write_raw(msg.topic(), ns, &msg.to_json())
    }

    /// Writes any bytes on a topic's channel: what a recorder does with a
    /// message it could not decode (its log time is then the arrival time).
    pub fn write_raw(
        &mut self,
        topic: Topic,
        log_time_ns: u64,
        body: &[u8],
    ) -> Result<(), LogError> {
        let channel = self.channels[topic as usize];
        self.inner.write(channel, log_time_ns, body)
    }

    /// Writes the summary; flush errors of a buffered file surface here.
    pub fn finish(self) -> Result<W, LogError> {
        self.inner.finish()
    }
}

impl SensorLogWriter<BufWriter<File>> {
    /// [`Self::finish`], then flushes the file.
    pub fn close(self) -> Result<(), LogError> {
        let mut w = self.finish()?;
        w.flush().map_err(|e| LogError::Mcap(e.into()))
    }
}
