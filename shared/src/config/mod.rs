//! The project's TOML configuration: the product catalog, store layouts and
//! the fleet learner's settings, loaded into typed values with errors that
//! name the file, the line, the key and what was expected.

mod catalog;
mod domain;
mod edge;
mod fleet;
mod store;
mod zenoh;

pub use catalog::{Better, Catalog, FeatureDef, FeatureValue, FeatureWords, Product};
pub use domain::{ClerkHabits, Domain};
pub use edge::{EdgeConfig, EdgeLimits, EdgeMode};
pub use fleet::{
    FleetConfig, GateConfig, LimitsConfig, RolloutConfig, TrainConfig, ZenohEndpoints,
};
pub use store::{DOOR, Landmark, LandmarkKind, SERVICE_COUNTER, StoreLayout};
pub use zenoh::{RETRY_INIT_MS, RETRY_MAX_MS, ZenohMode, render_zenoh_json5, zenoh_settings};

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

/// A configuration file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The TOML itself, or the type of a value, is wrong.
    #[error("{}{}: {}{message}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default(), key_prefix(key))]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line, when TOML gives a position.
        line: Option<usize>,
        /// Dotted key, e.g. `edge.mode`; empty for the whole file.
        key: String,
        /// What was expected and found (the TOML parser's words).
        message: String,
    },
    /// The values parse but do not make a usable configuration.
    #[error("{}: {}{message}", path.display(), key_prefix(key))]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Dotted key, e.g. `landmark[3].id`; empty for the whole file.
        key: String,
        /// What was expected and found.
        message: String,
    },
}

fn key_prefix(key: &str) -> String {
    if key.is_empty() {
        String::new()
    } else {
        format!("key `{key}`: ")
    }
}

impl ConfigError {
    pub(crate) fn invalid(path: &Path, key: impl Into<String>, message: impl Into<String>) -> Self {
        ConfigError::Invalid {
            path: path.to_owned(),
            key: key.into(),
            message: message.into(),
        }
    }

    /// The key the error is about (empty when it concerns the whole file).
    pub fn key(&self) -> &str {
        match self {
            ConfigError::Io { .. } => "",
            ConfigError::Parse { key, .. } | ConfigError::Invalid { key, .. } => key,
        }
    }
}

/// Parses TOML text into `T`; `path` is only used to name the file in errors.
pub fn parse_toml<T: DeserializeOwned>(path: &Path, text: &str) -> Result<T, ConfigError> {
    let line_of = |span: Option<std::ops::Range<usize>>| {
        span.map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1)
    };
    let de = toml::Deserializer::parse(text).map_err(|e| ConfigError::Parse {
        path: path.to_owned(),
        line: line_of(e.span()),
        key: String::new(),
        message: e.message().trim().to_owned(),
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let key = e.path().to_string();
        let inner = e.into_inner();
        ConfigError::Parse {
            path: path.to_owned(),
            line: line_of(inner.span()),
            key: if key == "." { String::new() } else { key },
            message: inner.message().trim().to_owned(),
        }
    })
}

pub(crate) fn read_toml<T: DeserializeOwned>(path: &Path) -> Result<T, ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
        path: path.to_owned(),
        source,
    })?;
    parse_toml(path, &text)
}

/// Checks that ids in a list are valid snake_case and unique.
pub(crate) fn check_ids<'a>(
    path: &Path,
    list: &str,
    what: &'static str,
    ids: impl Iterator<Item = &'a str>,
) -> Result<(), ConfigError> {
    let mut seen = std::collections::HashSet::new();
    for (i, id) in ids.enumerate() {
        crate::ids::check_snake(what, id)
            .map_err(|e| ConfigError::invalid(path, format!("{list}[{i}].id"), e.to_string()))?;
        if !seen.insert(id) {
            return Err(ConfigError::invalid(
                path,
                format!("{list}[{i}].id"),
                format!("{what} {id:?} is defined twice"),
            ));
        }
    }
    Ok(())
}
