//! Publishing a recorded log to the live sensor keys: drives a live agent
//! without hardware. Bodies go out byte for byte, malformed ones included,
//! so the agent's own sanitizer is what is exercised.

use std::time::Duration;

use hri_shared::keys::Keys;
use hri_shared::sensor::Topic;
use zenoh::pubsub::Publisher;

use super::LogEntry;
use crate::source::Pacer;
use crate::source::{Pacing, SourceError};
use hri_net::open_peer;

/// What a publish sent and left out.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PublishReport {
    /// Per live topic, in [`Topic::LIVE`] order.
    pub published: [u64; 3],
    /// Truth has no live key; unknown topics are not ours.
    pub not_published: u64,
    /// Whether a subscriber matched before the first message.
    pub subscriber_seen: bool,
}

/// [`publish_log`] on a session of its own that connects to `connect`
/// (scouting off), closed when done.
pub async fn publish_to(
    connect: &[String],
    keys: &Keys,
    store: &str,
    entries: &[LogEntry],
    pacing: Pacing,
    wait: Duration,
) -> Result<PublishReport, SourceError> {
    let session = open_peer(connect, &[]).await?;
    let r = publish_log(&session, keys, store, entries, pacing, wait).await;
    // Closing flushes what is still queued for the network.
    let closed = session.close().await.map_err(SourceError::Zenoh);
    let report = r?;
    closed?;
    Ok(report)
}

/// Publishes `entries` (log-time order) to `<prefix>/<store>/sensors/*`.
/// Waits up to `wait` for a subscriber first, so a freshly started agent
/// does not miss the start of the log.
pub async fn publish_log(
    session: &zenoh::Session,
    keys: &Keys,
    store: &str,
    entries: &[LogEntry],
    pacing: Pacing,
    wait: Duration,
) -> Result<PublishReport, SourceError> {
    let mut publishers: Vec<Publisher<'static>> = Vec::new();
    for t in Topic::LIVE {
        let p = session
            .declare_publisher(keys.sensors(store, t.stream())?)
            .await
            .map_err(SourceError::Zenoh)?;
        publishers.push(p);
    }
    let mut report = PublishReport {
        subscriber_seen: wait_for_subscriber(&publishers, wait).await,
        ..PublishReport::default()
    };
    let mut pacer = Pacer::new(pacing);
    for e in entries {
        let Some(i) =
            Topic::from_name(&e.topic).and_then(|t| Topic::LIVE.iter().position(|l| *l == t))
        else {
            report.not_published += 1;
            continue;
        };
        if let Some(due) = pacer.due(e.log_time) {
            tokio::time::sleep_until(due).await;
        }
        publishers[i]
            .put(e.data.clone())
            .await
            .map_err(SourceError::Zenoh)?;
        report.published[i] += 1;
    }
    Ok(report)
}

async fn wait_for_subscriber(publishers: &[Publisher<'static>], wait: Duration) -> bool {
    let deadline = tokio::time::Instant::now() + wait;
    loop {
        for p in publishers {
            if p.matching_status().await.is_ok_and(|m| m.matching()) {
                return true;
            }
        }
        if tokio::time::Instant::now() >= deadline {
            return false;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}
