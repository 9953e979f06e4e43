//! The fleet learner: ingest of session records from every shop into a
//! durable session store, the training schedule and promotion gate, the
//! model registry and the staged rollout, and the operator's admin
//! commands, all plugged into [`Learner`].
//!
//! Architecture invariant: only `net`, `edge`, `fleet` and `ros2` know
//! Zenoh; formats come from `hri-shared`.

#![cfg_attr(not(test), warn(clippy::unwrap_used))]

// One path per item (the ripgrep crates' shape). The learner's parts
// whose users name types (the learner, its sessions, registry, rollout,
// schedule, control, budget, plots) are private modules re-exported here.
// The stages read as namespaces stay public, their functions named for the
// stage: `admin::request`, `gate::decide`, `ingest::serve`,
// `probe::canaries`, `serve::registry`, `train::run`, and `metrics`, the
// metric names.
pub mod admin;
mod budget;
mod control;
pub mod gate;
pub mod ingest;
mod learner;
pub mod metrics;
mod plot;
pub mod probe;
mod registry;
mod rollout;
mod schedule;
pub mod serve;
mod sessions;
pub mod train;

pub use budget::{Budget, Permit};
pub use control::{Command, Control, Reply, Shared, Snapshot};
pub use learner::{Learner, LearnerConfig, LearnerError};
pub use plot::{LineChart, Series};
pub use registry::{Registry, RegistryError, version_number};
pub use rollout::{Change, Health, RolloutError, RolloutState, Stage};
pub use schedule::{Clock, ManualClock, Schedule, SystemClock, Trigger, parse_time_of_day};
pub use sessions::{
    Incoming, JOURNAL, PutOutcome, Recovery, SessionEntry, SessionFilter, SessionStore, StoreError,
    relative_path,
};
