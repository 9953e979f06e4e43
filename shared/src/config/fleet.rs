//! The fleet learner's settings (`configs/fleet.toml`).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{ConfigError, ZenohMode, read_toml};

/// `configs/fleet.toml`, the learner's whole configuration (`docs/config.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FleetConfig {
    /// Key-expression prefix shared by every agent of this fleet.
    #[serde(default = "default_prefix")]
    pub prefix: String,
    /// Where sessions, bundles and run records are kept, relative to the
    /// config file's folder unless absolute.
    pub data_dir: PathBuf,
    /// `[zenoh]`; empty by default: with neither `listen` nor `connect` the
    /// learner reaches nobody.
    #[serde(default)]
    pub zenoh: ZenohEndpoints,
    /// `[train]`: when and how to fit a candidate.
    pub train: TrainConfig,
    /// `[gate]`: when a candidate may replace production.
    #[serde(default)]
    pub gate: GateConfig,
    /// `[rollout]`: canaries and their trial window.
    #[serde(default)]
    pub rollout: RolloutConfig,
    /// The learner's secret key file (`hri keys new-learner`), relative to
    /// this file's folder: it signs bundles and rollout announcements.
    /// Without it, edges follow nothing this learner sends.
    #[serde(default)]
    pub signing_key: Option<PathBuf>,
    /// What the learner refuses unread, and how much it holds at once.
    #[serde(default)]
    pub limits: LimitsConfig,
    /// Where to serve Prometheus metrics (`host:port`); none: no endpoint.
    #[serde(default)]
    pub metrics: Option<std::net::SocketAddr>,
}

/// What the learner accepts from edges, with defaults that leave real
/// records far inside (a visit is kilobytes, a few hundred actions).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsConfig {
    /// Largest record payload (envelope bytes); larger is rejected unread.
    #[serde(default = "default_record_bytes")]
    pub record_bytes: u64,
    /// Most actions in one record.
    #[serde(default = "default_actions")]
    pub actions: usize,
    /// Bytes of ingest queries held at once; past it Zenoh stops reading
    /// (backpressure) instead of the learner's memory growing.
    #[serde(default = "default_in_flight")]
    pub in_flight_bytes: u64,
}

fn default_record_bytes() -> u64 {
    4 << 20
}

fn default_actions() -> usize {
    10_000
}

fn default_in_flight() -> u64 {
    64 << 20
}

impl Default for LimitsConfig {
    fn default() -> Self {
        Self {
            record_bytes: default_record_bytes(),
            actions: default_actions(),
            in_flight_bytes: default_in_flight(),
        }
    }
}

fn default_prefix() -> String {
    crate::keys::DEFAULT_PREFIX.to_owned()
}

/// Explicit endpoints: scouting is off in every `hri` process, so a fleet
/// never joins a network by accident.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZenohEndpoints {
    /// Endpoints to connect to, e.g. `tcp/10.0.0.5:7447`.
    #[serde(default)]
    pub connect: Vec<String>,
    /// Endpoints to accept on; empty opens no port.
    #[serde(default)]
    pub listen: Vec<String>,
    /// A Zenoh JSON5 file to start from, for TLS and authentication
    /// (an identity of `configs/secure/`); relative to the TOML file.
    #[serde(default)]
    pub config: Option<PathBuf>,
    /// Overrides the process's usual mode (peer). A learner behind a site
    /// router must be its `client`: with scouting off, Zenoh 1.x routes
    /// between a client and a peer through a router, not between two peers.
    #[serde(default)]
    pub mode: Option<ZenohMode>,
}

impl ZenohEndpoints {
    /// Connect to `connect`, listen on `listen` (an empty list opens no
    /// port), no base file, the process's usual mode: the common shape of
    /// tools, tests and the demo.
    pub fn new(connect: &[String], listen: &[String]) -> Self {
        Self {
            connect: connect.to_vec(),
            listen: listen.to_vec(),
            config: None,
            mode: None,
        }
    }

    /// Listen only, on the given endpoints.
    pub fn listening(listen: &[String]) -> Self {
        Self::new(&[], listen)
    }

    /// Connect only, to the given endpoints.
    pub fn connecting(connect: &[String]) -> Self {
        Self::new(connect, &[])
    }
}

/// `[train]` of `fleet.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig {
    /// One of nb-1, nb-3, dnn-1, dnn-3, dnn-3-am, nn.
    pub predictor: String,
    /// Retrain after this many new training sessions (0: never by count).
    #[serde(default)]
    pub every_sessions: usize,
    /// Retrain at these times of day, "HH:MM" in UTC.
    #[serde(default)]
    pub at: Vec<String>,
    /// Train on the robot's own (human-robot) sessions too. Off by default
    /// so that a robot never silently learns from itself.
    #[serde(default)]
    pub include_robot_sessions: bool,
    /// Train on the most recent this many sessions only (0: all of them).
    #[serde(default)]
    pub window_sessions: usize,
    /// Share of sessions held out for the promotion gate.
    #[serde(default = "default_holdout")]
    pub holdout: f64,
    /// LSA dimensions of customer and clerk speech (as `hri train
    /// --lsa-dim`); a fixed size keeps training working at any data size.
    #[serde(default = "default_lsa_dim")]
    pub lsa_dim: usize,
    /// Upper bound on training epochs (early stopping usually ends sooner).
    #[serde(default = "default_max_epochs")]
    pub max_epochs: usize,
    /// Seed of the fit: same data and seed, same bundle.
    #[serde(default)]
    pub seed: u64,
}

