//! The sensor log, version 2 (`docs/sensor-log.md`): the typed messages an
//! edge agent reads from its shop's tracker and speech recognizer, their
//! topics, JSON schemas, a lenient decoder and a stateful sanitizer.
//!
//! The same JSON bodies sit in MCAP files (one channel per topic) and
//! arrive live on `<prefix>/<store>/sensors/<stream>`. Apart from the MCAP
//! writer behind the `mcap` feature, this module does no I/O: the reader
//! and the Zenoh source live in `hri-edge`.

mod decode;
#[cfg(feature = "mcap")]
mod mcap_log;
mod sanitize;
mod schema;
mod stats;

pub use decode::{MAX_TIME_S, SensorError, check_message, decode, decode_as};
#[cfg(feature = "mcap")]
pub use mcap_log::{ChunkPolicy, JsonMcapWriter, McapLogError, SensorLogWriter, SyncedFile};
pub use sanitize::{Limits, Sanitizer};
pub use schema::schema_json;
pub use stats::{SensorStats, SkipReason};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Topic of customer entries and exits.
pub const TOPIC_SESSION: &str = "/hri/session";
/// Topic of tracker frames.
pub const TOPIC_TRACKS: &str = "/hri/tracks";
/// Topic of recognized utterances.
pub const TOPIC_SPEECH: &str = "/hri/speech";
/// Topic of the simulator's ground truth; the agent never reads it.
pub const TOPIC_TRUTH: &str = "/hri/truth";

/// The version of this format (`docs/sensor-log.md`, Versions), written
/// as `version` in the log's [`LOG_METADATA`] record. Version 1 logs have
/// no such record.
pub const LOG_VERSION: u32 = 2;
/// Name of the MCAP metadata record that carries [`LOG_VERSION`].
pub const LOG_METADATA: &str = "hri.sensor-log";

/// MCAP schema encoding of every channel.
pub const SCHEMA_ENCODING: &str = "jsonschema";
/// MCAP message encoding of every channel.
pub const MESSAGE_ENCODING: &str = "json";

/// One of the four sensor-log topics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Topic {
    /// `/hri/session`.
    Session,
    /// `/hri/tracks`.
    Tracks,
    /// `/hri/speech`.
    Speech,
    /// `/hri/truth` (simulator only).
    Truth,
}

impl Topic {
    /// Every topic, in declaration order.
    pub const ALL: [Topic; 4] = [Topic::Session, Topic::Tracks, Topic::Speech, Topic::Truth];
    /// The topics an agent consumes (live keys exist only for these).
    pub const LIVE: [Topic; 3] = [Topic::Session, Topic::Tracks, Topic::Speech];

    /// The MCAP topic name, e.g. `/hri/tracks`.
    pub fn name(self) -> &'static str {
        match self {
            Topic::Session => TOPIC_SESSION,
            Topic::Tracks => TOPIC_TRACKS,
            Topic::Speech => TOPIC_SPEECH,
            Topic::Truth => TOPIC_TRUTH,
        }
    }

    /// The last chunk of the live Zenoh key, e.g. `tracks`.
    pub fn stream(self) -> &'static str {
        match self {
            Topic::Session => "session",
            Topic::Tracks => "tracks",
            Topic::Speech => "speech",
            Topic::Truth => "truth",
        }
    }

    /// Name of the MCAP schema record, shared with the simulator's logs.
    pub fn schema_name(self) -> &'static str {
        match self {
            Topic::Session => "hri.Session",
            Topic::Tracks => "hri.Tracks",
            Topic::Speech => "hri.Speech",
            Topic::Truth => "hri.Truth",
        }
    }

    /// The topic of an MCAP topic name; `None` for an unknown one.
    pub fn from_name(name: &str) -> Option<Topic> {
        Topic::ALL.into_iter().find(|t| t.name() == name)
    }

    /// The topic of a live key's last chunk; `None` for an unknown one.
    pub fn from_stream(stream: &str) -> Option<Topic> {
        Topic::ALL.into_iter().find(|t| t.stream() == stream)
    }

    pub(crate) fn index(self) -> usize {
        self as usize
    }
}

impl std::fmt::Display for Topic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Who a tracked person or a speaker is, as the sensors classified them.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// A customer.
    Customer,
    /// A human clerk.
    Shopkeeper,
    /// The robot.
    Robot,
    /// The tracker could not tell.
    Unknown,
}

impl Role {
    /// Every role, in declaration order.
    pub const ALL: [Role; 4] = [Role::Customer, Role::Shopkeeper, Role::Robot, Role::Unknown];

