//! The operator's view of a running learner over Zenoh: queries on
//! `<prefix>/fleet/admin/<verb>` (status, train-now, rollout, rollback)
//! with JSON bodies, answered with an [`AdminReply`] in JSON or a Zenoh
//! error reply carrying the reason.

use std::collections::BTreeMap;
use std::time::Duration;

use hri_shared::keys::Keys;
use hri_shared::status::RobotStatus;
use serde::{Deserialize, Serialize};

use crate::rollout::Stage;
use crate::train::RunRecord;

/// The verbs the admin queryable answers, in the order `hri fleet --help` lists them.
pub const VERBS: &[&str] = &["status", "train-now", "rollout", "rollback"];

/// Body of a `rollout` query.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RolloutRequest {
    /// The registry version to roll out (`v7`).
    pub version: String,
    /// Canaries for this rollout; `None`: the configured ones. An empty
    /// list skips the trial, so it is refused unless `force` is set.
    #[serde(default)]
    pub canary: Option<Vec<String>>,
    /// Allow `canary: []`: the version goes to everyone at once.
    #[serde(default)]
    pub force: bool,
}

impl RolloutRequest {
    /// Checks the canaries (each `store/robot`, both valid ids) and refuses
    /// an empty list without `force`.
    pub fn check(&self) -> Result<(), String> {
        hri_shared::ids::check_chunk("version", &self.version).map_err(|e| e.to_string())?;
        match self.canary.as_deref() {
            Some([]) if !self.force => Err(
                "rollout: an empty canary list skips the trial on canaries; send \"force\": true \
                 (hri fleet rollout --force) to give the version to everyone at once"
                    .into(),
            ),
            Some(list) => check_canaries(list),
            None => Ok(()),
        }
    }
}

/// Every entry is `store/robot` with both parts valid ids.
pub fn check_canaries(list: &[String]) -> Result<(), String> {
    for (i, c) in list.iter().enumerate() {
        let ok = c.split_once('/').is_some_and(|(s, r)| {
            hri_shared::ids::check_chunk("store", s).is_ok()
                && hri_shared::ids::check_chunk("robot", r).is_ok()
        });
        if !ok {
            return Err(format!(
                "rollout: canary[{i}] {c:?}: expected \"store/robot\", each an id of ASCII letters, digits, '-', '_' or '.'"
            ));
        }
    }
    Ok(())
}

/// One robot in `hri fleet status`: what the store holds of it and what it reports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotRow {
    /// The shop's store id.
    pub store: String,
    /// The robot id within the store.
    pub robot: String,
    /// Sessions of this robot in the session store.
    pub sessions: usize,
    /// Its liveliness token was seen by the probe.
    pub alive: bool,
    /// Its status queryable's answer, `None` when it did not answer in time.
    pub status: Option<RobotStatus>,
}

/// The reply of the `status` verb: the learner's state and every robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FleetStatus {
    /// The version every non-canary robot runs, `None` before the first promotion.
    pub production: Option<String>,
    /// Stable, or a canary trial in progress.
    pub stage: Stage,
    /// Versions in the registry, ascending.
    pub versions: Vec<String>,
    /// Training sessions stored since the last run started.
    pub pending_sessions: usize,
    /// A training run is in progress.
    pub training: bool,
    /// The most recent run's record, `None` before the first run.
    pub last_run: Option<RunRecord>,
    /// Robots known from stored sessions, liveliness or status, ordered by store and robot.
    pub robots: Vec<RobotRow>,
}

/// The learner's answer to any verb, as JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AdminReply {
    /// What happened, for a person.
    pub message: String,
    /// Set by `status`.
    #[serde(default)]
    pub status: Option<FleetStatus>,
    /// Set by `train-now`: the run's record.
    #[serde(default)]
    pub run: Option<RunRecord>,
}

