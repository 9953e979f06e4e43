//! Decoding one JSON body into a [`SensorMessage`], and the stateless
//! checks every message passes, with errors that say what to fix.
//!
//! Lenient where it costs nothing (unknown extra fields are ignored, truth's
//! `topic` and `product` may be absent), strict where a wrong value would
//! mislead the agent (NaN, unknown roles, missing fields, negative times).

use serde::de::DeserializeOwned;

use super::{SensorMessage, SessionEvent, SkipReason, SpeechEvent, Topic, TrackFrame, TruthEvent};

/// Latest accepted message time, seconds (year 2286): anything later is a
/// broken clock, and would not fit an MCAP log time for long.
pub const MAX_TIME_S: f64 = 1e10;

/// Why a message was rejected. The message names the topic, the field
/// (dotted path, e.g. `people[2].role`) and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SensorError {
    /// A topic or live key that is not one of the sensor log's.
    #[error(
        "unknown sensor topic {topic:?}; expected /hri/session, /hri/tracks, /hri/speech or /hri/truth (live: a key ending in /sensors/session, /sensors/tracks or /sensors/speech)"
    )]
    UnknownTopic {
        /// The topic or key as received.
        topic: String,
    },
    /// Not JSON, truncated, or followed by trailing data.
    #[error("{topic}: not valid JSON: {reason}")]
    BadJson {
        /// The message's topic.
        topic: Topic,
        /// serde_json's reason.
        reason: String,
    },
    /// `NaN`, `Infinity` or an overflowing number anywhere, or a non-finite
    /// coordinate.
    #[error("{topic}: {at}: {found} is not a finite number (JSON has no NaN or Infinity)")]
    NonFinite {
        /// The message's topic.
        topic: Topic,
        /// Where: a position in the text or a field.
        at: String,
        /// The offending token or value.
        found: String,
    },
    /// A `role` outside customer, shopkeeper, robot, unknown.
    #[error("{topic}: `{field}` is {role:?}; expected customer, shopkeeper, robot or unknown")]
    UnknownRole {
        /// The message's topic.
        topic: Topic,
        /// Dotted path of the role field.
        field: String,
        /// The role as written.
        role: String,
    },
    /// A required field is absent.
    #[error("{topic}: missing field `{field}`")]
    MissingField {
        /// The message's topic.
        topic: Topic,
        /// Dotted path of the field.
        field: String,
    },
    /// A wrong type or an impossible value.
    #[error("{topic}: `{field}`: {reason}")]
    BadField {
        /// The message's topic.
        topic: Topic,
        /// Dotted path of the field.
        field: String,
        /// What was expected and found.
        reason: String,
    },
    /// A time below 0 or above [`MAX_TIME_S`].
    #[error("{topic}: `{field}` = {t} s is outside 0..{MAX_TIME_S:e} s; is the clock set?")]
    TimeOutOfRange {
        /// The message's topic.
        topic: Topic,
        /// The time field, e.g. `t_end`.
        field: &'static str,
        /// The time, seconds.
        t: f64,
    },
    /// Earlier than the previous accepted message of the same topic.
    #[error("{topic}: time went backwards: {t} s after {last} s")]
    TimeBackwards {
        /// The message's topic.
        topic: Topic,
        /// This message's time, seconds.
        t: f64,
        /// The previous accepted time, seconds.
        last: f64,
    },
    /// Two people with the same id in one tracker frame.
    #[error("/hri/tracks at {t} s: person id {id:?} appears more than once in the frame")]
    DuplicateId {
        /// The frame's time, seconds.
        t: f64,
        /// The repeated id.
        id: String,
    },
    /// A position far from the map origin or an impossible speed.
    #[error("/hri/tracks at {t} s: person {id:?} {what}")]
    Jump {
        /// The frame's time, seconds.
        t: f64,
        /// The person's tracker id.
        id: String,
        /// Where the person is and which limit it breaks.
        what: String,
    },
}

impl SensorError {
    /// The counter this error increments.
    pub fn reason(&self) -> SkipReason {
        match self {
            SensorError::UnknownTopic { .. } => SkipReason::UnknownTopic,
            SensorError::BadJson { .. } => SkipReason::BadJson,
            SensorError::NonFinite { .. } => SkipReason::NonFinite,
            SensorError::UnknownRole { .. } => SkipReason::UnknownRole,
            SensorError::MissingField { .. } => SkipReason::MissingField,
            SensorError::BadField { .. } => SkipReason::BadField,
            SensorError::TimeOutOfRange { .. } => SkipReason::TimeOutOfRange,
            SensorError::TimeBackwards { .. } => SkipReason::TimeBackwards,
            SensorError::DuplicateId { .. } => SkipReason::DuplicateId,
            SensorError::Jump { .. } => SkipReason::Jump,
        }
    }
}

/// Decodes a JSON body of the named MCAP topic and runs [`check_message`].
pub fn decode(topic: &str, bytes: &[u8]) -> Result<SensorMessage, SensorError> {
    let t = Topic::from_name(topic).ok_or_else(|| SensorError::UnknownTopic {
        topic: topic.to_owned(),
    })?;
    decode_as(t, bytes)
}

