//! An edge's presence and health on the fleet: a liveliness token on
//! `<prefix>/<store>/<robot>/alive` and a queryable on `.../status`
//! answering [`RobotStatus`] JSON. The decision loop and the uplink update
//! a shared [`StatusBoard`]; the rollout reads it to judge canaries.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use hri_shared::keys::Keys;
use hri_shared::status::RobotStatus;
use tokio::sync::watch;
use tokio::task::JoinHandle;

/// Whether an agent with this store and robot is already up: its
/// liveliness token answers. A second agent with the same identity would
/// share the first's robot and, on the same data folder, its outbox; the
/// status table would show one row for both.
pub async fn already_alive(
    session: &zenoh::Session,
    keys: &Keys,
    store: &str,
    robot: &str,
    timeout: std::time::Duration,
) -> Result<Option<String>, StatusError> {
    let key = keys.alive(store, robot).map_err(|e| StatusError {
        key: "alive".into(),
        message: e.to_string(),
    })?;
    let err = |e: &dyn std::fmt::Display| StatusError {
        key: key.clone(),
        message: e.to_string(),
    };
    let replies = session
        .liveliness()
        .get(&key)
        .timeout(timeout)
        .await
        .map_err(|e| err(&e))?;
    while let Ok(r) = replies.recv_async().await {
        if r.result().is_ok() {
            return Ok(Some(key));
        }
    }
    Ok(None)
}

/// Counters and labels an edge reports; cheap to update from any thread.
#[derive(Debug)]
pub struct StatusBoard {
    store: String,
    robot: String,
    started: Instant,
    decisions: AtomicU64,
    errors: AtomicU64,
    labels: Mutex<(String, Option<String>, Option<usize>)>,
    /// The session serving this board (set by [`StatusServer::start`]).
    instance: OnceLock<String>,
}

impl StatusBoard {
    /// A board for `store/robot`, mode `starting` until set.
    pub fn new(store: &str, robot: &str) -> Arc<Self> {
        Arc::new(Self {
            store: store.to_owned(),
            robot: robot.to_owned(),
            started: Instant::now(),
            decisions: AtomicU64::new(0),
            errors: AtomicU64::new(0),
            labels: Mutex::new(("starting".to_owned(), None, None)),
            instance: OnceLock::new(),
        })
    }

    fn labels(&self) -> std::sync::MutexGuard<'_, (String, Option<String>, Option<usize>)> {
        self.labels.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Collect, serve, or a phase name.
    pub fn set_mode(&self, mode: &str) {
        self.labels().0 = mode.to_owned();
    }

    /// The installed model, `None` for none.
    pub fn set_model_version(&self, v: Option<&str>) {
        self.labels().1 = v.map(str::to_owned);
    }

    /// Records queued; also the outbox-depth gauge.
    pub fn set_outbox_depth(&self, depth: usize) {
        self.labels().2 = Some(depth);
        metrics::gauge!(crate::metrics::OUTBOX_DEPTH).set(depth as f64);
    }

    /// Counts one decision.
    pub fn decided(&self) {
        self.decisions.fetch_add(1, Ordering::Relaxed);
    }

    /// Counts one failed decision.
    pub fn failed(&self) {
        self.errors.fetch_add(1, Ordering::Relaxed);
    }

    /// The status as the queryable answers it.
    pub fn snapshot(&self) -> RobotStatus {
        let l = self.labels();
        RobotStatus {
            store: self.store.clone(),
            robot: self.robot.clone(),
            mode: l.0.clone(),
            model_version: l.1.clone(),
            decisions: self.decisions.load(Ordering::Relaxed),
            errors: self.errors.load(Ordering::Relaxed),
            outbox_depth: l.2,
            uptime_secs: self.started.elapsed().as_secs_f64(),
            instance: self.instance.get().cloned(),
        }
    }
}

/// The token and the queryable; both go away on [`StatusServer::stop`]
/// (or when the session closes), which the fleet sees as "not alive".
pub struct StatusServer {
    stop: watch::Sender<bool>,
    task: JoinHandle<()>,
}

/// The liveliness token or the status queryable could not be declared.
#[derive(Debug, thiserror::Error)]
#[error("declaring {key}: {message}")]
pub struct StatusError {
    /// The key (or which key could not be made).
    pub key: String,
    /// Zenoh's reason.
    pub message: String,
}

