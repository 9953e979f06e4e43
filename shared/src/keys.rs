//! Builders of the Zenoh key expressions of DESIGN.md, so no crate spells a
//! key by hand. Every id is checked, so a key never carries a wildcard by
//! accident.
//!
//! ```text
//! <prefix>/<store>/<robot>/record/<session>   a finished session record
//! <prefix>/<store>/<robot>/action             live actions and decisions
//! <prefix>/<store>/<robot>/status             queryable, JSON
//! <prefix>/<store>/<robot>/alive              liveliness token
//! <prefix>/<store>/<robot>/cmd/<verb>         robot commands, JSON
//! <prefix>/<store>/sensors/<stream>           live sensor input, JSON
//! <prefix>/fleet/model/<version>              queryable serving a bundle
//! <prefix>/fleet/rollout                      desired model versions
//! ```

use crate::ids::{self, IdError};

/// The default key prefix.
pub const DEFAULT_PREFIX: &str = "hri";

/// Store ids that would collide with the fleet's own keys.
const RESERVED_STORES: &[&str] = &["fleet"];

/// Key builder for one prefix.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Keys {
    prefix: String,
}

impl Default for Keys {
    fn default() -> Self {
        Self {
            prefix: DEFAULT_PREFIX.to_owned(),
        }
    }
}

impl Keys {
    /// A prefix of one or more chunks, e.g. `hri` or `acme/hri`.
    pub fn new(prefix: &str) -> Result<Self, IdError> {
        for chunk in prefix.split('/') {
            ids::check_chunk("key prefix", chunk)?;
        }
        Ok(Self {
            prefix: prefix.to_owned(),
        })
    }

    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    fn robot_key(&self, store: &str, robot: &str, rest: &str) -> Result<String, IdError> {
        check_store(store)?;
        ids::check_chunk("robot", robot)?;
        Ok(format!("{}/{store}/{robot}/{rest}", self.prefix))
    }

    pub fn record(&self, store: &str, robot: &str, session: &str) -> Result<String, IdError> {
        ids::check_session(session)?;
        self.robot_key(store, robot, &format!("record/{session}"))
    }

    pub fn action(&self, store: &str, robot: &str) -> Result<String, IdError> {
        self.robot_key(store, robot, "action")
    }

    pub fn status(&self, store: &str, robot: &str) -> Result<String, IdError> {
        self.robot_key(store, robot, "status")
    }

    pub fn alive(&self, store: &str, robot: &str) -> Result<String, IdError> {
        self.robot_key(store, robot, "alive")
    }

    pub fn cmd(&self, store: &str, robot: &str, verb: &str) -> Result<String, IdError> {
        ids::check_chunk("command verb", verb)?;
        self.robot_key(store, robot, &format!("cmd/{verb}"))
    }

    pub fn sensors(&self, store: &str, stream: &str) -> Result<String, IdError> {
        check_store(store)?;
        ids::check_chunk("sensor stream", stream)?;
        Ok(format!("{}/{store}/sensors/{stream}", self.prefix))
    }

    /// Every sensor stream of one store, for a live source.
    pub fn sensors_all(&self, store: &str) -> Result<String, IdError> {
        check_store(store)?;
        Ok(format!("{}/{store}/sensors/*", self.prefix))
    }

    pub fn model(&self, version: &str) -> Result<String, IdError> {
        ids::check_chunk("model version", version)?;
        Ok(format!("{}/fleet/model/{version}", self.prefix))
    }

    pub fn rollout(&self) -> String {
        format!("{}/fleet/rollout", self.prefix)
    }

    /// Subscribes to the records of every store and robot.
    pub fn all_records(&self) -> String {
        format!("{}/*/*/record/**", self.prefix)
    }

    /// Every status queryable, for `hri fleet status`.
    pub fn all_status(&self) -> String {
        format!("{}/*/*/status", self.prefix)
    }

    /// Every liveliness token.
    pub fn all_alive(&self) -> String {
        format!("{}/*/*/alive", self.prefix)
    }
}

fn check_store(store: &str) -> Result<(), IdError> {
    ids::check_chunk("store", store)?;
    if RESERVED_STORES.contains(&store) {
        return Err(IdError::BadChar {
            what: "store",
            id: store.to_owned(),
            ch: store.chars().next().unwrap_or(' '),
            expected: "a store id other than the reserved `fleet`",
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_follow_the_design_layout() {
        let k = Keys::default();
        assert_eq!(
            k.record("store-a", "r1", "store-a/20261213/0007").unwrap(),
            "hri/store-a/r1/record/store-a/20261213/0007"
        );
        assert_eq!(k.status("store-a", "r1").unwrap(), "hri/store-a/r1/status");
        assert_eq!(k.cmd("s", "r", "say").unwrap(), "hri/s/r/cmd/say");
        assert_eq!(k.sensors("s", "tracks").unwrap(), "hri/s/sensors/tracks");
        assert_eq!(k.sensors_all("s").unwrap(), "hri/s/sensors/*");
        assert_eq!(k.model("v3").unwrap(), "hri/fleet/model/v3");
        assert_eq!(k.rollout(), "hri/fleet/rollout");
        assert_eq!(
            Keys::new("acme/hri").unwrap().alive("s", "r").unwrap(),
            "acme/hri/s/r/alive"
        );
    }

    #[test]
    fn bad_ids_never_make_a_key() {
        let k = Keys::default();
        assert!(k.status("*", "r").is_err());
        assert!(k.status("s", "$r").is_err());
        assert!(k.status("s/x", "r").is_err());
        assert!(k.status("", "r").is_err());
        assert!(k.status("fleet", "r").is_err());
        assert!(k.record("s", "r", "a/**").is_err());
        assert!(k.model("v1/x").is_err());
        assert!(Keys::new("hri/").is_err());
        assert!(k.status(&"s".repeat(65), "r").is_err());
    }
}
