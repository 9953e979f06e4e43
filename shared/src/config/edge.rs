//! The shop agent's settings: the `[edge]` table of a store file
//! (`configs/stores/*.toml`), so one file says both what the shop looks
//! like and how its robot runs there.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{ConfigError, ZenohEndpoints, read_toml};

/// What the agent does in the shop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EdgeMode {
    /// A human clerk works; the agent only builds and uploads records.
    #[default]
    Collect,
    /// The robot works: the agent decides and commands it.
    Serve,
}

impl EdgeMode {
    /// The TOML spelling, `collect` or `serve`.
    pub fn as_str(self) -> &'static str {
        match self {
            EdgeMode::Collect => "collect",
            EdgeMode::Serve => "serve",
        }
    }
}

/// The `[edge]` table of a store file (`docs/config.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EdgeConfig {
    /// This agent's robot id (the `<robot>` of its keys).
    #[serde(default = "default_robot")]
    pub robot: String,
    /// Collect (default) or serve.
    #[serde(default)]
    pub mode: EdgeMode,
    /// Key-expression prefix, one or more chunks (default `hri`).
    #[serde(default = "default_prefix")]
    pub prefix: String,
    /// Outbox, last good models and session logs; relative to the store
    /// file's folder unless absolute.
    #[serde(default = "default_data_dir")]
    pub data_dir: PathBuf,
    /// The store's motion calibration (`hri abstract --fit-calibration`);
    /// collect mode needs it, serve mode uses it for the customer's target.
    #[serde(default)]
    pub calibration: Option<PathBuf>,
    /// A bundle to start from when the data dir holds no good one.
    #[serde(default)]
    pub model: Option<PathBuf>,
    /// Decide on customer yields (off: the ch. 3.6 baseline).
    #[serde(default = "yes")]
    pub yields: bool,
    /// Write an MCAP per session (sensor input, decisions, commands).
    #[serde(default = "yes")]
    pub session_logs: bool,
    /// `[edge.zenoh]`; absent: connect to `tcp/127.0.0.1:7447`. A table that
    /// is present starts from empty lists.
    #[serde(default = "default_zenoh")]
    pub zenoh: ZenohEndpoints,
    /// Public key files of the learner (`hri keys new-learner`): only
    /// bundles and rollout announcements signed by one of them are
    /// followed. Two during a key rotation; none: nothing from the fleet
    /// is installed.
    #[serde(default)]
    pub learner_keys: Vec<PathBuf>,
    /// Sizes the agent refuses unread (`[edge.limits]`).
    #[serde(default)]
    pub limits: EdgeLimits,
    /// Where to serve Prometheus metrics (`host:port`); none: no endpoint,
    /// so an agent opens no port it was not asked to.
    #[serde(default)]
    pub metrics: Option<std::net::SocketAddr>,
    /// Where to serve the live Foxglove view of the visit logs
    /// (`host:port`, Foxglove WebSocket protocol); none: no view.
    #[serde(default)]
    pub foxglove_ws: Option<std::net::SocketAddr>,
}

/// Sizes an edge accepts from the network.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EdgeLimits {
    /// A model reply larger than this is refused unread.
    #[serde(default = "default_bundle_bytes")]
    pub bundle_bytes: u64,
}

fn default_bundle_bytes() -> u64 {
    256 << 20
}

impl Default for EdgeLimits {
    fn default() -> Self {
        Self {
            bundle_bytes: default_bundle_bytes(),
        }
    }
}

fn default_robot() -> String {
    "robot-1".to_owned()
}

fn default_prefix() -> String {
    crate::keys::DEFAULT_PREFIX.to_owned()
}

fn default_data_dir() -> PathBuf {
    PathBuf::from("../../var/edge")
}

fn yes() -> bool {
    true
}

fn default_zenoh() -> ZenohEndpoints {
    ZenohEndpoints::connecting(&["tcp/127.0.0.1:7447".to_owned()])
}