impl StatusServer {
    /// Declares the liveliness token and the status queryable of `board`'s robot;
    /// both stay until [`StatusServer::stop`].
    pub async fn start(
        session: &zenoh::Session,
        keys: &Keys,
        board: Arc<StatusBoard>,
    ) -> Result<Self, StatusError> {
        let err = |key: &str, e: &dyn std::fmt::Display| StatusError {
            key: key.to_owned(),
            message: e.to_string(),
        };
        let alive = keys
            .alive(&board.store, &board.robot)
            .map_err(|e| err("alive", &e))?;
        let status = keys
            .status(&board.store, &board.robot)
            .map_err(|e| err("status", &e))?;
        let _ = board.instance.set(session.zid().to_string());
        let token = session
            .liveliness()
            .declare_token(&alive)
            .await
            .map_err(|e| err(&alive, &e))?;
        let q = session
            .declare_queryable(&status)
            .await
            .map_err(|e| err(&status, &e))?;
        let (stop, mut stop_rx) = watch::channel(false);
        let task = tokio::spawn(async move {
            loop {
                let query = tokio::select! {
                    _ = async { let _ = stop_rx.wait_for(|s| *s).await; } => break,
                    r = q.recv_async() => match r { Ok(r) => r, Err(_) => break },
                };
                let json = hri_shared::encode::json(&board.snapshot());
                if let Err(e) = query.reply(&status, json).await {
                    tracing::debug!("status reply not sent: {e}");
                }
            }
            let _ = token.undeclare().await;
        });
        Ok(Self { stop, task })
    }

    /// Withdraws the token and the queryable.
    pub async fn stop(self) {
        let _ = self.stop.send(true);
        let _ = self.task.await;
    }
}

/// Another agent answering under `board`'s identity that keeps it, if
/// any. Asked after this one's [`StatusServer`] is up, so of two agents
/// started at the same instant each sees the other (a check before
/// declaring, [`already_alive`], lets both through). The one up longer
/// keeps the identity; two up within `young` of each other are told apart
/// by instance, the same way on both sides, so exactly one goes. An agent
/// older than the `instance` field never yields to this one.
pub async fn contested(
    session: &zenoh::Session,
    keys: &Keys,
    board: &StatusBoard,
    young: Duration,
    timeout: Duration,
) -> Result<Option<RobotStatus>, StatusError> {
    let key = keys
        .status(&board.store, &board.robot)
        .map_err(|e| StatusError {
            key: "status".into(),
            message: e.to_string(),
        })?;
    let replies = session
        .get(&key)
        .target(zenoh::query::QueryTarget::All)
        .consolidation(zenoh::query::ConsolidationMode::None)
        .timeout(timeout)
        .await
        .map_err(|e| StatusError {
            key: key.clone(),
            message: e.to_string(),
        })?;
    let mine = board.snapshot();
    while let Ok(r) = replies.recv_async().await {
        let Ok(sample) = r.result() else { continue };
        let Ok(other) = serde_json::from_slice::<RobotStatus>(&sample.payload().to_bytes()) else {
            continue;
        };
        if other.instance != mine.instance && keeps_identity(&other, &mine, young) {
            return Ok(Some(other));
        }
    }
    Ok(None)
}

/// Whether `other` keeps the identity over `mine` (both answer the same
/// status key). Symmetric by construction: exactly one of two agents
/// within `young` of each other yields.
fn keeps_identity(other: &RobotStatus, mine: &RobotStatus, young: Duration) -> bool {
    let (Some(theirs), Some(ours)) = (&other.instance, &mine.instance) else {
        return other.instance.is_none();
    };
    let gap = other.uptime_secs - mine.uptime_secs;
    if gap.abs() > young.as_secs_f64() {
        gap > 0.0
    } else {
        theirs < ours
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn of_two_agents_under_one_identity_exactly_one_keeps_it() {
        let at = |instance: Option<&str>, up: f64| RobotStatus {
            instance: instance.map(str::to_owned),
            uptime_secs: up,
            ..RobotStatus::default()
        };
        let young = Duration::from_secs(5);
        for (a, b) in [
            (at(Some("aa"), 1.0), at(Some("bb"), 1.5)),
            (at(Some("aa"), 100.0), at(Some("bb"), 1.0)),
            (at(Some("bb"), 100.0), at(Some("aa"), 1.0)),
        ] {
            assert_ne!(
                keeps_identity(&a, &b, young),
                keeps_identity(&b, &a, young),
                "{a:?} {b:?}"
            );
        }
        // The one up for long keeps it whatever the instances say.
        assert!(keeps_identity(
            &at(Some("bb"), 100.0),
            &at(Some("aa"), 1.0),
            young
        ));
        // An agent without the field predates the check: it never yields.
        assert!(keeps_identity(&at(None, 0.0), &at(Some("aa"), 50.0), young));
    }

    #[test]
    fn the_board_counts() {
        let b = StatusBoard::new("s", "r");
        b.decided();
        b.decided();
        b.failed();
        b.set_model_version(Some("v2"));
        b.set_mode("serving");
        b.set_outbox_depth(4);
        let s = b.snapshot();
        assert_eq!((s.decisions, s.errors, s.outbox_depth), (2, 1, Some(4)));
        assert_eq!(
            (s.mode.as_str(), s.model_version.as_deref()),
            ("serving", Some("v2"))
        );
        let back: RobotStatus = serde_json::from_slice(&serde_json::to_vec(&s).unwrap()).unwrap();
        assert_eq!(back, s);
    }
}
