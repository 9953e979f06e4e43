//! A store's motion calibration as a file: fitted once on many logs, then
//! reused by every later abstraction of that store.
//!
//! JSON, because only hri tools read it and a person may want to look at
//! the stopping locations; the type stays here (not hri-shared) because
//! every reader (ops, the edge agent) already depends on hri-policies.

use std::collections::BTreeMap;

use hri_shared::config::StoreLayout;
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::AbstractError;
use super::convert::landmarks_of;
use super::input::SessionLog;
use crate::motion::{Calibration, MotionConfig};
use crate::motion::{Landmark, Role};

/// The `format` value this version reads and writes.
pub const CALIBRATION_FORMAT: &str = "hri.motion-calibration/1";

/// A store's calibration file (`docs/calibration.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoreCalibration {
    /// Always [`CALIBRATION_FORMAT`]; checked by [`StoreCalibration::from_json`].
    pub format: String,
    /// The store id; a reader refuses another store's file.
    pub store: String,
    /// The layout's landmarks at fit time (formations need their kinds).
    pub landmarks: Vec<Landmark>,
    /// How many logs it was fitted on.
    pub logs: usize,
    /// The fitted segmentation, DTW settings and both roles.
    pub calibration: Calibration,
}

impl StoreCalibration {
    /// Fits stopping locations and typical trajectories of both roles.
    pub fn fit<R: Rng + ?Sized>(
        store: &StoreLayout,
        logs: &[SessionLog],
        cfg: &MotionConfig,
        rng: &mut R,
    ) -> Result<Self, AbstractError> {
        if logs.is_empty() {
            return Err(AbstractError::NoLogs);
        }
        let landmarks = landmarks_of(store);
        let mut tracks: BTreeMap<Role, Vec<Vec<_>>> = BTreeMap::new();
        for l in logs {
            for (role, t) in [(Role::Customer, &l.customer), (Role::Shopkeeper, &l.clerk)] {
                if !t.is_empty() {
                    tracks.entry(role).or_default().push(t.clone());
                }
            }
        }
        for role in [Role::Customer, Role::Shopkeeper] {
            if !tracks.contains_key(&role) {
                return Err(AbstractError::NoTrack(role));
            }
        }
        let calibration = Calibration::fit(&tracks, &landmarks, cfg, rng)?;
        Ok(Self {
            format: CALIBRATION_FORMAT.to_owned(),
            store: store.store.clone(),
            landmarks,
            logs: logs.len(),
            calibration,
        })
    }

    /// The file's bytes: pretty-printed JSON.
    pub fn to_json(&self) -> Vec<u8> {
        hri_shared::encode::json_pretty(self)
    }

    /// Parses a calibration file and checks its format and store.
    pub fn from_json(bytes: &[u8], store: &str) -> Result<Self, AbstractError> {
        let c: Self =
            serde_json::from_slice(bytes).map_err(|e| AbstractError::BadFile(e.to_string()))?;
        if c.format != CALIBRATION_FORMAT {
            return Err(AbstractError::BadFile(format!(
                "format {:?}, expected {CALIBRATION_FORMAT:?}",
                c.format
            )));
        }
        if c.store != store {
            return Err(AbstractError::WrongStore {
                expected: store.to_owned(),
                found: c.store,
            });
        }
        for role in [Role::Customer, Role::Shopkeeper] {
            c.calibration.role(role)?;
        }
        if c.landmarks.is_empty() {
            return Err(AbstractError::BadFile("no landmarks".into()));
        }
        Ok(c)
    }
}