/// Why an admin call failed, to tell the operator what to check.
#[derive(Debug, thiserror::Error)]
pub enum AdminError {
    /// Not one of [`VERBS`].
    #[error("unknown admin verb {0:?}")]
    Verb(String),
    /// The query could not be sent.
    #[error("zenoh: {0}")]
    Zenoh(String),
    /// Nothing answered within the timeout on this key.
    #[error("no learner answered on {0} (is `hri fleet` running and reachable?)")]
    NoAnswer(String),
    /// The learner answered with an error reply (its reason).
    #[error("the learner refused: {0}")]
    Refused(String),
    /// The reply was not an [`AdminReply`].
    #[error("unreadable reply: {0}")]
    Reply(String),
}

/// Sends one admin query and waits up to `timeout` for the learner.
pub async fn request(
    session: &zenoh::Session,
    keys: &Keys,
    verb: &str,
    body: Option<serde_json::Value>,
    timeout: Duration,
) -> Result<AdminReply, AdminError> {
    if !VERBS.contains(&verb) {
        return Err(AdminError::Verb(verb.to_owned()));
    }
    let key = keys
        .admin(verb)
        .map_err(|_| AdminError::Verb(verb.to_owned()))?;
    let mut get = session.get(&key).timeout(timeout);
    if let Some(b) = body {
        get = get.payload(b.to_string());
    }
    let replies = get.await.map_err(|e| AdminError::Zenoh(e.to_string()))?;
    let Ok(reply) = replies.recv_async().await else {
        return Err(AdminError::NoAnswer(key));
    };
    match reply.result() {
        Ok(sample) => serde_json::from_slice(&sample.payload().to_bytes())
            .map_err(|e| AdminError::Reply(e.to_string())),
        Err(e) => {
            let msg = String::from_utf8_lossy(&e.payload().to_bytes()).into_owned();
            if msg.contains("Timeout") && msg.len() < 40 {
                Err(AdminError::NoAnswer(key))
            } else {
                Err(AdminError::Refused(msg))
            }
        }
    }
}

/// Every robot known from sessions, liveliness or status, sorted.
pub fn robot_rows(
    sessions: &BTreeMap<(String, String), usize>,
    alive: &[(String, String)],
    status: Vec<RobotStatus>,
) -> Vec<RobotRow> {
    let mut rows: BTreeMap<(String, String), RobotRow> = BTreeMap::new();
    fn row<'a>(
        rows: &'a mut BTreeMap<(String, String), RobotRow>,
        s: &str,
        r: &str,
    ) -> &'a mut RobotRow {
        rows.entry((s.to_owned(), r.to_owned()))
            .or_insert_with(|| RobotRow {
                store: s.to_owned(),
                robot: r.to_owned(),
                sessions: 0,
                alive: false,
                status: None,
            })
    }
    for ((s, r), n) in sessions {
        row(&mut rows, s, r).sessions = *n;
    }
    for (s, r) in alive {
        row(&mut rows, s, r).alive = true;
    }
    for st in status {
        let (s, r) = (st.store.clone(), st.robot.clone());
        row(&mut rows, &s, &r).status = Some(st);
    }
    rows.into_values().collect()
}

/// Opens a short-lived Zenoh session to `connect` (scouting off), sends
/// one admin query and closes: what the `hri fleet` operator verbs do.
pub async fn call(
    prefix: &str,
    connect: &[String],
    verb: &str,
    body: Option<serde_json::Value>,
    timeout: Duration,
) -> Result<AdminReply, AdminError> {
    let endpoints = hri_shared::config::ZenohEndpoints::connecting(connect);
    call_as(prefix, &endpoints, verb, body, timeout).await
}

/// As [`call`], with a Zenoh base file: the operator's identity
/// (`configs/secure/operator.json5`) on a secured fleet, whose router
/// lets only operators reach the admin verbs.
pub async fn call_as(
    prefix: &str,
    endpoints: &hri_shared::config::ZenohEndpoints,
    verb: &str,
    body: Option<serde_json::Value>,
    timeout: Duration,
) -> Result<AdminReply, AdminError> {
    let keys = Keys::new(prefix).map_err(|e| AdminError::Zenoh(e.to_string()))?;
    let session = hri_net::open(endpoints)
        .await
        .map_err(|e| AdminError::Zenoh(e.to_string()))?;
    let res = request(&session, &keys, verb, body, timeout).await;
    let _ = session.close().await;
    res
}
