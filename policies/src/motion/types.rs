//! The small value types of the motion abstraction (points, samples, segments, landmarks, formations).
//!
//! These are local on purpose: the session-record types in hri-shared may
//! evolve separately; converting is a few lines at the edge.

use serde::{Deserialize, Serialize};

pub use hri_shared::geometry::{Point, Pose};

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

/// What a landmark is; formations need the kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LandmarkKind {
    /// The entrance.
    Door,
    /// The service counter: a clerk here with the customer elsewhere is waiting.
    Counter,
    /// A product display; its `pos` is the product itself.
    Display,
    /// Any other named area.
    Area,
}

/// A named semantic place of a store layout (spec: lowercase snake_case id).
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

/// The kind of spatial formation of customer and clerk (thesis 2.4.2.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FormationKind {
    /// Both at the same product.
    PresentObject,
    /// Close to each other, not at a product.
    FaceToFace,
    /// The clerk at the service counter, the customer not.
    Waiting,
    /// None of the three.
    None,
}

impl FormationKind {
    /// Every kind, in [`FormationKind::index`] order.
    pub const ALL: [FormationKind; 4] = [
        FormationKind::PresentObject,
        FormationKind::FaceToFace,
        FormationKind::Waiting,
        FormationKind::None,
    ];
    /// Position in [`FormationKind::ALL`] (0..4): a confusion-matrix row or column.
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
    /// Which formation.
    pub kind: FormationKind,
    /// The product for `present_object`, `None` otherwise.
    pub target: Option<String>,
}

impl Formation {
    /// Presenting `product`.
    pub fn present_object(product: &str) -> Self {
        Self {
            kind: FormationKind::PresentObject,
            target: Some(product.to_string()),
        }
    }
    /// Face to face, no target.
    pub fn face_to_face() -> Self {
        Self {
            kind: FormationKind::FaceToFace,
            target: None,
        }
    }
    /// Waiting, no target.
    pub fn waiting() -> Self {
        Self {
            kind: FormationKind::Waiting,
            target: None,
        }
    }
    /// No formation, no target.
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
