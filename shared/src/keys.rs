//! Builders of the Zenoh key expressions of `docs/wire.md`, so no crate spells a
//! key by hand. Every id is checked, so a key never carries a wildcard by
//! accident.
//!
//! ```text
//! <prefix>/<store>/<robot>/record/<session>   a finished session record
//! <prefix>/<store>/<robot>/action             live actions and decisions
//! <prefix>/<store>/<robot>/status             queryable, JSON
//! <prefix>/<store>/<robot>/alive              liveliness token
//! <prefix>/<store>/<robot>/cmd/<verb>         robot commands, JSON
//! <prefix>/<store>/<robot>/feedback           the robot's pose and speech, JSON
//! <prefix>/<store>/sensors/<stream>           live sensor input, JSON
//! <prefix>/fleet/model/<version>              queryable serving a bundle
//! <prefix>/fleet/rollout                      desired model versions
//! <prefix>/fleet/admin/<verb>                  operator commands, JSON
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

    /// The prefix, without a trailing `/`.
    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    fn robot_key(&self, store: &str, robot: &str, rest: &str) -> Result<String, IdError> {
        check_store(store)?;
        ids::check_chunk("robot", robot)?;
        Ok(format!("{}/{store}/{robot}/{rest}", self.prefix))
    }

    /// `<p>/<store>/<robot>/record/<session>`: the ingest query of one
    /// record. Every id is checked; the store may not be `fleet`.
    pub fn record(&self, store: &str, robot: &str, session: &str) -> Result<String, IdError> {
        ids::check_session(session)?;
        self.robot_key(store, robot, &format!("record/{session}"))
    }

    /// `<p>/<store>/<robot>/action`: reserved, unused in this version.
    pub fn action(&self, store: &str, robot: &str) -> Result<String, IdError> {
        self.robot_key(store, robot, "action")
    }

    /// `<p>/<store>/<robot>/status`: the edge's status queryable.
    pub fn status(&self, store: &str, robot: &str) -> Result<String, IdError> {
        self.robot_key(store, robot, "status")
    }

    /// `<p>/<store>/<robot>/alive`: the edge's liveliness token.
    pub fn alive(&self, store: &str, robot: &str) -> Result<String, IdError> {
        self.robot_key(store, robot, "alive")
    }

    /// `<p>/<store>/<robot>/cmd/<verb>`: a robot command publisher.
    pub fn cmd(&self, store: &str, robot: &str, verb: &str) -> Result<String, IdError> {
        ids::check_chunk("command verb", verb)?;
        self.robot_key(store, robot, &format!("cmd/{verb}"))
    }

    /// `<p>/<store>/<robot>/feedback`: what the robot's body reports.
    pub fn feedback(&self, store: &str, robot: &str) -> Result<String, IdError> {
        self.robot_key(store, robot, "feedback")
    }

    /// `<p>/<store>/sensors/<stream>` (`session`, `tracks` or `speech`).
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

    /// `<p>/fleet/model/<version>`: one bundle in the learner's registry.
    pub fn model(&self, version: &str) -> Result<String, IdError> {
        ids::check_chunk("model version", version)?;
        Ok(format!("{}/fleet/model/{version}", self.prefix))
    }

    /// `<p>/fleet/rollout`: the rollout announcement.
    pub fn rollout(&self) -> String {
        format!("{}/fleet/rollout", self.prefix)
    }

    /// Every model version, for the learner's registry queryable.
    pub fn all_models(&self) -> String {
        format!("{}/fleet/model/*", self.prefix)
    }

    /// The version named by a model key, if `key` is one.
    pub fn parse_model<'a>(&self, key: &'a str) -> Option<&'a str> {
        let v = key
            .strip_prefix(self.prefix.as_str())?
            .strip_prefix("/fleet/model/")?;
        ids::check_chunk("model version", v).ok()?;
        Some(v)
    }

    /// `<p>/fleet/admin/<verb>`: one admin command of the learner.
    pub fn admin(&self, verb: &str) -> Result<String, IdError> {
        ids::check_chunk("admin verb", verb)?;
        Ok(format!("{}/fleet/admin/{verb}", self.prefix))
    }

    /// Every admin verb, for the learner's admin queryable.
    pub fn all_admin(&self) -> String {
        format!("{}/fleet/admin/*", self.prefix)
    }

    /// The verb named by an admin key, if `key` is one.
    pub fn parse_admin<'a>(&self, key: &'a str) -> Option<&'a str> {
        key.strip_prefix(self.prefix.as_str())?
            .strip_prefix("/fleet/admin/")
            .filter(|v| ids::check_chunk("admin verb", v).is_ok())
    }

    /// The store and robot of a status or liveliness key.
    pub fn parse_robot_key<'a>(&self, key: &'a str, last: &str) -> Option<(&'a str, &'a str)> {
        let rest = key.strip_prefix(self.prefix.as_str())?.strip_prefix('/')?;
        let mut parts = rest.split('/');
        let (Some(store), Some(robot), Some(l), None) =
            (parts.next(), parts.next(), parts.next(), parts.next())
        else {
            return None;
        };
        (l == last && check_store(store).is_ok() && ids::check_chunk("robot", robot).is_ok())
            .then_some((store, robot))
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

/// The parts of a record key, as parsed by [`Keys::parse_record`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordKey {
    /// The store chunk.
    pub store: String,
    /// The robot chunk.
    pub robot: String,
    /// Everything after `record/`, possibly several chunks.
    pub session: String,
}

