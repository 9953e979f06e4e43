//! Zenoh session configs with explicit endpoints and scouting off, so a
//! shop never joins a network by accident.

/// A peer that connects to `connect` and listens on `listen` (nothing
/// else: an empty `listen` opens no port).
pub fn peer_config(connect: &[String], listen: &[String]) -> Result<zenoh::Config, zenoh::Error> {
    let json = serde_json::json!({
        "mode": "peer",
        "connect": {"endpoints": connect},
        "listen": {"endpoints": listen},
        "scouting": {
            "multicast": {"enabled": false},
            "gossip": {"enabled": false},
        },
    });
    // JSON is JSON5.
    zenoh::Config::from_json5(&json.to_string())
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
