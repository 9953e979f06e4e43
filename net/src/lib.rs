//! The Zenoh configuration of every `hri` process (edge agent, learner,
//! operator commands), from a `[zenoh]` table of endpoints: the settings of
//! `hri_shared::config::zenoh_settings` rendered whole, or laid over the
//! operator's own JSON5 file. One place, so the edge and the learner can
//! never disagree on scouting or retries.

#![cfg_attr(not(test), warn(clippy::unwrap_used))]

// Private modules, one path per item (the ripgrep crates' shape): what
// the operator's tools and the tests need is re-exported here.
mod acl;
mod credentials;
mod site;
mod tls;

pub use acl::{FleetIdentities, store_entries};
pub use credentials::{Credentials, TlsFiles, router_json5};
pub use site::{FleetFiles, is_tls, router_hosts, write_certificate, write_fleet, write_private};
pub use tls::{
    CA_CERT, CA_KEY, FleetCa, Issued, TlsError, cert_file, check_server_name, endpoint_host,
    key_file,
};

use hri_shared::config::{ZenohEndpoints, ZenohMode, render_zenoh_json5, zenoh_settings};

/// Zenoh refused the configuration: a base file that does not load, or a
/// setting it does not accept.
#[derive(Debug, thiserror::Error)]
#[error("zenoh configuration{}: {message}", file.as_ref().map(|f| format!(" {}", f.display())).unwrap_or_default())]
pub struct ZenohConfigError {
    /// The operator's JSON5 base file, `None` when the config was rendered whole.
    pub file: Option<std::path::PathBuf>,
    /// Zenoh's reason, prefixed with the setting's key where one failed.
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
    resolve_paths(&mut cfg, file).map_err(err)?;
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

/// The file paths a Zenoh config may hold: the router's user/password
/// dictionary and the TLS certificates and keys.
const PATH_KEYS: &[&str] = &[
    "transport/auth/usrpwd/dictionary_file",
    "transport/link/tls/root_ca_certificate",
    "transport/link/tls/listen_certificate",
    "transport/link/tls/listen_private_key",
    "transport/link/tls/connect_certificate",
    "transport/link/tls/connect_private_key",
];

/// Zenoh reads the files a config names relative to the process's working
/// directory; `hri` reads them relative to the config file, like every
/// other path in its configuration, so a shipped config works from any
/// directory. A named file that is not there is an error here, naming the
/// setting, rather than a link that silently never comes up.
fn resolve_paths(cfg: &mut zenoh::Config, file: &std::path::Path) -> Result<(), String> {
    for key in PATH_KEYS {
        let value = cfg.get_json(key).map_err(|e| format!("{key}: {e}"))?;
        let Ok(Some(path)) = serde_json::from_str::<Option<String>>(&value) else {
            continue;
        };
        let path = std::path::Path::new(&path);
        let full = match path.is_absolute() {
            true => path.to_owned(),
            false => file
                .parent()
                .unwrap_or(std::path::Path::new("."))
                .join(path),
        };
        if !full.is_file() {
            return Err(format!(
                "{key}: expected a file at {}, which is not a file",
                full.display()
            ));
        }
        let full = serde_json::Value::from(full.to_string_lossy().into_owned());
        cfg.insert_json5(key, &full.to_string())
            .map_err(|e| format!("{key}: {e}"))?;
    }
    Ok(())
}

/// A session could not be configured or opened.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    /// The configuration was refused.
    #[error(transparent)]
    Config(#[from] ZenohConfigError),
    /// Zenoh could not open the session (e.g. a `listen` port in use).
    #[error("opening the zenoh session: {0}")]
    Open(zenoh::Error),
}

/// A peer that connects to `connect` and listens on `listen` only (an
/// empty `listen` opens no port): the shape of tools and tests.
pub fn peer_config(
    connect: &[String],
    listen: &[String],
) -> Result<zenoh::Config, ZenohConfigError> {
    zenoh_config(&ZenohEndpoints::new(connect, listen), ZenohMode::Peer)
}

/// Opens a session on configured endpoints (a JSON5 base file included),
/// in the endpoints' own mode or else as a peer.
pub async fn open(endpoints: &ZenohEndpoints) -> Result<zenoh::Session, OpenError> {
    let config = zenoh_config(endpoints, ZenohMode::Peer)?;
    zenoh::open(config).await.map_err(OpenError::Open)
}

/// Opens a peer with [`peer_config`].
pub async fn open_peer(connect: &[String], listen: &[String]) -> Result<zenoh::Session, OpenError> {
    open(&ZenohEndpoints::new(connect, listen)).await
}

/// Opens a router on configured endpoints: with `endpoints.config` set
/// (`configs/secure/router.json5`), that file's authentication and access
/// control apply.
pub async fn open_router_with(endpoints: &ZenohEndpoints) -> Result<zenoh::Session, OpenError> {
    let config = zenoh_config(endpoints, ZenohMode::Router)?;
    zenoh::open(config).await.map_err(OpenError::Open)
}

/// Opens an embedded router listening on `listen` (a site router, and the
/// demo's and the tests' stand-in for one).
pub async fn open_router(listen: &[String]) -> Result<zenoh::Session, OpenError> {
    let config = zenoh_config(&ZenohEndpoints::listening(listen), ZenohMode::Router)?;
    zenoh::open(config).await.map_err(OpenError::Open)
}
