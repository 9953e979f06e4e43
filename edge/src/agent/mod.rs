//! The shop agent's loop (thesis fig. 3.7, the online part): sensor
//! messages in; robot commands, decision logs and finished session records
//! out. [`Agent`] is the synchronous core, one message at a time, so a
//! model swap can only fall between two messages and tests drive it
//! without a network; [`run`] wires it to Zenoh, the outbox and the model
//! receiver.
//!
//! A visit runs from the tracker's `begin` to its `end`. In `collect` mode
//! a human clerk works and the agent only gathers the visit for the
//! abstraction. In `serve` mode the brain decides on every tracker frame,
//! and the visit's record is built from the customer as tracked and the
//! robot as it acted (its own pose and words), a human-robot session for
//! the fleet's monitoring.

mod body;
mod recover;
mod run;
mod serve;
mod visit;

use std::path::PathBuf;

use hri_policies::abstraction::{SessionLog, StoreCalibration};
use hri_policies::motion::Pose;
use hri_policies::predict::Runtime;
use hri_shared::command::RobotCommand;
use hri_shared::config::{EdgeMode, SERVICE_COUNTER, StoreLayout};
use hri_shared::record::Session;
use hri_shared::sensor::{Role, SensorMessage, SessionEvent, SessionEventKind, TrackedPerson};

use crate::brain::{Brain, BrainConfig, DecisionLog, Utterance, World};
use crate::log::{LiveFeed, VisitLog};
use body::Body;
use hri_shared::sensor::ChunkPolicy;
pub use recover::{DROP_RULE, LogOutcome, LogRecovery, recover_dir};
pub use run::{AgentReport, Latencies, Wiring, run};

/// Everything the agent is set up with.
pub struct AgentSetup {
    /// The shop's layout and catalog.
    pub store: StoreLayout,
    /// This robot's id within the store (the key's robot chunk).
    pub robot: String,
    /// Collect records from human clerks, or serve with a model.
    pub mode: EdgeMode,
    /// How the robot decides (history kind, delays, proxemics).
    pub brain: BrainConfig,
    /// Needed for records; without it the agent serves but uploads nothing.
    pub calibration: Option<StoreCalibration>,
    /// Folder of the per-visit MCAPs; `None` writes none.
    pub log_dir: Option<PathBuf>,
    /// `None` (a shop): record ids end in 64 bits from the OS, so nobody
    /// can claim a visit's id ahead. `Some(seed)`: the bits are derived
    /// from the seed and the visit, so a simulated fleet (the demo) gives
    /// the same ids, hence the same held-out partition, on every run.
    pub record_id_seed: Option<u64>,
}

/// Counts over the agent's life, for its status and the console.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AgentStats {
    /// Sanitized sensor messages taken.
    pub messages: u64,
    /// Messages outside any visit (no `begin` seen), not acted on.
    pub outside_visit: u64,
    /// Visits begun.
    pub visits: u64,
    /// Records built and handed out for the outbox.
    pub records: u64,
    /// Visits whose record could not be built (no calibration, no track).
    pub record_failures: u64,
    /// Decisions the brain made (including decisions to do nothing).
    pub decisions: u64,
    /// `hri.cmd/1` commands produced.
    pub commands: u64,
    /// Decision points where the model failed; the robot waited instead.
    pub predict_errors: u64,
    /// Visit-log writes that failed (the rest of that visit goes unlogged).
    pub log_errors: u64,
    /// Visit-log messages that found their writer's queue full and waited
    /// for room (the writer fell behind; nothing was dropped).
    pub log_waits: u64,
    /// Models installed after the first (between two messages).
    pub swaps: u64,
    /// Visit logs found unfinished at start (the agent died mid-visit),
    /// rebuilt from their complete chunks; each such visit is dropped
    /// (no record), see [`recover_dir`].
    pub visits_dropped: u64,
    /// `hri.feedback/1` reports taken from the robot's body.
    pub feedback: u64,
}

