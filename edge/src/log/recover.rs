//! Rebuilding an MCAP file that its writer never finished (a killed
//! process, a power cut): every complete record before the damage is kept,
//! written again as a valid file with a summary and footer, and the rest is
//! counted as lost. The agent runs this on its own `.part` visit logs when
//! it restarts, and `hri log recover` on any file (a robot's own recorder).
//!
//! The walk is over the file's own record framing (opcode, length, body),
//! so it knows exactly where the damage starts: a chunk whose length runs
//! past the end of the file (the writer's placeholder was never patched)
//! or whose CRC does not match is where the good data ends. Messages,
//! schemas, channels and metadata are copied with their ids and times;
//! chunk boundaries are kept.

use std::collections::{BTreeMap, HashSet};
use std::io::Cursor;

use mcap::records::Record;

/// What a recovery kept of a file.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Recovered {
    /// Size of the file as found.
    pub bytes_in: u64,
    /// Bytes of the file before the damage: what was kept, as found.
    pub bytes_kept: u64,
    /// Size of the rebuilt file.
    pub bytes_out: u64,
    /// Messages in the kept chunks.
    pub messages: u64,
    /// Complete chunks kept.
    pub chunks: u64,
    /// The file was already whole (its data section was ended); nothing
    /// was lost.
    pub complete: bool,
    /// Why reading stopped before the end, when it did.
    pub damage: Option<String>,
    /// Records that were complete but not copied (attachments, unknown
    /// opcodes), by kind.
    pub not_copied: BTreeMap<String, u64>,
}

impl Recovered {
    /// One line for a person: how much was kept.
    pub fn describe(&self) -> String {
        let mut s = format!(
            "kept {} of {} bytes ({:.1}%), {} message(s) in {} chunk(s); rebuilt file {} bytes",
            self.bytes_kept,
            self.bytes_in,
            if self.bytes_in == 0 {
                100.0
            } else {
                100.0 * self.bytes_kept as f64 / self.bytes_in as f64
            },
            self.messages,
            self.chunks,
            self.bytes_out
        );
        if self.complete {
            s.push_str("; the file was already complete");
        }
        if let Some(d) = &self.damage {
            s.push_str(&format!("; lost from byte {}: {d}", self.bytes_kept));
        }
        for (kind, n) in &self.not_copied {
            s.push_str(&format!("; {n} {kind} record(s) not copied"));
        }
        s
    }
}

