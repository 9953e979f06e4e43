//! The learner's control loop: counts training sessions from ingest
//! events, watches the clock, runs training on a blocking thread (one run
//! at a time), drives the staged rollout, and answers operator commands.
//! It alone changes the rollout state; the queryables read snapshots.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use hri_shared::envelope;
use hri_shared::keys::Keys;
use hri_shared::record::Source;
use hri_shared::signing::Signer;
use hri_shared::wire::{Rollout, SignedRollout};
use tokio::sync::{broadcast, mpsc, oneshot, watch};

use crate::admin::{FleetStatus, robot_rows};
use crate::ingest::IngestEvent;
use crate::registry::Registry;
use crate::rollout::{Change, RolloutState};
use crate::schedule::{Clock, Schedule, Trigger};
use crate::sessions::{SessionFilter, SessionStore};
use crate::train::{self, LearnConfig, RunRecord};
use crate::{probe, train::read_records};

/// How often the clock triggers are looked at.
const TICK: Duration = Duration::from_millis(200);
/// How long one robot has to answer a probe.
const PROBE_TIMEOUT: Duration = Duration::from_millis(800);

/// Where the control loop sends one command's result; `Err` is the reason given to the operator.
pub type Reply<T> = oneshot::Sender<Result<T, String>>;

/// An operator command for the control loop, which alone changes the rollout state.
pub enum Command {
    /// Train now (after a run in progress) and reply with the run's record.
    TrainNow(Reply<RunRecord>),
    /// Put `version` on trial on `canary` (`None`: the configured canaries).
    Rollout {
        /// The registry version (`v7`).
        version: String,
        /// Canaries as `store/robot`; `None`: the configured ones.
        canary: Option<Vec<String>>,
        /// The control loop's answer, for the operator.
        reply: Reply<String>,
    },
    /// Return production to the previous version.
    Rollback(Reply<String>),
}

/// What the queryables read.
#[derive(Debug, Default)]
pub struct Snapshot {
    /// The rollout as last changed.
    pub state: RolloutState,
    /// Training sessions stored since the last run started.
    pub pending: usize,
    /// A run is in progress.
    pub training: bool,
    /// The most recent run's record.
    pub last_run: Option<RunRecord>,
}

/// What the control loop and the queryables share: the registry, the sessions, the
/// current announcement and a snapshot for status.
pub struct Shared {
    /// The key layout under the fleet's prefix.
    pub keys: Keys,
    /// The promoted bundles.
    pub registry: Registry,
    /// The stored sessions (for per-robot counts).
    pub store: Arc<SessionStore>,
    /// The announcement the registry queryable serves and the rollout publisher sends.
    pub rollout: watch::Sender<Rollout>,
    /// Read by the queryables, written by the control loop.
    pub snapshot: Mutex<Snapshot>,
    /// Signs announcements (bundles are signed by the registry). Without
    /// it announcements go out with an empty signature, which no edge
    /// follows.
    pub signer: Option<Arc<Signer>>,
}

impl Shared {
    /// The announcement as it goes on the wire.
    pub fn signed(&self, ann: Rollout) -> SignedRollout {
        match &self.signer {
            Some(s) => SignedRollout::sign(self.keys.prefix(), ann, s),
            None => SignedRollout {
                rollout: ann,
                signer: Vec::new(),
                signature: Vec::new(),
            },
        }
    }

    fn snap(&self) -> std::sync::MutexGuard<'_, Snapshot> {
        self.snapshot.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The whole fleet as `hri fleet status` shows it.
    pub async fn status(&self, session: &zenoh::Session) -> FleetStatus {
        let mut per_robot: BTreeMap<(String, String), usize> = BTreeMap::new();
        for e in self
            .store
            .list(&SessionFilter::default())
            .unwrap_or_default()
        {
            *per_robot.entry((e.store, e.robot)).or_default() += 1;
        }
        let alive = probe::alive(session, &self.keys, PROBE_TIMEOUT).await;
        let st = probe::statuses(session, &self.keys.all_status(), PROBE_TIMEOUT).await;
        let versions = self
            .registry
            .versions()
            .unwrap_or_default()
            .into_iter()
            .map(|n| format!("v{n}"))
            .collect();
        let s = self.snap();
        FleetStatus {
            production: s.state.production.clone(),
            stage: s.state.stage.clone(),
            versions,
            pending_sessions: s.pending,
            training: s.training,
            last_run: s.last_run.clone(),
            robots: robot_rows(&per_robot, &alive, st),
        }
    }
}

