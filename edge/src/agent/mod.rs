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

pub mod body;
pub mod run;

use std::path::PathBuf;

use hri_policies::abstraction::{AbstractParams, SessionLog, StoreCalibration, abstract_session};
use hri_policies::motion::{Point, Pose};
use hri_policies::predict::Runtime;
use hri_shared::command::{CommandBody, RobotCommand};
use hri_shared::config::{EdgeMode, SERVICE_COUNTER, StoreLayout};
use hri_shared::record::Session;
use hri_shared::sensor::{
    Role, SensorMessage, SessionEvent, SessionEventKind, SpeechEvent, TrackFrame, TrackedPerson,
};

use crate::brain::{Brain, BrainConfig, Command, DecisionLog, Observation, Utterance, World};
use crate::log::VisitLog;
use body::Body;

/// Everything the agent is set up with.
pub struct AgentSetup {
    pub store: StoreLayout,
    pub robot: String,
    pub mode: EdgeMode,
    pub brain: BrainConfig,
    /// Needed for records; without it the agent serves but uploads nothing.
    pub calibration: Option<StoreCalibration>,
    /// Folder of the per-visit MCAPs; `None` writes none.
    pub log_dir: Option<PathBuf>,
}

/// Counts over the agent's life, for its status and the console.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AgentStats {
    pub messages: u64,
    /// Messages outside any visit (no `begin` seen), not acted on.
    pub outside_visit: u64,
    pub visits: u64,
    pub records: u64,
    /// Visits whose record could not be built (no calibration, no track).
    pub record_failures: u64,
    pub decisions: u64,
    pub commands: u64,
    pub predict_errors: u64,
    pub log_errors: u64,
    pub swaps: u64,
}

/// What one message produced.
#[derive(Debug, Default)]
pub struct Produced {
    pub commands: Vec<RobotCommand>,
    pub decisions: Vec<DecisionLog>,
    /// A finished visit's record, for the outbox.
    pub record: Option<Session>,
    /// The visit's MCAP, closed.
    pub log: Option<PathBuf>,
}

