//! Motion abstraction: segmentation, stopping locations, typical trajectories, formations (thesis ch. 2.4.3).
//!
//! Offline, [`Calibration::fit`] turns raw tracker data (20 Hz, noisy, with
//! dropouts) into per-role stopping locations (k-means, named by the nearest
//! landmark so records stay layout-independent) and typical trajectories
//! (k-medoids under DTW). Online, [`TargetEstimator`] matches a customer's
//! trajectory so far against those typical trajectories. [`formation()`] and
//! [`target_formation_by_lookahead`] name the spatial formation of a pair;
//! [`robot_goal`] turns a target formation back into a pose (ch. 2.4.4.4).
//!
//! Everything here is pure: time comes from the samples, randomness from the
//! caller's generator.

// Private parts, one path per item (the ripgrep crates' shape), read as
// `motion::segment`, `motion::TargetEstimator`. `synth` stays a namespace:
// the synthetic walks of tests and benches, kept apart from the method.
mod calibration;
mod dtw;
mod formation;
mod kmeans;
mod kmedoids;
mod metrics;
mod proxemics;
mod segment;
pub mod synth;
mod target;
mod track;
mod types;

pub use calibration::{
    Calibration, MotionConfig, RoleCalibration, StoppingLocation, TypicalTrajectory,
};
pub use dtw::{DtwParams, dtw, dtw_open_end, resample};
pub use formation::{
    FormationParams, FormationRule, Person, formation, target_formation_by_lookahead,
};
pub use kmeans::{KMeans, kmeans};
pub use kmedoids::{DistMatrix, KMedoids, kmedoids};
pub use metrics::{FormationScore, MoveTruth, target_hit_rate};
pub use proxemics::{ProxemicsParams, robot_goal};
pub use segment::{SegmentConfig, segment};
pub use target::{Estimate, TargetEstimator, TargetParams, shares};
pub use track::{AbstractTrack, StateSpan};
pub use types::{
    Formation, FormationKind, Landmark, LandmarkKind, Point, Pose, Role, Segment, SegmentKind,
    SpatialState, TrackSample, landmark_kind, nearest_landmark,
};

/// What can go wrong when fitting or using a motion calibration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MotionError {
    /// Fitting needs at least one landmark.
    #[error("no landmarks given: stopping locations cannot be named")]
    NoLandmarks,
    /// This role's tracks never stop.
    #[error("role {0:?}: the tracks contain no stopped segment, so there is no stopping location")]
    NoStops(Role),
    /// The calibration has no entry for this role.
    #[error("role {0:?} is not in the calibration")]
    MissingRole(Role),
    /// A [`MotionConfig`] value out of range (which one, in words).
    #[error("invalid motion config: {0}")]
    Config(String),
}
