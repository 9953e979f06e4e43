//! The Zenoh settings every `hri` process runs with, rendered without
//! depending on Zenoh: `edge` and `fleet` hand the text to
//! `zenoh::Config::from_json5`, or apply [`zenoh_settings`] one by one over
//! an operator's own JSON5 file (for TLS and authentication).
//!
//! Scouting (multicast and gossip) is always off, so a process only ever
//! talks to the endpoints written in its configuration and never joins a
//! neighbour's network by accident. Connections are retried in the
//! background with a capped period, so a peer opens at once even when the
//! other side is down, and finds it again within
//! [`RETRY_MAX_MS`] of its return.

use serde_json::{Map, Value, json};

use super::ZenohEndpoints;

/// Longest wait between two connection attempts to a configured endpoint.
pub const RETRY_MAX_MS: u64 = 2000;

/// Links one process accepts. Zenoh's default of 1,000 stops a site router
/// at 999 shops, the 1,000th waiting for ever (`tests/examples/fleet_size.rs`
/// measured it); a router of this fleet is sized for up to 10,000.
pub const MAX_SESSIONS: u64 = 10_000;
/// First wait after a failed connection attempt.
pub const RETRY_INIT_MS: u64 = 250;

/// The Zenoh node kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ZenohMode {
    /// Edges and the learner: talk directly to the configured endpoints.
    Peer,
    /// Talks only through one router; opening waits until it is reached.
    Client,
    /// A relay between sites (`configs/zenoh/router.json5`).
    Router,
}

impl ZenohMode {
    /// Zenoh's spelling of the mode.
    pub fn as_str(self) -> &'static str {
        match self {
            ZenohMode::Peer => "peer",
            ZenohMode::Client => "client",
            ZenohMode::Router => "router",
        }
    }
}

/// The settings as (`/`-separated Zenoh config path, JSON value) pairs, in
/// the form `zenoh::Config::insert_json5` takes. Endpoint lists are always
/// included, empty ones too (an empty `listen` means "accept nothing").
pub fn zenoh_settings(endpoints: &ZenohEndpoints, mode: ZenohMode) -> Vec<(&'static str, Value)> {
    let mode = endpoints.mode.unwrap_or(mode);
    vec![
        ("mode", json!(mode.as_str())),
        ("scouting/multicast/enabled", json!(false)),
        ("scouting/gossip/enabled", json!(false)),
        ("scouting/delay", json!(RETRY_INIT_MS)),
        ("listen/endpoints", json!(endpoints.listen)),
        ("listen/timeout_ms", json!(0)),
        ("listen/exit_on_failure", json!(true)),
        ("connect/endpoints", json!(endpoints.connect)),
        ("connect/timeout_ms", json!(-1)),
        ("connect/exit_on_failure", json!(false)),
        ("transport/unicast/max_sessions", json!(MAX_SESSIONS)),
        // One object: Zenoh cannot set a key inside an absent optional table.
        (
            "connect/retry",
            json!({
                "period_init_ms": RETRY_INIT_MS,
                "period_max_ms": RETRY_MAX_MS,
                "period_increase_factor": 2,
            }),
        ),
    ]
}

/// A whole Zenoh JSON5 configuration made of [`zenoh_settings`] (all other
/// keys keep Zenoh's defaults).
pub fn render_zenoh_json5(endpoints: &ZenohEndpoints, mode: ZenohMode) -> String {
    let mut root = Map::new();
    for (path, value) in zenoh_settings(endpoints, mode) {
        let mut node = &mut root;
        let mut parts = path.split('/').peekable();
        while let Some(part) = parts.next() {
            if parts.peek().is_none() {
                node.insert(part.to_owned(), value.clone());
            } else {
                let child = node
                    .entry(part.to_owned())
                    .or_insert_with(|| Value::Object(Map::new()));
                if !child.is_object() {
                    *child = Value::Object(Map::new());
                }
                node = match child {
                    Value::Object(m) => m,
                    _ => unreachable!("made an object just above"),
                };
            }
        }
    }
    // `{:#}` is serde_json's own indented form of a value, which cannot fail.
    let body = format!("{:#}", Value::Object(root));
    format!("// Rendered by hri from its TOML configuration; scouting is off.\n{body}\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_explicit_endpoints_with_scouting_off() {
        let e = ZenohEndpoints::connecting(&["tcp/127.0.0.1:7447".into()]);
        let text = render_zenoh_json5(&e, ZenohMode::Peer);
        let body: Value = serde_json::from_str(text.split_once('\n').unwrap().1).unwrap();
        assert_eq!(body["mode"], "peer");
        assert_eq!(body["scouting"]["multicast"]["enabled"], false);
        assert_eq!(body["scouting"]["gossip"]["enabled"], false);
        assert_eq!(body["transport"]["unicast"]["max_sessions"], MAX_SESSIONS);
        assert_eq!(body["connect"]["endpoints"][0], "tcp/127.0.0.1:7447");
        assert_eq!(body["listen"]["endpoints"], json!([]));
        assert_eq!(
            body["connect"]["retry"]["period_max_ms"],
            json!(RETRY_MAX_MS)
        );
    }
}
