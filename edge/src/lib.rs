//! The shop agent: sensor sources (replay, live Zenoh, in-process
//! messages), sensor logs on disk, the robot's decision loop ([`brain`])
//! and, with the `sim` feature, its closed loop with the simulated shop
//! (`closed_loop`) and the simulator as a source, the
//! durable outbox of finished records and the uplink that drains it to the
//! fleet learner, the model receiver that follows the fleet's rollout, and
//! the status a robot reports.
//!
//! Architecture invariant: the agent reads sensor input only through a
//! [`Source`], so every message it sees passed the sanitizer; it
//! never reads `/hri/truth`. Only `net`, `edge`, `fleet` and `ros2` know
//! Zenoh; formats come from `hri-shared`.

#![cfg_attr(not(test), warn(clippy::unwrap_used))]
// One path per item (the ripgrep crates' shape): the agent's parts are
// private modules re-exported here. Three stay public, read as
// namespaces: `brain`, the decision loop, whose vocabulary (`Command`,
// `Trigger`, `Pending`, `Product`, `Change`) is its own and would collide
// at the root; `log`, the sensor and visit log files (`log::read_log`,
// `log::rebuild`, `log::foxglove`); `metrics`, the metric names.
mod agent;
pub mod brain;
#[cfg(feature = "sim")]
mod closed_loop;
pub mod log;
pub mod metrics;
#[cfg(feature = "sim")]
mod misses;
mod models;
mod outbox;
mod source;
mod status;
mod uplink;

pub use agent::{
    Agent, AgentReport, AgentSetup, AgentStats, DROP_RULE, Latencies, LogOutcome, LogRecovery,
    Produced, Wiring, recover_dir, run,
};
#[cfg(feature = "sim")]
pub use closed_loop::{LoopStats, RobotClerk, RobotStats, WriteError, run_robot};
#[cfg(feature = "sim")]
pub use misses::{Cause as MissCause, Misses};
pub use models::{
    DEFAULT_MAX_BUNDLE_BYTES, Installed, ModelError, ModelReceiver, OperatorModel, ReceiverConfig,
    ReceiverStatus, fetch, install, load_last_good, load_operator_model,
};
pub use outbox::{Outbox, OutboxError, Pending, RejectedEntry};
pub use source::{
    Gate, LiveSource, MemorySource, Pacing, ReplaySource, Source, SourceCounters, SourceEnd,
    SourceError, SourceOptions, SourceResult,
};
#[cfg(feature = "sim")]
pub use source::{SimSourceError, sim_log, sim_sources};
pub use status::{StatusBoard, StatusError, StatusServer, already_alive, contested};
pub use uplink::{Backoff, SendError, Uplink, UplinkConfig, UplinkEvent, UplinkStatus, send_once};
