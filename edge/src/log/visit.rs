//! The agent's MCAP of one visit, as the agent holds it: each call queues
//! the message for the log's own writer thread ([`super::visit_writer`]),
//! which serializes, compresses and writes it, so a decision never waits
//! for JSON, zstd or the disk.
//!
//! Nothing is dropped: the queue holds [`LOG_QUEUE`] messages, and a
//! message that finds it full waits for room (counted in
//! [`VisitLog::waits`] and `hri_edge_log_queue_waits_total`), so the visit
//! log still holds every frame, decision and command. A write the writer
//! failed is reported by the next call (the agent then logs no more of the
//! visit, as before the writer had a thread).
//!
//! Crash safety: the file is written as `<name>.mcap.part` in short,
//! fsynced chunks ([`ChunkPolicy`]) and renamed to `<name>.mcap` only when
//! closed (summary and footer written). So a `.part` file is a visit whose
//! writer never finished: the agent's restart rebuilds it from its
//! complete chunks (`super::recover`). A kill loses the open chunk and
//! what was still queued (the writer keeps up with a 20 Hz tracker, so
//! that is the last few milliseconds).

use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use hri_shared::command::RobotCommand;
use hri_shared::config::StoreLayout;
use hri_shared::record::Action;
use hri_shared::sensor::{ChunkPolicy, SensorMessage};

use super::LogError;
use super::live::LiveFeed;
use super::visit_writer::Writer;
use crate::brain::DecisionLog;

pub use super::visit_writer::SCENE_EVERY;

/// Suffix of a visit log being written (or cut short by a crash).
pub const PART_SUFFIX: &str = ".part";

/// Messages queued between the agent and a visit log's writer, at most:
/// at 20 Hz and a few messages a frame, tens of seconds of a stalled disk.
pub const LOG_QUEUE: usize = 1024;

/// The name a log has while it is written: `path` + [`PART_SUFFIX`].
pub fn part_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(PART_SUFFIX);
    PathBuf::from(s)
}

/// What the agent hands the writer thread.
enum Op {
    Sensor(SensorMessage, Option<(f64, f64, f64)>),
    Decision(Box<DecisionLog>),
    Command(Box<RobotCommand>),
    Action(Box<Action>),
    Warn(f64, String),
    /// Everything before it written (and its chunk closed and fsynced
    /// when `flush`), then `done` is answered.
    Barrier {
        flush: bool,
        done: SyncSender<()>,
    },
}

/// The first error of the writer, for the agent's next call.
type Failed = Arc<Mutex<Option<LogError>>>;

/// A visit's MCAP, open. Dropping it closes it like [`VisitLog::close`]
/// (errors are logged), so a caller that forgets leaves a finished file.
pub struct VisitLog {
    /// `None` once closing.
    tx: Option<SyncSender<Op>>,
    closing: Option<ClosingLog>,
    waits: u64,
}

/// A visit log whose writer is finishing it (the queue, then summary,
/// footer, fsync and rename) on its own thread: see
/// [`VisitLog::close_in_background`].
pub struct ClosingLog {
    thread: Option<JoinHandle<Result<PathBuf, LogError>>>,
    failed: Failed,
    path: PathBuf,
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
    /// The file is created here (an error is known at once); its writer
    /// then runs on a thread of its own.
    pub fn create_live(
        path: &Path,
        store: &StoreLayout,
        robot: &str,
        t: f64,
        policy: ChunkPolicy,
        live: Option<LiveFeed>,
    ) -> Result<Self, LogError> {
        let writer = Writer::create(path, store, robot, t, policy, live)?;
        let (tx, rx) = sync_channel(LOG_QUEUE);
        let failed = Failed::default();
        let report = Arc::clone(&failed);
        let thread = std::thread::Builder::new()
            .name("visit-log".into())
            .spawn(move || write_all(writer, rx, &report))
            .map_err(|source| LogError::Io {
                path: path.to_owned(),
                source,
            })?;
        Ok(Self {
            tx: Some(tx),
            closing: Some(ClosingLog {
                thread: Some(thread),
                failed,
                path: path.to_owned(),
            }),
            waits: 0,
        })
    }

    /// The final path (the file is at its `.part` until [`Self::close`]).
    pub fn path(&self) -> &Path {
        self.closing.as_ref().map_or(Path::new(""), |c| &c.path)
    }

    /// Messages that found the queue full and waited for room.
    pub fn waits(&self) -> u64 {
        self.waits
    }

    fn send(&mut self, op: Op) -> Result<(), LogError> {
        if let Some(e) = self.closing.as_ref().and_then(ClosingLog::take_failure) {
            return Err(e);
        }
        let Some(tx) = &self.tx else {
            return Err(self.gone());
        };
        let sent = match tx.try_send(op) {
            Ok(()) => Ok(()),
            Err(TrySendError::Full(op)) => {
                self.waits += 1;
                metrics::counter!(crate::metrics::LOG_QUEUE_WAITS).increment(1);
                tx.send(op).map_err(drop)
            }
            Err(TrySendError::Disconnected(_)) => Err(()),
        };
        sent.map_err(|()| self.gone())
    }

    /// The writer thread is gone (it panicked): its error if it left one.
    fn gone(&self) -> LogError {
        self.closing
            .as_ref()
            .and_then(ClosingLog::take_failure)
            .unwrap_or_else(|| LogError::Io {
                path: self.path().to_owned(),
                source: std::io::Error::other("the visit log's writer stopped"),
            })
    }

