//! The vocabulary every `hri` crate shares: the session record (the fleet
//! learner's only input), the sensor log an edge reads, the Zenoh wire
//! envelope, key expressions, the deictic scene format and the project's
//! configuration files.
//!
//! Architecture invariant: this is the only crate that defines a file or
//! wire format. It knows nothing of Zenoh sessions, models or clocks and
//! stays dependency-light so that every tool can read a record.

#![warn(missing_docs)]
#![cfg_attr(not(test), warn(clippy::unwrap_used))]

pub mod bundle;
pub mod command;
pub mod config;
pub mod deictic;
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
