//! One training run: gather the training sessions of every store, split
//! them by the stable held-out partition (`compare::held_out`, by session
//! id), fit a candidate on the training side, and let the gate (`gate.rs`)
//! compare it with production on held-out sessions neither trained on.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::{Instant, UNIX_EPOCH};

use hri_policies::nn::EpochReport;
use hri_policies::predict::{self, FitConfig, PredictorKind, Runtime, compare};
use hri_policies::stats::McNemar;
use hri_policies::text::Dim;
use hri_shared::config::FleetConfig;
use hri_shared::record::{Session, Source};

use crate::gate::{self, GateReport, GateRule, ProductionTraining, Score};

mod record;
use crate::registry::Registry;
use crate::schedule::{Trigger, parse_time_of_day};
use crate::sessions::{SessionEntry, SessionFilter, SessionStore};
use record::write_curve;
pub use record::{
    RUN_RECORD_FORMAT, RunData, RunParams, RunRecord, curve_path, read_records, write_record,
};

/// What the learner trains and how it judges; from `fleet.toml`, with the
/// fit settings open so tests can shrink them.
#[derive(Debug, Clone)]
pub struct LearnConfig {
    /// How the abstraction and predictor are fitted.
    pub fit: FitConfig,
    /// Retrain after this many new training sessions (0: never on count).
    pub every_sessions: usize,
    /// Minutes after midnight UTC.
    pub at: Vec<u32>,
    /// Also train on robot-served sessions (off: the robot would learn from itself).
    pub include_robot_sessions: bool,
    /// Train on the most recent this many sessions (0: all).
    pub window: usize,
    /// Share of the stable held-out partition (`compare::held_out`).
    pub holdout: f64,
    /// Seed of the fit and of the held-out split.
    pub seed: u64,
    /// The promotion gate's settings.
    pub gate: GateRule,
    /// `store/robot` of the canaries.
    pub canary: Vec<String>,
    /// Seconds every canary must stay healthy before everyone gets the version.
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
            gate: GateRule::default(),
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
            gate: GateRule {
                max_drop: c.gate.max_drop,
                min_points: c.gate.min_points,
                alpha: c.gate.alpha,
            },
            canary: c.rollout.canary.clone(),
            window_secs: c.rollout.window_secs as f64,
            check_every: std::time::Duration::from_secs(5),
        }
    }
}

