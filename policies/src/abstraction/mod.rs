//! Abstraction of one session's sensor messages into a session record (thesis ch. 2.4.2-2.4.3).
//!
//! [`SessionLog`] gathers the messages of one visit into a customer track,
//! a clerk track and utterances; [`StoreCalibration`] fits the store's
//! stopping locations and typical trajectories once over many logs;
//! [`abstract_session`] turns one log into a [`hri_shared::record::Session`];
//! [`AbstractionReport`] scores produced records against a simulator's.
//!
//! Pure: the caller reads the MCAP files and writes the records.

mod convert;
mod input;
mod report;
mod session;
mod store;
mod tidy;

pub use convert::{landmarks_of, motion_state, record_state};
pub use input::{SessionLog, Utterance};
pub use report::{AbstractionReport, FIELDS, FieldAgreement, match_actions, true_moves};
pub use session::{AbstractParams, Abstracted, abstract_session};
pub use store::{CALIBRATION_FORMAT, StoreCalibration};

use crate::motion::{MotionError, Role};

/// Why a log could not be abstracted or a calibration used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AbstractError {
    /// No `begin` event, so the record would have no session id.
    #[error("the log has no /hri/session begin event naming the session")]
    NoSession,
    /// No tracker frame of the log (or of any calibration log) shows this role.
    #[error("the log has no usable {0:?} track: no tracker frame shows that role")]
    NoTrack(Role),
    /// The tracker saw a robot serve, and a human-robot record needs its id.
    #[error("a robot served but no robot id was given")]
    NoRobot,
    /// A calibration fit was asked for with no logs.
    #[error("no calibration logs: nothing to fit on")]
    NoLogs,
    /// The calibration file is another store's.
    #[error("calibration is for store {found:?}, not {expected:?}")]
    WrongStore {
        /// The store being abstracted.
        expected: String,
        /// The file's `store`.
        found: String,
    },
    /// The calibration file does not parse or fails a check (the reason).
    #[error("not a calibration file: {0}")]
    BadFile(String),
    /// Fitting or using the motion calibration failed.
    #[error(transparent)]
    Motion(#[from] MotionError),
}
