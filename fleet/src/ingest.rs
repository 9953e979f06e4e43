//! The ingest queryable: edges send finished records as queries on
//! `<prefix>/<store>/<robot>/record/<session>`; each is judged, stored
//! durably and answered with an [`IngestReply`].
//!
//! Queries that arrive while a batch is being written wait in Zenoh's
//! queue and form the next batch, so many edges share one index commit
//! and one folder fsync instead of paying for them one by one.

use std::sync::Arc;

use hri_shared::envelope;
use hri_shared::keys::Keys;
use hri_shared::record::{self, Session};
use hri_shared::wire::IngestReply;
use tokio::sync::{broadcast, watch};
use zenoh::query::Query;

use crate::store::{Incoming, PutOutcome, SessionEntry, SessionStore, relative_path};

/// Most records written in one batch (one index transaction).
pub const MAX_BATCH: usize = 64;
/// At most this many problems are quoted in a rejection.
const MAX_REASONS: usize = 5;

/// What happened to one query, for logs and the `hri fleet` console.
#[derive(Debug, Clone, PartialEq)]
pub enum IngestEvent {
    Stored(SessionEntry),
    Duplicate {
        key: String,
    },
    Rejected {
        key: String,
        reason: String,
    },
    /// Not judged: the store failed. The edge got an error reply and will
    /// send the record again.
    Failed {
        key: String,
        error: String,
    },
}

#[derive(Debug, thiserror::Error)]
pub enum IngestError {
    #[error("cannot declare the ingest queryable on {key}: {message}")]
    Declare { key: String, message: String },
}

/// Checks one query: the key is a record key, the payload a valid
/// record, and the key's store, robot and session agree with its header.
/// `Err` is the rejection reason sent back.
pub fn judge(keys: &Keys, key: &str, payload: Option<&[u8]>) -> Result<Incoming, String> {
    let k = keys.parse_record(key).map_err(|e| e.to_string())?;
    let bytes = payload.ok_or("the query carries no record (empty payload)")?;
    let session: Session = envelope::decode(bytes).map_err(|e| e.to_string())?;
    let problems = record::validate(&session);
    if !problems.is_empty() {
        let mut parts: Vec<String> = problems
            .iter()
            .take(MAX_REASONS)
            .map(|p| format!("line {}: {}", p.line, p.what()))
            .collect();
        if problems.len() > MAX_REASONS {
            parts.push(format!("and {} more", problems.len() - MAX_REASONS));
        }
        return Err(format!("invalid record: {}", parts.join("; ")));
    }
    let h = &session.header;
    let mismatch = |what: &str, key_has: &str, header_has: &str| {
        Err(format!(
            "key/header mismatch: the key names {what} {key_has:?}, the header {header_has:?}"
        ))
    };
    if h.store != k.store {
        return mismatch("store", &k.store, &h.store);
    }
    if h.session != k.session {
        return mismatch("session", &k.session, &h.session);
    }
    if let Some(r) = h.robot.as_deref().filter(|r| *r != k.robot) {
        return mismatch("robot", &k.robot, r);
    }
    relative_path(&h.store, &k.robot, &h.session)?;
    Ok(Incoming {
        robot: k.robot,
        session,
    })
}

/// Serves ingest on `session` until `stop` turns true. Returns an error
/// only when the queryable cannot be declared; store failures are answered
/// (error reply) and logged, and serving goes on.
pub async fn serve(
    session: zenoh::Session,
    keys: Keys,
    store: Arc<SessionStore>,
    events: broadcast::Sender<IngestEvent>,
    mut stop: watch::Receiver<bool>,
) -> Result<(), IngestError> {
    let key = keys.all_records();
    let queryable = session
        .declare_queryable(&key)
        .await
        .map_err(|e| IngestError::Declare {
            key: key.clone(),
            message: e.to_string(),
        })?;
    tracing::info!("ingesting records on {key}");
    loop {
        let first = tokio::select! {
            q = queryable.recv_async() => match q {
                Ok(q) => q,
                Err(_) => break,
            },
            _ = stop.wait_for(|s| *s) => break,
        };
        let mut batch = vec![first];
        while batch.len() < MAX_BATCH {
            match queryable.try_recv() {
                Ok(Some(q)) => batch.push(q),
                _ => break,
            }
        }
        handle_batch(&keys, &store, &events, batch).await;
    }
    Ok(())
}