/// A key that is not a record key of this prefix.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum KeyError {
    /// The key does not have the record key's shape under this prefix.
    #[error("key {key:?} is not a record key: expected {expected}")]
    NotARecordKey {
        /// The key as received.
        key: String,
        /// The expected shape, with this prefix.
        expected: String,
    },
    /// The shape is right but an id in it is not valid.
    #[error("key {key:?}: {source}")]
    BadId {
        /// The key as received.
        key: String,
        /// Which id and why.
        source: IdError,
    },
}

impl Keys {
    /// Splits `<prefix>/<store>/<robot>/record/<session>` and checks every
    /// id, so the ingest side can compare the key with the record header.
    pub fn parse_record(&self, key: &str) -> Result<RecordKey, KeyError> {
        let not = || KeyError::NotARecordKey {
            key: key.to_owned(),
            expected: format!("{}/<store>/<robot>/record/<session>", self.prefix),
        };
        let rest = key
            .strip_prefix(self.prefix.as_str())
            .and_then(|r| r.strip_prefix('/'))
            .ok_or_else(not)?;
        let mut parts = rest.splitn(4, '/');
        let (Some(store), Some(robot), Some("record"), Some(session)) =
            (parts.next(), parts.next(), parts.next(), parts.next())
        else {
            return Err(not());
        };
        let bad = |source| KeyError::BadId {
            key: key.to_owned(),
            source,
        };
        check_store(store).map_err(bad)?;
        ids::check_chunk("robot", robot).map_err(bad)?;
        ids::check_session(session).map_err(bad)?;
        Ok(RecordKey {
            store: store.to_owned(),
            robot: robot.to_owned(),
            session: session.to_owned(),
        })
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
        assert_eq!(k.parse_model("hri/fleet/model/v3"), Some("v3"));
        assert_eq!(k.parse_model("hri/fleet/model/v3/x"), None);
        assert_eq!(k.admin("status").unwrap(), "hri/fleet/admin/status");
        assert_eq!(k.parse_admin("hri/fleet/admin/rollback"), Some("rollback"));
        assert_eq!(
            k.parse_robot_key("hri/s/r/status", "status"),
            Some(("s", "r"))
        );
        assert_eq!(k.parse_robot_key("hri/s/r/alive", "status"), None);
        assert_eq!(k.parse_robot_key("hri/fleet/r/alive", "alive"), None);
        assert_eq!(
            Keys::new("acme/hri").unwrap().alive("s", "r").unwrap(),
            "acme/hri/s/r/alive"
        );
    }

    #[test]
    fn record_keys_parse_back() {
        let k = Keys::new("acme/hri").unwrap();
        let key = k.record("store-a", "r1", "store-a/2026/0007").unwrap();
        assert_eq!(
            k.parse_record(&key).unwrap(),
            RecordKey {
                store: "store-a".into(),
                robot: "r1".into(),
                session: "store-a/2026/0007".into(),
            }
        );
        for bad in [
            "hri/store-a/r1/record/x",
            "acme/hri/store-a/r1/status",
            "acme/hri/store-a/r1/record/",
            "acme/hri/st*re/r1/record/x",
            "acme/hri/fleet/r1/record/x",
            "acme/hrix/s/r/record/x",
        ] {
            assert!(k.parse_record(bad).is_err(), "{bad}");
        }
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