/// The control loop's own state; [`Control::run`] drives it until stopped.
pub struct Control {
    /// For probing robots and publishing announcements.
    pub session: zenoh::Session,
    /// Shared with the queryables.
    pub shared: Arc<Shared>,
    /// What to train and how to judge.
    pub cfg: LearnConfig,
    /// Injected so tests move time by hand.
    pub clock: Arc<dyn Clock>,
    /// The authoritative rollout state (saved to `rollout.json` on every change).
    pub state: RolloutState,
}

type RunResult = Result<RunRecord, String>;

impl Control {
    fn state_path(&self) -> std::path::PathBuf {
        self.shared.registry.data_dir().join("rollout.json")
    }

    /// Saves, snapshots and announces the rollout state.
    async fn publish(&mut self) {
        self.state
            .raise_seq((self.clock.now().max(0.0) * 1e6) as u64);
        if let Err(e) = self.state.save(&self.state_path()) {
            tracing::error!("{e}");
        }
        let ann = self.state.announcement();
        self.shared.snap().state = self.state.clone();
        crate::metrics::rollout(&self.state);
        self.shared.rollout.send_replace(ann.clone());
        let key = self.shared.keys.rollout();
        let signed = self.shared.signed(ann);
        if let Err(e) = self.session.put(&key, envelope::encode(&signed)).await {
            tracing::warn!("announcing the rollout on {key}: {e}");
        }
    }

    fn start_run(&self, trigger: Trigger) -> tokio::task::JoinHandle<RunResult> {
        let sh = Arc::clone(&self.shared);
        let cfg = self.cfg.clone();
        // A version on trial is what the candidate must beat: it becomes
        // production unless its canaries fail.
        let production = match &self.state.stage {
            crate::rollout::Stage::Canary { version, .. } => Some(version.clone()),
            crate::rollout::Stage::Stable => self.state.production.clone(),
        };
        let now = self.clock.now();
        self.shared.snap().training = true;
        tokio::task::spawn_blocking(move || {
            let id = format!("run-{:05}", read_records(sh.registry.data_dir()).len() + 1);
            train::run(
                &sh.store,
                &sh.registry,
                &cfg,
                production.as_deref(),
                &id,
                trigger,
                now,
            )
            .map_err(|e| e.to_string())
        })
    }

    async fn finish_run(&mut self, res: RunResult) -> RunResult {
        crate::metrics::run_finished(&res);
        {
            let mut s = self.shared.snap();
            s.training = false;
            if let Ok(r) = &res {
                s.last_run = Some(r.clone());
            }
        }
        match &res {
            Ok(r) if r.promoted => {
                let v = r.version.clone().unwrap_or_default();
                tracing::info!("run {}: promoted {v} ({})", r.id, r.reason);
                self.state.start(&v, &self.cfg.canary, self.clock.now());
                self.publish().await;
            }
            Ok(r) => tracing::info!("run {}: not promoted ({})", r.id, r.reason),
            Err(e) => tracing::error!("training run failed: {e}"),
        }
        res
    }

    fn rollout(&mut self, version: &str, canary: Option<Vec<String>>) -> Result<String, String> {
        if !self.shared.registry.contains(version) {
            return Err(format!("no model version {version:?} in the registry"));
        }
        let canary = canary.unwrap_or_else(|| self.cfg.canary.clone());
        crate::admin::check_canaries(&canary)?;
        self.state.start(version, &canary, self.clock.now());
        Ok(if canary.is_empty() {
            format!("{version} is production for everyone")
        } else {
            format!("{version} on trial on {}", canary.join(", "))
        })
    }