async fn handle_batch(
    keys: &Keys,
    store: &Arc<SessionStore>,
    events: &broadcast::Sender<IngestEvent>,
    batch: Vec<Query>,
) {
    let mut accepted = Vec::new();
    let mut items = Vec::new();
    for q in batch {
        let key = q.key_expr().as_str().to_owned();
        let payload = q.payload().map(|p| p.to_bytes().into_owned());
        match judge(keys, &key, payload.as_deref()) {
            Ok(item) => {
                items.push(item);
                accepted.push((q, key));
            }
            Err(reason) => {
                tracing::warn!("rejected {key}: {reason}");
                let reply = IngestReply::Rejected {
                    reason: reason.clone(),
                };
                send(&q, &key, &reply).await;
                let _ = events.send(IngestEvent::Rejected { key, reason });
            }
        }
    }
    if items.is_empty() {
        return;
    }
    let st = Arc::clone(store);
    let written = tokio::task::spawn_blocking(move || st.put_batch(&items)).await;
    let outcomes = match written {
        Ok(Ok(o)) => o,
        Ok(Err(e)) => return fail_all(accepted, events, e.to_string()).await,
        Err(e) => return fail_all(accepted, events, format!("store task: {e}")).await,
    };
    for ((q, key), outcome) in accepted.into_iter().zip(outcomes) {
        match outcome {
            PutOutcome::Stored(entry) => {
                tracing::debug!("stored {key}");
                send(&q, &key, &IngestReply::Stored).await;
                let _ = events.send(IngestEvent::Stored(entry));
            }
            PutOutcome::Duplicate => {
                tracing::debug!("duplicate {key}");
                send(&q, &key, &IngestReply::Duplicate).await;
                let _ = events.send(IngestEvent::Duplicate { key });
            }
        }
    }
}

async fn fail_all(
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
        let _ = events.send(IngestEvent::Failed {
            key,
            error: error.clone(),
        });
    }
}

async fn send(q: &Query, key: &str, reply: &IngestReply) {
    // A lost reply is harmless: the edge times out, sends again and hears
    // Duplicate.
    if let Err(e) = q.reply(key, envelope::encode(reply)).await {
        tracing::debug!("reply to {key} not sent: {e}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hri_shared::record::sample_session;

    #[test]
    fn judge_checks_key_payload_and_header() {
        let keys = Keys::default();
        let s = sample_session("store-a", "store-a/1", 10.0, 3);
        let key = keys.record("store-a", "r1", "store-a/1").unwrap();
        let ok = judge(&keys, &key, Some(&envelope::encode(&s))).unwrap();
        assert_eq!((ok.robot.as_str(), &ok.session), ("r1", &s));

        let reason = judge(&keys, &key, Some(b"garbage")).unwrap_err();
        assert!(reason.contains("not an hri envelope"), "{reason}");
        assert!(judge(&keys, &key, None).unwrap_err().contains("no record"));

        let other = keys.record("store-b", "r1", "store-a/1").unwrap();
        let reason = judge(&keys, &other, Some(&envelope::encode(&s))).unwrap_err();
        assert!(
            reason.contains("mismatch") && reason.contains("store"),
            "{reason}"
        );

        let mut robot = s.clone();
        robot.header.robot = Some("r2".into());
        let reason = judge(&keys, &key, Some(&envelope::encode(&robot))).unwrap_err();
        assert!(reason.contains("robot \"r1\""), "{reason}");

        let mut back = s.clone();
        back.actions[2].t = back.actions[0].t - 0.5;
        let reason = judge(&keys, &key, Some(&envelope::encode(&back))).unwrap_err();
        assert!(
            reason.contains("line 4: `t`: time goes backwards"),
            "{reason}"
        );
    }
}
