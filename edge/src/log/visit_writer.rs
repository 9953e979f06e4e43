//! The writing side of a visit's MCAP ([`super::VisitLog`] is the
//! agent's end): the sensor input as it arrived (the spec's channels, so
//! the file replays like any sensor log), every decision with its history,
//! probabilities and attention, every command, the abstracted record
//! actions, and Foxglove views of all of it (people and robot as a scene,
//! speech and decisions as log lines). The same messages go to the live
//! Foxglove view when one is attached ([`super::live`]). It runs on the
//! log's own thread: serializing and compressing are most of a frame's
//! logging cost, and none of it is the decision's.

use std::fs::File;
use std::path::{Path, PathBuf};

use hri_shared::command::{CommandBody, RobotCommand};
use hri_shared::config::{LandmarkKind, StoreLayout};
use hri_shared::record::Action;
use hri_shared::sensor::{self, Role, SensorMessage};

use super::LogError;
use super::channels::{self, Ch};
use super::foxglove::{self, Level, Marker};
use super::live::LiveFeed;
use super::visit::part_path;
use crate::brain::DecisionLog;
use hri_shared::durable;
use hri_shared::sensor::{ChunkPolicy, JsonMcapWriter, SyncedFile};

/// A visit's MCAP, open, on the writer's side.
pub(super) struct Writer {
    w: JsonMcapWriter<SyncedFile>,
    /// MCAP channel ids, indexed by [`Ch`].
    ids: [u16; channels::COUNT],
    live: Option<LiveFeed>,
    /// The final name; the file is at [`part_path`] until closed.
    path: PathBuf,
    robot: String,
    /// Log time of the last scene drawn.
    last_scene: f64,
}

/// Seconds between two scenes: the tracks themselves are logged at the
/// tracker's rate, the 3D view needs less, and drawing 30 people as JSON
/// entities is most of a frame's logging cost.
pub const SCENE_EVERY: f64 = 0.2;

fn ns(t: f64) -> Result<u64, LogError> {
    sensor::seconds_to_ns(t).ok_or(LogError::BadTime { t })
}

fn rgba(role: Role) -> [f64; 4] {
    match role {
        Role::Customer => [0.25, 0.55, 1.0, 1.0],
        Role::Shopkeeper => [0.2, 0.8, 0.3, 1.0],
        Role::Robot => [1.0, 0.55, 0.1, 1.0],
        Role::Unknown => [0.6, 0.6, 0.6, 1.0],
    }
}

impl Writer {
    /// Creates `path`'s `.part` (and fsyncs its folder), registers the
    /// channels and writes the store's furniture at `t` in a first flushed
    /// chunk. On the caller's thread, so that a log that cannot be
    /// created is known at once.
    pub(super) fn create(
        path: &Path,
        store: &StoreLayout,
        robot: &str,
        t: f64,
        policy: ChunkPolicy,
        live: Option<LiveFeed>,
    ) -> Result<Self, LogError> {
        let part = part_path(path);
        let file = File::create(&part).map_err(|source| LogError::Io {
            path: part.clone(),
            source,
        })?;
        // The new name must survive a crash too, or the restart would not
        // find the file to recover.
        if let Some(dir) = path.parent() {
            durable::sync_dir(dir).map_err(|source| LogError::Io {
                path: dir.to_owned(),
                source,
            })?;
        }
        let mut w = JsonMcapWriter::with_policy(SyncedFile::new(file), policy)?;
        let mut ids = [0; channels::COUNT];
        for (slot, c) in ids.iter_mut().zip(channels::all()) {
            *slot = w.add_channel(c.topic, c.schema_name, &c.schema)?;
        }
        let mut v = Self {
            w,
            ids,
            live,
            path: path.to_owned(),
            robot: robot.to_owned(),
            last_scene: f64::NEG_INFINITY,
        };
        let furniture: Vec<Marker> = store
            .landmarks
            .iter()
            .filter(|l| matches!(l.kind, LandmarkKind::Display | LandmarkKind::Counter))
            .map(|l| Marker {
                id: format!("landmark/{}", l.id),
                x: l.x,
                y: l.y,
                theta: l.facing.unwrap_or(0.0),
                rgba: [0.5, 0.5, 0.55, 0.8],
                label: l.id.clone(),
                person: false,
            })
            .collect();
        v.json(Ch::Scene, t, &foxglove::scene(t, &furniture, 0.0))?;
        // Schemas, channels and furniture on disk before the first frame.
        v.flush_chunk()?;
        Ok(v)
    }

    /// Closes the open chunk and has it fsynced.
    pub(super) fn flush_chunk(&mut self) -> Result<(), LogError> {
        Ok(self.w.flush_chunk()?)
    }

    /// One message to the file and, when attached, the live view.
    fn emit(&mut self, ch: Ch, ns: u64, bytes: &[u8]) -> Result<(), LogError> {
        let id = self.ids[ch as usize];
        self.w.write(id, ns, bytes)?;
        if let Some(l) = &self.live {
            l.offer(ch, ns, bytes);
        }
        Ok(())
    }

