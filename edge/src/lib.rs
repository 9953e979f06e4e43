//! The shop agent: sensor sources (replay, live Zenoh, in-process
//! simulator), sensor logs on disk, the durable outbox of finished records
//! and the uplink that drains it to the fleet learner.
//!
//! Architecture invariant: the agent reads sensor input only through a
//! [`source::Source`], so every message it sees passed the sanitizer; it
//! never reads `/hri/truth`. Only `edge` and `fleet` know Zenoh; formats
//! come from `hri-shared`.

pub mod log;
pub mod net;
pub mod outbox;
pub mod source;
pub mod uplink;
