//! The staged rollout as a state machine with no I/O of its own: which
//! version is production, which is on trial on the canaries, and what the
//! fleet is told ([`Rollout`]). The learner feeds it canary health and
//! persists it as `<data_dir>/rollout.json`.
//!
//! A canary is healthy when its liveliness token is up, its status answers,
//! it reports the version on trial, and its error count has not grown
//! since it first reported that version. The version goes to everyone once
//! every canary has been healthy for a whole window; a canary still (or
//! again) unhealthy once a window has passed since the start fails the
//! rollout, and the canaries return to production.

use std::collections::BTreeMap;
use std::path::Path;

use hri_shared::durable;
use hri_shared::status::RobotStatus;
use hri_shared::wire::Rollout;
use serde::{Deserialize, Serialize};

/// Where a rollout is: everyone on production, or a version on trial on the canaries.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "stage", rename_all = "kebab-case")]
pub enum Stage {
    /// Every robot runs production.
    #[default]
    Stable,
    /// A version on trial on the canaries; everyone else keeps production.
    Canary {
        /// The version on trial.
        version: String,
        /// The robots trying it, each `store/robot`.
        canaries: Vec<String>,
        /// When the trial began, Unix seconds.
        started_at: f64,
        /// Since when every canary has been healthy together, Unix seconds; `None`
        /// while any is not.
        healthy_since: Option<f64>,
        /// Each canary's error count when it first reported the version.
        baseline_errors: BTreeMap<String, u64>,
    },
}

/// The learner's rollout, saved as `<data_dir>/rollout.json` and restored on start.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RolloutState {
    /// Sequence number of the last announcement; edges ignore one not above what they have seen.
    pub seq: u64,
    /// The highest version number ever put on trial or in production:
    /// an announcement that sends anyone below it is a rollback.
    #[serde(default)]
    pub newest: u64,
    /// The version every non-canary robot runs, `None` before the first promotion.
    pub production: Option<String>,
    /// Earlier production versions, the most recent last: what a rollback
    /// returns to.
    pub history: Vec<String>,
    /// Stable or on trial.
    pub stage: Stage,
}

/// One canary as seen by a check.
#[derive(Debug, Clone, PartialEq)]
pub struct Health {
    /// Its liveliness token is up.
    pub alive: bool,
    /// Its status answer, `None` when it did not answer.
    pub status: Option<RobotStatus>,
}

/// What a check or command changed.
#[derive(Debug, Clone, PartialEq)]
pub enum Change {
    /// The canaries run the version; everyone gets it.
    Completed {
        /// The version everyone now runs.
        version: String,
    },
    /// A canary was unhealthy (`reason`); the canaries go back to production.
    Failed {
        /// The version taken off trial.
        version: String,
        /// Which canary failed and how.
        reason: String,
    },
}

/// Why a rollout command or the state file failed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum RolloutError {
    /// Rollback with no earlier production version.
    #[error("nothing to roll back to: no earlier production version")]
    NothingToRollBack,
    /// `rollout.json` could not be read, parsed or written.
    #[error("reading or writing the rollout state {path}: {message}")]
    File {
        /// The state file.
        path: String,
        /// What failed.
        message: String,
    },
}

