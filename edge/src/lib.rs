//! The shop agent: sensor sources (replay, live Zenoh, in-process
//! messages), sensor logs on disk, the robot's decision loop ([`brain`])
//! and, with the `sim` feature, its closed loop with the simulated shop
//! (`closed_loop`) and the simulator as a source, the
//! durable outbox of finished records and the uplink that drains it to the
//! fleet learner, the model receiver that follows the fleet's rollout, and
//! the status a robot reports.
//!
//! Architecture invariant: the agent reads sensor input only through a
//! [`source::Source`], so every message it sees passed the sanitizer; it
//! never reads `/hri/truth`. Only `edge` and `fleet` know Zenoh; formats
//! come from `hri-shared`.

#![cfg_attr(not(test), warn(clippy::unwrap_used))]
// Each module but `log` warns on a missing doc (`#![warn(missing_docs)]`
// at its top); once `log` is documented too, one crate-level attribute
// replaces them.

pub mod agent;
pub mod brain;
#[cfg(feature = "sim")]
pub mod closed_loop;
pub mod log;
pub mod metrics;
#[cfg(feature = "sim")]
pub mod misses;
pub mod models;
pub mod outbox;
pub mod source;
pub mod status;
pub mod uplink;
