//! The channels of a visit's log, listed once: the MCAP file
//! ([`super::VisitLog`]) and the live Foxglove view ([`super::LiveFeed`])
//! advertise exactly these, with the same topics, schema names and
//! schemas, so a layout made on a file works live and the other way.

use hri_shared::command::RobotCommand;
use hri_shared::json_schema;
use hri_shared::record::Action;
use hri_shared::sensor::{self, Topic};
use serde_json::Value;
use std::sync::OnceLock;

use super::foxglove;
use crate::brain::DecisionLog;

/// The brain's decisions, one JSON message each, for replaying why the robot acted.
pub const DECISION_TOPIC: &str = "/hri/decision";
/// The `hri.cmd/1` commands sent to the robot, as sent.
pub const COMMAND_TOPIC: &str = "/hri/command";
/// The record's actions, written when the record is built, to check the abstraction against the
/// sensors.
pub const ACTION_TOPIC: &str = "/hri/action";
/// Foxglove's 3D panel: people, robot and furniture as markers.
pub const SCENE_TOPIC: &str = "/foxglove/scene";
/// Foxglove's log panel: one human-readable line per event.
pub const LOG_TOPIC: &str = "/foxglove/log";

/// A channel's place in [`all`]; the sensor topics come first, in
/// [`Topic::ALL`] order, so `Topic as usize` is a sensor's place.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ch {
    /// `/hri/session`.
    Session,
    /// `/hri/tracks`.
    Tracks,
    /// `/hri/speech`.
    Speech,
    /// `/hri/truth` (simulated visits only).
    Truth,
    /// [`DECISION_TOPIC`].
    Decision,
    /// [`COMMAND_TOPIC`].
    Command,
    /// [`ACTION_TOPIC`].
    Action,
    /// [`SCENE_TOPIC`].
    Scene,
    /// [`LOG_TOPIC`].
    Log,
}

/// How many channels [`all`] lists.
pub const COUNT: usize = 9;

impl Ch {
    /// A sensor topic's channel: sensor messages are logged on their own topic.
    pub fn of(topic: Topic) -> Ch {
        match topic {
            Topic::Session => Ch::Session,
            Topic::Tracks => Ch::Tracks,
            Topic::Speech => Ch::Speech,
            Topic::Truth => Ch::Truth,
        }
    }
}

/// One channel: its topic, schema name and JSON schema (every message is
/// JSON, every schema `jsonschema`).
#[derive(Debug, Clone)]
pub struct ChannelSpec {
    /// The MCAP topic, also the live view's.
    pub topic: &'static str,
    /// The schema's name; Foxglove picks its panels by it.
    pub schema_name: &'static str,
    /// The JSON schema every message on the channel meets.
    pub schema: Value,
}

/// Every channel of a visit log, indexed by [`Ch`]; derived once.
pub fn all() -> &'static [ChannelSpec] {
    static ALL: OnceLock<Vec<ChannelSpec>> = OnceLock::new();
    ALL.get_or_init(derive)
}

fn derive() -> Vec<ChannelSpec> {
    let mut v: Vec<ChannelSpec> = Topic::ALL
        .into_iter()
        .map(|t| ChannelSpec {
            topic: t.name(),
            schema_name: t.schema_name(),
            schema: sensor::schema_json(t),
        })
        .collect();
    let ours = [
        (
            DECISION_TOPIC,
            "hri.Decision",
            json_schema::of::<DecisionLog>("hri.Decision"),
        ),
        (
            COMMAND_TOPIC,
            "hri.Command",
            json_schema::of::<RobotCommand>("hri.Command"),
        ),
        (
            ACTION_TOPIC,
            "hri.Action",
            json_schema::of::<Action>("hri.Action"),
        ),
        (
            SCENE_TOPIC,
            foxglove::SCENE_SCHEMA,
            foxglove::scene_schema(),
        ),
        (LOG_TOPIC, foxglove::LOG_SCHEMA, foxglove::log_schema()),
    ];
    v.extend(
        ours.into_iter()
            .map(|(topic, schema_name, schema)| ChannelSpec {
                topic,
                schema_name,
                schema,
            }),
    );
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_channel_has_a_schema_with_fields_and_its_place() {
        let all = all();
        assert_eq!(all.len(), COUNT);
        for t in Topic::ALL {
            assert_eq!(all[Ch::of(t) as usize].topic, t.name());
        }
        assert_eq!(all[Ch::Decision as usize].topic, DECISION_TOPIC);
        assert_eq!(all[Ch::Log as usize].topic, LOG_TOPIC);
        for c in all {
            assert_eq!(c.schema["title"], c.schema_name, "{}", c.topic);
            let fields = c.schema["properties"].as_object().map_or(0, |p| p.len());
            assert!(
                fields >= 2,
                "{}: {} fields in {}",
                c.topic,
                fields,
                c.schema
            );
        }
        // The command's verb-specific fields are reachable, not hidden
        // behind an empty object.
        let cmd = all[Ch::Command as usize].schema.to_string();
        for f in [
            "\"verb\"",
            "\"text\"",
            "\"replan\"",
            "\"pointing\"",
            "\"seq\"",
        ] {
            assert!(cmd.contains(f), "{f} missing from {cmd}");
        }
    }
}
