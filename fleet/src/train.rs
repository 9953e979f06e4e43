//! One training run: gather the training sessions of every store, hold
//! some out (seeded), fit a candidate, evaluate it and the production
//! bundle on the same held-out sessions, and let the gate decide.
//!
//! The gate's metric is the agreement of `predict::evaluate` (same target
//! formation and overlapping words, or both doing nothing): the learner
//! never reads `truth` (a fleet has none), so it can only ask whether a
//! model does what the human clerk did. Exact-action accuracy would not do:
//! it scores each model against its own action space, so a model with
//! fewer classes looks better.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::Instant;

use hri_policies::predict::{self, FitConfig, PredictorKind, Runtime, compare};
use hri_policies::text::Dim;
use hri_shared::config::FleetConfig;
use hri_shared::durable;
use hri_shared::record::{Session, Source};
use serde::{Deserialize, Serialize};

use crate::registry::Registry;
use crate::schedule::{Trigger, parse_time_of_day};
use crate::store::{SessionFilter, SessionStore};

/// What the learner trains and how it judges; from `fleet.toml`, with the
/// fit settings open so tests can shrink them.
#[derive(Debug, Clone)]
pub struct LearnConfig {
    pub fit: FitConfig,
    pub every_sessions: usize,
    /// Minutes after midnight UTC.
    pub at: Vec<u32>,
    pub include_robot_sessions: bool,
    /// Train on the most recent this many sessions (0: all).
    pub window: usize,
    pub holdout: f64,
    pub seed: u64,
    pub max_drop: f64,
    /// `store/robot` of the canaries.
    pub canary: Vec<String>,
    pub window_secs: f64,
    /// How often canaries are checked during a staged rollout.
    pub check_every: std::time::Duration,
}

impl Default for LearnConfig {
    /// Never trains on its own (no count, no times): for ingest-only use.
    fn default() -> Self {
        Self {
            fit: FitConfig::new(PredictorKind::Nb1),
            every_sessions: 0,
            at: Vec::new(),
            include_robot_sessions: false,
            window: 0,
            holdout: 0.2,
            seed: 0,
            max_drop: 0.0,
            canary: Vec::new(),
            window_secs: 300.0,
            check_every: std::time::Duration::from_secs(5),
        }
    }
}

impl From<&FleetConfig> for LearnConfig {
    /// `FleetConfig::load` has checked the predictor and times already.
    fn from(c: &FleetConfig) -> Self {
        let kind = PredictorKind::parse(&c.train.predictor).unwrap_or(PredictorKind::Dnn3Am);
        let mut fit = FitConfig::new(kind);
        fit.seed = c.train.seed;
        fit.customer_text.dim = Dim::Fixed(c.train.lsa_dim);
        fit.clerk_text.dim = Dim::Fixed(c.train.lsa_dim);
        fit.train.max_epochs = c.train.max_epochs;
        Self {
            fit,
            every_sessions: c.train.every_sessions,
            at: c
                .train
                .at
                .iter()
                .filter_map(|t| parse_time_of_day(t))
                .collect(),
            include_robot_sessions: c.train.include_robot_sessions,
            window: c.train.window_sessions,
            holdout: c.train.holdout,
            seed: c.train.seed,
            max_drop: c.gate.max_drop,
            canary: c.rollout.canary.clone(),
            window_secs: c.rollout.window_secs as f64,
            check_every: std::time::Duration::from_secs(5),
        }
    }
}

/// Held-out accuracy of one model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Score {
    pub version: Option<String>,
    /// Decision points of the held-out sessions.
    pub points: usize,
    /// Points where the model agrees with what the clerk did.
    pub exact: usize,
    /// exact / points (0 with no points).
    pub accuracy: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunData {
    pub sessions: usize,
    pub train_sessions: usize,
    pub held_out: usize,
    pub stores: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunParams {
    pub predictor: String,
    pub holdout: f64,
    pub seed: u64,
    pub max_drop: f64,
    pub include_robot_sessions: bool,
    /// Most recent sessions trained on (0: all); absent in older records.
    #[serde(default)]
    pub window: usize,
    pub fit: FitConfig,
}

/// The file `<data_dir>/runs/<id>.json`: everything needed to see why a
/// model was or was not promoted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    pub id: String,
    pub trigger: Trigger,
    pub started_at: f64,
    pub duration_secs: f64,
    pub data: RunData,
    pub parameters: RunParams,
    pub candidate: Option<Score>,
    pub production: Option<Score>,
    pub promoted: bool,
    /// The registry version of the promoted candidate.
    pub version: Option<String>,
    pub reason: String,
}

