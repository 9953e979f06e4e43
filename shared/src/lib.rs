//! The vocabulary every `hri` crate shares: the session record (the fleet
//! learner's only input), the sensor log an edge reads, the Zenoh wire
//! envelope, key expressions, the deictic scene format and the project's
//! configuration files.
//!
//! Architecture invariant: this is the only crate that defines a file or
//! wire format. It knows nothing of Zenoh sessions, models or clocks and
//! stays dependency-light so that every tool can read a record.

#![cfg_attr(not(test), warn(clippy::unwrap_used))]

// Public modules, each read as a namespace: one module per format of
// docs/ (`record::Session`, `bundle::encode`, `envelope::decode`,
// `keys::Keys`), and the formats share item names (`MAGIC`, `encode`,
// `decode`, `Source`), so a flat root would have to rename them. Nothing is
// re-exported at the root, so every item still has one path; modules with
// parts (`record`, `sensor`, `config`) keep those parts private and
// re-export them.
pub mod bundle;
pub mod command;
pub mod config;
pub mod deictic;
pub mod dir_lock;
pub mod durable;
pub mod encode;
pub mod envelope;
pub mod eval;
pub mod feedback;
pub mod geometry;
pub mod ids;
pub mod json_schema;
pub mod keys;
pub mod record;
pub mod sensor;
pub mod signing;
pub mod status;
pub mod wire;