    fn json(&mut self, ch: Ch, t: f64, v: &impl serde::Serialize) -> Result<(), LogError> {
        let bytes = serde_json::to_vec(v)?;
        self.emit(ch, ns(t)?, &bytes)
    }

    fn line(&mut self, t: f64, level: Level, name: &str, msg: &str) -> Result<(), LogError> {
        self.json(Ch::Log, t, &foxglove::log(t, level, name, msg))
    }

    /// A sensor message as received, plus its Foxglove view. `robot` is
    /// the robot's pose when the agent dead-reckons it (no tracker pose).
    pub(super) fn sensor(
        &mut self,
        m: &SensorMessage,
        robot: Option<(f64, f64, f64)>,
    ) -> Result<(), LogError> {
        let t = m.time();
        self.emit(Ch::of(m.topic()), ns(t)?, &m.to_json())?;
        match m {
            SensorMessage::Tracks(f) if f.t - self.last_scene >= SCENE_EVERY => {
                self.last_scene = f.t;
                let mut people: Vec<Marker> = f
                    .people
                    .iter()
                    .map(|p| Marker {
                        id: format!("person/{}", p.id),
                        x: p.x,
                        y: p.y,
                        theta: p.theta,
                        rgba: rgba(p.role),
                        label: format!("{} {}", p.role.as_str(), p.id),
                        person: true,
                    })
                    .collect();
                if let Some((x, y, theta)) = robot {
                    people.push(Marker {
                        id: format!("robot/{}", self.robot),
                        x,
                        y,
                        theta,
                        rgba: rgba(Role::Robot),
                        label: self.robot.clone(),
                        person: true,
                    });
                }
                // Entities outlive a scene a little so they do not flicker.
                self.json(
                    Ch::Scene,
                    t,
                    &foxglove::scene(t, &people, 1.5 * SCENE_EVERY),
                )
            }
            SensorMessage::Tracks(_) => Ok(()),
            SensorMessage::Speech(s) => {
                let who = format!("{} {}", s.role.as_str(), s.speaker);
                self.line(s.t_end, Level::Info, &who, &s.text)
            }
            SensorMessage::Session(e) => {
                let what = format!("session {} {:?}", e.session, e.event).to_lowercase();
                self.line(t, Level::Info, "tracker", &what)
            }
            SensorMessage::Truth(_) => Ok(()),
        }
    }

    /// A decision: its JSON on the decision channel and a readable line in the log panel.
    pub(super) fn decision(&mut self, d: &DecisionLog) -> Result<(), LogError> {
        self.json(Ch::Decision, d.t, &serde_json::to_value(d)?)?;
        let what = match (&d.text, &d.target) {
            (Some(t), _) => format!("say {t:?}"),
            (None, Some(f)) => {
                format!("move to {:?} {}", f.kind, f.target.as_deref().unwrap_or(""))
            }
            (None, None) => "no action".to_owned(),
        };
        let when = d
            .due
            .map(|due| format!(" in {:.1} s", due - d.t))
            .unwrap_or_default();
        let att = d
            .attention
            .as_ref()
            .map(|a| format!(" attention {a:.2?}"))
            .unwrap_or_default();
        let msg = format!(
            "{:?}: {what}{when} (class {}, p {:.2}){att}",
            d.trigger, d.class, d.probability
        );
        self.line(d.t, Level::Info, "decision", &msg)
    }

    /// A command sent to the robot: its JSON and a readable line.
    pub(super) fn command(&mut self, c: &RobotCommand) -> Result<(), LogError> {
        self.json(Ch::Command, c.t, &serde_json::to_value(c)?)?;
        let msg = match &c.body {
            CommandBody::Say { text } => format!("say {text:?}"),
            CommandBody::GoTo { x, y, replan, .. } => {
                format!(
                    "go to ({x:.2}, {y:.2}){}",
                    if *replan { " (re-plan)" } else { "" }
                )
            }
            CommandBody::Point {
                pointing,
                descriptive,
                utterance,
                ..
            } => {
                format!(
                    "point {pointing:?}{} {utterance:?}",
                    if *descriptive { " + term" } else { "" }
                )
            }
        };
        let name = format!("robot {}", self.robot);
        self.line(c.t, Level::Info, &name, &msg)
    }

    /// An action of the visit's record (written when the record is made).
    pub(super) fn action(&mut self, a: &Action) -> Result<(), LogError> {
        self.json(Ch::Action, a.t, &serde_json::to_value(a)?)
    }

    /// A warning line in the log panel (the agent carries on).
    pub(super) fn warn(&mut self, t: f64, msg: &str) -> Result<(), LogError> {
        self.line(t, Level::Warning, "agent", msg)
    }

    /// Writes the summary and footer, fsyncs the file and gives it its
    /// final name (the rename fsynced too).
    pub(super) fn finish(self) -> Result<PathBuf, LogError> {
        let part = part_path(&self.path);
        self.w.finish()?.sync().map_err(|source| LogError::Io {
            path: part.clone(),
            source,
        })?;
        durable::rename_durable(&part, &self.path)
            .map_err(|source| LogError::Io { path: part, source })?;
        Ok(self.path)
    }
}
