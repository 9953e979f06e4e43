//! The JSON an edge answers on its `<prefix>/<store>/<robot>/status`
//! queryable: what `hri fleet status` shows and what the rollout reads to
//! judge a canary. JSON, not postcard, so an operator can `z_get` it.

use serde::{Deserialize, Serialize};

/// One status answer (`docs/wire.md`, "Status JSON"); unknown fields are
/// accepted and there is no version field.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct RobotStatus {
    /// The edge's store id.
    pub store: String,
    /// The edge's robot id.
    pub robot: String,
    /// What the agent does: `collect`, `serve`, or `serve (waiting for a
    /// model)`; `starting` before its loop runs.
    pub mode: String,
    /// The installed model bundle's version, if any.
    pub model_version: Option<String>,
    /// Decisions taken since the process started.
    pub decisions: u64,
    /// Failed decisions (model errors) since the process started.
    pub errors: u64,
    /// Records waiting in the outbox, when the edge reports it.
    #[serde(default)]
    pub outbox_depth: Option<usize>,
    /// Seconds since the agent process started.
    pub uptime_secs: f64,
    /// Which running process answers (its Zenoh session id), so two agents
    /// started under one identity can tell each other apart; absent from
    /// edges older than this field.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub instance: Option<String>,
}