    fn barrier(&mut self, flush: bool) -> Result<(), LogError> {
        let (done, wait) = sync_channel(1);
        self.send(Op::Barrier { flush, done })?;
        wait.recv().map_err(|_| self.gone())?;
        match self.closing.as_ref().and_then(ClosingLog::take_failure) {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Waits until the writer has written every message queued so far, its
    /// chunk closed and fsynced: everything logged so far survives a crash
    /// from here on.
    pub fn flush_chunk(&mut self) -> Result<(), LogError> {
        self.barrier(true)
    }

    /// Waits until the writer has taken every message queued so far into
    /// the file (its open chunk stays open): what a kill would leave from
    /// here on is the file as it is.
    pub fn written(&mut self) -> Result<(), LogError> {
        self.barrier(false)
    }

    /// A sensor message as received, plus its Foxglove view. `robot` is
    /// the robot's pose when the agent dead-reckons it (no tracker pose).
    pub fn sensor(
        &mut self,
        m: SensorMessage,
        robot: Option<(f64, f64, f64)>,
    ) -> Result<(), LogError> {
        self.send(Op::Sensor(m, robot))
    }

    /// A decision: its JSON on the decision channel and a readable line in the log panel.
    pub fn decision(&mut self, d: &DecisionLog) -> Result<(), LogError> {
        self.send(Op::Decision(Box::new(d.clone())))
    }

    /// A command sent to the robot: its JSON and a readable line.
    pub fn command(&mut self, c: &RobotCommand) -> Result<(), LogError> {
        self.send(Op::Command(Box::new(c.clone())))
    }

    /// An action of the visit's record (written when the record is made).
    pub fn action(&mut self, a: &Action) -> Result<(), LogError> {
        self.send(Op::Action(Box::new(a.clone())))
    }

    /// A warning line in the log panel (the agent carries on).
    pub fn warn(&mut self, t: f64, msg: &str) -> Result<(), LogError> {
        self.send(Op::Warn(t, msg.to_owned()))
    }

    /// Writes what is queued, then the summary and footer, fsyncs the file
    /// and gives it its final name (the rename fsynced too). Returns the
    /// final path, or the first error the writer met.
    pub fn close(self) -> Result<PathBuf, LogError> {
        self.close_in_background().wait()
    }

    /// As [`Self::close`] without waiting: the writer finishes on its own
    /// thread; [`ClosingLog::wait`] returns what `close` would.
    pub fn close_in_background(mut self) -> ClosingLog {
        self.tx = None;
        self.closing.take().unwrap_or(ClosingLog {
            thread: None,
            failed: Failed::default(),
            path: PathBuf::new(),
        })
    }
}

impl ClosingLog {
    fn take_failure(&self) -> Option<LogError> {
        self.failed.lock().unwrap_or_else(|p| p.into_inner()).take()
    }

    /// The final path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether [`Self::wait`] would return at once.
    pub fn is_finished(&self) -> bool {
        self.thread.as_ref().is_none_or(JoinHandle::is_finished)
    }

    /// Waits for the writer: the final path, or the first error it met.
    pub fn wait(mut self) -> Result<PathBuf, LogError> {
        self.join()
    }

    fn join(&mut self) -> Result<PathBuf, LogError> {
        let Some(thread) = self.thread.take() else {
            return Ok(self.path.clone());
        };
        let finished = thread.join().unwrap_or_else(|_| {
            Err(LogError::Io {
                path: self.path.clone(),
                source: std::io::Error::other("the visit log's writer panicked"),
            })
        });
        match self.take_failure() {
            Some(e) => Err(e),
            None => finished,
        }
    }
}

impl std::fmt::Debug for VisitLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VisitLog")
            .field("path", &self.path())
            .field("open", &self.tx.is_some())
            .finish()
    }
}

impl std::fmt::Debug for ClosingLog {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClosingLog")
            .field("path", &self.path)
            .field("finished", &self.is_finished())
            .finish()
    }
}

impl Drop for VisitLog {
    fn drop(&mut self) {
        self.tx = None;
        if let Some(mut c) = self.closing.take()
            && let Err(e) = c.join()
        {
            tracing::warn!("visit log {}: {e}", c.path.display());
        }
    }
}

impl Drop for ClosingLog {
    /// Waits for the writer, so a finished process leaves finished files.
    fn drop(&mut self) {
        if let Err(e) = self.join() {
            tracing::warn!("visit log {}: {e}", self.path.display());
        }
    }
}

/// The writer thread: every queued message in order until the agent's end
/// closes, then the file finished. After a failed write it writes no more
/// (the error waits in `failed` for the agent) but still answers barriers
/// and finishes the file.
fn write_all(
    mut w: Writer,
    rx: Receiver<Op>,
    failed: &Mutex<Option<LogError>>,
) -> Result<PathBuf, LogError> {
    let mut ok = true;
    for op in rx {
        let wrote = match op {
            Op::Barrier { flush, done } => {
                if ok
                    && flush
                    && let Err(e) = w.flush_chunk()
                {
                    ok = false;
                    *failed.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
                }
                let _ = done.send(());
                continue;
            }
            _ if !ok => continue,
            Op::Sensor(m, robot) => w.sensor(&m, robot),
            Op::Decision(d) => w.decision(&d),
            Op::Command(c) => w.command(&c),
            Op::Action(a) => w.action(&a),
            Op::Warn(t, msg) => w.warn(t, &msg),
        };
        if let Err(e) = wrote {
            ok = false;
            *failed.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
        }
    }
    w.finish()
}
