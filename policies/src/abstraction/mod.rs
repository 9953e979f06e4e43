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

pub use convert::{landmarks_of, motion_formation, motion_state, record_formation, record_state};
pub use input::{SessionLog, Utterance};
pub use report::{AbstractionReport, FIELDS, FieldAgreement, match_actions, true_moves};
pub use session::{AbstractParams, Abstracted, abstract_session};
pub use store::{CALIBRATION_FORMAT, StoreCalibration};

use crate::motion::{MotionError, Role};

/// Why a log could not be abstracted or a calibration used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AbstractError {
    #[error("the log has no /hri/session begin event naming the session")]
    NoSession,
    #[error("the log has no usable {0:?} track: no tracker frame shows that role")]
    NoTrack(Role),
    #[error("a robot served but no robot id was given")]
    NoRobot,
    #[error("no calibration logs: nothing to fit on")]
    NoLogs,
    #[error("calibration is for store {found:?}, not {expected:?}")]
    WrongStore { expected: String, found: String },
    #[error("not a calibration file: {0}")]
    BadFile(String),
    #[error(transparent)]
    Motion(#[from] MotionError),
}
