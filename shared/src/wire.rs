//! The record-ingest protocol between an edge and the fleet learner, and
//! the edge's on-disk outbox entry.
//!
//! An edge sends a finished record as a Zenoh query on
//! `<prefix>/<store>/<robot>/record/<session>` whose payload is the
//! envelope-encoded [`Session`](crate::record::Session). The learner
//! answers with one [`IngestReply`], and only once the record is durably
//! stored (or known to be). A transient learner failure (a full disk, say)
//! is a Zenoh error reply instead: the record was neither stored nor judged,
//! so the edge keeps it and retries.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::envelope::Wire;

/// The learner's verdict on one record.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum IngestReply {
    /// Written and fsynced (file, folder and index) before this reply.
    Stored,
    /// A record with this session id is already stored; the new copy was
    /// ignored, not rewritten. The edge may forget it like a stored one.
    Duplicate,
    /// The record is not valid and was not stored; sending it again gives
    /// the same answer, so the edge sets it aside with the reason.
    Rejected {
        /// The first record problems, for the edge's `<seq>.reason.txt`.
        reason: String,
    },
}

impl Wire for IngestReply {
    const SCHEMA: &'static str = "hri.ingest-reply";
    const VERSION: u16 = 1;
}

/// One file of an edge's outbox: the key to send to and the exact payload,
/// so that an entry that cannot even be decoded (a test's garbage bytes,
/// a record of a future version) still reaches the learner's judgement and
/// is never silently lost.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct OutboxEntry {
    /// The Zenoh key to query, `<prefix>/<store>/<robot>/record/<session>`.
    pub key: String,
    /// The query payload, byte for byte (normally an `hri.session` envelope).
    pub payload: Vec<u8>,
}

impl Wire for OutboxEntry {
    const SCHEMA: &'static str = "hri.outbox-entry";
    const VERSION: u16 = 1;
}

/// The learner's announcement of which model version each robot should
/// run, published on `<prefix>/fleet/rollout` whenever it changes and
/// served there too, so an edge that starts late asks for it.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Rollout {
    /// Grows with every change, so an edge can ignore an older copy that
    /// arrives after a newer one.
    pub seq: u64,
    /// The version this announcement is about (the one being rolled out,
    /// or rolled back to).
    pub version: Option<String>,
    /// Desired version per `store/robot`, overriding `default`.
    pub targets: BTreeMap<String, String>,
    /// Desired version of everyone not in `targets` (`None`: no model yet).
    pub default: Option<String>,
}

impl Rollout {
    /// The version robot `store/robot` should run: its target, else the
    /// default; `None` when neither is set.
    pub fn desired(&self, store: &str, robot: &str) -> Option<&str> {
        self.targets
            .get(&format!("{store}/{robot}"))
            .or(self.default.as_ref())
            .map(String::as_str)
    }
}

impl Wire for Rollout {
    const SCHEMA: &'static str = "hri.rollout";
    const VERSION: u16 = 1;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envelope::{EnvelopeError, decode, encode};

    #[test]
    fn replies_round_trip_and_are_not_mistaken_for_entries() {
        for r in [
            IngestReply::Stored,
            IngestReply::Duplicate,
            IngestReply::Rejected {
                reason: "line 3: `t`: time goes backwards".into(),
            },
        ] {
            let bytes = encode(&r);
            assert_eq!(decode::<IngestReply>(&bytes).unwrap(), r);
            assert!(matches!(
                decode::<OutboxEntry>(&bytes),
                Err(EnvelopeError::WrongSchema { .. })
            ));
        }
        let e = OutboxEntry {
            key: "hri/s/r/record/x".into(),
            payload: vec![0, 1, 255],
        };
        assert_eq!(decode::<OutboxEntry>(&encode(&e)).unwrap(), e);
    }

    #[test]
    fn rollout_targets_override_the_default() {
        let r = Rollout {
            seq: 3,
            version: Some("v2".into()),
            targets: BTreeMap::from([("s/r1".into(), "v2".into())]),
            default: Some("v1".into()),
        };
        assert_eq!(r.desired("s", "r1"), Some("v2"));
        assert_eq!(r.desired("s", "r2"), Some("v1"));
        assert_eq!(Rollout::default().desired("s", "r1"), None);
        assert_eq!(decode::<Rollout>(&encode(&r)).unwrap(), r);
    }
}
