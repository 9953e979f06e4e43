//! The receiver task: follows the signed rollout announcement, fetches
//! the bundle meant for this robot from every queryable that answers,
//! installs it through [`super::install`] and hands it to the decision
//! loop.

use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::metrics::{self, Refusal, refused};
use hri_shared::bundle;
use hri_shared::durable;
use hri_shared::envelope;
use hri_shared::keys::Keys;
use hri_shared::signing::Trust;
use hri_shared::wire::{Rollout, SignedRollout};
use tokio::sync::{mpsc, watch};
use tokio::task::JoinHandle;
use zenoh::qos::CongestionControl;
use zenoh::query::{ConsolidationMode, QueryTarget};

use super::{DEFAULT_MAX_BUNDLE_BYTES, Installed, ModelError, PREVIOUS, install, io, kept_version};

const SEQ: &str = "rollout.seq";

/// Where and how the model receiver follows the rollout.
#[derive(Debug, Clone)]
pub struct ReceiverConfig {
    /// This robot's store id.
    pub store: String,
    /// This robot's id.
    pub robot: String,
    /// Where the last good bundles are kept.
    pub dir: PathBuf,
    /// How long one bundle fetch may take.
    pub fetch_timeout: Duration,
    /// How often the announcement is asked for again (a missed
    /// publication, a failed fetch).
    pub poll: Duration,
    /// The learner keys pinned in the edge's config; with none, nothing
    /// from the fleet is followed.
    pub trust: Trust,
    /// A reply larger than this is refused before it is parsed.
    pub max_bundle_bytes: u64,
}

impl ReceiverConfig {
    /// Defaults for `store/robot`: 30 s fetches, a 10 s poll, bundles up to
    /// [`DEFAULT_MAX_BUNDLE_BYTES`].
    pub fn new(store: &str, robot: &str, dir: &Path, trust: Trust) -> Self {
        Self {
            store: store.to_owned(),
            robot: robot.to_owned(),
            dir: dir.to_owned(),
            fetch_timeout: Duration::from_secs(30),
            poll: Duration::from_secs(10),
            trust,
            max_bundle_bytes: DEFAULT_MAX_BUNDLE_BYTES,
        }
    }
}

/// What the receiver has done, for the status queryable and tests.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReceiverStatus {
    /// The version installed, `None` before the first.
    pub version: Option<String>,
    /// The version the fleet wants this robot to run.
    pub desired: Option<String>,
    /// Bundles installed since start.
    pub installs: u64,
    /// The last failure (fetch, verification, signature), `None` before any and after an install.
    pub last_error: Option<String>,
    /// Announcements not followed: undecodable, unsigned, mis-signed, or
    /// older than the highest seq followed (a replay).
    pub ignored: u64,
    /// The seq of the announcement `desired` was read from: once it shows,
    /// this robot knows what that announcement asks of it, so a caller
    /// can wait for "read and not followed" instead of sleeping.
    pub seq: Option<u64>,
}

/// Asks the fleet for a bundle and returns the first reply that is
/// signed by a pinned key and names `version`. Every queryable is asked
/// and every reply looked at, so an impostor answering first only costs
/// a refusal. Replies to a `Block` query are never dropped under load,
/// which matters for megabytes.
pub async fn fetch(
    session: &zenoh::Session,
    keys: &Keys,
    version: &str,
    timeout: Duration,
    trust: &Trust,
    max_bytes: u64,
) -> Result<Vec<u8>, ModelError> {
    let key = keys.model(version).map_err(|e| ModelError::Fetch {
        key: version.to_owned(),
        message: e.to_string(),
    })?;
    let err = |message: String| ModelError::Fetch {
        key: key.clone(),
        message,
    };
    let replies = session
        .get(&key)
        .congestion_control(CongestionControl::Block)
        .target(QueryTarget::All)
        .consolidation(ConsolidationMode::None)
        .timeout(timeout)
        .await
        .map_err(|e| err(e.to_string()))?;
    let mut refused = Vec::new();
    while let Ok(r) = replies.recv_async().await {
        let bytes = match r.result() {
            Ok(s) => s.payload(),
            Err(e) => {
                refused.push(String::from_utf8_lossy(&e.payload().to_bytes()).into_owned());
                continue;
            }
        };
        if bytes.len() as u64 > max_bytes {
            tracing::warn!(
                "refused a reply to {key}: {} bytes, more than {max_bytes}",
                bytes.len()
            );
            metrics::refused(Refusal::TooLarge);
            refused.push(
                ModelError::TooLarge {
                    found: bytes.len() as u64,
                    max: max_bytes,
                }
                .to_string(),
            );
            continue;
        }
        let bytes = bytes.to_bytes().into_owned();
        match bundle::verify(&bytes, trust) {
            Ok((m, _)) if m.version == version => return Ok(bytes),
            Ok((m, _)) => {
                tracing::warn!("refused a reply to {key}: it holds {}", m.version);
                metrics::refused(Refusal::WrongVersion);
                refused.push(format!("a reply holds {}", m.version))
            }
            Err(e) => {
                tracing::warn!("refused a reply to {key}: {e}");
                metrics::refused(Refusal::from_bundle(&e));
                refused.push(e.to_string());
            }
        }
    }
    Err(err(if refused.is_empty() {
        "no answer".into()
    } else {
        format!("no acceptable answer: {}", refused.join("; "))
    }))
}

