//! Where the agent's sensor messages come from: a replayed MCAP log, live
//! Zenoh keys, or messages built in process (the simulator). Every source
//! passes its input through one
//! [`Sanitizer`](hri_shared::sensor::Sanitizer) and delivers only accepted
//! messages into a tokio mpsc channel, in arrival (or log-time) order.

mod gate;
mod replay;
#[cfg(feature = "sim")]
mod sim;
mod zenoh_live;

use std::sync::{Arc, Mutex};
use std::time::Duration;

use hri_shared::sensor::{Limits, SensorMessage, SensorStats};
use tokio::sync::mpsc;

pub use gate::Gate;
pub(crate) use replay::Pacer;
pub use replay::{MemorySource, ReplaySource};
#[cfg(feature = "sim")]
pub use sim::{SimSourceError, sim_log, sim_sources};
pub use zenoh_live::LiveSource;

/// How fast a recorded stream is delivered.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pacing {
    /// As fast as the receiver takes them.
    Fast,
    /// At recorded speed times `speed` (2.0: twice as fast), on tokio's
    /// clock, so a test with paused time runs instantly and exactly.
    RealTime {
        /// Multiplier of the recorded pace; positive.
        speed: f64,
    },
}

impl Pacing {
    /// Real time at `speed`, which must be a positive finite factor.
    pub fn real_time(speed: f64) -> Result<Self, SourceError> {
        if speed.is_finite() && speed > 0.0 {
            Ok(Pacing::RealTime { speed })
        } else {
            Err(SourceError::BadSpeed { speed })
        }
    }

    /// How long after the first message one `dt_ns` later is due.
    pub fn delay(self, dt_ns: u64) -> Option<Duration> {
        match self {
            Pacing::Fast => None,
            Pacing::RealTime { speed } => Some(
                Duration::try_from_secs_f64(dt_ns as f64 * 1e-9 / speed).unwrap_or(Duration::MAX),
            ),
        }
    }
}

/// What every source is configured with.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SourceOptions {
    /// Bounds the sanitizer holds each message to.
    pub limits: Limits,
    /// Deliver `/hri/truth` too (evaluation tools); an agent never does.
    pub include_truth: bool,
}

/// Accepted and skipped counts of a running source, readable from any task
/// (the agent's status queryable) while the source runs.
#[derive(Debug, Clone, Default)]
pub struct SourceCounters(Arc<Mutex<SensorStats>>);

impl SourceCounters {
    /// The counts as last published by the source.
    pub fn snapshot(&self) -> SensorStats {
        // A poisoned lock still holds valid counters: they are plain integers.
        *self.0.lock().unwrap_or_else(|p| p.into_inner())
    }

    fn publish(&self, stats: &SensorStats) {
        *self.0.lock().unwrap_or_else(|p| p.into_inner()) = *stats;
    }
}

/// Why a source stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SourceEnd {
    /// A replay delivered its last message.
    Exhausted,
    /// The receiver was dropped: the agent is shutting down.
    ReceiverClosed,
    /// The live subscription ended (the Zenoh session closed).
    Disconnected,
}

/// A source failed to start.
#[derive(Debug, thiserror::Error)]
pub enum SourceError {
    /// A replay speed of zero, negative or not a number.
    #[error("replay speed must be a positive number, got {speed}")]
    BadSpeed {
        /// The speed given.
        speed: f64,
    },
    /// The sensor log could not be read.
    #[error(transparent)]
    Log(#[from] crate::log::LogError),
    /// The store or prefix does not make a key.
    #[error("bad key: {0}")]
    Key(#[from] hri_shared::ids::IdError),
    /// The live subscription could not be declared.
    #[error("zenoh: {0}")]
    Zenoh(zenoh::Error),
    /// The Zenoh session could not be opened.
    #[error(transparent)]
    Open(#[from] hri_net::OpenError),
}

/// How a source ended, and its final counts.
pub type SourceResult = Result<(SourceEnd, SensorStats), SourceError>;

/// One of the sources; the agent's live loop only sees the channel.
pub enum Source {
    /// An MCAP sensor log.
    Replay(ReplaySource),
    /// The shop's live Zenoh keys.
    Live(LiveSource),
    /// Typed messages from the in-process simulator.
    Memory(MemorySource),
}

impl Source {
    /// The source's counters, readable while it runs.
    pub fn counters(&self) -> SourceCounters {
        match self {
            Source::Replay(s) => s.counters(),
            Source::Live(s) => s.counters(),
            Source::Memory(s) => s.counters(),
        }
    }

    /// Delivers accepted messages into `tx` until the input ends or the
    /// receiver is dropped; returns the final counts.
    pub async fn run(self, tx: mpsc::Sender<SensorMessage>) -> SourceResult {
        match self {
            Source::Replay(s) => Ok(s.run(tx).await),
            Source::Live(s) => s.run(tx).await,
            Source::Memory(s) => Ok(s.run(tx).await),
        }
    }

    /// [`Self::run`] on its own task, with a channel of `capacity`.
    pub fn spawn(
        self,
        capacity: usize,
    ) -> (
        mpsc::Receiver<SensorMessage>,
        SourceCounters,
        tokio::task::JoinHandle<SourceResult>,
    ) {
        let (tx, rx) = mpsc::channel(capacity.max(1));
        let counters = self.counters();
        (rx, counters, tokio::spawn(self.run(tx)))
    }
}