#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    #[error("session store: {0}")]
    Store(#[from] crate::store::StoreError),
    #[error("reading {path}: {message}")]
    Read { path: PathBuf, message: String },
    #[error("model: {0}")]
    Predict(#[from] predict::PredictError),
    #[error(transparent)]
    Registry(#[from] crate::registry::RegistryError),
    #[error("writing the run record {path}: {source}")]
    Record {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// The training sessions, ordered by session id so the seeded split does
/// not depend on ingest order. `window` > 0 keeps only the most recent
/// that many (by start time): the shops' behaviour drifts, and a run's
/// memory grows with its data.
pub fn training_sessions(
    store: &SessionStore,
    include_robot: bool,
    window: usize,
) -> Result<Vec<Session>, TrainError> {
    let mut entries = store.list(&SessionFilter::default())?;
    entries.retain(|e| include_robot || e.source == Source::HumanHuman);
    if window > 0 && entries.len() > window {
        entries.sort_by(|a, b| {
            b.started
                .total_cmp(&a.started)
                .then_with(|| a.session.cmp(&b.session))
        });
        entries.truncate(window);
    }
    entries.sort_by(|a, b| a.session.cmp(&b.session));
    entries
        .iter()
        .map(|e| {
            store.read(e).map_err(|err| TrainError::Read {
                path: e.path.clone(),
                message: err.to_string(),
            })
        })
        .collect()
}

fn score(version: Option<String>, rt: &Runtime, held: &[Session]) -> Result<Score, TrainError> {
    let ev = predict::evaluate(rt, held)?;
    let exact = ev.iter().filter(|e| e.agrees).count();
    let points = ev.len();
    let accuracy = if points == 0 {
        0.0
    } else {
        exact as f64 / points as f64
    };
    Ok(Score {
        version,
        points,
        exact,
        accuracy,
    })
}

/// The gate: promote when there is no production model, or the candidate
/// is at least production minus `max_drop`. A candidate judged on no
/// decision points is never promoted.
pub fn gate(candidate: &Score, production: Option<&Score>, max_drop: f64) -> (bool, String) {
    if candidate.points == 0 {
        return (false, "no held-out decision points to judge on".into());
    }
    match production {
        None => (true, "no production model yet".into()),
        Some(p) if candidate.accuracy >= p.accuracy - max_drop => (
            true,
            format!(
                "candidate {:.4} >= production {:.4} - {max_drop}",
                candidate.accuracy, p.accuracy
            ),
        ),
        Some(p) => (
            false,
            format!(
                "candidate {:.4} < production {:.4} - {max_drop}",
                candidate.accuracy, p.accuracy
            ),
        ),
    }
}

/// Runs one training run on a blocking thread's time; a promoted
/// candidate is in the registry when this returns, and the run record is
/// on disk either way.
pub fn run(
    store: &SessionStore,
    registry: &Registry,
    cfg: &LearnConfig,
    production: Option<&str>,
    id: &str,
    trigger: Trigger,
    now: f64,
) -> Result<RunRecord, TrainError> {
    let t0 = Instant::now();
    let sessions = training_sessions(store, cfg.include_robot_sessions, cfg.window)?;
    let stores: BTreeSet<String> = sessions.iter().map(|s| s.header.store.clone()).collect();
    let (train_idx, held_idx) = if sessions.len() < 2 {
        ((0..sessions.len()).collect(), Vec::new())
    } else {
        compare::split(sessions.len(), cfg.holdout, cfg.seed)
    };
    let train: Vec<Session> = train_idx.iter().map(|&i| sessions[i].clone()).collect();
    let held: Vec<Session> = held_idx.iter().map(|&i| sessions[i].clone()).collect();
    let version = registry.next_version()?;
    let mut fit_cfg = cfg.fit.clone();
    fit_cfg.version = version.clone();
    let mut rec = RunRecord {
        id: id.to_owned(),
        trigger,
        started_at: now,
        duration_secs: 0.0,
        data: RunData {
            sessions: sessions.len(),
            train_sessions: train.len(),
            held_out: held.len(),
            stores: stores.into_iter().collect(),
        },
        parameters: RunParams {
            predictor: fit_cfg.predictor.as_str().to_owned(),
            holdout: cfg.holdout,
            seed: cfg.seed,
            max_drop: cfg.max_drop,
            include_robot_sessions: cfg.include_robot_sessions,
            window: cfg.window,
            fit: fit_cfg.clone(),
        },
        candidate: None,
        production: None,
        promoted: false,
        version: None,
        reason: String::new(),
    };
    let outcome = fit_and_judge(&train, &held, &fit_cfg, registry, production, cfg.max_drop);
    match outcome {
        Ok((cand, prod, promoted, reason, bytes)) => {
            if promoted {
                registry.put(&version, &bytes)?;
                rec.version = Some(version);
            }
            rec.candidate = Some(cand);
            rec.production = prod;
            rec.promoted = promoted;
            rec.reason = reason;
        }
        Err(e) => rec.reason = format!("training failed: {e}"),
    }
    rec.duration_secs = t0.elapsed().as_secs_f64();
    write_record(registry.data_dir(), &rec)?;
    Ok(rec)
}

type Judged = (Score, Option<Score>, bool, String, Vec<u8>);

fn fit_and_judge(
    train: &[Session],
    held: &[Session],
    fit_cfg: &FitConfig,
    registry: &Registry,
    production: Option<&str>,
    max_drop: f64,
) -> Result<Judged, TrainError> {
    let (_, bytes) = predict::fit(train, fit_cfg, &mut |_| {})?;
    let (_, rt) = Runtime::load(&bytes)?;
    let cand = score(Some(fit_cfg.version.clone()), &rt, held)?;
    let prod = match production {
        Some(v) => {
            let (_, prt) = Runtime::load(&registry.get(v)?)?;
            Some(score(Some(v.to_owned()), &prt, held)?)
        }
        None => None,
    };
    let (promoted, reason) = gate(&cand, prod.as_ref(), max_drop);
    Ok((cand, prod, promoted, reason, bytes))
}

/// Writes `<data_dir>/runs/<id>.json` atomically.
pub fn write_record(data_dir: &Path, rec: &RunRecord) -> Result<(), TrainError> {
    let path = data_dir.join("runs").join(format!("{}.json", rec.id));
    let json = serde_json::to_vec_pretty(rec).unwrap_or_default();
    durable::write_atomic(&path, &json).map_err(|source| TrainError::Record { path, source })
}

/// Run records, oldest first.
pub fn read_records(data_dir: &Path) -> Vec<RunRecord> {
    let Ok(rd) = std::fs::read_dir(data_dir.join("runs")) else {
        return Vec::new();
    };
    let mut out: Vec<RunRecord> = rd
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == "json"))
        .filter_map(|e| serde_json::from_slice(&std::fs::read(e.path()).ok()?).ok())
        .collect();
    out.sort_by(|a, b| a.id.cmp(&b.id));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(points: usize, exact: usize) -> Score {
        Score {
            version: None,
            points,
            exact,
            accuracy: exact as f64 / points.max(1) as f64,
        }
    }

    #[test]
    fn a_window_keeps_the_most_recent_human_sessions() {
        let dir = tempfile::tempdir().unwrap();
        let store = SessionStore::open(dir.path()).unwrap();
        for i in 0..6 {
            let started = 100.0 * (5 - i) as f64;
            let s =
                hri_shared::record::sample_session("store-a", &format!("store-a/{i}"), started, 3);
            store.put("robot-1", &s).unwrap();
        }
        let all = training_sessions(&store, false, 0).unwrap();
        assert_eq!(all.len(), 6);
        let recent = training_sessions(&store, false, 2).unwrap();
        let ids: Vec<&str> = recent.iter().map(|s| s.header.session.as_str()).collect();
        assert_eq!(
            ids,
            ["store-a/0", "store-a/1"],
            "the two latest, in id order"
        );
    }

    #[test]
    fn the_gate_allows_at_most_max_drop() {
        assert!(gate(&s(10, 5), None, 0.0).0);
        assert!(!gate(&s(0, 0), None, 0.0).0);
        assert!(gate(&s(10, 5), Some(&s(10, 5)), 0.0).0, "ties promote");
        assert!(!gate(&s(10, 4), Some(&s(10, 5)), 0.0).0);
        assert!(gate(&s(10, 4), Some(&s(10, 5)), 0.1 + 1e-9).0);
        let (ok, why) = gate(&s(10, 3), Some(&s(10, 5)), 0.1);
        assert!(!ok && why.contains("0.3000 < production 0.5000"), "{why}");
    }
}