/// The highest announcement seq this edge followed, from `<dir>/rollout.seq`.
fn read_seq(dir: &Path) -> Option<u64> {
    std::fs::read_to_string(dir.join(SEQ))
        .ok()?
        .trim()
        .parse()
        .ok()
}

/// The running receiver task; [`ModelReceiver::stop`] ends it.
pub struct ModelReceiver {
    stop: watch::Sender<bool>,
    status: watch::Receiver<ReceiverStatus>,
    task: JoinHandle<()>,
}

impl ModelReceiver {
    /// Follows the rollout for `cfg.store/cfg.robot`, starting from the
    /// bundle the owner already runs (`current`, e.g. from
    /// [`super::load_last_good`]); every newly installed bundle goes to `out`.
    pub fn spawn(
        session: zenoh::Session,
        keys: Keys,
        cfg: ReceiverConfig,
        current: Option<String>,
        out: mpsc::Sender<Installed>,
    ) -> Self {
        let (stop, stop_rx) = watch::channel(false);
        let (status_tx, status) = watch::channel(ReceiverStatus {
            version: current,
            ..ReceiverStatus::default()
        });
        let task = tokio::spawn(follow(session, keys, cfg, out, status_tx, stop_rx));
        Self { stop, status, task }
    }

    /// What it has done so far.
    pub fn status(&self) -> ReceiverStatus {
        self.status.borrow().clone()
    }

    /// Stops the task and waits for it (a fetch in flight is dropped).
    pub async fn stop(self) {
        let _ = self.stop.send(true);
        let _ = self.task.await;
    }
}

async fn follow(
    session: zenoh::Session,
    keys: Keys,
    cfg: ReceiverConfig,
    out: mpsc::Sender<Installed>,
    status: watch::Sender<ReceiverStatus>,
    mut stop: watch::Receiver<bool>,
) {
    let key = keys.rollout();
    let sub = match session.declare_subscriber(&key).await {
        Ok(s) => s,
        Err(e) => {
            status.send_modify(|s| s.last_error = Some(format!("subscribing to {key}: {e}")));
            return;
        }
    };
    if cfg.trust.is_empty() {
        let e = "no learner key is pinned (edge.learner_keys): fleet models are refused";
        tracing::warn!("{e}");
        status.send_modify(|s| s.last_error = Some(e.into()));
    }
    let mut last_seq = read_seq(&cfg.dir);
    let mut poll = tokio::time::interval(cfg.poll);
    loop {
        let ann: Option<Rollout> = tokio::select! {
            _ = async { let _ = stop.wait_for(|s| *s).await; } => break,
            s = sub.recv_async() => match s {
                Ok(s) => accept(&s.payload().to_bytes(), keys.prefix(), &cfg.trust, &status),
                Err(_) => break,
            },
            _ = poll.tick() => query_rollout(&session, &keys, &cfg, &status).await,
        };
        let Some(ann) = ann else { continue };
        if last_seq.is_some_and(|l| ann.seq < l) {
            tracing::warn!("ignored a replayed rollout announcement (seq {})", ann.seq);
            refused(Refusal::Replayed);
            status.send_modify(|s| s.ignored += 1);
            continue;
        }
        if last_seq != Some(ann.seq) {
            let path = cfg.dir.join(SEQ);
            let written = std::fs::create_dir_all(&cfg.dir)
                .and_then(|_| durable::write_atomic(&path, ann.seq.to_string().as_bytes()));
            if let Err(e) = written {
                tracing::warn!("{}: {e}", path.display());
            }
            last_seq = Some(ann.seq);
        }
        let desired = ann.desired(&cfg.store, &cfg.robot).map(str::to_owned);
        status.send_modify(|s| {
            s.desired = desired.clone();
            s.seq = Some(ann.seq);
        });
        let Some(want) = desired else { continue };
        let running = status.borrow().version.clone();
        if running.as_deref() == Some(want.as_str()) {
            continue;
        }
        if let Some(running) = running.filter(|r| is_older(&want, r) && !ann.rollback) {
            let e = ModelError::Downgrade {
                running,
                wanted: want.clone(),
            };
            tracing::warn!("{e}");
            refused(Refusal::Downgrade);
            status.send_modify(|s| s.last_error = Some(e.to_string()));
            continue;
        }
        match obtain(&session, &keys, &cfg, &want).await {
            Ok(inst) => {
                tracing::info!("installed model {want}");
                status.send_modify(|s| {
                    s.version = Some(want.clone());
                    s.installs += 1;
                    s.last_error = None;
                });
                if out.send(inst).await.is_err() {
                    break;
                }
            }
            Err(e) => {
                tracing::warn!("model {want}: {e} (retrying at the next poll)");
                status.send_modify(|s| s.last_error = Some(e.to_string()));
            }
        }
    }
}

