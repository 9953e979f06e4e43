//! The shop agent: sensor sources (replay, live Zenoh, in-process
//! simulator), sensor logs on disk, and, later, the live loop, inference
//! and uplink.
//!
//! Architecture invariant: the agent reads sensor input only through a
//! [`source::Source`], so every message it sees passed the sanitizer; it
//! never reads `/hri/truth`.

pub mod log;
pub mod source;
pub mod zenoh_config;