/// Why a training run failed; written as its run record's reason.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// The session store failed.
    #[error("session store: {0}")]
    Store(#[from] crate::sessions::StoreError),
    /// A stored session file could not be read.
    #[error("reading {path}: {message}")]
    Read {
        /// The session file.
        path: PathBuf,
        /// Why it could not be read or parsed.
        message: String,
    },
    /// Fitting or evaluating the model failed.
    #[error("model: {0}")]
    Predict(#[from] predict::PredictError),
    /// The registry could not store the candidate.
    #[error(transparent)]
    Registry(#[from] crate::registry::RegistryError),
    /// The run record could not be written.
    #[error("writing the run record {path}: {source}")]
    Record {
        /// The run record's path.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// Store entries as a fit's session source: each of the fit's two passes
/// reads them from the store one at a time, in the entries' order, so a
/// run never holds its training sessions at once.
pub struct StoredSessions<'a> {
    /// The store read from.
    pub store: &'a SessionStore,
    /// The sessions, in the order every pass gives them.
    pub entries: &'a [SessionEntry],
}

impl predict::SessionSource for StoredSessions<'_> {
    fn for_each(&self, each: &mut dyn FnMut(Session)) -> Result<(), predict::PredictError> {
        for e in self.entries {
            let s = self.store.read(e).map_err(|err| {
                predict::PredictError::Source(format!("{}: {err}", e.path.display()))
            })?;
            each(s);
        }
        Ok(())
    }
}

/// The store entries of the training sessions, ordered by session id.
/// `window` > 0 keeps only the most recent that many (by start time): the
/// shops' behaviour drifts. Also returns how many there were before the
/// window.
pub fn training_entries(
    store: &SessionStore,
    include_robot: bool,
    window: usize,
) -> Result<(Vec<SessionEntry>, usize), TrainError> {
    let mut entries = eligible(store, include_robot)?;
    let available = entries.len();
    if window > 0 && entries.len() > window {
        entries.sort_by(|a, b| {
            b.started
                .total_cmp(&a.started)
                .then_with(|| a.session.cmp(&b.session))
        });
        entries.truncate(window);
    }
    entries.sort_by(|a, b| a.session.cmp(&b.session));
    Ok((entries, available))
}

/// The sessions of `entries`, read from the store, in their order.
pub fn read_sessions(
    store: &SessionStore,
    entries: &[SessionEntry],
) -> Result<Vec<Session>, TrainError> {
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

/// [`training_entries`] with their sessions read.
pub fn training_sessions(
    store: &SessionStore,
    include_robot: bool,
    window: usize,
) -> Result<(Vec<(SessionEntry, Session)>, usize), TrainError> {
    let (entries, available) = training_entries(store, include_robot, window)?;
    let sessions = read_sessions(store, &entries)?;
    Ok((entries.into_iter().zip(sessions).collect(), available))
}

/// The store's entries a run may train on.
pub fn eligible(
    store: &SessionStore,
    include_robot: bool,
) -> Result<Vec<SessionEntry>, TrainError> {
    let mut entries = store.list(&SessionFilter::default())?;
    entries.retain(|e| include_robot || e.source == Source::HumanHuman);
    Ok(entries)
}

/// Training sessions stored since the last run: the schedule's progress,
/// derived from the store and the run records so a learner restart keeps
/// it. Records before format 2 count from the sessions they considered.
pub fn pending_sessions(
    store: &SessionStore,
    data_dir: &Path,
    include_robot: bool,
) -> Result<usize, TrainError> {
    let now = eligible(store, include_robot)?.len();
    let seen = read_records(data_dir)
        .last()
        .map_or(0, |r| r.data.available.unwrap_or(r.data.sessions));
    Ok(now.saturating_sub(seen))
}

/// Production's training sessions from its run record, and when its bundle
/// was stored (the fallback when the record does not list them).
fn production_training(
    registry: &Registry,
    version: &str,
) -> (Option<BTreeSet<String>>, Option<f64>) {
    let listed = read_records(registry.data_dir())
        .into_iter()
        .rev()
        .find(|r| r.promoted && r.version.as_deref() == Some(version))
        .and_then(|r| r.data.trained_on)
        .map(|v| v.into_iter().collect());
    let stored_at = std::fs::metadata(registry.path(version))
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| t.duration_since(UNIX_EPOCH).ok())
        .map(|d| d.as_secs_f64());
    (listed, stored_at)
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
    let (entries, available) = training_entries(store, cfg.include_robot_sessions, cfg.window)?;
    let stores: BTreeSet<String> = entries.iter().map(|e| e.store.clone()).collect();
    let (held, train): (Vec<_>, Vec<_>) = entries
        .into_iter()
        .partition(|e| compare::held_out(&e.session, cfg.holdout));
    let version = registry.next_version()?;
    let mut fit_cfg = cfg.fit.clone();
    fit_cfg.version = version.clone();
    let mut rec = RunRecord {
        format: RUN_RECORD_FORMAT,
        id: id.to_owned(),
        trigger,
        started_at: now,
        duration_secs: 0.0,
        data: RunData {
            sessions: train.len() + held.len(),
            train_sessions: train.len(),
            held_out: held.len(),
            stores: stores.into_iter().collect(),
            available: Some(available),
            trained_on: Some(train.iter().map(|e| e.session.clone()).collect()),
        },
        parameters: RunParams {
            predictor: fit_cfg.predictor.as_str().to_owned(),
            holdout: cfg.holdout,
            seed: cfg.seed,
            max_drop: cfg.gate.max_drop,
            min_points: Some(cfg.gate.min_points),
            alpha: Some(cfg.gate.alpha),
            include_robot_sessions: cfg.include_robot_sessions,
            window: cfg.window,
            fit: fit_cfg.clone(),
        },
        candidate: None,
        production: None,
        promoted: false,
        version: None,
        reason: String::new(),
        gate: None,
        training_curve: Vec::new(),
    };
    let held_times: Vec<(String, f64)> = held
        .iter()
        .map(|e| (e.session.clone(), e.ingested_at))
        .collect();
    let (excluded, known) = match production {
        Some(v) => {
            let (listed, stored_at) = production_training(registry, v);
            gate::excluded(&held_times, listed.as_ref(), stored_at)
        }
        None => (Vec::new(), ProductionTraining::None),
    };
    let compared: Vec<SessionEntry> = held
        .into_iter()
        .filter(|e| !excluded.contains(&e.session))
        .collect();
    let mut report = GateReport {
        metric: gate::METRIC.into(),
        rule: cfg.gate,
        sessions: compared.iter().map(|e| e.session.clone()).collect(),
        excluded,
        production_training: known,
        test: None,
        promoted: false,
    };
    let judged = fit_and_judge(
        &train, store, &compared, &fit_cfg, registry, production, &cfg.gate,
    );
    match judged {
        Ok(j) => {
            if j.promoted {
                let trained_on = rec.data.trained_on.as_deref().unwrap_or_default();
                let bytes = name_run(&j.bytes, id, trained_on)?;
                registry.put(&version, &bytes)?;
                rec.version = Some(version);
            }
            rec.candidate = Some(j.candidate);
            rec.production = j.production;
            rec.promoted = j.promoted;
            rec.reason = j.reason;
            report.test = j.test;
            report.promoted = j.promoted;
            rec.training_curve = j.curve;
        }
        Err(e) => rec.reason = format!("training failed: {e}"),
    }
    rec.gate = Some(report);
    rec.duration_secs = t0.elapsed().as_secs_f64();
    write_record(registry.data_dir(), &rec)?;
    write_curve(registry.data_dir(), &rec);
    Ok(rec)
}

/// The bundle with its manifest naming the run and the hash of its
/// training sessions (docs/bundle.md), so a model on any edge leads back
/// to its run record.
fn name_run(bytes: &[u8], run: &str, trained_on: &[String]) -> Result<Vec<u8>, TrainError> {
    let (mut m, body) = hri_shared::bundle::decode(bytes).map_err(predict::PredictError::from)?;
    m.run = Some(run.to_owned());
    m.data_sha256 = Some(hri_shared::bundle::session_set_sha256(trained_on));
    Ok(hri_shared::bundle::encode(&m, body))
}

struct Judged {
    candidate: Score,
    production: Option<Score>,
    test: Option<McNemar>,
    promoted: bool,
    reason: String,
    bytes: Vec<u8>,
    curve: Vec<EpochReport>,
}

/// Held-out sessions read and scored at a time: the gate's points are
/// kept, the sessions are not.
const JUDGE_CHUNK: usize = 256;

/// Fits on the `train` sessions, read from the store as the fit's passes
/// ask ([`StoredSessions`]), then scores candidate and production on the
/// `compared` sessions, read a chunk at a time.
fn fit_and_judge(
    train: &[SessionEntry],
    store: &SessionStore,
    compared: &[SessionEntry],
    fit_cfg: &FitConfig,
    registry: &Registry,
    production: Option<&str>,
    rule: &GateRule,
) -> Result<Judged, TrainError> {
    let mut curve = Vec::new();
    let source = StoredSessions {
        store,
        entries: train,
    };
    let (_, bytes) = predict::fit_from(&source, fit_cfg, &mut |p| {
        if let predict::Progress::Epoch(e) = p {
            curve.push(e.clone());
        }
    })?;
    let (_, rt) = Runtime::load(&bytes)?;
    let prt = match production {
        Some(v) => Some((v, Runtime::load(&registry.get(v)?)?.1)),
        None => None,
    };
    let (mut cand, mut prod) = (Vec::new(), Vec::new());
    for (k, chunk) in compared.chunks(JUDGE_CHUNK).enumerate() {
        let sessions = read_sessions(store, chunk)?;
        // Points are told apart by session index: number them in the
        // whole list, not the chunk.
        let offset = |mut e: predict::Evaluated| {
            e.session += k * JUDGE_CHUNK;
            e
        };
        cand.extend(predict::evaluate(&rt, &sessions)?.into_iter().map(offset));
        if let Some((_, prt)) = &prt {
            prod.extend(predict::evaluate(prt, &sessions)?.into_iter().map(offset));
        }
    }
    let prod = prt.map(|(v, _)| (v, prod));
    let (candidate, production, test) = gate::paired(
        (&fit_cfg.version, &cand),
        prod.as_ref().map(|(v, e)| (*v, e.as_slice())),
    );
    let (promoted, reason) = gate::decide(&candidate, production.as_ref().zip(test.as_ref()), rule);
    Ok(Judged {
        candidate,
        production,
        test,
        promoted,
        reason,
        bytes,
        curve,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let (all, n) = training_sessions(&store, false, 0).unwrap();
        assert_eq!((all.len(), n), (6, 6));
        let (recent, n) = training_sessions(&store, false, 2).unwrap();
        let ids: Vec<&str> = recent
            .iter()
            .map(|(_, s)| s.header.session.as_str())
            .collect();
        assert_eq!(
            ids,
            ["store-a/0", "store-a/1"],
            "the two latest, in id order"
        );
        assert_eq!(n, 6, "counted before the window");
    }

    #[test]
    fn a_format_1_record_still_reads() {
        let old = r#"{"id":"run-00001","trigger":"command","started_at":0.0,"duration_secs":1.0,
            "data":{"sessions":10,"train_sessions":8,"held_out":2,"stores":["store-a"]},
            "parameters":{"predictor":"nb-1","holdout":0.2,"seed":1,"max_drop":0.0,
              "include_robot_sessions":false,"fit":FIT},
            "candidate":{"version":"v1","points":7,"exact":3,"accuracy":0.42857},
            "production":null,"promoted":true,"version":"v1","reason":"no production model yet"}"#;
        let fit = serde_json::to_string(&FitConfig::new(PredictorKind::Nb1)).unwrap();
        let rec: RunRecord = serde_json::from_str(&old.replace("FIT", &fit)).unwrap();
        assert_eq!(rec.format, 1);
        assert_eq!(rec.candidate.unwrap().agreeing, 3);
        assert!(rec.gate.is_none() && rec.data.trained_on.is_none());
    }
}