fn default_holdout() -> f64 {
    0.2
}

fn default_lsa_dim() -> usize {
    100
}

fn default_max_epochs() -> usize {
    200
}

/// How the learner judges a candidate against production
/// (`docs/config.md`). Both models are scored by their agreement with the
/// human clerk on the same held-out decision points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GateConfig {
    /// Keep production only if the candidate's held-out agreement is below
    /// production's minus this margin and McNemar's test says so.
    #[serde(default)]
    pub max_drop: f64,
    /// Decision points judged by both models, at least, before a candidate
    /// may replace production: fewer cannot tell two models apart. Absent
    /// in older files: the default.
    #[serde(default = "default_min_points")]
    pub min_points: usize,
    /// Significance level of McNemar's test.
    #[serde(default = "default_alpha")]
    pub alpha: f64,
}

fn default_min_points() -> usize {
    200
}

fn default_alpha() -> f64 {
    0.05
}

impl Default for GateConfig {
    fn default() -> Self {
        Self {
            max_drop: 0.0,
            min_points: default_min_points(),
            alpha: default_alpha(),
        }
    }
}

/// `[rollout]` of `fleet.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RolloutConfig {
    /// Robots (`store/robot`) that get a new version first.
    #[serde(default)]
    pub canary: Vec<String>,
    /// Seconds canaries must report healthy decisions before everyone
    /// gets the version.
    #[serde(default = "default_window")]
    pub window_secs: u64,
}

fn default_window() -> u64 {
    300
}

impl Default for RolloutConfig {
    fn default() -> Self {
        Self {
            canary: Vec::new(),
            window_secs: default_window(),
        }
    }
}

const PREDICTORS: &[&str] = &["nb-1", "nb-3", "dnn-1", "dnn-3", "dnn-3-am", "nn"];

impl FleetConfig {
    /// Reads and checks `path` (prefix, predictor name, `at` times, holdout,
    /// `max_drop`, canary ids); a relative `data_dir` is resolved against
    /// the file's folder.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let mut c: FleetConfig = read_toml(path)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        if c.data_dir.is_relative() {
            c.data_dir = dir.join(&c.data_dir);
        }
        for k in [&mut c.signing_key, &mut c.zenoh.config]
            .into_iter()
            .flatten()
            .filter(|k| k.is_relative())
        {
            *k = dir.join(&*k);
        }
        c.check(path)?;
        Ok(c)
    }

    fn check(&self, path: &Path) -> Result<(), ConfigError> {
        crate::keys::Keys::new(&self.prefix)
            .map_err(|e| ConfigError::invalid(path, "prefix", e.to_string()))?;
        if !PREDICTORS.contains(&self.train.predictor.as_str()) {
            return Err(ConfigError::invalid(
                path,
                "train.predictor",
                format!(
                    "expected one of {}, found {:?}",
                    PREDICTORS.join(", "),
                    self.train.predictor
                ),
            ));
        }
        for (i, t) in self.train.at.iter().enumerate() {
            let ok = t.split_once(':').is_some_and(|(h, m)| {
                h.len() == 2
                    && m.len() == 2
                    && h.parse::<u8>().is_ok_and(|h| h < 24)
                    && m.parse::<u8>().is_ok_and(|m| m < 60)
            });
            if !ok {
                return Err(ConfigError::invalid(
                    path,
                    format!("train.at[{i}]"),
                    format!("expected a time \"HH:MM\", found {t:?}"),
                ));
            }
        }
        if !(0.0..1.0).contains(&self.train.holdout) {
            return Err(ConfigError::invalid(
                path,
                "train.holdout",
                format!("expected a share in [0, 1), found {}", self.train.holdout),
            ));
        }
        if !(self.gate.max_drop.is_finite() && self.gate.max_drop >= 0.0) {
            return Err(ConfigError::invalid(
                path,
                "gate.max_drop",
                "expected a non-negative share",
            ));
        }
        if !(self.gate.alpha > 0.0 && self.gate.alpha < 1.0) {
            return Err(ConfigError::invalid(
                path,
                "gate.alpha",
                format!("expected a level in (0, 1), found {}", self.gate.alpha),
            ));
        }
        for (i, c) in self.rollout.canary.iter().enumerate() {
            let ok = c.split_once('/').is_some_and(|(s, r)| {
                crate::ids::check_chunk("store", s).is_ok()
                    && crate::ids::check_chunk("robot", r).is_ok()
            });
            if !ok {
                return Err(ConfigError::invalid(
                    path,
                    format!("rollout.canary[{i}]"),
                    format!("expected \"store/robot\", found {c:?}"),
                ));
            }
        }
        Ok(())
    }
}
