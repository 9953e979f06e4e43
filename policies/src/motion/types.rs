//! The small value types of the motion abstraction (points, samples, segments, landmarks, formations).
//!
//! These are local on purpose: the session-record types in hri-shared may
//! evolve separately; converting is a few lines at the edge.

use serde::{Deserialize, Serialize};

pub use hri_shared::geometry::{Point, Pose};

/// One tracker observation of one person.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrackSample {
    pub t: f64,
    pub x: f64,
    pub y: f64,
}

impl TrackSample {
    pub const fn new(t: f64, x: f64, y: f64) -> Self {
        Self { t, x, y }
    }
    pub fn pos(&self) -> Point {
        Point::new(self.x, self.y)
    }
    pub fn is_finite(&self) -> bool {
        self.t.is_finite() && self.x.is_finite() && self.y.is_finite()
    }
}

/// Whose motion a calibration describes: the thesis fits each role apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    Customer,
    Shopkeeper,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SegmentKind {
    Stopped,
    Moving,
}

/// A maximal run of samples on one side of the speed threshold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    pub kind: SegmentKind,
    /// Time of the first and last sample of the run.
    pub t0: f64,
    pub t1: f64,
    /// Indices into the input slice of the first and last sample (inclusive).
    pub start: usize,
    pub end: usize,
    /// Mean position of the run's samples.
    pub mean: Point,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LandmarkKind {
    Door,
    Counter,
    /// A product display; its `pos` is the product itself.
    Display,
    Area,
}

/// A named semantic place of a store layout (spec: lowercase snake_case id).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Landmark {
    pub id: String,
    pub kind: LandmarkKind,
    pub pos: Point,
}

impl Landmark {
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

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FormationKind {
    PresentObject,
    FaceToFace,
    Waiting,
    None,
}

impl FormationKind {
    pub const ALL: [FormationKind; 4] = [
        FormationKind::PresentObject,
        FormationKind::FaceToFace,
        FormationKind::Waiting,
        FormationKind::None,
    ];
    pub fn index(self) -> usize {
        match self {
            FormationKind::PresentObject => 0,
            FormationKind::FaceToFace => 1,
            FormationKind::Waiting => 2,
            FormationKind::None => 3,
        }
    }
}

/// A spatial formation and its target: the product for `present_object`,
/// otherwise `None` (spec: session-record.md `formation`).
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Formation {
    pub kind: FormationKind,
    pub target: Option<String>,
}

impl Formation {
    pub fn present_object(product: &str) -> Self {
        Self {
            kind: FormationKind::PresentObject,
            target: Some(product.to_string()),
        }
    }
    pub fn face_to_face() -> Self {
        Self {
            kind: FormationKind::FaceToFace,
            target: None,
        }
    }
    pub fn waiting() -> Self {
        Self {
            kind: FormationKind::Waiting,
            target: None,
        }
    }
    pub fn none() -> Self {
        Self {
            kind: FormationKind::None,
            target: None,
        }
    }
}

/// A participant's abstracted motion state (spec: stopped -> `at`; moving ->
/// `from` the last stop, `to` the target or `None` while unknown).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "state", rename_all = "snake_case")]
pub enum SpatialState {
    Stopped {
        at: String,
    },
    Moving {
        from: Option<String>,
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
