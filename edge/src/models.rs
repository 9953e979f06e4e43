//! The edge's model receiver: follows the fleet's rollout announcement,
//! fetches the bundle meant for this robot, verifies it (hash and golden
//! inputs, `Runtime::load`), keeps it on disk as the last good bundle (and
//! the one before, for a rollback without the network), and hands it to
//! the decision loop, which swaps it in between two decisions.
//!
//! On disk: `<dir>/current.hri` and `<dir>/previous.hri`, written
//! atomically, so a crash leaves a verified bundle or none.

use std::path::{Path, PathBuf};
use std::time::Duration;

use hri_policies::predict::Runtime;
use hri_shared::bundle::{self, Manifest};
use hri_shared::durable;
use hri_shared::envelope;
use hri_shared::keys::Keys;
use hri_shared::wire::Rollout;
use tokio::sync::{mpsc, watch};
use tokio::task::JoinHandle;
use zenoh::qos::CongestionControl;

const CURRENT: &str = "current.hri";
const PREVIOUS: &str = "previous.hri";

#[derive(Debug, Clone)]
pub struct ReceiverConfig {
    pub store: String,
    pub robot: String,
    /// Where the last good bundles are kept.
    pub dir: PathBuf,
    pub fetch_timeout: Duration,
    /// How often the announcement is asked for again (a missed
    /// publication, a failed fetch).
    pub poll: Duration,
}

impl ReceiverConfig {
    pub fn new(store: &str, robot: &str, dir: &Path) -> Self {
        Self {
            store: store.to_owned(),
            robot: robot.to_owned(),
            dir: dir.to_owned(),
            fetch_timeout: Duration::from_secs(30),
            poll: Duration::from_secs(10),
        }
    }
}

/// A verified bundle ready to decide with.
pub struct Installed {
    pub manifest: Manifest,
    pub runtime: Runtime,
}

impl std::fmt::Debug for Installed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Installed")
            .field("version", &self.manifest.version)
            .finish()
    }
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReceiverStatus {
    pub version: Option<String>,
    /// The version the fleet wants this robot to run.
    pub desired: Option<String>,
    pub installs: u64,
    pub last_error: Option<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("bundle store {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("bundle does not verify: {0}")]
    Verify(#[from] hri_policies::predict::PredictError),
    #[error("asked for {wanted}, the bundle says {found}")]
    WrongVersion { wanted: String, found: String },
    #[error("fetching {key}: {message}")]
    Fetch { key: String, message: String },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ModelError + '_ {
    move |source| ModelError::Io {
        path: path.to_owned(),
        source,
    }
}

/// The last good bundle in `dir`, verified; the previous one if the
/// current no longer verifies; `None` with neither.
pub fn load_last_good(dir: &Path) -> Option<Installed> {
    for name in [CURRENT, PREVIOUS] {
        let Ok(bytes) = std::fs::read(dir.join(name)) else {
            continue;
        };
        match Runtime::load(&bytes) {
            Ok((manifest, runtime)) => return Some(Installed { manifest, runtime }),
            Err(e) => tracing::warn!("{} does not verify: {e}", dir.join(name).display()),
        }
    }
    None
}

/// The version of a kept bundle, without verifying it.
fn kept_version(path: &Path) -> Option<String> {
    bundle::manifest(&std::fs::read(path).ok()?)
        .ok()
        .map(|m| m.version)
}

/// Verifies `bytes` as `version` and makes it the current bundle; the
/// current one becomes the previous.
pub fn install(dir: &Path, version: &str, bytes: &[u8]) -> Result<Installed, ModelError> {
    let (manifest, runtime) = Runtime::load(bytes)?;
    if manifest.version != version {
        return Err(ModelError::WrongVersion {
            wanted: version.to_owned(),
            found: manifest.version,
        });
    }
    let cur = dir.join(CURRENT);
    if kept_version(&cur).is_some_and(|v| v != version) {
        let prev = dir.join(PREVIOUS);
        durable::rename_durable(&cur, &prev).map_err(io(&prev))?;
    }
    durable::write_atomic(&cur, bytes).map_err(io(&cur))?;
    Ok(Installed { manifest, runtime })
}

/// Asks the fleet for a bundle; replies to a `Block` query are never
/// dropped under load, which matters for megabytes.
pub async fn fetch(
    session: &zenoh::Session,
    keys: &Keys,
    version: &str,
    timeout: Duration,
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
        .timeout(timeout)
        .await
        .map_err(|e| err(e.to_string()))?;
    match replies.recv_async().await {
        Ok(r) => match r.result() {
            Ok(s) => Ok(s.payload().to_bytes().into_owned()),
            Err(e) => Err(err(String::from_utf8_lossy(&e.payload().to_bytes()).into())),
        },
        Err(_) => Err(err("no answer".into())),
    }
}

pub struct ModelReceiver {
    stop: watch::Sender<bool>,
    status: watch::Receiver<ReceiverStatus>,
    task: JoinHandle<()>,
}

impl ModelReceiver {
    /// Follows the rollout for `cfg.store/cfg.robot`, starting from the
    /// bundle the owner already runs (`current`, e.g. from
    /// [`load_last_good`]); every newly installed bundle goes to `out`.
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

    pub fn status(&self) -> ReceiverStatus {
        self.status.borrow().clone()
    }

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
    let mut last_seq = None::<u64>;
    let mut poll = tokio::time::interval(cfg.poll);
    loop {
        let ann: Option<Rollout> = tokio::select! {
            _ = async { let _ = stop.wait_for(|s| *s).await; } => break,
            s = sub.recv_async() => match s {
                Ok(s) => envelope::decode(&s.payload().to_bytes()).ok(),
                Err(_) => break,
            },
            _ = poll.tick() => query_rollout(&session, &key, cfg.fetch_timeout).await,
        };
        let Some(ann) = ann else { continue };
        if last_seq.is_some_and(|l| ann.seq < l) {
            continue;
        }
        last_seq = Some(ann.seq);
        let desired = ann.desired(&cfg.store, &cfg.robot).map(str::to_owned);
        status.send_modify(|s| s.desired = desired.clone());
        let Some(want) = desired else { continue };
        if status.borrow().version.as_deref() == Some(want.as_str()) {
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

async fn query_rollout(session: &zenoh::Session, key: &str, timeout: Duration) -> Option<Rollout> {
    let replies = session.get(key).timeout(timeout).await.ok()?;
    let r = replies.recv_async().await.ok()?;
    envelope::decode(&r.result().ok()?.payload().to_bytes()).ok()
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
        _ => fetch(session, keys, want, cfg.fetch_timeout).await?,
    };
    let (dir, want) = (cfg.dir.clone(), want.to_owned());
    tokio::task::spawn_blocking(move || install(&dir, &want, &bytes))
        .await
        .map_err(|e| ModelError::Fetch {
            key: "install task".into(),
            message: e.to_string(),
        })?
}
