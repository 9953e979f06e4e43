//! The Zenoh configuration of every `hri` process (edge agent, learner,
//! operator commands), from a `[zenoh]` table of endpoints: the settings of
//! `hri_shared::config::zenoh_settings` rendered whole, or laid over the
//! operator's own JSON5 file. One place, so the edge and the learner can
//! never disagree on scouting or retries.

use hri_shared::config::{ZenohEndpoints, ZenohMode, render_zenoh_json5, zenoh_settings};

#[derive(Debug, thiserror::Error)]
#[error("zenoh configuration{}: {message}", file.as_ref().map(|f| format!(" {}", f.display())).unwrap_or_default())]
pub struct ZenohConfigError {
    pub file: Option<std::path::PathBuf>,
    pub message: String,
}

/// A Zenoh config with scouting off and exactly the given endpoints. With
/// `endpoints.config` set, that file is the base and every `hri` setting is
/// applied over it, except endpoint lists left empty in the TOML, which
/// keep the file's.
pub fn zenoh_config(
    endpoints: &ZenohEndpoints,
    mode: ZenohMode,
) -> Result<zenoh::Config, ZenohConfigError> {
    let err = |message: String| ZenohConfigError {
        file: endpoints.config.clone(),
        message,
    };
    let Some(file) = &endpoints.config else {
        return zenoh::Config::from_json5(&render_zenoh_json5(endpoints, mode))
            .map_err(|e| err(e.to_string()));
    };
    let mut cfg = zenoh::Config::from_file(file).map_err(|e| err(e.to_string()))?;
    for (key, value) in zenoh_settings(endpoints, mode) {
        let empty_list = value.as_array().is_some_and(Vec::is_empty);
        if empty_list && key.ends_with("/endpoints") {
            continue;
        }
        cfg.insert_json5(key, &value.to_string())
            .map_err(|e| err(format!("setting {key}: {e}")))?;
    }
    Ok(cfg)
}
