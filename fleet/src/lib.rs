//! The fleet learner: ingest of session records from every shop into a
//! durable session store, the training schedule and promotion gate, the
//! model registry and the staged rollout, and the operator's admin
//! commands, all plugged into [`learner::Learner`].
//!
//! Architecture invariant: only `edge` and `fleet` know Zenoh; formats come
//! from `hri-shared`.

#![warn(missing_docs)]
#![cfg_attr(not(test), warn(clippy::unwrap_used))]

pub mod admin;
pub mod budget;
pub mod control;
pub mod gate;
pub mod ingest;
pub mod learner;
pub mod metrics;
pub mod plot;
pub mod probe;
pub mod registry;
pub mod rollout;
pub mod schedule;
pub mod serve;
pub mod sessions;
pub mod train;
