//! ROS 2 over Zenoh without a ROS install: the rmw_zenoh conventions (data
//! keys per domain, topic, type and type hash; `@ros2_lv` liveliness
//! tokens for discovery; CDR payloads) spoken directly, so a ROS 2 robot
//! using `rmw_zenoh_cpp` takes hri's commands as standard messages and
//! reports back. See `docs/ros2.md`.

#![warn(missing_docs)]
#![cfg_attr(not(test), warn(clippy::unwrap_used))]

pub mod bridge;
pub mod cdr;
pub mod graph;
pub mod humans;
pub mod msgs;
pub mod translate;
pub mod type_hash;

pub use bridge::{Bridge, BridgeConfig, BridgeCounts, Topics};

#[cfg(test)]
mod tests;