impl RolloutState {
    /// The saved state; a missing file is a fresh (stable, empty) state.
    pub fn load(path: &Path) -> Result<Self, RolloutError> {
        let err = |message: String| RolloutError::File {
            path: path.display().to_string(),
            message,
        };
        match std::fs::read(path) {
            Ok(b) => serde_json::from_slice(&b).map_err(|e| err(e.to_string())),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Self::default()),
            Err(e) => Err(err(e.to_string())),
        }
    }

    /// Writes the state atomically (a crash leaves the old file or the new).
    pub fn save(&self, path: &Path) -> Result<(), RolloutError> {
        let json = hri_shared::encode::json_pretty(self);
        durable::write_atomic(path, &json).map_err(|e| RolloutError::File {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }

    /// What the fleet is told: production for everyone, the trial version
    /// for the canaries.
    pub fn announcement(&self) -> Rollout {
        let (version, targets) = match &self.stage {
            Stage::Stable => (self.production.clone(), BTreeMap::new()),
            Stage::Canary {
                version, canaries, ..
            } => (
                Some(version.clone()),
                canaries
                    .iter()
                    .map(|c| (c.clone(), version.clone()))
                    .collect(),
            ),
        };
        let number = |v: &String| crate::registry::version_number(v).unwrap_or(u64::MAX);
        let rollback = targets
            .values()
            .chain(self.production.iter())
            .any(|v| number(v) < self.newest);
        Rollout {
            seq: self.seq,
            version,
            targets,
            default: self.production.clone(),
            rollback,
        }
    }

    /// Notes `version` as announced.
    fn saw(&mut self, version: &str) {
        if let Some(n) = crate::registry::version_number(version) {
            self.newest = self.newest.max(n);
        }
    }

    /// Raises `seq` to at least `floor` (the clock's microseconds when
    /// announcing), so a state restored from a backup never announces a
    /// seq that edges have already seen.
    pub fn raise_seq(&mut self, floor: u64) {
        self.seq = self.seq.max(floor);
    }

    /// Puts `version` on trial on `canaries`, or straight to everyone when
    /// there are none. A trial in progress is replaced.
    pub fn start(&mut self, version: &str, canaries: &[String], now: f64) {
        self.saw(version);
        if canaries.is_empty() {
            self.make_production(version);
            return;
        }
        self.seq += 1;
        self.stage = Stage::Canary {
            version: version.to_owned(),
            canaries: canaries.to_vec(),
            started_at: now,
            healthy_since: None,
            baseline_errors: BTreeMap::new(),
        };
    }

    fn make_production(&mut self, version: &str) {
        if let Some(p) = self.production.take().filter(|p| p != version) {
            self.history.push(p);
        }
        self.production = Some(version.to_owned());
        self.stage = Stage::Stable;
        self.seq += 1;
    }

    /// Judges the canaries (`health` by `store/robot`; a missing entry is
    /// unhealthy).
    pub fn check(
        &mut self,
        health: &BTreeMap<String, Health>,
        now: f64,
        window: f64,
    ) -> Option<Change> {
        let Stage::Canary {
            version,
            canaries,
            started_at,
            healthy_since,
            baseline_errors,
        } = &mut self.stage
        else {
            return None;
        };
        let mut sick = Vec::new();
        for c in canaries.iter() {
            let h = health.get(c);
            let why = match h {
                None | Some(Health { alive: false, .. }) => Some("not alive".to_owned()),
                Some(Health { status: None, .. }) => Some("no status".to_owned()),
                Some(Health {
                    status: Some(st), ..
                }) if st.model_version.as_deref() != Some(version.as_str()) => Some(format!(
                    "runs {}",
                    st.model_version.as_deref().unwrap_or("no model")
                )),
                Some(Health {
                    status: Some(st), ..
                }) => {
                    let base = *baseline_errors.entry(c.clone()).or_insert(st.errors);
                    (st.errors > base).then(|| format!("{} new error(s)", st.errors - base))
                }
            };
            if let Some(why) = why {
                sick.push(format!("{c}: {why}"));
            }
        }
        if sick.is_empty() {
            let since = *healthy_since.get_or_insert(now);
            if now - since >= window {
                let version = version.clone();
                self.make_production(&version);
                return Some(Change::Completed { version });
            }
            return None;
        }
        *healthy_since = None;
        if now - *started_at < window {
            return None;
        }
        let (version, reason) = (version.clone(), sick.join("; "));
        self.stage = Stage::Stable;
        self.seq += 1;
        Some(Change::Failed { version, reason })
    }

    /// Ends a trial (the canaries return to production) or, with none in
    /// progress, makes the previous production version current again.
    /// Returns the version everyone now runs.
    pub fn rollback(&mut self) -> Result<Option<String>, RolloutError> {
        if matches!(self.stage, Stage::Canary { .. }) {
            self.stage = Stage::Stable;
        } else {
            let prev = self.history.pop().ok_or(RolloutError::NothingToRollBack)?;
            self.production = Some(prev);
        }
        self.seq += 1;
        Ok(self.production.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn healthy(version: &str, errors: u64) -> Health {
        Health {
            alive: true,
            status: Some(RobotStatus {
                model_version: Some(version.into()),
                errors,
                ..RobotStatus::default()
            }),
        }
    }

    #[test]
    fn canary_then_everyone_then_rollback() {
        let mut st = RolloutState::default();
        st.start("v1", &[], 0.0);
        assert_eq!(st.announcement().default.as_deref(), Some("v1"));
        let c = vec!["s/r1".to_owned()];
        st.start("v2", &c, 10.0);
        let a = st.announcement();
        assert_eq!(
            (a.desired("s", "r1"), a.desired("s", "r2")),
            (Some("v2"), Some("v1"))
        );
        let mut h = BTreeMap::from([("s/r1".to_owned(), healthy("v1", 0))]);
        assert_eq!(st.check(&h, 11.0, 5.0), None, "still fetching");
        h.insert("s/r1".into(), healthy("v2", 0));
        assert_eq!(st.check(&h, 12.0, 5.0), None);
        assert_eq!(st.check(&h, 16.0, 5.0), None, "window not over");
        assert_eq!(
            st.check(&h, 17.0, 5.0),
            Some(Change::Completed {
                version: "v2".into()
            })
        );
        assert_eq!(st.announcement().desired("s", "r2"), Some("v2"));
        assert!(st.announcement().targets.is_empty());
        assert!(!st.announcement().rollback);
        assert_eq!(st.rollback(), Ok(Some("v1".into())));
        assert!(st.announcement().rollback, "v1 < v2: edges may go back");
        assert_eq!(st.rollback(), Err(RolloutError::NothingToRollBack));
        let seq = st.seq;
        st.raise_seq(seq - 1);
        assert_eq!(st.seq, seq, "never lowered");
        st.raise_seq(1 << 50);
        assert_eq!(st.seq, 1 << 50);
    }

    #[test]
    fn sick_canaries_fail_after_the_window() {
        let mut st = RolloutState::default();
        st.start("v1", &[], 0.0);
        let c = vec!["s/r1".to_owned()];
        st.start("v2", &c, 0.0);
        let seq = st.seq;
        let mut h = BTreeMap::from([("s/r1".to_owned(), healthy("v2", 3))]);
        assert_eq!(st.check(&h, 1.0, 5.0), None);
        h.insert("s/r1".into(), healthy("v2", 4));
        assert_eq!(st.check(&h, 2.0, 5.0), None, "inside the first window");
        let Some(Change::Failed { reason, .. }) = st.check(&h, 5.0, 5.0) else {
            panic!("should fail");
        };
        assert!(reason.contains("1 new error"), "{reason}");
        assert!(st.seq > seq);
        assert!(st.announcement().rollback, "the canary returns to v1");
        assert_eq!(st.announcement().desired("s", "r1"), Some("v1"));
        st.start("v3", &c, 10.0);
        assert!(st.check(&BTreeMap::new(), 15.0, 5.0).is_some());
        assert_eq!(st.production.as_deref(), Some("v1"));
    }
}
