//! The small value types of the motion abstraction (samples, segments,
//! landmarks, motion states). Formations and landmark kinds are the
//! record's and the store layout's own types, so a formation computed here
//! goes into a record unchanged.

use serde::{Deserialize, Serialize};

pub use hri_shared::config::LandmarkKind;
pub use hri_shared::geometry::{Point, Pose};
pub use hri_shared::record::{Formation, FormationKind};

/// One tracker observation of one person.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrackSample {
    /// Seconds, sensor clock.
    pub t: f64,
    /// Metres, store map frame.
    pub x: f64,
    /// Metres, store map frame.
    pub y: f64,
}

impl TrackSample {
    /// The sample at time `t` (s) and position `(x, y)` (m).
    pub const fn new(t: f64, x: f64, y: f64) -> Self {
        Self { t, x, y }
    }
    /// The position, without the time.
    pub fn pos(&self) -> Point {
        Point::new(self.x, self.y)
    }
    /// Neither time nor coordinate is NaN or infinite.
    pub fn is_finite(&self) -> bool {
        self.t.is_finite() && self.x.is_finite() && self.y.is_finite()
    }
}

/// Whose motion a calibration describes: the thesis fits each role apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// The customer.
    Customer,
    /// The clerk (human or robot).
    Shopkeeper,
}

/// Which side of the speed threshold a segment is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SegmentKind {
    /// Smoothed speed at or below the threshold (0.55 m/s in the thesis).
    Stopped,
    /// Smoothed speed above the threshold.
    Moving,
}

/// A maximal run of samples on one side of the speed threshold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    /// Stopped or moving.
    pub kind: SegmentKind,
    /// Time of the first and last sample of the run.
    pub t0: f64,
    /// Time of the last sample, seconds.
    pub t1: f64,
    /// Indices into the input slice of the first and last sample (inclusive).
    pub start: usize,
    /// Index of the last sample (inclusive).
    pub end: usize,
    /// Mean position of the run's samples.
    pub mean: Point,
}

/// A named semantic place of a store layout (spec: lowercase snake_case id).
///
/// Not the layout's own [`hri_shared::config::Landmark`], on purpose: this
/// is the calibration file's form (`docs/calibration.md`: `pos` as one
/// point, no `facing`, unknown fields accepted), while the store file's
/// `[[landmark]]` rejects unknown keys and has `x`, `y` and `facing`.
/// Making them one type would change `hri.motion-calibration/1` (a /2 and
/// a reader of both) and either loosen the store file's key check or keep
/// a second type for the file after all; `abstraction::landmarks_of` is
/// the one conversion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Landmark {
    /// snake_case id; a display's is its product's.
    pub id: String,
    /// Door, counter, display or area.
    pub kind: LandmarkKind,
    /// Metres, store map frame.
    pub pos: Point,
}

impl Landmark {
    /// The landmark `id` of `kind` at `(x, y)` (m).
    pub fn new(id: &str, kind: LandmarkKind, x: f64, y: f64) -> Self {
        Self {
            id: id.to_string(),
            kind,
            pos: Point::new(x, y),
        }
    }
}

/// The landmark closest to `p`; `None` when there is none or `p` is not finite.
pub fn nearest_landmark(landmarks: &[Landmark], p: Point) -> Option<&Landmark> {
    if !p.is_finite() {
        return None;
    }
    landmarks
        .iter()
        .min_by(|a, b| a.pos.dist(p).total_cmp(&b.pos.dist(p)))
}

/// The kind of the landmark called `id`, if the layout has it.
pub fn landmark_kind(landmarks: &[Landmark], id: &str) -> Option<LandmarkKind> {
    landmarks.iter().find(|l| l.id == id).map(|l| l.kind)
}

/// A participant's abstracted motion state (spec: stopped -> `at`; moving ->
/// `from` the last stop, `to` the target or `None` while unknown).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "state", rename_all = "snake_case")]
pub enum SpatialState {
    /// Standing at a landmark.
    Stopped {
        /// The landmark's id.
        at: String,
    },
    /// Walking.
    Moving {
        /// The last stop, `None` when the track has had none yet.
        from: Option<String>,
        /// The target, `None` while unknown.
        to: Option<String>,
    },
}

impl SpatialState {
    /// The landmark the person stands at, when stopped.
    pub fn at(&self) -> Option<&str> {
        match self {
            SpatialState::Stopped { at } => Some(at),
            SpatialState::Moving { .. } => None,
        }
    }
    /// The motion target, when moving and known.
    pub fn to(&self) -> Option<&str> {
        match self {
            SpatialState::Moving { to, .. } => to.as_deref(),
            SpatialState::Stopped { .. } => None,
        }
    }
}
