//! hri messages to ROS 2 messages and back, pure functions so the mapping
//! is tested without a network. Everything is in the store's `map` frame.

use hri_shared::command::{CommandBody, RobotCommand};
use hri_shared::feedback::{FeedbackEvent, RobotFeedback};
use hri_shared::sensor::{Role, TrackFrame, TrackedPerson};

use crate::msgs::{
    Header, People, Person, Point, PointStamped, Pose, PoseStamped, Quaternion, StringMsg, Time,
};

/// The frame of every coordinate the bridge sends.
pub const MAP_FRAME: &str = "map";

/// Below this speed (m/s) a person's velocity says nothing of their heading.
const STILL: f64 = 0.05;

/// One ROS 2 message a command becomes.
#[derive(Debug, Clone, PartialEq)]
pub enum Outgoing {
    /// A navigation goal (`go_to`).
    Goal(PoseStamped),
    /// A sentence to speak (`say`, and a pointing gesture's utterance).
    Say(StringMsg),
    /// Where to point (`point`).
    PointAt(PointStamped),
}

fn header(t: f64) -> Header {
    Header {
        stamp: Time::from_secs(t),
        frame_id: MAP_FRAME.to_owned(),
    }
}

/// The messages of one command, in the order to publish them.
pub fn command_to_ros(c: &RobotCommand) -> Vec<Outgoing> {
    match &c.body {
        CommandBody::Say { text } => vec![Outgoing::Say(StringMsg { data: text.clone() })],
        CommandBody::GoTo { x, y, theta, .. } => vec![Outgoing::Goal(PoseStamped {
            header: header(c.t),
            pose: Pose {
                position: Point {
                    x: *x,
                    y: *y,
                    z: 0.0,
                },
                orientation: Quaternion::yaw(*theta),
            },
        })],
        CommandBody::Point {
            x, y, utterance, ..
        } => vec![
            Outgoing::PointAt(PointStamped {
                header: header(c.t),
                point: Point {
                    x: *x,
                    y: *y,
                    z: 0.0,
                },
            }),
            Outgoing::Say(StringMsg {
                data: utterance.clone(),
            }),
        ],
    }
}

/// A tracker frame from `people_msgs/People`: `name` is the track id; the
/// tags `role` (`customer`, `shopkeeper`, `robot`, `unknown`; default
/// `customer`, what a shop's people tracker mostly sees) and `theta`
/// (radians) are read when present, else the heading is the direction of
/// the velocity (0 for someone standing still).
pub fn people_to_tracks(p: &People) -> Result<TrackFrame, String> {
    let people = p
        .people
        .iter()
        .map(person_to_track)
        .collect::<Result<Vec<_>, _>>()?;
    Ok(TrackFrame {
        t: p.header.stamp.secs(),
        people,
    })
}

fn person_to_track(p: &Person) -> Result<TrackedPerson, String> {
    let role = match p.tag("role") {
        None => Role::Customer,
        Some(r) => Role::ALL
            .into_iter()
            .find(|k| k.as_str() == r)
            .ok_or_else(|| {
                format!(
                    "person {:?}: role {r:?} is not one of customer, shopkeeper, robot, unknown",
                    p.name
                )
            })?,
    };
    let theta = match p.tag("theta") {
        Some(t) => t
            .parse::<f64>()
            .map_err(|_| format!("person {:?}: theta {t:?} is not a number", p.name))?,
        None if p.velocity.x.hypot(p.velocity.y) >= STILL => p.velocity.y.atan2(p.velocity.x),
        None => 0.0,
    };
    Ok(TrackedPerson {
        id: p.name.clone(),
        role,
        x: p.position.x,
        y: p.position.y,
        theta,
    })
}

/// The robot's localisation as feedback.
pub fn pose_to_feedback(p: &PoseStamped) -> RobotFeedback {
    RobotFeedback::new(
        p.header.stamp.secs(),
        FeedbackEvent::Pose {
            x: p.pose.position.x,
            y: p.pose.position.y,
            theta: p.pose.orientation.heading(),
        },
    )
}
