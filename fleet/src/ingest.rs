//! The ingest queryable: edges send finished records as queries on
//! `<prefix>/<store>/<robot>/record/<session>`; each is judged, stored
//! durably and answered with an [`IngestReply`].
//!
//! Queries that arrive while a batch is being written wait in Zenoh's
//! queue and form the next batch, so many edges share one index commit
//! and one folder fsync instead of paying for them one by one.

use std::sync::Arc;

use hri_shared::config::LimitsConfig;
use hri_shared::envelope;
use hri_shared::keys::Keys;
use hri_shared::record::{self, Session};
use hri_shared::wire::IngestReply;
use tokio::sync::{broadcast, watch};
use zenoh::query::Query;

use crate::budget::{Budget, Permit};
use crate::sessions::{Incoming, SessionEntry, SessionStore, relative_path};

mod commit;

/// Most queries judged in one batch (one blocking task).
pub const MAX_BATCH: usize = 64;
/// At most this many problems are quoted in a rejection.
const MAX_REASONS: usize = 5;

/// What happened to one query, for logs and the `hri fleet` console.
#[derive(Debug, Clone, PartialEq)]
pub enum IngestEvent {
    /// Written durably and acknowledged.
    Stored(SessionEntry),
    /// Already stored (the same record from the same robot); acknowledged, nothing written.
    Duplicate {
        /// The record key.
        key: String,
    },
    /// A different record under a stored session id, kept aside.
    Conflict {
        /// The record key.
        key: String,
        /// How it differs, with where the new copy is kept.
        reason: String,
    },
    /// Not a valid record for its key; the reason went back to the edge.
    Rejected {
        /// The record key.
        key: String,
        /// What is wrong, sent back to the edge.
        reason: String,
    },
    /// Not judged: the store failed. The edge got an error reply and will
    /// send the record again.
    Failed {
        /// The record key.
        key: String,
        /// The store's error.
        error: String,
    },
}

/// Ingest could not start.
#[derive(Debug, thiserror::Error)]
pub enum IngestError {
    /// Zenoh refused the queryable on `key`.
    #[error("cannot declare the ingest queryable on {key}: {message}")]
    Declare {
        /// The key expression.
        key: String,
        /// Zenoh's reason.
        message: String,
    },
}

/// The security reason of a refusal [`judge`] gave, for the
/// `hri_fleet_security_refusals_total` counter; `None` for a malformed or
/// invalid record (counted as `refused` ingest only).
pub fn security_kind(reason: &str) -> Option<&'static str> {
    if reason.starts_with(MISMATCH) {
        Some("not_the_senders")
    } else if reason.contains("(limits.record_bytes)") {
        Some("too_large")
    } else if reason.contains("(limits.actions)") {
        Some("too_many_actions")
    } else {
        None
    }
}

const MISMATCH: &str = "key/header mismatch";

