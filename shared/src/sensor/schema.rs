//! The JSON Schema (draft 2020-12) of each sensor-log channel, derived
//! from the message types (`crate::json_schema`), so Foxglove and the
//! `mcap` tools can show a log without knowing `hri`.

use serde_json::Value;

use super::{SessionEvent, SpeechEvent, Topic, TrackFrame, TruthEvent};
use crate::json_schema;

/// The schema of one topic's messages, as written into MCAP schema records.
pub fn schema_json(topic: Topic) -> Value {
    let name = topic.schema_name();
    match topic {
        Topic::Session => json_schema::of::<SessionEvent>(name),
        Topic::Tracks => json_schema::of::<TrackFrame>(name),
        Topic::Speech => json_schema::of::<SpeechEvent>(name),
        Topic::Truth => json_schema::of::<TruthEvent>(name),
    }
}