/// What one message produced.
#[derive(Debug, Default)]
pub struct Produced {
    /// Commands for the robot, in order.
    pub commands: Vec<RobotCommand>,
    /// The decisions behind them, for the visit log and the monitor.
    pub decisions: Vec<DecisionLog>,
    /// A finished visit's record, for the outbox.
    pub record: Option<Session>,
    /// The visit's MCAP, closed.
    pub log: Option<PathBuf>,
    /// The MCAP of the visit whose `record` this is, every chunk fsynced
    /// but not yet closed: close it once the record is durable (queued in
    /// the outbox), so that a finished log always means a queued record
    /// and an unfinished one a visit to recover. Dropping it closes it.
    pub open_log: Option<VisitLog>,
}

struct Visit {
    id: String,
    input: SessionLog,
    mcap: Option<VisitLog>,
    last_t: f64,
}

/// The synchronous core of a shop's agent: one sanitized message in, commands,
/// decision logs and at a visit's end its record out, so a model can only change
/// between two messages.
pub struct Agent {
    setup: AgentSetup,
    brain: Option<Brain>,
    model_version: Option<String>,
    body: Body,
    visit: Option<Visit>,
    heard: Vec<Utterance>,
    customer_at: Option<(f64, f64)>,
    seq: u64,
    warned_no_calibration: bool,
    log_chunks: ChunkPolicy,
    live: Option<LiveFeed>,
    /// Counts since the agent started.
    pub stats: AgentStats,
}

fn home(store: &StoreLayout) -> Pose {
    store
        .landmark(SERVICE_COUNTER)
        .map(|l| Pose {
            x: l.x,
            y: l.y,
            theta: l.facing.unwrap_or(0.0),
        })
        .unwrap_or(Pose {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
        })
}

fn pose_of(p: &TrackedPerson) -> Pose {
    Pose {
        x: p.x,
        y: p.y,
        theta: p.theta,
    }
}

impl Agent {
    /// `model`: the bundle to decide with (serve mode; collect ignores it)
    /// and its version.
    pub fn new(setup: AgentSetup, model: Option<(String, Runtime)>) -> Self {
        let body = Body::new(
            home(&setup.store),
            body::DEFAULT_SPEED,
            setup.brain.speech_rate,
        );
        let mut a = Self {
            body,
            brain: None,
            model_version: None,
            visit: None,
            heard: Vec::new(),
            customer_at: None,
            seq: 0,
            warned_no_calibration: false,
            log_chunks: ChunkPolicy::SHORT,
            live: None,
            stats: AgentStats::default(),
            setup,
        };
        if let Some((v, rt)) = model {
            a.install(v, rt);
        }
        a
    }

    /// Collect or serve, as set up.
    pub fn mode(&self) -> EdgeMode {
        self.setup.mode
    }

    /// This robot's id.
    pub fn robot(&self) -> &str {
        &self.setup.robot
    }

    /// How the visit logs are chunked (default [`ChunkPolicy::SHORT`]):
    /// what a crash can lose of a visit's log is its open chunk.
    pub fn with_log_chunks(mut self, policy: ChunkPolicy) -> Self {
        self.log_chunks = policy;
        self
    }

    /// Every visit log's messages also go to a live Foxglove view
    /// (`hri edge --foxglove-ws`), never waiting for it.
    pub fn with_live_view(mut self, feed: LiveFeed) -> Self {
        self.live = Some(feed);
        self
    }

    /// The shop it serves.
    pub fn store(&self) -> &StoreLayout {
        &self.setup.store
    }

    /// The installed model's version, `None` while collecting without one.
    pub fn model_version(&self) -> Option<&str> {
        self.model_version.as_deref()
    }

    /// The brain's model generation (0 for the first, +1 per swap).
    pub fn generation(&self) -> Option<u32> {
        self.brain.as_ref().map(Brain::generation)
    }

