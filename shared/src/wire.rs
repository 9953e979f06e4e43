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
    /// The same record (byte for byte, from the same robot) is already
    /// stored; the copy was ignored. The edge may forget it like a stored
    /// one.
    Duplicate,
    /// A different record under a session id already stored (a forgery
    /// sent first, or a clash of ids): the stored one was not touched, the
    /// new one is kept aside at the learner for the operator. The edge
    /// keeps its copy (set aside with the reason) and does not resend it.
    Conflict {
        /// What differs, and where the new record was kept.
        reason: String,
    },
    /// The record is not valid and was not stored; sending it again gives
    /// the same answer, so the edge sets it aside with the reason.
    Rejected {
        /// The first record problems, for the edge's `<seq>.reason.txt`.
        reason: String,
    },
}

impl Wire for IngestReply {
    const SCHEMA: &'static str = "hri.ingest-reply";
    const VERSION: u16 = 2;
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
/// served there too, so an edge that starts late asks for it. It travels
/// signed ([`SignedRollout`]).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Rollout {
    /// Grows with every change, so an edge can ignore an older copy that
    /// arrives after a newer one (a replay). The learner never issues one
    /// below the clock's microseconds, so restoring its state from a
    /// backup cannot rewind it.
    pub seq: u64,
    /// The version this announcement is about (the one being rolled out,
    /// or rolled back to).
    pub version: Option<String>,
    /// Desired version per `store/robot`, overriding `default`.
    pub targets: BTreeMap<String, String>,
    /// Desired version of everyone not in `targets` (`None`: no model yet).
    pub default: Option<String>,
    /// Some robot is sent back to an older version than the newest the
    /// learner ever announced (a rollback, a failed trial). Without it an
    /// edge refuses to install a version older than the one it runs.
    pub rollback: bool,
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

/// A [`Rollout`] with the learner's signature over the fleet's prefix and
/// the announcement, so neither a forged one nor one of another fleet
/// that shares the key is followed.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SignedRollout {
    /// The announcement itself.
    pub rollout: Rollout,
    /// The signer's ed25519 public key (32 bytes).
    pub signer: Vec<u8>,
    /// Ed25519 over [`ROLLOUT_DOMAIN`], a zero byte, the prefix, a zero
    /// byte and the postcard of `rollout` (64 bytes).
    pub signature: Vec<u8>,
}

/// The domain string of rollout signatures: a signature over anything
/// else never verifies as an announcement.
pub const ROLLOUT_DOMAIN: &str = "hri.rollout/2";

fn rollout_message(prefix: &str, r: &Rollout) -> Vec<u8> {
    let mut m = prefix.as_bytes().to_vec();
    m.push(0);
    m.extend(crate::encode::postcard(r));
    m
}

impl SignedRollout {
    /// Signs `rollout` for the fleet under `prefix`.
    pub fn sign(prefix: &str, rollout: Rollout, signer: &crate::signing::Signer) -> Self {
        let signature = signer
            .sign(ROLLOUT_DOMAIN, &rollout_message(prefix, &rollout))
            .to_vec();
        Self {
            rollout,
            signer: signer.public().to_bytes().to_vec(),
            signature,
        }
    }

    /// The announcement, if a key in `trust` signed it for `prefix`.
    pub fn verify(
        &self,
        prefix: &str,
        trust: &crate::signing::Trust,
    ) -> Result<&Rollout, crate::signing::SignError> {
        trust.verify(
            "the rollout announcement",
            ROLLOUT_DOMAIN,
            &rollout_message(prefix, &self.rollout),
            &self.signer,
            &self.signature,
        )?;
        Ok(&self.rollout)
    }
}

impl Wire for SignedRollout {
    const SCHEMA: &'static str = "hri.rollout";
    const VERSION: u16 = 2;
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
            IngestReply::Conflict {
                reason: "another record is stored as s/1".into(),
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
            rollback: false,
        };
        assert_eq!(r.desired("s", "r1"), Some("v2"));
        assert_eq!(r.desired("s", "r2"), Some("v1"));
        assert_eq!(Rollout::default().desired("s", "r1"), None);
    }

    #[test]
    fn a_rollout_verifies_only_as_signed_and_for_its_prefix() {
        use crate::signing::{SignError, Signer, Trust};
        let learner = Signer::from_seed([1; 32]);
        let trust = Trust::new(vec![learner.public()]);
        let r = Rollout {
            seq: 5,
            version: Some("v2".into()),
            default: Some("v2".into()),
            ..Rollout::default()
        };
        let signed = SignedRollout::sign("hri", r.clone(), &learner);
        let back: SignedRollout = decode(&encode(&signed)).unwrap();
        assert_eq!(back.verify("hri", &trust), Ok(&r));
        assert!(
            back.verify("other", &trust).is_err(),
            "another fleet's prefix"
        );
        // A huge seq or an older version under the learner's signature.
        for edit in [
            |r: &mut Rollout| r.seq = u64::MAX,
            |r: &mut Rollout| r.default = Some("v1".into()),
            |r: &mut Rollout| r.rollback = true,
        ] {
            let mut f = back.clone();
            edit(&mut f.rollout);
            assert!(matches!(
                f.verify("hri", &trust),
                Err(SignError::BadSignature { .. })
            ));
        }
        let forged = SignedRollout::sign("hri", r, &Signer::from_seed([2; 32]));
        assert!(matches!(
            forged.verify("hri", &trust),
            Err(SignError::UnknownSigner { .. })
        ));
    }
}