/// Checks one query: the key is a record key, the payload a valid
/// record, and the key's store, robot and session agree with its header.
/// `Err` is the rejection reason sent back.
pub fn judge(
    keys: &Keys,
    key: &str,
    payload: Option<&[u8]>,
    limits: &LimitsConfig,
) -> Result<Incoming, String> {
    let k = keys.parse_record(key).map_err(|e| e.to_string())?;
    let bytes = payload.ok_or("the query carries no record (empty payload)")?;
    if bytes.len() as u64 > limits.record_bytes {
        return Err(format!(
            "the record is {} bytes, more than the {} this learner accepts (limits.record_bytes)",
            bytes.len(),
            limits.record_bytes
        ));
    }
    let session: Session = envelope::decode(bytes).map_err(|e| e.to_string())?;
    if session.actions.len() > limits.actions {
        return Err(format!(
            "the record has {} actions, more than the {} this learner accepts (limits.actions)",
            session.actions.len(),
            limits.actions
        ));
    }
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
            "{MISMATCH}: the key names {what} {key_has:?}, the header {header_has:?}"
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
///
/// Two stages run at once: this loop judges a batch (decoding and
/// validation, on a blocking thread) while [`commit::run`] writes and
/// fsyncs the batches judged before it; whatever was judged while the
/// disk was busy joins the next commit, so a slow disk makes batches
/// larger rather than queues longer.
pub async fn serve(
    session: zenoh::Session,
    keys: Keys,
    store: Arc<SessionStore>,
    events: broadcast::Sender<IngestEvent>,
    mut stop: watch::Receiver<bool>,
    limits: LimitsConfig,
) -> Result<(), IngestError> {
    let key = keys.all_records();
    let budget = Budget::new(limits.in_flight_bytes);
    let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel::<(Query, Permit)>();
    let b = Arc::clone(&budget);
    // Zenoh calls this on its own threads; waiting for the budget there
    // is the backpressure (module doc of `budget`).
    let _queryable = session
        .declare_queryable(&key)
        .callback(move |q: Query| {
            let bytes = q.payload().map_or(0, |p| p.len() as u64);
            let permit = b.acquire(bytes);
            let _ = tx.send((q, permit));
        })
        .await
        .map_err(|e| IngestError::Declare {
            key: key.clone(),
            message: e.to_string(),
        })?;
    tracing::info!("ingesting records on {key}");
    let (judged, to_commit) = tokio::sync::mpsc::unbounded_channel();
    let committer = tokio::spawn(commit::run(Arc::clone(&store), events.clone(), to_commit));
    loop {
        let first = tokio::select! {
            q = rx.recv() => match q {
                Some(q) => q,
                None => break,
            },
            _ = stop.wait_for(|s| *s) => break,
        };
        let mut batch = vec![first];
        while batch.len() < MAX_BATCH {
            match rx.try_recv() {
                Ok(q) => batch.push(q),
                _ => break,
            }
        }
        judge_batch(&keys, &events, batch, limits, &judged).await;
    }
    // What was judged is still committed and answered before we return.
    drop(judged);
    if let Err(e) = committer.await {
        tracing::error!("ingest commit task: {e}");
    }
    Ok(())
}

/// Judges `batch` off the executor, answers the rejected queries and hands
/// the accepted ones to the commit stage.
async fn judge_batch(
    keys: &Keys,
    events: &broadcast::Sender<IngestEvent>,
    batch: Vec<(Query, Permit)>,
    limits: LimitsConfig,
    judged: &tokio::sync::mpsc::UnboundedSender<commit::Judged>,
) {
    // Decoding and validating megabytes is CPU work: off the executor.
    let inputs: Vec<(String, Option<Vec<u8>>)> = batch
        .iter()
        .map(|(q, _)| {
            let payload = q.payload().map(|p| p.to_bytes().into_owned());
            (q.key_expr().as_str().to_owned(), payload)
        })
        .collect();
    let k = keys.clone();
    let verdicts = tokio::task::spawn_blocking(move || {
        inputs
            .into_iter()
            .map(|(key, p)| {
                // The record's text is rendered here, in parallel with the
                // commit of the batch before, not under the store's lock.
                let v = judge(&k, &key, p.as_deref(), &limits)
                    .map(|item| (record::write_session(&item.session), item));
                (key, v)
            })
            .collect::<Vec<_>>()
    })
    .await;
    let verdicts = match verdicts {
        Ok(v) => v,
        Err(e) => {
            let qs = batch
                .into_iter()
                .map(|(q, _)| {
                    let key = q.key_expr().as_str().to_owned();
                    (q, key)
                })
                .collect();
            return commit::fail_all(qs, events, format!("judging task: {e}")).await;
        }
    };
    for ((query, permit), (key, verdict)) in batch.into_iter().zip(verdicts) {
        match verdict {
            Ok((text, item)) => {
                let j = commit::Judged {
                    query,
                    key,
                    item,
                    text,
                    _permit: permit,
                };
                if let Err(back) = judged.send(j) {
                    let j = back.0;
                    let error = "the learner is stopping".to_owned();
                    commit::fail_all(vec![(j.query, j.key)], events, error).await;
                }
            }
            Err(reason) => {
                tracing::warn!("rejected {key}: {reason}");
                if let Some(kind) = security_kind(&reason) {
                    crate::metrics::security_refused(kind);
                }
                let reply = IngestReply::Rejected {
                    reason: reason.clone(),
                };
                commit::send(&query, &key, &reply).await;
                crate::metrics::ingested("refused");
                let _ = events.send(IngestEvent::Rejected { key, reason });
            }
        }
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
        let lim = LimitsConfig::default();
        let judge = |keys: &Keys, key: &str, p: Option<&[u8]>| judge(keys, key, p, &lim);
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

        let small = LimitsConfig {
            record_bytes: 64,
            actions: 2,
            ..LimitsConfig::default()
        };
        let payload = envelope::encode(&s);
        let reason = super::judge(&keys, &key, Some(&payload), &small).unwrap_err();
        assert!(
            reason.contains(&format!("{} bytes", payload.len()))
                && reason.contains("limits.record_bytes"),
            "{reason}"
        );
        let few = LimitsConfig {
            actions: 2,
            ..LimitsConfig::default()
        };
        let reason = super::judge(&keys, &key, Some(&payload), &few).unwrap_err();
        assert!(reason.contains("limits.actions"), "{reason}");
        assert_eq!(security_kind(&reason), Some("too_many_actions"));
        let big = super::judge(&keys, &key, Some(&payload), &small).unwrap_err();
        assert_eq!(security_kind(&big), Some("too_large"));
        let other = judge(&keys, &other, Some(&envelope::encode(&s))).unwrap_err();
        assert_eq!(security_kind(&other), Some("not_the_senders"));
        let garbage = judge(&keys, &key, Some(b"garbage")).unwrap_err();
        assert_eq!(security_kind(&garbage), None);
    }
}
