//! The learner's queryables besides ingest: model bundles by version
//! (`<prefix>/fleet/model/<version>`), the current rollout announcement
//! (`<prefix>/fleet/rollout`, for late joiners) and the admin verbs.
//!
//! Bundle replies travel with the congestion control of the query (Zenoh
//! replies cannot choose their own), so fetchers ask with `Block`.

use std::sync::Arc;
use std::time::Duration;

use hri_shared::envelope;
use tokio::sync::{mpsc, oneshot, watch};
use zenoh::query::Query;

use crate::admin::{AdminReply, RolloutRequest};
use crate::control::{Command, Shared};

/// How long an admin command may wait for the control loop (training can
/// take long; the operator's query timeout is the real limit).
const COMMAND_WAIT: Duration = Duration::from_secs(24 * 3600);

async fn declare(
    session: &zenoh::Session,
    key: &str,
) -> Result<zenoh::query::Queryable<zenoh::handlers::FifoChannelHandler<Query>>, String> {
    session
        .declare_queryable(key)
        .await
        .map_err(|e| format!("cannot declare the queryable on {key}: {e}"))
}

/// Serves bundles and the rollout announcement until `stop`.
pub async fn registry(
    session: zenoh::Session,
    shared: Arc<Shared>,
    mut stop: watch::Receiver<bool>,
) -> Result<(), String> {
    let models = declare(&session, &shared.keys.all_models()).await?;
    let rollout = declare(&session, &shared.keys.rollout()).await?;
    loop {
        let (q, is_model) = tokio::select! {
            _ = async { let _ = stop.wait_for(|s| *s).await; } => break,
            q = models.recv_async() => match q { Ok(q) => (q, true), Err(_) => break },
            q = rollout.recv_async() => match q { Ok(q) => (q, false), Err(_) => break },
        };
        {
            if is_model {
                let key = q.key_expr().as_str().to_owned();
                let reg = shared.registry.clone();
                let version = shared.keys.parse_model(&key).map(str::to_owned);
                let bytes = match version {
                    Some(v) => tokio::task::spawn_blocking(move || reg.get(&v))
                        .await
                        .map_err(|e| e.to_string())
                        .and_then(|r| r.map_err(|e| e.to_string())),
                    None => Err(format!("{key} names no model version")),
                };
                let sent = match bytes {
                    Ok(b) => q.reply(&key, b).await,
                    Err(e) => q.reply_err(e).await,
                };
                if let Err(e) = sent {
                    tracing::debug!("model reply on {key} not sent: {e}");
                }
            } else {
                let ann = shared.signed(shared.rollout.borrow().clone());
                if let Err(e) = q.reply(shared.keys.rollout(), envelope::encode(&ann)).await {
                    tracing::debug!("rollout reply not sent: {e}");
                }
            }
        }
    }
    Ok(())
}

/// Serves the admin verbs until `stop`. Each query is handled in its own
/// task so a long `train-now` does not hold up `status`.
pub async fn admin(
    session: zenoh::Session,
    shared: Arc<Shared>,
    commands: mpsc::Sender<Command>,
    mut stop: watch::Receiver<bool>,
) -> Result<(), String> {
    let q_admin = declare(&session, &shared.keys.all_admin()).await?;
    loop {
        let q = tokio::select! {
            _ = async { let _ = stop.wait_for(|s| *s).await; } => break,
            q = q_admin.recv_async() => match q { Ok(q) => q, Err(_) => break },
        };
        let (session, shared, commands) = (session.clone(), Arc::clone(&shared), commands.clone());
        tokio::spawn(async move {
            let key = q.key_expr().as_str().to_owned();
            let body = q.payload().map(|p| p.to_bytes().into_owned());
            let res = handle(&session, &shared, &commands, &key, body.as_deref()).await;
            let sent = match res {
                Ok(r) => q.reply(&key, hri_shared::encode::json(&r)).await,
                Err(e) => q.reply_err(e).await,
            };
            if let Err(e) = sent {
                tracing::debug!("admin reply on {key} not sent: {e}");
            }
        });
    }
    Ok(())
}

async fn ask<T>(
    commands: &mpsc::Sender<Command>,
    make: impl FnOnce(oneshot::Sender<Result<T, String>>) -> Command,
) -> Result<T, String> {
    let (tx, rx) = oneshot::channel();
    commands
        .send(make(tx))
        .await
        .map_err(|_| "the learner is stopping".to_owned())?;
    tokio::time::timeout(COMMAND_WAIT, rx)
        .await
        .map_err(|_| "timed out".to_owned())?
        .map_err(|_| "the learner is stopping".to_owned())?
}

async fn handle(
    session: &zenoh::Session,
    shared: &Shared,
    commands: &mpsc::Sender<Command>,
    key: &str,
    body: Option<&[u8]>,
) -> Result<AdminReply, String> {
    let verb = shared.keys.parse_admin(key).ok_or("not an admin key")?;
    let reply = |message: String| AdminReply {
        message,
        status: None,
        run: None,
    };
    match verb {
        "status" => Ok(AdminReply {
            status: Some(shared.status(session).await),
            ..reply(String::new())
        }),
        "train-now" => {
            let run = ask(commands, Command::TrainNow).await?;
            Ok(AdminReply {
                run: Some(run.clone()),
                ..reply(run.reason)
            })
        }
        "rollout" => {
            let req: RolloutRequest = serde_json::from_slice(body.unwrap_or_default())
                .map_err(|e| format!("rollout body: {e}"))?;
            req.check()?;
            let msg = ask(commands, |r| Command::Rollout {
                version: req.version,
                canary: req.canary,
                reply: r,
            })
            .await?;
            Ok(reply(msg))
        }
        "rollback" => Ok(reply(ask(commands, Command::Rollback).await?)),
        other => Err(format!(
            "unknown admin verb {other:?}; expected one of {}",
            crate::admin::VERBS.join(", ")
        )),
    }
}