    /// The JSON spelling, e.g. `customer`.
    pub fn as_str(self) -> &'static str {
        match self {
            Role::Customer => "customer",
            Role::Shopkeeper => "shopkeeper",
            Role::Robot => "robot",
            Role::Unknown => "unknown",
        }
    }
}

/// Whether a customer entered or left.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum SessionEventKind {
    /// The customer entered.
    Begin,
    /// The customer left.
    End,
}

/// `/hri/session`: a customer enters or leaves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SessionEvent {
    /// Seconds.
    pub t: f64,
    /// Entry or exit.
    pub event: SessionEventKind,
    /// The visit's session id, non-empty.
    #[schemars(length(min = 1))]
    pub session: String,
    /// The store id, non-empty.
    #[schemars(length(min = 1))]
    pub store: String,
}

/// One person in a tracker frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TrackedPerson {
    /// The tracker's person id; it changes when the tracker swaps ids.
    #[schemars(length(min = 1))]
    pub id: String,
    /// What the tracker takes this person for.
    pub role: Role,
    /// Metres in the store's map frame.
    pub x: f64,
    /// Metres in the store's map frame.
    pub y: f64,
    /// Body orientation, radians.
    pub theta: f64,
}

/// `/hri/tracks`: every tracker frame (20 Hz in the thesis).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TrackFrame {
    /// Seconds, sensor clock, of the frame.
    pub t: f64,
    /// Everyone seen in the frame; ids unique within it.
    pub people: Vec<TrackedPerson>,
}

/// `/hri/speech`: one recognized utterance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SpeechEvent {
    /// Seconds, sensor clock, of the utterance's start.
    pub t_start: f64,
    /// Seconds, sensor clock, of the utterance's end (`>= t_start`).
    pub t_end: f64,
    /// The tracker's id of the speaker.
    #[schemars(length(min = 1))]
    pub speaker: String,
    /// What the tracker takes the speaker for.
    pub role: Role,
    /// The recognizer's hypothesis, errors included.
    pub text: String,
}

/// `/hri/truth`: what a simulated speaker meant. Only evaluation reads it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TruthEvent {
    /// Seconds, sensor clock.
    pub t: f64,
    /// The tracker's id of the speaker.
    #[schemars(length(min = 1))]
    pub speaker: String,
    /// The speech act, in the simulator's vocabulary.
    pub intent: String,
    /// Null when the utterance has no topic (a greeting).
    #[serde(default)]
    pub topic: Option<String>,
    /// Null when the utterance names no product.
    #[serde(default)]
    pub product: Option<String>,
    /// The utterance before recognition noise.
    pub clean_text: String,
}

/// Any sensor-log message.
#[derive(Debug, Clone, PartialEq)]
pub enum SensorMessage {
    /// On `/hri/session`.
    Session(SessionEvent),
    /// On `/hri/tracks`.
    Tracks(TrackFrame),
    /// On `/hri/speech`.
    Speech(SpeechEvent),
    /// On `/hri/truth`.
    Truth(TruthEvent),
}

impl SensorMessage {
    /// The topic this message travels on.
    pub fn topic(&self) -> Topic {
        match self {
            SensorMessage::Session(_) => Topic::Session,
            SensorMessage::Tracks(_) => Topic::Tracks,
            SensorMessage::Speech(_) => Topic::Speech,
            SensorMessage::Truth(_) => Topic::Truth,
        }
    }

    /// When the message became known, seconds: an utterance at its end.
    /// This is the MCAP log time and the order of a replay.
    pub fn time(&self) -> f64 {
        match self {
            SensorMessage::Session(m) => m.t,
            SensorMessage::Tracks(m) => m.t,
            SensorMessage::Speech(m) => m.t_end,
            SensorMessage::Truth(m) => m.t,
        }
    }

    /// The MCAP log time: [`Self::time`] in whole nanoseconds, or `None`
    /// when the time is negative, not finite or past the year 2554.
    pub fn log_time_ns(&self) -> Option<u64> {
        seconds_to_ns(self.time())
    }

    /// The JSON body, exactly as the spec spells it.
    pub fn to_json(&self) -> Vec<u8> {
        match self {
            SensorMessage::Session(m) => crate::encode::json(m),
            SensorMessage::Tracks(m) => crate::encode::json(m),
            SensorMessage::Speech(m) => crate::encode::json(m),
            SensorMessage::Truth(m) => crate::encode::json(m),
        }
    }
}

/// Seconds to whole nanoseconds, `None` outside what a `u64` log time holds.
pub fn seconds_to_ns(t: f64) -> Option<u64> {
    let ns = (t * 1e9).round();
    (ns.is_finite() && ns >= 0.0 && ns < u64::MAX as f64).then_some(ns as u64)
}

#[cfg(test)]
mod tests;