    /// What the status reports as the mode.
    pub fn mode_label(&self) -> &'static str {
        match (self.setup.mode, &self.brain) {
            (EdgeMode::Collect, _) => "collect",
            (EdgeMode::Serve, Some(_)) => "serve",
            (EdgeMode::Serve, None) => "serve (waiting for a model)",
        }
    }

    /// Installs a model between two messages: the visit's history and a
    /// waiting decision stay (ch. 3's history must not be cut by a rollout).
    pub fn install(&mut self, version: String, runtime: Runtime) {
        match &mut self.brain {
            Some(b) => {
                b.swap_model(runtime);
                self.stats.swaps += 1;
            }
            None => {
                let world = World::from_store(&self.setup.store);
                let estimator = self.setup.calibration.as_ref().and_then(|c| {
                    hri_policies::motion::TargetEstimator::new(
                        &c.calibration,
                        hri_policies::motion::Role::Customer,
                        Default::default(),
                    )
                    .ok()
                });
                self.brain = Some(Brain::new(runtime, world, self.setup.brain, estimator));
            }
        }
        self.model_version = Some(version);
    }

    /// Handles one sanitized message.
    pub fn handle(&mut self, msg: &SensorMessage) -> Produced {
        self.stats.messages += 1;
        let mut out = Produced::default();
        if let SensorMessage::Session(e) = msg {
            match e.event {
                SessionEventKind::Begin => {
                    if self.visit.is_some() {
                        // The tracker missed an end: close the old visit.
                        self.finish(&mut out);
                    }
                    self.begin(e);
                }
                SessionEventKind::End => {}
            }
        }
        let Some(v) = &mut self.visit else {
            self.stats.outside_visit += 1;
            return out;
        };
        v.last_t = v.last_t.max(msg.time());
        match (self.setup.mode, msg) {
            (_, SensorMessage::Truth(_)) => {}
            (EdgeMode::Serve, SensorMessage::Tracks(f)) => self.serve_frame(f, &mut out),
            (EdgeMode::Serve, SensorMessage::Speech(s)) => {
                // Only the customer's words: the robot's own are added as
                // it says them, and a human clerk's are not the robot's.
                if s.role == Role::Customer {
                    self.heard.push(Utterance {
                        text: s.text.clone(),
                        t_end: s.t_end,
                    });
                    v.input.push(msg);
                }
                Self::log(&mut self.stats, v, |l| l.sensor(msg.clone(), None));
            }
            _ => {
                v.input.push(msg);
                Self::log(&mut self.stats, v, |l| l.sensor(msg.clone(), None));
            }
        }
        if matches!(msg, SensorMessage::Session(e) if e.event == SessionEventKind::End) {
            self.finish(&mut out);
        }
        out
    }

    /// What the robot's body reports (`hri.feedback/1`): its pose replaces
    /// dead-reckoning, its speech-done ends the speaking it was told to do.
    pub fn feedback(&mut self, f: &hri_shared::feedback::RobotFeedback) {
        use hri_shared::feedback::FeedbackEvent;
        self.stats.feedback += 1;
        match f.event {
            FeedbackEvent::Pose { x, y, theta } => self.body.reported(Pose { x, y, theta }),
            FeedbackEvent::SpeechDone => self.body.speech_done(),
        }
    }

    /// Ends the open visit (shutdown, a source that ran out).
    pub fn close(&mut self) -> Produced {
        let mut out = Produced::default();
        self.finish(&mut out);
        out
    }

    fn log(
        stats: &mut AgentStats,
        v: &mut Visit,
        f: impl FnOnce(&mut VisitLog) -> Result<(), crate::log::LogError>,
    ) {
        let Some(l) = &mut v.mcap else { return };
        let waits = l.waits();
        let done = f(l);
        stats.log_waits += l.waits() - waits;
        if let Err(e) = done {
            stats.log_errors += 1;
            tracing::warn!("visit log {}: {e}; no more of this visit is logged", v.id);
            v.mcap = None;
        }
    }

    fn begin(&mut self, e: &SessionEvent) {
        self.stats.visits += 1;
        if let Some(b) = &mut self.brain {
            b.reset();
        }
        self.body.reset();
        self.heard.clear();
        self.customer_at = None;
        let mcap = self.setup.log_dir.as_ref().and_then(|dir| {
            // Session ids may hold '/' (store/day/n): one flat file each.
            let path = dir.join(format!("{}.mcap", e.session.replace('/', "_")));
            match VisitLog::create_live(
                &path,
                &self.setup.store,
                &self.setup.robot,
                e.t,
                self.log_chunks,
                self.live.clone(),
            ) {
                Ok(l) => Some(l),
                Err(err) => {
                    self.stats.log_errors += 1;
                    tracing::warn!("visit log {}: {err}", path.display());
                    None
                }
            }
        });
        self.visit = Some(Visit {
            id: e.session.clone(),
            input: SessionLog::default(),
            mcap,
            last_t: e.t,
        });
    }
}
