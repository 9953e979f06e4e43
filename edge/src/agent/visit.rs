//! The end of a visit: its record from the abstraction (with the store's
//! calibration) and its MCAP flushed, to be closed once the record is
//! queued (`Produced::open_log`).

use hri_policies::abstraction::{AbstractParams, abstract_session};
use hri_shared::config::EdgeMode;
use hri_shared::record::Session;
use sha2::{Digest, Sha256};

use super::{Agent, Produced, Visit};

/// `<id>/<16 hex digits from the OS>`: the bridge's visit ids are
/// predictable (a date and a counter), and the learner keeps the first
/// record under an id, so a forger could claim a visit's id before the
/// edge sends it. 64 random bits cannot be guessed ahead. The visit log
/// keeps the bridge's id, a prefix of the record's.
pub(crate) fn unguessable(id: &str, seed: Option<u64>) -> String {
    if let Some(seed) = seed {
        let mut h = Sha256::new();
        h.update(seed.to_le_bytes());
        h.update(id.as_bytes());
        return format!("{id}/{}", hri_shared::signing::hex(&h.finalize()[..8]));
    }
    let mut r = [0u8; 8];
    match getrandom::fill(&mut r) {
        Ok(()) => format!("{id}/{}", hri_shared::signing::hex(&r)),
        Err(e) => {
            tracing::warn!("no random bytes for the record id of {id}: {e}");
            id.to_owned()
        }
    }
}

impl Agent {
    pub(super) fn finish(&mut self, out: &mut Produced) {
        let Some(mut v) = self.visit.take() else {
            return;
        };
        out.record = self.record(&mut v);
        if let Some(s) = &out.record {
            for a in &s.actions {
                Self::log(&mut self.stats, &mut v, |l| l.action(a));
            }
        }
        if out.record.is_some() {
            // Closed by whoever queues the record, after it is durable.
            Self::log(&mut self.stats, &mut v, |l| l.flush_chunk());
            out.open_log = v.mcap.take();
        } else if let Some(l) = v.mcap.take() {
            match l.close() {
                Ok(p) => out.log = Some(p),
                Err(e) => {
                    self.stats.log_errors += 1;
                    tracing::warn!("visit log {}: {e}", v.id);
                }
            }
        }
    }

    fn record(&mut self, v: &mut Visit) -> Option<Session> {
        let Some(cal) = &self.setup.calibration else {
            self.stats.record_failures += 1;
            if !self.warned_no_calibration {
                self.warned_no_calibration = true;
                tracing::warn!(
                    "no motion calibration configured: visits are not recorded (fit one with `hri abstract --fit-calibration`)"
                );
            }
            return None;
        };
        let params = AbstractParams {
            robot: (self.setup.mode == EdgeMode::Serve).then(|| self.setup.robot.clone()),
            ..AbstractParams::default()
        };
        match abstract_session(&v.input, cal, &params) {
            Ok(a) => {
                self.stats.records += 1;
                let mut s = a.session;
                s.header.session = unguessable(&s.header.session, self.setup.record_id_seed);
                Some(s)
            }
            Err(e) => {
                self.stats.record_failures += 1;
                tracing::warn!("visit {}: no record: {e}", v.id);
                let t = v.last_t;
                Self::log(&mut self.stats, v, |l| {
                    l.warn(t, &format!("no record: {e}"))
                });
                None
            }
        }
    }
}