/// `a` is an older fleet version than `b` (`v3` < `v7`); names that are
/// not `v<N>` have no order.
fn is_older(a: &str, b: &str) -> bool {
    let n = |v: &str| v.strip_prefix('v')?.parse::<u64>().ok();
    matches!((n(a), n(b)), (Some(a), Some(b)) if a < b)
}

/// The announcement in `bytes` if a pinned key signed it for `prefix`;
/// anything else is logged and noted in the status, never followed.
fn accept(
    bytes: &[u8],
    prefix: &str,
    trust: &Trust,
    status: &watch::Sender<ReceiverStatus>,
) -> Option<Rollout> {
    let res = envelope::decode::<SignedRollout>(bytes)
        .map_err(|e| (Refusal::Malformed, e.to_string()))
        .and_then(|s| {
            s.verify(prefix, trust)
                .cloned()
                .map_err(|e| (Refusal::from_sign(&e), e.to_string()))
        });
    match res {
        Ok(r) => Some(r),
        Err((reason, e)) => {
            tracing::warn!("ignored a rollout announcement ({}): {e}", reason.as_str());
            refused(reason);
            status.send_modify(|s| {
                s.last_error = Some(format!("rollout announcement: {e}"));
                s.ignored += 1;
            });
            None
        }
    }
}

/// Asks every queryable for the announcement; the valid one with the
/// highest seq wins.
async fn query_rollout(
    session: &zenoh::Session,
    keys: &Keys,
    cfg: &ReceiverConfig,
    status: &watch::Sender<ReceiverStatus>,
) -> Option<Rollout> {
    let replies = session
        .get(keys.rollout())
        .target(QueryTarget::All)
        .consolidation(ConsolidationMode::None)
        .timeout(cfg.fetch_timeout)
        .await
        .ok()?;
    let mut best: Option<Rollout> = None;
    while let Ok(r) = replies.recv_async().await {
        let Ok(sample) = r.result() else { continue };
        let bytes = sample.payload().to_bytes();
        if let Some(a) = accept(&bytes, keys.prefix(), &cfg.trust, status)
            && best.as_ref().is_none_or(|b| a.seq > b.seq)
        {
            best = Some(a);
        }
    }
    best
}

/// The previous bundle from disk when it is the one wanted (a rollback),
/// otherwise a fetch; either way verified and installed.
async fn obtain(
    session: &zenoh::Session,
    keys: &Keys,
    cfg: &ReceiverConfig,
    want: &str,
) -> Result<Installed, ModelError> {
    let prev = cfg.dir.join(PREVIOUS);
    let bytes = match kept_version(&prev) {
        Some(v) if v == want => std::fs::read(&prev).map_err(io(&prev))?,
        _ => {
            fetch(
                session,
                keys,
                want,
                cfg.fetch_timeout,
                &cfg.trust,
                cfg.max_bundle_bytes,
            )
            .await?
        }
    };
    let (dir, want, trust) = (cfg.dir.clone(), want.to_owned(), cfg.trust.clone());
    tokio::task::spawn_blocking(move || install(&dir, &want, &bytes, &trust))
        .await
        .map_err(|e| ModelError::Fetch {
            key: "install task".into(),
            message: e.to_string(),
        })?
}
