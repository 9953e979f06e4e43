//! The uplink task: drains the [`Outbox`] to the fleet learner over Zenoh,
//! oldest record first, up to [`UplinkConfig::in_flight`] queries at a
//! time. Why several: the learner makes what arrives together durable with
//! one flush, so an edge that waited for each answer before the next send
//! would hand it one record per flush; the records are independent (each
//! is stored once by session id), so their answers may come in any order.
//!
//! Each record is a query with a timeout. When the learner does not answer
//! (down, unreachable, too slow), the task waits with exponential backoff,
//! capped, and tries the same record again: a shop keeps working offline
//! and the backlog drains in order when the learner returns. Zenoh itself
//! reconnects the link in the background.

use std::time::Duration;

use hri_shared::envelope;
use hri_shared::wire::IngestReply;
use tokio::sync::{broadcast, watch};
use tokio::task::JoinHandle;

use crate::outbox::Outbox;

/// Extra wait beyond the query timeout for Zenoh's own timeout reply.
const GRACE: Duration = Duration::from_millis(500);
/// Default of [`UplinkConfig::in_flight`]: one at a time. Eight fill the
/// learner's group commits better (49,000 against 34,000 actions/s from
/// 50 edges over TLS, `ingest_bench`), but Zenoh 1.10's TLS link reads
/// and writes one rustls stream from two tasks at once (eclipse-zenoh
/// issue 2557, open), and with eight in flight per edge the benchmark's
/// process died of it (an invalid instruction on Zenoh's `tx-0` thread)
/// in 2 of 5 runs; one at a time it has not. Raise it once Zenoh is fixed.
pub const IN_FLIGHT: usize = 1;

/// How the uplink sends and retries.
#[derive(Debug, Clone, PartialEq)]
pub struct UplinkConfig {
    /// How long the learner has to store and answer one record.
    pub query_timeout: Duration,
    /// First wait after a failed attempt; doubles up to `backoff_max`.
    pub backoff_min: Duration,
    /// Longest wait between attempts.
    pub backoff_max: Duration,
    /// Records sent and not yet answered, at most (1: one at a time).
    pub in_flight: usize,
}

impl Default for UplinkConfig {
    fn default() -> Self {
        Self {
            query_timeout: Duration::from_secs(10),
            backoff_min: Duration::from_millis(250),
            backoff_max: Duration::from_secs(30),
            in_flight: IN_FLIGHT,
        }
    }
}

/// For `status` queryables and the console.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct UplinkStatus {
    /// Records waiting in the outbox.
    pub depth: usize,
    /// Records the learner stored.
    pub stored: u64,
    /// Records it already had.
    pub duplicates: u64,
    /// Records it refused (moved to `rejected/`).
    pub rejected: u64,
    /// Attempts that got no verdict (no learner, timeout, learner error).
    pub failures: u64,
    /// Whether the last attempt reached a learner.
    pub reachable: bool,
    /// The last attempt's error, `None` after a verdict.
    pub last_error: Option<String>,
}

/// What happened to one attempt.
#[derive(Debug, Clone, PartialEq)]
pub enum UplinkEvent {
    /// The learner has the record (`Stored` or `Duplicate`); it left the outbox.
    Acked {
        /// The record's outbox sequence number.
        seq: u64,
        /// The record key it was sent on.
        key: String,
        /// The learner's verdict.
        reply: IngestReply,
        /// From the send to the verdict.
        took: Duration,
    },
    /// The learner refused the record (`reason`); it moved to `rejected/`.
    Rejected {
        /// The record's outbox sequence number.
        seq: u64,
        /// The record key it was sent on.
        key: String,
        /// The learner's reason; the record moved to `rejected/`.
        reason: String,
    },
    /// No verdict; the record stays and is retried after `retry_in`.
    Failed {
        /// The record's outbox sequence number.
        seq: u64,
        /// Why no verdict came.
        error: String,
        /// The backoff before the next attempt.
        retry_in: Duration,
    },
}

/// Why one send got no verdict.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SendError {
    /// No queryable matched the key (no learner reachable).
    #[error("no learner answers on this key")]
    NoLearner,
    /// No answer within the query timeout.
    #[error("the learner did not answer within {0:?}")]
    Timeout(Duration),
    /// The learner answered with an error reply (it could not store the record); retried.
    #[error("the learner could not store the record: {0}")]
    LearnerError(String),
    /// The reply is not an `IngestReply` envelope.
    #[error("the learner's reply cannot be read: {0}")]
    BadReply(String),
    /// The query could not be sent.
    #[error("zenoh: {0}")]
    Zenoh(String),
}