    /// Runs until `stop` turns true; a run in progress is awaited first.
    pub async fn run(
        mut self,
        mut events: broadcast::Receiver<IngestEvent>,
        mut commands: mpsc::Receiver<Command>,
        mut stop: watch::Receiver<bool>,
    ) {
        let mut schedule = Schedule::new(
            self.cfg.every_sessions,
            self.cfg.at.clone(),
            self.clock.now(),
        );
        let mut running: Option<tokio::task::JoinHandle<RunResult>> = None;
        let mut queued: Option<Trigger> = None;
        // The schedule's progress survives a restart: it is what the store
        // holds beyond what the last run saw, not a counter in memory.
        match train::pending_sessions(
            &self.shared.store,
            self.shared.registry.data_dir(),
            self.cfg.include_robot_sessions,
        ) {
            Ok(n) if n > 0 && schedule.on_sessions(n) => {
                queued = Some(Trigger::Sessions);
            }
            Ok(_) => {}
            Err(e) => tracing::warn!("counting the sessions since the last run: {e}"),
        }
        self.shared.snap().pending = schedule.pending();
        let mut waiters: Vec<Reply<RunRecord>> = Vec::new();
        let mut next_waiters: Vec<Reply<RunRecord>> = Vec::new();
        let mut tick = tokio::time::interval(TICK);
        let mut last_check = tokio::time::Instant::now();
        self.publish().await;
        loop {
            tokio::select! {
                _ = async { let _ = stop.wait_for(|s| *s).await; } => break,
                ev = events.recv() => {
                    let n = match ev {
                        Ok(IngestEvent::Stored(e)) => usize::from(
                            self.cfg.include_robot_sessions || e.source == Source::HumanHuman,
                        ),
                        Ok(_) => 0,
                        Err(broadcast::error::RecvError::Lagged(n)) => n as usize,
                        Err(broadcast::error::RecvError::Closed) => break,
                    };
                    if n > 0 && schedule.on_sessions(n) {
                        queued.get_or_insert(Trigger::Sessions);
                    }
                    self.shared.snap().pending = schedule.pending();
                }
                cmd = commands.recv() => match cmd {
                    Some(Command::TrainNow(r)) => {
                        queued = Some(Trigger::Command);
                        next_waiters.push(r);
                    }
                    Some(Command::Rollout { version, canary, reply }) => {
                        let res = self.rollout(&version, canary);
                        if res.is_ok() {
                            self.publish().await;
                        }
                        let _ = reply.send(res);
                    }
                    Some(Command::Rollback(reply)) => {
                        let res = self.state.rollback().map_err(|e| e.to_string());
                        if res.is_ok() {
                            self.publish().await;
                        }
                        let _ = reply.send(res.map(|v| {
                            format!("everyone returns to {}", v.as_deref().unwrap_or("no model"))
                        }));
                    }
                    None => {}
                },
                res = async { running.as_mut().expect("guarded").await }, if running.is_some() => {
                    running = None;
                    let res = res.unwrap_or_else(|e| Err(format!("training task: {e}")));
                    let res = self.finish_run(res).await;
                    for w in waiters.drain(..) {
                        let _ = w.send(res.clone());
                    }
                }
                _ = tick.tick() => {
                    if schedule.clock_due(self.clock.now()) {
                        queued.get_or_insert(Trigger::Schedule);
                    }
                    if last_check.elapsed() >= self.cfg.check_every {
                        last_check = tokio::time::Instant::now();
                        self.check_canaries().await;
                    }
                }
            }
            if running.is_none()
                && let Some(trigger) = queued.take()
            {
                schedule.started();
                self.shared.snap().pending = 0;
                waiters.append(&mut next_waiters);
                running = Some(self.start_run(trigger));
            }
        }
        if let Some(h) = running {
            let _ = h.await;
        }
    }

    async fn check_canaries(&mut self) {
        let crate::rollout::Stage::Canary { canaries, .. } = &self.state.stage else {
            return;
        };
        let health =
            probe::canaries(&self.session, &self.shared.keys, canaries, PROBE_TIMEOUT).await;
        let now = self.clock.now();
        let change = self.state.check(&health, now, self.cfg.window_secs);
        self.shared.snap().state = self.state.clone();
        match change {
            Some(Change::Completed { version }) => {
                tracing::info!("rollout of {version}: canaries healthy, everyone gets it");
                self.publish().await;
            }
            Some(Change::Failed { version, reason }) => {
                tracing::warn!("rollout of {version} failed ({reason}): back to production");
                self.publish().await;
            }
            None => {}
        }
    }
}
