//! The shop agent. So far: the durable outbox of finished records, the
//! uplink that drains it to the fleet learner, the model receiver that
//! follows the fleet's rollout, and the status a robot reports.
//!
//! Architecture invariant: only `edge` and `fleet` know Zenoh; formats come
//! from `hri-shared`.

pub mod models;
pub mod net;
pub mod outbox;
pub mod status;
pub mod uplink;