/// Sends one payload as a query and waits for the learner's verdict.
pub async fn send_once(
    session: &zenoh::Session,
    key: &str,
    payload: Vec<u8>,
    timeout: Duration,
) -> Result<IngestReply, SendError> {
    let replies = session
        .get(key)
        .payload(payload)
        .timeout(timeout)
        .await
        .map_err(|e| SendError::Zenoh(e.to_string()))?;
    let reply = match tokio::time::timeout(timeout + GRACE, replies.recv_async()).await {
        Err(_) => return Err(SendError::Timeout(timeout)),
        Ok(Err(_)) => return Err(SendError::NoLearner),
        Ok(Ok(r)) => r,
    };
    match reply.result() {
        Ok(sample) => envelope::decode::<IngestReply>(&sample.payload().to_bytes())
            .map_err(|e| SendError::BadReply(e.to_string())),
        Err(e) => {
            let text = String::from_utf8_lossy(&e.payload().to_bytes()).into_owned();
            if text == "Timeout" {
                Err(SendError::Timeout(timeout))
            } else {
                Err(SendError::LearnerError(text))
            }
        }
    }
}

/// Capped exponential backoff.
#[derive(Debug, Clone)]
pub struct Backoff {
    min: Duration,
    max: Duration,
    next: Duration,
}

impl Backoff {
    /// Waits from `min`, doubling to at most `max` (raised to `min` if below).
    pub fn new(min: Duration, max: Duration) -> Self {
        Self {
            min,
            max: max.max(min),
            next: min,
        }
    }

    /// The wait before the next attempt; each call doubles the following one.
    pub fn next_wait(&mut self) -> Duration {
        let w = self.next;
        self.next = (self.next * 2).min(self.max);
        w
    }

    /// Back to `min`, after a success.
    pub fn reset(&mut self) {
        self.next = self.min;
    }
}

/// A running uplink task.
pub struct Uplink {
    outbox: Outbox,
    status: watch::Receiver<UplinkStatus>,
    events: broadcast::Sender<UplinkEvent>,
    stop: watch::Sender<bool>,
    task: JoinHandle<()>,
}

impl Uplink {
    /// Starts draining `outbox` over `session`. The receiver is subscribed
    /// before the first attempt.
    pub fn spawn(
        session: zenoh::Session,
        outbox: Outbox,
        cfg: UplinkConfig,
    ) -> (Self, broadcast::Receiver<UplinkEvent>) {
        let (events, rx) = broadcast::channel(4096);
        let (status_tx, status) = watch::channel(UplinkStatus {
            depth: outbox.depth(),
            ..Default::default()
        });
        let (stop, stop_rx) = watch::channel(false);
        let task = tokio::spawn(drain(
            session,
            outbox.clone(),
            cfg,
            status_tx,
            events.clone(),
            stop_rx,
        ));
        let up = Self {
            outbox,
            status,
            events,
            stop,
            task,
        };
        (up, rx)
    }

    /// The current status, with the outbox depth read now.
    pub fn status(&self) -> UplinkStatus {
        let mut s = self.status.borrow().clone();
        s.depth = self.outbox.depth();
        s
    }

    /// Follows the status as it changes.
    pub fn watch_status(&self) -> watch::Receiver<UplinkStatus> {
        self.status.clone()
    }

    /// A new receiver of attempt events from now on.
    pub fn subscribe(&self) -> broadcast::Receiver<UplinkEvent> {
        self.events.subscribe()
    }

    /// Stops after the attempt in flight (its record stays if unanswered).
    pub async fn stop(self) {
        let _ = self.stop.send(true);
        let _ = self.task.await;
    }
}

/// One answered (or failed) send: its entry, when it was sent, the result.
type Sent = (
    u64,
    String,
    std::time::Instant,
    Result<IngestReply, SendError>,
);

