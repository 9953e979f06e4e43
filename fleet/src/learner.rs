//! The fleet learner process: one Zenoh session, the session store, and
//! the tasks that serve them. Today that is ingest; the training schedule,
//! the gate and rollout join here as further tasks over the same store.

use std::path::PathBuf;
use std::sync::Arc;

use hri_shared::config::{FleetConfig, ZenohEndpoints, ZenohMode};
use hri_shared::keys::Keys;
use tokio::sync::{broadcast, watch};
use tokio::task::JoinHandle;

use crate::ingest::{self, IngestError, IngestEvent};
use crate::net::{ZenohConfigError, zenoh_config};
use crate::store::{SessionStore, StoreError};

/// Events kept for a slow listener before it starts missing some.
const EVENT_BUFFER: usize = 4096;

/// What the learner needs to run; `From<&FleetConfig>` for the real thing.
#[derive(Debug, Clone)]
pub struct LearnerConfig {
    pub prefix: String,
    pub data_dir: PathBuf,
    pub zenoh: ZenohEndpoints,
}

impl From<&FleetConfig> for LearnerConfig {
    fn from(c: &FleetConfig) -> Self {
        Self {
            prefix: c.prefix.clone(),
            data_dir: c.data_dir.clone(),
            zenoh: c.zenoh.clone(),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum LearnerError {
    #[error("key prefix: {0}")]
    Prefix(#[from] hri_shared::ids::IdError),
    #[error(transparent)]
    Store(#[from] StoreError),
    #[error(transparent)]
    Config(#[from] ZenohConfigError),
    #[error("zenoh: {0}")]
    Zenoh(String),
    #[error(transparent)]
    Ingest(#[from] IngestError),
    #[error("learner task failed: {0}")]
    Task(String),
}

pub struct Learner {
    session: zenoh::Session,
    store: Arc<SessionStore>,
    events: broadcast::Sender<IngestEvent>,
    stop: watch::Sender<bool>,
    ingest: JoinHandle<Result<(), IngestError>>,
}

impl Learner {
    /// Opens the store (repairing its index), opens Zenoh and starts
    /// ingest. The receiver is subscribed before the first query can
    /// arrive, so it sees every event.
    pub async fn start(
        cfg: &LearnerConfig,
    ) -> Result<(Self, broadcast::Receiver<IngestEvent>), LearnerError> {
        let keys = Keys::new(&cfg.prefix)?;
        let dir = cfg.data_dir.clone();
        let store = tokio::task::spawn_blocking(move || SessionStore::open(&dir))
            .await
            .map_err(|e| LearnerError::Task(e.to_string()))??;
        let store = Arc::new(store);
        let zcfg = zenoh_config(&cfg.zenoh, ZenohMode::Peer)?;
        let session = zenoh::open(zcfg)
            .await
            .map_err(|e| LearnerError::Zenoh(e.to_string()))?;
        let (events, rx) = broadcast::channel(EVENT_BUFFER);
        let (stop, stop_rx) = watch::channel(false);
        let ingest = tokio::spawn(ingest::serve(
            session.clone(),
            keys,
            Arc::clone(&store),
            events.clone(),
            stop_rx,
        ));
        Ok((
            Self {
                session,
                store,
                events,
                stop,
                ingest,
            },
            rx,
        ))
    }

    pub fn store(&self) -> &Arc<SessionStore> {
        &self.store
    }

    pub fn subscribe(&self) -> broadcast::Receiver<IngestEvent> {
        self.events.subscribe()
    }

    /// True once a task has ended on its own (a failed declaration).
    pub fn is_finished(&self) -> bool {
        self.ingest.is_finished()
    }

    /// Stops the tasks (a batch being written is finished and answered
    /// first) and closes Zenoh.
    pub async fn stop(self) -> Result<(), LearnerError> {
        let _ = self.stop.send(true);
        let res = self
            .ingest
            .await
            .map_err(|e| LearnerError::Task(e.to_string()))?;
        self.session
            .close()
            .await
            .map_err(|e| LearnerError::Zenoh(e.to_string()))?;
        Ok(res?)
    }
}
