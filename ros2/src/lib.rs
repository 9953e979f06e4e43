//! ROS 2 over Zenoh without a ROS install: the rmw_zenoh conventions (data
//! keys per domain, topic, type and type hash; `@ros2_lv` liveliness
//! tokens for discovery; CDR payloads) spoken directly, so a ROS 2 robot
//! using `rmw_zenoh_cpp` takes hri's commands as standard messages and
//! reports back. See `docs/ros2.md`.

#![cfg_attr(not(test), warn(clippy::unwrap_used))]

// One path per item (the ripgrep crates' shape): the bridge's parts are
// private modules re-exported here. Three stay public, read as
// namespaces: `msgs`, the ROS message types as ROS names them
// (`msgs::PoseStamped`); `cdr`, the payload encoding (`cdr::encode`);
// `graph`, rmw_zenoh's key and liveliness conventions (`graph::topic_key`).
mod bridge;
pub mod cdr;
pub mod graph;
mod humans;
pub mod msgs;
mod translate;
mod type_hash;

pub use bridge::{Bridge, BridgeConfig, BridgeCounts, BridgeError, Topics, rep155};
pub use humans::{Humans, PERSON_FRAME_PREFIX};
pub use translate::{MAP_FRAME, Outgoing, command_to_ros, people_to_tracks, pose_to_feedback};
pub use type_hash::{FieldType, MissingType, TypeDescription, type_hash};

#[cfg(test)]
mod tests;