/// [`decode`] for a topic already known (e.g. from a live key).
pub fn decode_as(topic: Topic, bytes: &[u8]) -> Result<SensorMessage, SensorError> {
    let msg = match topic {
        Topic::Session => SensorMessage::Session(parse::<SessionEvent>(topic, bytes)?),
        Topic::Tracks => SensorMessage::Tracks(parse::<TrackFrame>(topic, bytes)?),
        Topic::Speech => SensorMessage::Speech(parse::<SpeechEvent>(topic, bytes)?),
        Topic::Truth => SensorMessage::Truth(parse::<TruthEvent>(topic, bytes)?),
    };
    check_message(&msg)?;
    Ok(msg)
}

fn parse<T: DeserializeOwned>(topic: Topic, bytes: &[u8]) -> Result<T, SensorError> {
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let value =
        serde_path_to_error::deserialize::<_, T>(&mut de).map_err(|e| classify(topic, bytes, e))?;
    de.end().map_err(|e| SensorError::BadJson {
        topic,
        reason: e.to_string(),
    })?;
    Ok(value)
}

fn classify(
    topic: Topic,
    bytes: &[u8],
    e: serde_path_to_error::Error<serde_json::Error>,
) -> SensorError {
    let path = e.path().to_string();
    let inner = e.into_inner();
    let msg = inner.to_string();
    if !inner.is_data() {
        let at = format!("line {} column {}", inner.line(), inner.column());
        if let Some(token) = non_finite_token(bytes) {
            return SensorError::NonFinite {
                topic,
                at,
                found: token.to_owned(),
            };
        }
        if msg.starts_with("number out of range") {
            return SensorError::NonFinite {
                topic,
                at,
                found: "a number too large for a float".to_owned(),
            };
        }
        return SensorError::BadJson { topic, reason: msg };
    }
    let field = if path == "." { String::new() } else { path };
    if let Some(name) = msg.strip_prefix("missing field `") {
        let name = name.split('`').next().unwrap_or_default();
        let field = if field.is_empty() {
            name.to_owned()
        } else {
            format!("{field}.{name}")
        };
        return SensorError::MissingField { topic, field };
    }
    let is_role = field == "role" || field.ends_with(".role");
    if let Some(found) = msg.strip_prefix("unknown variant `").filter(|_| is_role) {
        let role = found.split('`').next().unwrap_or_default().to_owned();
        return SensorError::UnknownRole { topic, field, role };
    }
    SensorError::BadField {
        topic,
        field,
        reason: msg,
    }
}

/// `NaN` or `Infinity` outside a string: what Python's `json.dumps` and
/// JavaScript's loose writers emit for non-finite floats.
fn non_finite_token(bytes: &[u8]) -> Option<&'static str> {
    let (mut in_string, mut escaped) = (false, false);
    for (i, &b) in bytes.iter().enumerate() {
        if in_string {
            match b {
                _ if escaped => escaped = false,
                b'\\' => escaped = true,
                b'"' => in_string = false,
                _ => {}
            }
        } else if b == b'"' {
            in_string = true;
        } else if bytes[i..].starts_with(b"NaN") {
            return Some("NaN");
        } else if bytes[i..].starts_with(b"Infinity") {
            return Some("Infinity");
        }
    }
    None
}

/// The checks that need no history: finite numbers, times in range, ids
/// present, utterances that end after they start. Messages built in
/// process (the simulator) pass here too, since a struct can hold NaN.
pub fn check_message(msg: &SensorMessage) -> Result<(), SensorError> {
    let topic = msg.topic();
    match msg {
        SensorMessage::Session(m) => {
            time(topic, "t", m.t)?;
            non_empty(topic, "session", &m.session)?;
            non_empty(topic, "store", &m.store)
        }
        SensorMessage::Tracks(m) => {
            time(topic, "t", m.t)?;
            for (i, p) in m.people.iter().enumerate() {
                let field = |name: &str| format!("people[{i}].{name}");
                for (name, v) in [("x", p.x), ("y", p.y), ("theta", p.theta)] {
                    finite(topic, || field(name), v)?;
                }
                if p.id.is_empty() {
                    return Err(empty(topic, field("id")));
                }
            }
            Ok(())
        }
        SensorMessage::Speech(m) => {
            time(topic, "t_start", m.t_start)?;
            time(topic, "t_end", m.t_end)?;
            non_empty(topic, "speaker", &m.speaker)?;
            if m.t_end < m.t_start {
                return Err(SensorError::BadField {
                    topic,
                    field: "t_end".to_owned(),
                    reason: format!(
                        "the utterance ends ({} s) before it starts ({} s)",
                        m.t_end, m.t_start
                    ),
                });
            }
            Ok(())
        }
        SensorMessage::Truth(m) => {
            time(topic, "t", m.t)?;
            non_empty(topic, "speaker", &m.speaker)
        }
    }
}

fn time(topic: Topic, field: &'static str, t: f64) -> Result<(), SensorError> {
    finite(topic, || field.to_owned(), t)?;
    if !(0.0..=MAX_TIME_S).contains(&t) {
        return Err(SensorError::TimeOutOfRange { topic, field, t });
    }
    Ok(())
}

fn finite(topic: Topic, field: impl FnOnce() -> String, v: f64) -> Result<(), SensorError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(SensorError::NonFinite {
            topic,
            at: format!("`{}`", field()),
            found: v.to_string(),
        })
    }
}

fn non_empty(topic: Topic, field: &str, v: &str) -> Result<(), SensorError> {
    if v.is_empty() {
        Err(empty(topic, field.to_owned()))
    } else {
        Ok(())
    }
}

fn empty(topic: Topic, field: String) -> SensorError {
    SensorError::BadField {
        topic,
        field,
        reason: "is empty; expected an id".to_owned(),
    }
}