struct Visit {
    id: String,
    input: SessionLog,
    mcap: Option<VisitLog>,
    last_t: f64,
}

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
            stats: AgentStats::default(),
            setup,
        };
        if let Some((v, rt)) = model {
            a.install(v, rt);
        }
        a
    }

    pub fn mode(&self) -> EdgeMode {
        self.setup.mode
    }

    pub fn robot(&self) -> &str {
        &self.setup.robot
    }

    pub fn store(&self) -> &StoreLayout {
        &self.setup.store
    }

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
                Self::log(&mut self.stats, v, |l| l.sensor(msg, None));
            }
            _ => {
                v.input.push(msg);
                Self::log(&mut self.stats, v, |l| l.sensor(msg, None));
            }
        }
        if matches!(msg, SensorMessage::Session(e) if e.event == SessionEventKind::End) {
            self.finish(&mut out);
        }
        out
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
        if let Some(l) = &mut v.mcap
            && let Err(e) = f(l)
        {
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
            match VisitLog::create(&path, &self.setup.store, &self.setup.robot, e.t) {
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

    fn serve_frame(&mut self, f: &TrackFrame, out: &mut Produced) {
        let robot = self.setup.robot.clone();
        let seen = f
            .people
            .iter()
            .find(|p| p.role == Role::Robot && p.id == robot)
            .or_else(|| f.people.iter().find(|p| p.role == Role::Robot));
        match seen {
            Some(r) => self.body.seen(f.t, pose_of(r)),
            None => self.body.advance(f.t),
        }
        let customer = follow(&f.people, self.customer_at);
        self.customer_at = customer.map(|c| (c.x, c.y));
        let others: Vec<Point> = f
            .people
            .iter()
            .filter(|p| p.role != Role::Robot && customer.is_none_or(|c| !std::ptr::eq(*p, c)))
            .map(|p| Point::new(p.x, p.y))
            .collect();
        let me = self.body.pose();
        let session = self.visit.as_ref().map(|v| v.id.clone());
        if let Some(brain) = &mut self.brain {
            let o = brain.tick(&Observation {
                t: f.t,
                heard: &self.heard,
                customer: customer.map(pose_of),
                me,
                moving: self.body.moving(),
                speaking: self.body.speaking(f.t),
                customer_speaking: false,
                others: &others,
            });
            self.heard.clear();
            self.stats.decisions += o.decisions.len() as u64;
            self.stats.predict_errors += o.errors.len() as u64;
            for e in &o.errors {
                tracing::warn!("decision failed: {e}");
            }
            let replan = o.acted.is_none();
            for c in o.commands {
                let body = self.command_body(f.t, c, replan);
                self.seq += 1;
                out.commands
                    .push(RobotCommand::new(self.seq, f.t, session.as_deref(), body));
            }
            out.decisions = o.decisions;
        }
        self.stats.commands += out.commands.len() as u64;
        let Some(v) = &mut self.visit else { return };
        // The record sees the customers as tracked and the robot as it is.
        let mut people: Vec<TrackedPerson> = f
            .people
            .iter()
            .filter(|p| p.role == Role::Customer)
            .cloned()
            .collect();
        let p = self.body.pose();
        people.push(TrackedPerson {
            id: robot.clone(),
            role: Role::Robot,
            x: p.x,
            y: p.y,
            theta: p.theta,
        });
        v.input
            .push(&SensorMessage::Tracks(TrackFrame { t: f.t, people }));
        let dead_reckoned = seen.is_none().then_some((p.x, p.y, p.theta));
        let msg = SensorMessage::Tracks(f.clone());
        Self::log(&mut self.stats, v, |l| l.sensor(&msg, dead_reckoned));
        for d in &out.decisions {
            Self::log(&mut self.stats, v, |l| l.decision(d));
        }
        for c in &out.commands {
            Self::log(&mut self.stats, v, |l| l.command(c));
            if let CommandBody::Say { text } = &c.body {
                // The robot's own words, dated at their end like a
                // recognizer would.
                let end = c.t
                    + self.setup.brain.speech_rate.recip() * text.split_whitespace().count() as f64;
                v.input.push(&SensorMessage::Speech(SpeechEvent {
                    t_start: c.t,
                    t_end: if end.is_finite() { end } else { c.t },
                    speaker: robot.clone(),
                    role: Role::Robot,
                    text: text.clone(),
                }));
            }
        }
    }

    fn command_body(&mut self, t: f64, c: Command, replan: bool) -> CommandBody {
        match c {
            Command::Say { text } => {
                self.body.say(t, &text);
                CommandBody::Say { text }
            }
            Command::GoTo { x, y, theta } => {
                self.body.go_to(Pose { x, y, theta });
                CommandBody::GoTo {
                    x,
                    y,
                    theta,
                    replan,
                }
            }
            Command::Point {
                behaviour,
                x,
                y,
                utterance,
            } => CommandBody::Point {
                pointing: behaviour.pointing,
                descriptive: behaviour.descriptive,
                x,
                y,
                utterance,
            },
        }
    }

    fn finish(&mut self, out: &mut Produced) {
        let Some(mut v) = self.visit.take() else {
            return;
        };
        out.record = self.record(&mut v);
        if let Some(s) = &out.record {
            for a in &s.actions {
                Self::log(&mut self.stats, &mut v, |l| l.action(a));
            }
        }
        if let Some(l) = v.mcap.take() {
            match l.close() {
                Ok(p) => out.log = Some(p),
                Err(e) => {
                    self.stats.log_errors += 1;
                    tracing::warn!("visit log {}: {e}", v.id);
                }
            }
        }
    }

    fn record(&mut self, v: &mut Visit) -> Option<Session> {
        let Some(cal) = &self.setup.calibration else {
            self.stats.record_failures += 1;
            if !self.warned_no_calibration {
                self.warned_no_calibration = true;
                tracing::warn!(
                    "no motion calibration configured: visits are not recorded (fit one with `hri abstract --fit-calibration`)"
                );
            }
            return None;
        };
        let params = AbstractParams {
            robot: (self.setup.mode == EdgeMode::Serve).then(|| self.setup.robot.clone()),
            ..AbstractParams::default()
        };
        match abstract_session(&v.input, cal, &params) {
            Ok(a) => {
                self.stats.records += 1;
                Some(a.session)
            }
            Err(e) => {
                self.stats.record_failures += 1;
                tracing::warn!("visit {}: no record: {e}", v.id);
                let t = v.last_t;
                Self::log(&mut self.stats, v, |l| {
                    l.warn(t, &format!("no record: {e}"))
                });
                None
            }
        }
    }
}

/// The customer the robot attends to: the one nearest where it last was,
/// the first one tracked when it is new.
fn follow(people: &[TrackedPerson], last: Option<(f64, f64)>) -> Option<&TrackedPerson> {
    let customers = people.iter().filter(|p| p.role == Role::Customer);
    match last {
        None => customers.into_iter().next(),
        Some((x, y)) => customers.min_by(|a, b| {
            let d = |p: &TrackedPerson| (p.x - x).powi(2) + (p.y - y).powi(2);
            d(a).total_cmp(&d(b))
        }),
    }
}
