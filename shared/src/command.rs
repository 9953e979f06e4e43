//! Robot commands as they travel to a robot's body: JSON on
//! `<prefix>/<store>/<robot>/cmd/<verb>`, one message per command, so any
//! robot bridge (ROS, a vendor SDK, a test) can consume them without our
//! crates. The format is `hri.cmd/1`:
//!
//! ```json
//! {"format": "hri.cmd/1", "seq": 7, "t": 12.35, "session": "store-a-0001",
//!  "verb": "say", "text": "This one is the lightest we have."}
//! {"format": "hri.cmd/1", "seq": 8, "t": 12.35, "session": "store-a-0001",
//!  "verb": "go_to", "x": 1.9, "y": 3.1, "theta": 3.14, "replan": false}
//! {"format": "hri.cmd/1", "seq": 9, "t": 12.35, "session": "store-a-0001",
//!  "verb": "point", "pointing": "casual", "descriptive": true,
//!  "x": 0.9, "y": 3.0, "utterance": "Over there we have the Sony."}
//! ```
//!
//! - `seq` grows by one per command of an agent run, so a bridge can see a
//!   lost or reordered message; `t` is the sensor clock (seconds) of the
//!   tick that issued it.
//! - `go_to` is a pose in the store's map frame (m, rad). `replan: true`
//!   marks a corrected goal while the robot is already driving towards the
//!   customer (fig. 2.12): it replaces the previous goal.
//! - `point` names the gesture of ch. 4 (`gaze`, `casual`, `precise`) at
//!   a map position, with the sentence to say with it.
//! - Commands issued at the same tick belong together (say while going).

use serde::{Deserialize, Serialize};

use crate::deictic::Pointing;

/// The only `format` value this build writes and reads.
pub const COMMAND_FORMAT: &str = "hri.cmd/1";

/// What the body is told to do; `verb` in the JSON and in the key.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "verb", rename_all = "snake_case", deny_unknown_fields)]
pub enum CommandBody {
    /// Speak a sentence.
    Say {
        /// The sentence (a typical utterance).
        text: String,
    },
    /// Drive to a pose.
    GoTo {
        /// Metres, store map frame.
        x: f64,
        /// Metres, store map frame.
        y: f64,
        /// Heading at the goal, radians in the map frame.
        theta: f64,
        /// A corrected goal while already driving towards the customer: it
        /// replaces the previous goal.
        replan: bool,
    },
    /// Make a deictic gesture (ch. 4) while saying the reference term.
    Point {
        /// Gaze only, casual or precise pointing.
        pointing: Pointing,
        /// Whether the reference term is descriptive.
        descriptive: bool,
        /// Metres, store map frame: where to point.
        x: f64,
        /// Metres, store map frame: where to point.
        y: f64,
        /// The sentence to say with the gesture.
        utterance: String,
    },
}

impl CommandBody {
    /// The last chunk of the command's key.
    pub fn verb(&self) -> &'static str {
        match self {
            CommandBody::Say { .. } => "say",
            CommandBody::GoTo { .. } => "go_to",
            CommandBody::Point { .. } => "point",
        }
    }
}

/// One `hri.cmd/1` message (`docs/commands.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct RobotCommand {
    /// Always [`COMMAND_FORMAT`]; checked by [`RobotCommand::from_json`].
    pub format: String,
    /// Grows by one per command of one agent run (restarts with the process).
    pub seq: u64,
    /// Seconds, sensor clock, of the tick that issued the command.
    pub t: f64,
    /// The visit it belongs to, `None` outside a session.
    pub session: Option<String>,
    /// The verb and its fields.
    #[serde(flatten)]
    pub body: CommandBody,
}

impl RobotCommand {
    /// A command of the current format.
    pub fn new(seq: u64, t: f64, session: Option<&str>, body: CommandBody) -> Self {
        Self {
            format: COMMAND_FORMAT.to_owned(),
            seq,
            t,
            session: session.map(str::to_owned),
            body,
        }
    }

    /// The JSON message as published.
    pub fn to_json(&self) -> Vec<u8> {
        crate::encode::json(self)
    }

    /// Parses a command, refusing another format version.
    pub fn from_json(bytes: &[u8]) -> Result<Self, CommandFormatError> {
        let c: RobotCommand = serde_json::from_slice(bytes)?;
        if c.format != COMMAND_FORMAT {
            return Err(CommandFormatError::Version(c.format));
        }
        Ok(c)
    }
}

/// Why bytes are not a command this build reads.
#[derive(Debug, thiserror::Error)]
pub enum CommandFormatError {
    /// Not JSON of a command: an unknown verb, a missing or unknown field.
    #[error("not a command: {0}")]
    Json(#[from] serde_json::Error),
    /// Parsed, but `format` (given) is not [`COMMAND_FORMAT`].
    #[error("command format {0:?}, this build reads {COMMAND_FORMAT}")]
    Version(String),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_round_trip_with_the_documented_shape() {
        let c = RobotCommand::new(
            9,
            12.35,
            Some("s-1"),
            CommandBody::Point {
                pointing: Pointing::Casual,
                descriptive: true,
                x: 0.9,
                y: 3.0,
                utterance: "Over there we have the Sony.".into(),
            },
        );
        let j: serde_json::Value = serde_json::from_slice(&c.to_json()).unwrap();
        assert_eq!(j["verb"], "point");
        assert_eq!(j["pointing"], "casual");
        assert_eq!(j["format"], COMMAND_FORMAT);
        assert_eq!(RobotCommand::from_json(&c.to_json()).unwrap(), c);
        let other = String::from_utf8(c.to_json())
            .unwrap()
            .replace("hri.cmd/1", "hri.cmd/2");
        assert!(matches!(
            RobotCommand::from_json(other.as_bytes()),
            Err(CommandFormatError::Version(_))
        ));
        let go = RobotCommand::new(
            1,
            0.0,
            None,
            CommandBody::GoTo {
                x: 1.0,
                y: 2.0,
                theta: 0.5,
                replan: true,
            },
        );
        assert_eq!(go.body.verb(), "go_to");
        assert_eq!(RobotCommand::from_json(&go.to_json()).unwrap(), go);
    }
}