async fn drain(
    session: zenoh::Session,
    outbox: Outbox,
    cfg: UplinkConfig,
    status: watch::Sender<UplinkStatus>,
    events: broadcast::Sender<UplinkEvent>,
    mut stop: watch::Receiver<bool>,
) {
    let mut backoff = Backoff::new(cfg.backoff_min, cfg.backoff_max);
    let update = |f: &dyn Fn(&mut UplinkStatus)| {
        status.send_modify(|s| {
            f(s);
            s.depth = outbox.depth();
        })
    };
    let window = cfg.in_flight.max(1);
    // Sends in flight (dropped at stop: their records stay queued).
    let mut sends: tokio::task::JoinSet<Sent> = tokio::task::JoinSet::new();
    let mut flying = std::collections::BTreeSet::new();
    loop {
        if *stop.borrow() {
            break;
        }
        let mut failed = None;
        while sends.len() < window {
            match outbox.oldest_except(&flying) {
                Ok(Some(p)) => {
                    flying.insert(p.seq);
                    let (s, timeout) = (session.clone(), cfg.query_timeout);
                    sends.spawn(async move {
                        let t0 = std::time::Instant::now();
                        let r = send_once(&s, &p.key, p.payload, timeout).await;
                        (p.seq, p.key, t0, r)
                    });
                }
                Ok(None) => break,
                Err(e) => {
                    failed = Some(e);
                    break;
                }
            }
        }
        if let Some(e) = failed.filter(|_| sends.is_empty()) {
            let wait = backoff.next_wait();
            tracing::error!("outbox: {e}; retrying in {wait:?}");
            update(&|s| s.last_error = Some(e.to_string()));
            tokio::select! {
                _ = tokio::time::sleep(wait) => continue,
                _ = stop.wait_for(|s| *s) => break,
            }
        }
        if sends.is_empty() {
            update(&|_| {});
            tokio::select! {
                _ = outbox.changed() => continue,
                _ = stop.wait_for(|s| *s) => break,
            }
        }
        let joined = tokio::select! {
            r = sends.join_next() => r,
            _ = stop.wait_for(|s| *s) => break,
        };
        let Some(Ok((seq, key, t0, sent))) = joined else {
            // A send task panicked: its entry is still queued but unknown
            // here; forget every claim so the next round resends it.
            if sends.is_empty() {
                flying.clear();
            }
            continue;
        };
        flying.remove(&seq);
        let done = match sent {
            // A conflict is set aside like a rejection (kept, never
            // deleted, not resent), its reason saying so.
            Ok(IngestReply::Rejected { reason } | IngestReply::Conflict { reason }) => {
                outbox.reject(seq, &reason).map(|()| {
                    tracing::warn!("learner rejected {key}: {reason}");
                    metrics::counter!(crate::metrics::UPLINK_REPLIES, "reply" => "rejected")
                        .increment(1);
                    update(&|s| {
                        s.rejected += 1;
                        s.reachable = true;
                    });
                    UplinkEvent::Rejected {
                        seq,
                        key: key.clone(),
                        reason,
                    }
                })
            }
            Ok(reply) => remove(&outbox, seq).await.map(|()| {
                let dup = reply == IngestReply::Duplicate;
                let name = if dup { "duplicate" } else { "stored" };
                metrics::counter!(crate::metrics::UPLINK_REPLIES, "reply" => name).increment(1);
                update(&|s| {
                    if dup {
                        s.duplicates += 1;
                    } else {
                        s.stored += 1;
                    }
                    s.reachable = true;
                    s.last_error = None;
                });
                UplinkEvent::Acked {
                    seq,
                    key: key.clone(),
                    reply,
                    took: t0.elapsed(),
                }
            }),
            Err(e) => {
                let retry_in = backoff.next_wait();
                metrics::counter!(crate::metrics::UPLINK_RETRIES).increment(1);
                tracing::debug!("sending {key} failed: {e}; retry in {retry_in:?}");
                let reached = matches!(e, SendError::LearnerError(_) | SendError::BadReply(_));
                update(&|s| {
                    s.failures += 1;
                    s.reachable = reached;
                    s.last_error = Some(e.to_string());
                });
                let _ = events.send(UplinkEvent::Failed {
                    seq,
                    error: e.to_string(),
                    retry_in,
                });
                tokio::select! {
                    _ = tokio::time::sleep(retry_in) => continue,
                    _ = stop.wait_for(|s| *s) => break,
                }
            }
        };
        match done {
            Ok(ev) => {
                backoff.reset();
                let _ = events.send(ev);
            }
            Err(e) => {
                let wait = backoff.next_wait();
                tracing::error!("outbox: {e}; retrying in {wait:?}");
                tokio::time::sleep(wait).await;
            }
        }
    }
}

/// [`Outbox::remove`] on a blocking thread: an unlink waits for the file
/// system (and for a discard on some mounts), which must not stall the
/// executor that also runs the agent.
async fn remove(outbox: &Outbox, seq: u64) -> Result<(), crate::outbox::OutboxError> {
    let o = outbox.clone();
    match tokio::task::spawn_blocking(move || o.remove(seq)).await {
        Ok(r) => r,
        // The task panicked or the runtime is stopping: remove here.
        Err(_) => outbox.remove(seq),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backoff_doubles_up_to_its_cap_and_resets() {
        let mut b = Backoff::new(Duration::from_millis(100), Duration::from_millis(350));
        let waits: Vec<u128> = (0..5).map(|_| b.next_wait().as_millis()).collect();
        assert_eq!(waits, [100, 200, 350, 350, 350]);
        b.reset();
        assert_eq!(b.next_wait(), Duration::from_millis(100));
    }
}