/// Why a file cannot be recovered at all.
#[derive(Debug, thiserror::Error)]
pub enum RecoverError {
    /// Nothing before the damage is MCAP: there is nothing to keep.
    #[error("not an MCAP file (no MCAP magic at byte 0)")]
    NotMcap,
    /// The rebuilt file could not be written.
    #[error("writing the rebuilt file: {0}")]
    Write(#[from] mcap::McapError),
}

/// Metadata record name of the note a recovery adds to the rebuilt file.
pub const RECOVERY_METADATA: &str = "hri.recovery";

/// Whether `bytes` is a finished MCAP: both magics and a readable summary.
pub fn is_complete(bytes: &[u8]) -> bool {
    bytes.len() >= 2 * mcap::MAGIC.len()
        && bytes.starts_with(mcap::MAGIC)
        && bytes.ends_with(mcap::MAGIC)
        && matches!(mcap::Summary::read(bytes), Ok(Some(_)))
}

struct Copier {
    w: mcap::Writer<Cursor<Vec<u8>>>,
    schemas: HashSet<u16>,
    channels: HashSet<u16>,
    messages: u64,
    not_copied: BTreeMap<String, u64>,
}

impl Copier {
    /// Copies one record of the data section (from a chunk or not).
    fn copy(&mut self, r: &Record) -> Result<(), mcap::McapError> {
        match r {
            // Repeats (a writer may write them again) are copied once.
            Record::Schema { header, data } if header.id != 0 && self.schemas.insert(header.id) => {
                self.w
                    .add_schema_with_id(header.id, &header.name, &header.encoding, data)?;
            }
            Record::Channel(c) if self.channels.insert(c.id) => {
                self.w.add_channel_with_id(
                    c.id,
                    c.schema_id,
                    &c.topic,
                    &c.message_encoding,
                    &c.metadata,
                )?;
            }
            Record::Message { header, data } => {
                self.w.write_to_known_channel(header, data)?;
                self.messages += 1;
            }
            Record::Metadata(m) => self.w.write_metadata(m)?,
            Record::Attachment { .. } => {
                *self.not_copied.entry("attachment".into()).or_default() += 1
            }
            Record::Unknown { opcode, .. } => {
                *self
                    .not_copied
                    .entry(format!("opcode 0x{opcode:02x}"))
                    .or_default() += 1
            }
            // Indexes and summaries are rebuilt by the writer.
            _ => {}
        }
        Ok(())
    }
}

/// One framed record: opcode, body, and the offset just past it; `Err`
/// says why the record at `at` is not whole.
fn framed(bytes: &[u8], at: usize) -> Result<(u8, &[u8], usize), String> {
    let head = bytes
        .get(at..at + 9)
        .ok_or_else(|| format!("a record header cut at byte {}", bytes.len()))?;
    let op = head[0];
    let mut len = [0u8; 8];
    len.copy_from_slice(&head[1..9]);
    let len = u64::from_le_bytes(len);
    let start = at + 9;
    let remaining = (bytes.len() - start) as u64;
    if len > remaining {
        return Err(format!(
            "record 0x{op:02x} at byte {at} claims {len} bytes, {remaining} remain (unfinished)"
        ));
    }
    let end = start + len as usize;
    Ok((op, &bytes[start..end], end))
}

/// Rebuilds `input` as a valid MCAP from its complete records, with
/// `note` added as a [`RECOVERY_METADATA`] metadata record (with the
/// figures of the returned [`Recovered`]). A file shorter than the magic
/// (created, nothing flushed yet) rebuilds to an empty valid file.
pub fn rebuild(
    input: &[u8],
    note: &BTreeMap<String, String>,
) -> Result<(Vec<u8>, Recovered), RecoverError> {
    let magic = mcap::MAGIC;
    let mut rec = Recovered {
        bytes_in: input.len() as u64,
        ..Recovered::default()
    };
    if !input.starts_with(magic) && !magic.starts_with(input) {
        return Err(RecoverError::NotMcap);
    }
    let mut profile = String::new();
    let mut library = concat!("hri/", env!("CARGO_PKG_VERSION"), " (recovered)").to_owned();
    // The header comes first; read it before creating the writer.
    if let Ok((mcap::records::op::HEADER, body, _)) = framed(input, magic.len())
        && let Ok(Record::Header(h)) = mcap::parse_record(mcap::records::op::HEADER, body)
    {
        profile = h.profile;
        library = format!("{} (recovered by hri)", h.library);
    }
    let w = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .chunk_size(None)
        .profile(profile)
        .library(library)
        .create(Cursor::new(Vec::new()))?;
    let mut c = Copier {
        w,
        schemas: HashSet::new(),
        channels: HashSet::new(),
        messages: 0,
        not_copied: BTreeMap::new(),
    };
    let mut at = magic.len().min(input.len());
    rec.bytes_kept = at as u64;
    while at < input.len() {
        let (op, body, end) = match framed(input, at) {
            Ok(f) => f,
            Err(why) => {
                rec.damage = Some(why);
                break;
            }
        };
        let record = match mcap::parse_record(op, body) {
            Ok(r) => r,
            Err(e) => {
                rec.damage = Some(format!("record 0x{op:02x} at byte {at}: {e}"));
                break;
            }
        };
        match record {
            Record::Chunk { header, data } => {
                // Read the whole chunk (CRC checked) before copying any of
                // it, so a chunk is kept whole or not at all.
                let inner = mcap::read::ChunkReader::new(header, &data[..])
                    .and_then(|r| r.collect::<Result<Vec<_>, _>>());
                match inner {
                    Ok(records) => {
                        for r in &records {
                            c.copy(r)?;
                        }
                        c.w.flush()?;
                        rec.chunks += 1;
                    }
                    Err(e) => {
                        rec.damage = Some(format!("chunk at byte {at}: {e}"));
                        break;
                    }
                }
            }
            Record::DataEnd(_) => {
                rec.complete = true;
                rec.bytes_kept = end as u64;
                break;
            }
            Record::Header(_) => {}
            other => c.copy(&other)?,
        }
        at = end;
        rec.bytes_kept = at as u64;
    }
    if rec.complete {
        rec.bytes_kept = rec.bytes_in;
    }
    rec.messages = c.messages;
    rec.not_copied = c.not_copied.clone();
    let mut meta = note.clone();
    for (k, v) in [
        ("bytes_in", rec.bytes_in),
        ("bytes_kept", rec.bytes_kept),
        ("messages_kept", rec.messages),
        ("chunks_kept", rec.chunks),
    ] {
        meta.insert(k.to_owned(), v.to_string());
    }
    if let Some(d) = &rec.damage {
        meta.insert("damage".to_owned(), d.clone());
    }
    c.w.write_metadata(&mcap::records::Metadata {
        name: RECOVERY_METADATA.to_owned(),
        metadata: meta,
    })?;
    c.w.finish()?;
    let out = c.w.into_inner().into_inner();
    rec.bytes_out = out.len() as u64;
    Ok((out, rec))
}

/// The note of a rebuilt file, if it has one.
pub fn recovery_note(bytes: &[u8]) -> Option<BTreeMap<String, String>> {
    let summary = mcap::Summary::read(bytes).ok()??;
    let index = summary
        .metadata_indexes
        .iter()
        .find(|m| m.name == RECOVERY_METADATA)?;
    mcap::read::metadata(bytes, index).ok().map(|m| m.metadata)
}
