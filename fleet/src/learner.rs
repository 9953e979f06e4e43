//! The fleet learner process: one Zenoh session, the session store, and
//! the tasks that serve them: ingest, the control loop (schedule,
//! training, gate, staged rollout), the registry and admin queryables.

use std::path::PathBuf;
use std::sync::Arc;

use hri_shared::config::{FleetConfig, ZenohEndpoints, ZenohMode};
use hri_shared::keys::Keys;
use tokio::sync::{broadcast, watch};
use tokio::task::JoinHandle;

use crate::admin::FleetStatus;
use crate::control::{Command, Control, Shared, Snapshot};
use crate::ingest::{self, IngestError, IngestEvent};
use crate::registry::{Registry, RegistryError};
use crate::rollout::{RolloutError, RolloutState};
use crate::schedule::{Clock, SystemClock};
use crate::sessions::{SessionStore, StoreError};
use crate::train::{LearnConfig, RunRecord};
use hri_net::{ZenohConfigError, zenoh_config};

/// Events kept for a slow listener before it starts missing some.
const EVENT_BUFFER: usize = 4096;

/// What the learner needs to run; `From<&FleetConfig>` for the real thing.
#[derive(Debug, Clone)]
pub struct LearnerConfig {
    /// The key prefix shared with every edge (`hri`).
    pub prefix: String,
    /// Where sessions, models, runs and `rollout.json` live.
    pub data_dir: PathBuf,
    /// Where to listen (or connect, behind a router).
    pub zenoh: ZenohEndpoints,
    /// Peer (listening for edges, the default) or client of a site
    /// router. Zenoh 1.x with gossip off does not route between two peers
    /// through a router, so a learner behind a router is its client.
    pub mode: ZenohMode,
    /// What to train, when, and how to judge and roll out.
    pub learn: LearnConfig,
    /// The clock of the schedule and the rollout windows; injected so tests move time by hand.
    pub clock: Arc<dyn Clock>,
    /// The learner's key: signs every bundle it registers and every
    /// rollout announcement. Without one, edges follow nothing it sends.
    pub signer: Option<Arc<hri_shared::signing::Signer>>,
    /// Sizes accepted at ingest.
    pub limits: hri_shared::config::LimitsConfig,
}

impl From<&FleetConfig> for LearnerConfig {
    fn from(c: &FleetConfig) -> Self {
        Self {
            prefix: c.prefix.clone(),
            data_dir: c.data_dir.clone(),
            zenoh: c.zenoh.clone(),
            mode: ZenohMode::Peer,
            learn: LearnConfig::from(c),
            clock: Arc::new(SystemClock),
            signer: None,
            limits: c.limits,
        }
    }
}

