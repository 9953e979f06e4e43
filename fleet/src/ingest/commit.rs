//! The commit stage of ingest: takes every judged record waiting, stores
//! them as one batch (one journal append, one `fdatasync`), then answers
//! them all. While one batch is on the disk the judge stage keeps
//! filling the queue, so the next batch is as large as the disk was slow.

use std::sync::Arc;

use hri_shared::envelope;
use hri_shared::wire::IngestReply;
use tokio::sync::{broadcast, mpsc};
use zenoh::query::Query;

use super::IngestEvent;
use crate::budget::Permit;
use crate::sessions::{Incoming, PutOutcome, SessionStore};

/// Most records in one commit: bounds one journal frame and the replies
/// that wait on one fsync (the byte budget bounds the memory).
pub const MAX_COMMIT: usize = 1024;

/// A record that passed [`super::judge`], waiting for its commit.
pub(super) struct Judged {
    pub query: Query,
    pub key: String,
    pub item: Incoming,
    /// The record's JSONL text (`record::write_session`), rendered by the
    /// judge stage.
    pub text: String,
    /// Held until the reply is sent.
    pub _permit: Permit,
}

/// Commits what `judged` brings until every sender is gone.
pub(super) async fn run(
    store: Arc<SessionStore>,
    events: broadcast::Sender<IngestEvent>,
    mut judged: mpsc::UnboundedReceiver<Judged>,
) {
    while let Some(first) = judged.recv().await {
        let mut batch = vec![first];
        while batch.len() < MAX_COMMIT {
            match judged.try_recv() {
                Ok(j) => batch.push(j),
                Err(_) => break,
            }
        }
        commit(&store, &events, batch).await;
    }
}

async fn commit(
    store: &Arc<SessionStore>,
    events: &broadcast::Sender<IngestEvent>,
    batch: Vec<Judged>,
) {
    let mut waiting = Vec::with_capacity(batch.len());
    let mut items = Vec::with_capacity(batch.len());
    let mut texts = Vec::with_capacity(batch.len());
    let mut _permits = Vec::with_capacity(batch.len());
    for j in batch {
        waiting.push((j.query, j.key));
        items.push(j.item);
        texts.push(j.text);
        _permits.push(j._permit);
    }
    let st = Arc::clone(store);
    let written = tokio::task::spawn_blocking(move || st.put_rendered(&items, &texts)).await;
    // A due checkpoint flushes after this batch's replies, off their path.
    let _checkpoint = CheckpointAfter(Arc::clone(store));
    let outcomes = match written {
        Ok(Ok(o)) => o,
        Ok(Err(e)) => return fail_all(waiting, events, e.to_string()).await,
        Err(e) => return fail_all(waiting, events, format!("store task: {e}")).await,
    };
    for ((q, key), outcome) in waiting.into_iter().zip(outcomes) {
        match outcome {
            PutOutcome::Stored(entry) => {
                tracing::debug!("stored {key}");
                send(&q, &key, &IngestReply::Stored).await;
                crate::metrics::ingested("stored");
                let _ = events.send(IngestEvent::Stored(entry));
            }
            PutOutcome::Duplicate => {
                tracing::debug!("duplicate {key}");
                send(&q, &key, &IngestReply::Duplicate).await;
                crate::metrics::ingested("duplicate");
                let _ = events.send(IngestEvent::Duplicate { key });
            }
            PutOutcome::Conflict { reason, .. } => {
                tracing::warn!("conflict on {key}: {reason}");
                let reply = IngestReply::Conflict {
                    reason: reason.clone(),
                };
                send(&q, &key, &reply).await;
                crate::metrics::ingested("conflict");
                let _ = events.send(IngestEvent::Conflict { key, reason });
            }
        }
    }
}

/// Starts a due checkpoint when dropped, on a blocking thread: at the
/// end of a batch, whichever way it ends.
struct CheckpointAfter(Arc<SessionStore>);

impl Drop for CheckpointAfter {
    fn drop(&mut self) {
        // Without a runtime (shutting down) the store's own close checkpoints.
        let Ok(rt) = tokio::runtime::Handle::try_current() else {
            return;
        };
        let st = Arc::clone(&self.0);
        rt.spawn_blocking(move || {
            if let Err(e) = st.checkpoint_if_due() {
                tracing::warn!(
                    "session store checkpoint failed (the journal keeps the records): {e}"
                );
            }
        });
    }
}

/// Answers every query with an error reply: not stored, the edges retry.
pub(super) async fn fail_all(
    accepted: Vec<(Query, String)>,
    events: &broadcast::Sender<IngestEvent>,
    error: String,
) {
    tracing::error!(
        "storing {} record(s) failed, the edges will retry: {error}",
        accepted.len()
    );
    for (q, key) in accepted {
        if let Err(e) = q.reply_err(error.clone()).await {
            tracing::debug!("error reply to {key} not sent: {e}");
        }
        crate::metrics::ingested("failed");
        let _ = events.send(IngestEvent::Failed {
            key,
            error: error.clone(),
        });
    }
}

pub(super) async fn send(q: &Query, key: &str, reply: &IngestReply) {
    // A lost reply is harmless: the edge times out, sends again and hears
    // Duplicate.
    if let Err(e) = q.reply(key, envelope::encode(reply)).await {
        tracing::debug!("reply to {key} not sent: {e}");
    }
}
