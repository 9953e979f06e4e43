//! Recorded input: a sensor log replayed from MCAP, or typed messages from
//! the in-process simulator, delivered fast or paced on tokio's clock.

use std::path::Path;
use std::time::Duration;

use hri_shared::sensor::{SensorMessage, SensorStats, Topic};
use tokio::sync::mpsc;
use tokio::time::Instant;

use super::{Gate, Pacing, SourceCounters, SourceEnd, SourceOptions};
use crate::log::{self, LogContents, LogEntry, LogError};

/// Longest wait between two messages; a gap beyond is a broken clock.
const MAX_DELAY: Duration = Duration::from_secs(365 * 24 * 3600);

/// A sensor log, read fully into memory, replayed in log-time order.
pub struct ReplaySource {
    entries: Vec<LogEntry>,
    pacing: Pacing,
    opts: SourceOptions,
    counters: SourceCounters,
}

impl ReplaySource {
    /// Reads the log; a damaged tail is logged and the rest replayed.
    pub fn open(path: &Path, pacing: Pacing, opts: SourceOptions) -> Result<Self, LogError> {
        let contents = log::read_log(path)?;
        if let Some(d) = &contents.damage {
            tracing::warn!(log = %path.display(), "damaged sensor log: {d}");
        }
        Ok(Self::new(contents, pacing, opts))
    }

    /// A replay of a log already read.
    pub fn new(contents: LogContents, pacing: Pacing, opts: SourceOptions) -> Self {
        Self {
            entries: contents.entries,
            pacing,
            opts,
            counters: SourceCounters::default(),
        }
    }

    /// The counters, readable while it runs.
    pub fn counters(&self) -> SourceCounters {
        self.counters.clone()
    }

    /// Sends every message through the gate at the pacing's speed; ends when the
    /// log does or the receiver is dropped.
    pub async fn run(self, tx: mpsc::Sender<SensorMessage>) -> (SourceEnd, SensorStats) {
        let mut gate = Gate::new(&self.opts, self.counters.clone(), "replay");
        let mut pacer = Pacer::new(self.pacing);
        for e in &self.entries {
            if !pacer.wait(e.log_time, &tx).await {
                return (SourceEnd::ReceiverClosed, gate.stats());
            }
            if let Some(m) = gate.bytes(Topic::from_name(&e.topic), &e.topic, &e.data)
                && tx.send(m).await.is_err()
            {
                return (SourceEnd::ReceiverClosed, gate.stats());
            }
        }
        (SourceEnd::Exhausted, gate.stats())
    }

    /// Replays as fast as possible into `f`, without a channel or a
    /// runtime: what summaries and evaluation tools want.
    pub fn for_each(self, mut f: impl FnMut(SensorMessage)) -> SensorStats {
        let mut gate = Gate::new(&self.opts, self.counters.clone(), "replay");
        for e in &self.entries {
            if let Some(m) = gate.bytes(Topic::from_name(&e.topic), &e.topic, &e.data) {
                f(m);
            }
        }
        gate.stats()
    }
}

/// Typed messages made in process (the simulator), in time order.
pub struct MemorySource {
    messages: Box<dyn Iterator<Item = SensorMessage> + Send>,
    pacing: Pacing,
    opts: SourceOptions,
    counters: SourceCounters,
}

impl MemorySource {
    /// A source of `messages` in time order.
    pub fn new(
        messages: impl IntoIterator<Item = SensorMessage, IntoIter: Send + 'static>,
        pacing: Pacing,
        opts: SourceOptions,
    ) -> Self {
        Self {
            messages: Box::new(messages.into_iter()),
            pacing,
            opts,
            counters: SourceCounters::default(),
        }
    }

    /// The counters, readable while it runs.
    pub fn counters(&self) -> SourceCounters {
        self.counters.clone()
    }

    /// Sends every message through the gate at the pacing's speed; ends when the
    /// iterator does or the receiver is dropped.
    pub async fn run(self, tx: mpsc::Sender<SensorMessage>) -> (SourceEnd, SensorStats) {
        let mut gate = Gate::new(&self.opts, self.counters.clone(), "memory");
        let mut pacer = Pacer::new(self.pacing);
        for m in self.messages {
            // A message without a valid time is not waited for: the gate
            // rejects it anyway.
            if let Some(ns) = m.log_time_ns()
                && !pacer.wait(ns, &tx).await
            {
                return (SourceEnd::ReceiverClosed, gate.stats());
            }
            if let Some(m) = gate.message(m)
                && tx.send(m).await.is_err()
            {
                return (SourceEnd::ReceiverClosed, gate.stats());
            }
        }
        (SourceEnd::Exhausted, gate.stats())
    }
}

/// Waits until a log time is due: the first message is due at once, the
/// others `(log time - first log time) / speed` later.
pub(crate) struct Pacer {
    pacing: Pacing,
    origin: Option<(Instant, u64)>,
}

impl Pacer {
    pub(crate) fn new(pacing: Pacing) -> Self {
        Self {
            pacing,
            origin: None,
        }
    }

    /// When a message of `log_time` is due; `None` when not pacing.
    pub(crate) fn due(&mut self, log_time: u64) -> Option<Instant> {
        let (start, first) = *self.origin.get_or_insert((Instant::now(), log_time));
        let delay = self.pacing.delay(log_time.saturating_sub(first))?;
        Some(
            start
                .checked_add(delay.min(MAX_DELAY))
                .unwrap_or_else(Instant::now),
        )
    }

    /// Waits until `log_time` is due; false when the receiver went away.
    async fn wait<T>(&mut self, log_time: u64, tx: &mpsc::Sender<T>) -> bool {
        match self.due(log_time) {
            None => !tx.is_closed(),
            Some(due) => tokio::select! {
                () = tokio::time::sleep_until(due) => true,
                () = tx.closed() => false,
            },
        }
    }
}