/// Why the learner could not start or a command failed.
#[derive(Debug, thiserror::Error)]
pub enum LearnerError {
    /// The key prefix is not a valid id chunk.
    #[error("key prefix: {0}")]
    Prefix(#[from] hri_shared::ids::IdError),
    /// The session store could not be opened.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// The Zenoh settings were refused.
    #[error(transparent)]
    Config(#[from] ZenohConfigError),
    /// Zenoh could not open a session.
    #[error("zenoh: {0}")]
    Zenoh(String),
    /// The ingest queryable could not be declared.
    #[error(transparent)]
    Ingest(#[from] IngestError),
    /// A blocking task panicked or was cancelled.
    #[error("learner task failed: {0}")]
    Task(String),
    /// The model registry could not be opened.
    #[error(transparent)]
    Registry(#[from] RegistryError),
    /// The saved rollout state could not be read.
    #[error(transparent)]
    Rollout(#[from] RolloutError),
    /// The control loop refused a command (its reason) or is stopping.
    #[error("{0}")]
    Command(String),
}

/// A running learner: ingest, the registry and admin queryables, and the control
/// loop, each a task; stopped by [`Learner::stop`].
pub struct Learner {
    session: zenoh::Session,
    store: Arc<SessionStore>,
    events: broadcast::Sender<IngestEvent>,
    stop: watch::Sender<bool>,
    ingest: JoinHandle<Result<(), IngestError>>,
    shared: Arc<Shared>,
    commands: tokio::sync::mpsc::Sender<Command>,
    tasks: Vec<JoinHandle<Result<(), String>>>,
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
        let zcfg = zenoh_config(&cfg.zenoh, cfg.mode)?;
        let session = zenoh::open(zcfg)
            .await
            .map_err(|e| LearnerError::Zenoh(e.to_string()))?;
        let registry = Registry::open(&cfg.data_dir)?.with_signer(cfg.signer.clone());
        if cfg.signer.is_none() {
            tracing::warn!("the learner has no signing key: edges will refuse its models");
        }
        let state = RolloutState::load(&cfg.data_dir.join("rollout.json"))?;
        let (events, rx) = broadcast::channel(EVENT_BUFFER);
        let control_events = events.subscribe();
        let (stop, stop_rx) = watch::channel(false);
        let shared = Arc::new(Shared {
            keys: keys.clone(),
            registry,
            store: Arc::clone(&store),
            rollout: watch::channel(state.announcement()).0,
            snapshot: std::sync::Mutex::new(Snapshot {
                state: state.clone(),
                last_run: crate::train::read_records(&cfg.data_dir).pop(),
                ..Snapshot::default()
            }),
            signer: cfg.signer.clone(),
        });
        let (commands, commands_rx) = tokio::sync::mpsc::channel(16);
        let control = Control {
            session: session.clone(),
            shared: Arc::clone(&shared),
            cfg: cfg.learn.clone(),
            clock: Arc::clone(&cfg.clock),
            state,
        };
        let ingest = tokio::spawn(ingest::serve(
            session.clone(),
            keys,
            Arc::clone(&store),
            events.clone(),
            stop_rx.clone(),
            cfg.limits,
        ));
        let c_stop = stop_rx.clone();
        let tasks = vec![
            tokio::spawn(crate::serve::registry(
                session.clone(),
                Arc::clone(&shared),
                stop_rx.clone(),
            )),
            tokio::spawn(crate::serve::admin(
                session.clone(),
                Arc::clone(&shared),
                commands.clone(),
                stop_rx,
            )),
            tokio::spawn(async move {
                control.run(control_events, commands_rx, c_stop).await;
                Ok(())
            }),
        ];
        Ok((
            Self {
                session,
                store,
                events,
                stop,
                ingest,
                shared,
                commands,
                tasks,
            },
            rx,
        ))
    }

    /// The session store, shared with ingest (for tests and `hri fleet sessions`).
    pub fn store(&self) -> &Arc<SessionStore> {
        &self.store
    }

    /// A new receiver of ingest events from now on (events before it are missed).
    pub fn subscribe(&self) -> broadcast::Receiver<IngestEvent> {
        self.events.subscribe()
    }

    /// The model registry, for reading stored bundles.
    pub fn registry(&self) -> &Registry {
        &self.shared.registry
    }

    /// What `hri fleet status` shows (robots are asked over Zenoh).
    pub async fn status(&self) -> FleetStatus {
        self.shared.status(&self.session).await
    }

    /// The rollout stage as the control loop last left it.
    pub fn stage(&self) -> crate::rollout::Stage {
        self.shared
            .snapshot
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .state
            .stage
            .clone()
    }

    /// The rollout announcement as last published.
    pub fn rollout(&self) -> hri_shared::wire::Rollout {
        self.shared.rollout.borrow().clone()
    }

    async fn ask<T>(
        &self,
        make: impl FnOnce(tokio::sync::oneshot::Sender<Result<T, String>>) -> Command,
    ) -> Result<T, LearnerError> {
        let (tx, rx) = tokio::sync::oneshot::channel();
        let stopping = || LearnerError::Command("the learner is stopping".into());
        self.commands.send(make(tx)).await.map_err(|_| stopping())?;
        rx.await
            .map_err(|_| stopping())?
            .map_err(LearnerError::Command)
    }

    /// Trains now (after a run in progress) and returns the run's record.
    pub async fn train_now(&self) -> Result<RunRecord, LearnerError> {
        self.ask(Command::TrainNow).await
    }

    /// Rolls `version` out, to `canary` first (`None`: the configured ones).
    pub async fn start_rollout(
        &self,
        version: &str,
        canary: Option<Vec<String>>,
    ) -> Result<String, LearnerError> {
        let version = version.to_owned();
        self.ask(|reply| Command::Rollout {
            version,
            canary,
            reply,
        })
        .await
    }

    /// Returns production to the previous version; the reply says which.
    pub async fn rollback(&self) -> Result<String, LearnerError> {
        self.ask(Command::Rollback).await
    }

    /// True once a task has ended on its own (a failed declaration).
    pub fn is_finished(&self) -> bool {
        self.ingest.is_finished() || self.tasks.iter().any(JoinHandle::is_finished)
    }

    /// Stops the tasks (a batch being written is finished and answered
    /// first) and closes Zenoh.
    pub async fn stop(self) -> Result<(), LearnerError> {
        let _ = self.stop.send(true);
        for t in self.tasks {
            match t.await {
                Ok(Ok(())) => {}
                Ok(Err(e)) => tracing::error!("{e}"),
                Err(e) => tracing::error!("learner task: {e}"),
            }
        }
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
