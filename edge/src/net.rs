//! The edge's Zenoh configuration: the one builder every `hri` process
//! uses, plus the plain peer sessions of sensor tools.

use hri_shared::config::{ZenohEndpoints, ZenohMode};

pub use hri_net::{ZenohConfigError, zenoh_config};

/// A peer that connects to `connect` and listens on `listen` only (an
/// empty `listen` opens no port), through [`zenoh_config`].
pub fn peer_config(connect: &[String], listen: &[String]) -> Result<zenoh::Config, zenoh::Error> {
    let endpoints = ZenohEndpoints {
        connect: connect.to_vec(),
        listen: listen.to_vec(),
        config: None,
        mode: None,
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

/// Opens a peer session on configured endpoints (a JSON5 base file
/// included), through [`zenoh_config`].
pub async fn open_configured(
    e: &ZenohEndpoints,
) -> Result<zenoh::Session, crate::source::SourceError> {
    let config = zenoh_config(e, ZenohMode::Peer)
        .map_err(|err| crate::source::SourceError::Zenoh(err.to_string().into()))?;
    zenoh::open(config)
        .await
        .map_err(crate::source::SourceError::Zenoh)
}

/// Opens an embedded router listening on `listen` (the demo's and the
/// tests' stand-in for a site router).
pub async fn open_router(listen: &[String]) -> Result<zenoh::Session, crate::source::SourceError> {
    let e = ZenohEndpoints {
        connect: Vec::new(),
        listen: listen.to_vec(),
        config: None,
        mode: None,
    };
    let config = zenoh_config(&e, ZenohMode::Router)
        .map_err(|err| crate::source::SourceError::Zenoh(err.to_string().into()))?;
    zenoh::open(config)
        .await
        .map_err(crate::source::SourceError::Zenoh)
}
