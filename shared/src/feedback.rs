//! What a robot's body reports back to its agent: JSON on
//! `<prefix>/<store>/<robot>/feedback`, format `hri.feedback/1`
//! (`docs/commands.md`, "Feedback"). Without it the agent dead-reckons
//! its robot from its own commands; with it, the robot's word wins.
//!
//! ```json
//! {"format": "hri.feedback/1", "t": 12.5, "event": "pose", "x": 1.2, "y": 3.0, "theta": 1.57}
//! {"format": "hri.feedback/1", "t": 14.1, "event": "speech_done"}
//! ```

use serde::{Deserialize, Serialize};

/// The only `format` value this build writes and reads.
pub const FEEDBACK_FORMAT: &str = "hri.feedback/1";

/// What happened; `event` in the JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case", deny_unknown_fields)]
pub enum FeedbackEvent {
    /// Where the robot is (its localisation), store map frame.
    Pose {
        /// Metres.
        x: f64,
        /// Metres.
        y: f64,
        /// Heading, radians.
        theta: f64,
    },
    /// The robot finished saying what it was told.
    SpeechDone,
}

/// One `hri.feedback/1` message.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotFeedback {
    /// Always [`FEEDBACK_FORMAT`].
    pub format: String,
    /// Seconds, the robot's clock (its message stamp); kept for logs,
    /// the agent applies feedback when it arrives.
    pub t: f64,
    /// The event and its fields.
    #[serde(flatten)]
    pub event: FeedbackEvent,
}

impl RobotFeedback {
    /// A message of the current format.
    pub fn new(t: f64, event: FeedbackEvent) -> Self {
        Self {
            format: FEEDBACK_FORMAT.to_owned(),
            t,
            event,
        }
    }

    /// The JSON message as published.
    pub fn to_json(&self) -> Vec<u8> {
        crate::encode::json(self)
    }

    /// Parses a message, refusing another format version.
    pub fn from_json(bytes: &[u8]) -> Result<Self, FeedbackFormatError> {
        let f: RobotFeedback = serde_json::from_slice(bytes)?;
        if f.format != FEEDBACK_FORMAT {
            return Err(FeedbackFormatError::Version(f.format));
        }
        Ok(f)
    }
}

/// Why bytes are not feedback this build reads.
#[derive(Debug, thiserror::Error)]
pub enum FeedbackFormatError {
    /// Not JSON of a feedback message: an unknown event, a missing field.
    #[error("not robot feedback: {0}")]
    Json(#[from] serde_json::Error),
    /// Parsed, but `format` (given) is not [`FEEDBACK_FORMAT`].
    #[error("feedback format {0:?}, this build reads {FEEDBACK_FORMAT}")]
    Version(String),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn feedback_round_trips_and_refuses_other_versions() {
        let f = RobotFeedback::new(
            12.5,
            FeedbackEvent::Pose {
                x: 1.2,
                y: 3.0,
                theta: 1.5,
            },
        );
        let json = f.to_json();
        assert_eq!(RobotFeedback::from_json(&json).unwrap(), f);
        let text = String::from_utf8(json).unwrap();
        assert!(text.contains("\"event\":\"pose\""), "{text}");
        let other = text.replace("hri.feedback/1", "hri.feedback/2");
        assert!(matches!(
            RobotFeedback::from_json(other.as_bytes()),
            Err(FeedbackFormatError::Version(v)) if v == "hri.feedback/2"
        ));
        let done = br#"{"format":"hri.feedback/1","t":3.0,"event":"speech_done"}"#;
        assert_eq!(
            RobotFeedback::from_json(done).unwrap().event,
            FeedbackEvent::SpeechDone
        );
        assert!(
            RobotFeedback::from_json(br#"{"format":"hri.feedback/1","t":3.0,"event":"fly"}"#)
                .is_err()
        );
    }
}
