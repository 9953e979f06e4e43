//! The edge's Zenoh configuration, from its `[zenoh]` endpoints: the
//! settings of `hri_shared::config::zenoh_settings`
//! rendered whole, or laid over the operator's own JSON5 file.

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

/// A peer that connects to `connect` and listens on `listen` only (an
/// empty `listen` opens no port), through [`zenoh_config`].
pub fn peer_config(connect: &[String], listen: &[String]) -> Result<zenoh::Config, zenoh::Error> {
    let endpoints = ZenohEndpoints {
        connect: connect.to_vec(),
        listen: listen.to_vec(),
        config: None,
    };
    zenoh_config(&endpoints, ZenohMode::Peer).map_err(|e| e.to_string().into())
}

/// Opens a session with [`peer_config`].
pub async fn open_peer(
    connect: &[String],
    listen: &[String],
) -> Result<zenoh::Session, crate::source::SourceError> {
    let config = peer_config(connect, listen).map_err(crate::source::SourceError::Zenoh)?;
    zenoh::open(config)
        .await
        .map_err(crate::source::SourceError::Zenoh)
}