impl Default for EdgeConfig {
    fn default() -> Self {
        Self {
            robot: default_robot(),
            mode: EdgeMode::default(),
            prefix: default_prefix(),
            data_dir: default_data_dir(),
            calibration: None,
            model: None,
            yields: true,
            session_logs: true,
            zenoh: default_zenoh(),
            learner_keys: Vec::new(),
            limits: EdgeLimits::default(),
            metrics: None,
            foxglove_ws: None,
        }
    }
}

/// Only the `[edge]` table; the layout loader checks the rest.
#[derive(Deserialize)]
struct EdgeFile {
    #[serde(default)]
    edge: Option<EdgeConfig>,
}

impl EdgeConfig {
    /// The `[edge]` table of a store file (defaults when it has none),
    /// with relative paths resolved against the file's folder. The data
    /// dir gets the store and robot appended, so two agents sharing a
    /// config folder never share an outbox.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let f: EdgeFile = read_toml(path)?;
        let mut c = f.edge.unwrap_or_default();
        let dir = path.parent().unwrap_or(Path::new("."));
        for p in [&mut c.calibration, &mut c.model, &mut c.zenoh.config]
            .into_iter()
            .flatten()
            .chain(c.learner_keys.iter_mut())
        {
            if p.is_relative() {
                *p = dir.join(&*p);
            }
        }
        if c.data_dir.is_relative() {
            c.data_dir = dir.join(&c.data_dir);
        }
        c.check(path)?;
        Ok(c)
    }

    /// Where this robot's files go in a store.
    pub fn robot_dir(&self, store: &str) -> PathBuf {
        self.data_dir.join(store).join(&self.robot)
    }

    /// Checks the robot id (one key chunk) and the prefix; `path` names the
    /// file in errors.
    pub fn check(&self, path: &Path) -> Result<(), ConfigError> {
        crate::ids::check_chunk("robot", &self.robot)
            .map_err(|e| ConfigError::invalid(path, "edge.robot", e.to_string()))?;
        crate::keys::Keys::new(&self.prefix)
            .map_err(|e| ConfigError::invalid(path, "edge.prefix", e.to_string()))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(text: &str) -> Result<EdgeConfig, ConfigError> {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("store.toml");
        std::fs::write(&p, text).unwrap();
        EdgeConfig::load(&p).map(|mut c| {
            // Paths are resolved against the temp folder; keep the rest.
            c.data_dir = c.data_dir.strip_prefix(dir.path()).unwrap().to_owned();
            c
        })
    }

    #[test]
    fn a_store_file_without_an_edge_table_gets_the_defaults() {
        let c = load("store = \"s\"\n").unwrap();
        assert_eq!(c.mode, EdgeMode::Collect);
        assert_eq!(c.robot, "robot-1");
        assert_eq!(c.data_dir, PathBuf::from("../../var/edge"));
        assert_eq!(c.zenoh.connect, ["tcp/127.0.0.1:7447"]);
    }

    #[test]
    fn the_edge_table_is_read_and_checked() {
        let c = load("[edge]\nrobot = \"r2\"\nmode = \"serve\"\nyields = false\n").unwrap();
        assert_eq!(
            (c.robot.as_str(), c.mode, c.yields),
            ("r2", EdgeMode::Serve, false)
        );
        let e = load("[edge]\nmode = \"dance\"\n").unwrap_err().to_string();
        assert!(e.contains("edge.mode") && e.contains("store.toml:2"), "{e}");
        let e = load("[edge]\nrobot = \"a/b\"\n").unwrap_err().to_string();
        assert!(e.contains("edge.robot"), "{e}");
        let e = load("[edge]\nrobbot = \"x\"\n").unwrap_err().to_string();
        assert!(e.contains("robbot"), "{e}");
        let c =
            load("[edge]\nlearner_keys = [\"k/learner.pub\"]\n[edge.limits]\nbundle_bytes = 9\n")
                .unwrap();
        assert!(c.learner_keys[0].ends_with("k/learner.pub") && c.learner_keys[0].is_absolute());
        assert_eq!(c.limits.bundle_bytes, 9);
        assert_eq!(EdgeConfig::default().limits.bundle_bytes, 256 << 20);
    }
}
