//! The shop agent. So far: the durable outbox of finished records and the
//! uplink that drains it to the fleet learner.
//!
//! Architecture invariant: only `edge` and `fleet` know Zenoh; formats come
//! from `hri-shared`.

pub mod net;
pub mod outbox;
pub mod uplink;
