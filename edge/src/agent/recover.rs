//! The agent's restart after a crash: visit logs it never finished.
//!
//! A visit log is `<name>.mcap.part` until the visit's record is queued in
//! the outbox and the log closed (`log::visit`). At start the agent looks
//! for `.part` files in its log folder:
//! - a `.part` that is a complete MCAP was closed but not yet renamed (the
//!   crash fell between the two): its record is queued; it is renamed;
//! - any other `.part` is a visit cut short. It is rebuilt from its
//!   complete chunks into `<name>.mcap` and the visit is **dropped**: it
//!   gets no record, because the abstraction of a visit without its end
//!   would tell the learner the customer left at the crash. The drop is
//!   counted (`AgentStats::visits_dropped`), logged, and written into the
//!   rebuilt file's `hri.recovery` metadata (`visit = dropped`), so it is
//!   never silent and anyone can still abstract the kept part by hand.
//!
//! Every step is idempotent: a crash during recovery leaves the `.part`
//! (or a rebuilt `.mcap` beside it), and the next start does it again.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use hri_shared::durable;

use super::Agent;
use crate::log::{self, PART_SUFFIX, Recovered};

/// What the restart did with one unfinished visit log.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LogOutcome {
    /// Complete; only the rename was missing.
    Renamed,
    /// Rebuilt from its complete chunks; the visit is dropped.
    Dropped(Recovered),
    /// Could not be rebuilt (left as it is, for a person).
    Failed(String),
}

/// One unfinished visit log found at start and what became of it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogRecovery {
    /// The `.part` file found.
    pub part: PathBuf,
    /// The finished log's path.
    pub log: PathBuf,
    /// Renamed, rebuilt or left.
    pub outcome: LogOutcome,
}

impl LogRecovery {
    /// One line for the console.
    pub fn describe(&self) -> String {
        match &self.outcome {
            LogOutcome::Renamed => format!(
                "visit log {}: finished before the stop, renamed",
                self.log.display()
            ),
            LogOutcome::Dropped(r) => format!(
                "visit log {} was cut short and rebuilt: {}; visit dropped (no record)",
                self.log.display(),
                r.describe()
            ),
            LogOutcome::Failed(e) => {
                format!("visit log {} not recovered: {e}", self.part.display())
            }
        }
    }
}

/// The rule written into a dropped visit's rebuilt log.
pub const DROP_RULE: &str = "the agent stopped before the visit ended; a visit without its end gets no record (docs/sensor-log.md, Surviving a crash)";

/// Finds and repairs every unfinished log in `dir` (see the module doc).
pub fn recover_dir(dir: &Path) -> std::io::Result<Vec<LogRecovery>> {
    let mut parts = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        if durable::is_tmp(&path) {
            // A rebuilt file whose write never returned.
            std::fs::remove_file(&path)?;
        } else if path
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| n.ends_with(PART_SUFFIX))
        {
            parts.push(path);
        }
    }
    parts.sort();
    Ok(parts.into_iter().map(|p| recover_one(&p)).collect())
}

fn recover_one(part: &Path) -> LogRecovery {
    let name = part.to_string_lossy();
    let log = PathBuf::from(name.strip_suffix(PART_SUFFIX).unwrap_or(&name).to_owned());
    let outcome = match repair(part, &log) {
        Ok(o) => o,
        Err(e) => LogOutcome::Failed(e),
    };
    LogRecovery {
        part: part.to_owned(),
        log,
        outcome,
    }
}

fn repair(part: &Path, log: &Path) -> Result<LogOutcome, String> {
    let bytes = std::fs::read(part).map_err(|e| format!("{}: {e}", part.display()))?;
    if log::is_complete(&bytes) {
        durable::rename_durable(part, log).map_err(|e| format!("{}: {e}", part.display()))?;
        return Ok(LogOutcome::Renamed);
    }
    let note = BTreeMap::from([
        ("visit".to_owned(), "dropped".to_owned()),
        ("rule".to_owned(), DROP_RULE.to_owned()),
    ]);
    let rec = log::recover_file(part, log, &note).map_err(|e| e.to_string())?;
    // The rebuilt file is durable; only now may the original go.
    std::fs::remove_file(part).map_err(|e| format!("{}: {e}", part.display()))?;
    if let Some(dir) = part.parent() {
        durable::sync_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    Ok(LogOutcome::Dropped(rec))
}

impl Agent {
    /// Repairs the visit logs a crash left unfinished (nothing without a
    /// log folder); counts and logs the dropped visits.
    pub fn recover_logs(&mut self) -> Vec<LogRecovery> {
        let Some(dir) = self.setup.log_dir.clone() else {
            return Vec::new();
        };
        let found = match recover_dir(&dir) {
            Ok(f) => f,
            Err(e) => {
                self.stats.log_errors += 1;
                tracing::error!("visit logs {}: {e}", dir.display());
                return Vec::new();
            }
        };
        for r in &found {
            match r.outcome {
                LogOutcome::Renamed => tracing::info!("{}", r.describe()),
                LogOutcome::Dropped(_) => {
                    self.stats.visits_dropped += 1;
                    tracing::warn!("{}", r.describe());
                }
                LogOutcome::Failed(_) => {
                    self.stats.log_errors += 1;
                    tracing::error!("{}", r.describe());
                }
            }
        }
        found
    }
}
