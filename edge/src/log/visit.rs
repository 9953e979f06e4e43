//! The agent's MCAP of one visit: the sensor input as it arrived (the
//! spec's channels, so the file replays like any sensor log), every
//! decision with its history, probabilities and attention, every command,
//! the abstracted record actions, and Foxglove views of all of it (people
//! and robot as a scene, speech and decisions as log lines). The same
//! messages go to the live Foxglove view when one is attached
//! ([`super::live`]).
//!
//! Crash safety: the file is written as `<name>.mcap.part` in short,
//! fsynced chunks ([`ChunkPolicy`]) and renamed to `<name>.mcap` only when
//! closed (summary and footer written). So a `.part` file is a visit whose
//! writer never finished: the agent's restart rebuilds it from its
//! complete chunks (`super::recover`).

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
use crate::brain::DecisionLog;
use hri_shared::durable;
use hri_shared::sensor::{ChunkPolicy, JsonMcapWriter, SyncedFile};

/// Suffix of a visit log being written (or cut short by a crash).
pub const PART_SUFFIX: &str = ".part";

/// The name a log has while it is written: `path` + [`PART_SUFFIX`].
pub fn part_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(PART_SUFFIX);
    PathBuf::from(s)
}

/// A visit's MCAP, open. Dropping it closes it like [`VisitLog::close`]
/// (errors are logged), so a caller that forgets leaves a finished file.
pub struct VisitLog {
    /// `None` once closed.
    w: Option<JsonMcapWriter<SyncedFile>>,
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

impl VisitLog {
    /// Starts the log of `path` (as its `.part`) and draws the store's
    /// furniture at `t`; chunks as [`ChunkPolicy::SHORT`].
    pub fn create(path: &Path, store: &StoreLayout, robot: &str, t: f64) -> Result<Self, LogError> {
        Self::create_with(path, store, robot, t, ChunkPolicy::SHORT)
    }

    /// As [`Self::create`] with its own chunking: [`ChunkPolicy::SHORT`] bounds what a crash loses,
    /// a longer one costs fewer fsyncs.
    pub fn create_with(
        path: &Path,
        store: &StoreLayout,
        robot: &str,
        t: f64,
        policy: ChunkPolicy,
    ) -> Result<Self, LogError> {
        Self::create_live(path, store, robot, t, policy, None)
    }

    /// As [`Self::create_with`], every message also offered to `live`.
    pub fn create_live(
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
            w: Some(w),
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

    fn writer(&mut self) -> Result<&mut JsonMcapWriter<SyncedFile>, LogError> {
        self.w.as_mut().ok_or_else(|| LogError::Io {
            path: self.path.clone(),
            source: std::io::Error::other("the log is closed"),
        })
    }

    /// Closes the open chunk and fsyncs it: everything logged so far
    /// survives a crash from here on.
    pub fn flush_chunk(&mut self) -> Result<(), LogError> {
        Ok(self.writer()?.flush_chunk()?)
    }

    /// The final path (the file is at its `.part` until [`Self::close`]).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// One message to the file and, when attached, the live view.
    fn emit(&mut self, ch: Ch, ns: u64, bytes: &[u8]) -> Result<(), LogError> {
        let id = self.ids[ch as usize];
        self.writer()?.write(id, ns, bytes)?;
        if let Some(l) = &self.live {
            l.offer(ch, ns, bytes);
        }
        Ok(())
    }

    fn json(&mut self, ch: Ch, t: f64, v: &serde_json::Value) -> Result<(), LogError> {
        let bytes = serde_json::to_vec(v)?;
        self.emit(ch, ns(t)?, &bytes)
    }

    fn line(&mut self, t: f64, level: Level, name: &str, msg: &str) -> Result<(), LogError> {
        self.json(Ch::Log, t, &foxglove::log(t, level, name, msg))
    }

    /// A sensor message as received, plus its Foxglove view. `robot` is
    /// the robot's pose when the agent dead-reckons it (no tracker pose).
    pub fn sensor(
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
    pub fn decision(&mut self, d: &DecisionLog) -> Result<(), LogError> {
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
    pub fn command(&mut self, c: &RobotCommand) -> Result<(), LogError> {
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
    pub fn action(&mut self, a: &Action) -> Result<(), LogError> {
        self.json(Ch::Action, a.t, &serde_json::to_value(a)?)
    }

    /// A warning line in the log panel (the agent carries on).
    pub fn warn(&mut self, t: f64, msg: &str) -> Result<(), LogError> {
        self.line(t, Level::Warning, "agent", msg)
    }

    /// Writes the summary and footer, fsyncs the file and gives it its
    /// final name (the rename fsynced too). Returns the final path.
    pub fn close(mut self) -> Result<PathBuf, LogError> {
        self.finish()?;
        Ok(self.path.clone())
    }

    fn finish(&mut self) -> Result<(), LogError> {
        let Some(w) = self.w.take() else {
            return Ok(());
        };
        let part = part_path(&self.path);
        w.finish()?.sync().map_err(|source| LogError::Io {
            path: part.clone(),
            source,
        })?;
        durable::rename_durable(&part, &self.path)
            .map_err(|source| LogError::Io { path: part, source })
    }
}

impl std::fmt::Debug for VisitLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VisitLog")
            .field("path", &self.path)
            .field("open", &self.w.is_some())
            .finish()
    }
}

impl Drop for VisitLog {
    fn drop(&mut self) {
        if let Err(e) = self.finish() {
            tracing::warn!("visit log {}: {e}", self.path.display());
        }
    }
}
