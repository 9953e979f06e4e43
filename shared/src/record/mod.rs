//! The session record, version 1 (`docs/session-record.md`): one customer's
//! visit after abstraction, as a header and a time-ordered list of actions.
//!
//! The same types travel on Zenoh (postcard, inside an envelope) and sit on
//! disk as JSON Lines. Readers accept unknown extra fields and reject a
//! `record` value they do not know.

mod jsonl;
mod problem;
mod sample;
mod stats;
mod validate;

pub use jsonl::{
    FileRead, collect_record_files, parse_session, read_session, read_sessions, write_session,
    write_session_file,
};
pub use problem::{Problem, RecordError};
pub use sample::sample_session;
pub use stats::{AsrCounts, RecordStats, VOCABULARY_AT, clerk_gaps, word_errors};
pub use validate::validate;

use serde::{Deserialize, Serialize};

/// The only `record` value this version reads and writes.
pub const RECORD_V1: &str = "hri.session/1";

/// The `record` field of a header. An enum with one variant so that serde
/// itself rejects another version with "unknown variant ..., expected
/// `hri.session/1`".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum RecordVersion {
    /// `hri.session/1`, the only version.
    #[default]
    #[serde(rename = "hri.session/1")]
    V1,
}

/// Who served the customer, which decides whether a record is training data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Source {
    /// A human clerk served: the learner's training data.
    #[serde(rename = "human-human")]
    HumanHuman,
    /// The robot served: its own decisions are in the actions.
    #[serde(rename = "human-robot")]
    HumanRobot,
}

/// Line 1 of a record file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionHeader {
    /// The format version, always `hri.session/1`.
    pub record: RecordVersion,
    /// The session id: `/`-separated key chunks, at most 256 characters.
    pub session: String,
    /// The store id, one key chunk of at most 64 characters.
    pub store: String,
    /// The robot that served; required when `source` is `human-robot`.
    pub robot: Option<String>,
    /// Who served: decides whether the record is training data.
    pub source: Source,
    /// Opaque id of the human clerk, `None` when unknown.
    pub demonstrator: Option<String>,
    /// Seconds (any epoch) when the customer entered; finite, `<= ended`.
    pub started: f64,
    /// Seconds (same epoch) when the customer left.
    pub ended: f64,
    /// The landmarks spatial states may name: snake_case, unique, at least one.
    pub landmarks: Vec<String>,
}

/// Who acted.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Actor {
    /// The customer.
    Customer,
    /// A human clerk.
    Shopkeeper,
    /// The robot clerk; not allowed in a `human-human` session.
    Robot,
}

impl Actor {
    /// Shopkeeper and robot both fill the clerk's role in the interaction.
    pub fn is_clerk(self) -> bool {
        !matches!(self, Actor::Customer)
    }

    /// The JSON spelling: `customer`, `shopkeeper` or `robot`.
    pub fn as_str(self) -> &'static str {
        match self {
            Actor::Customer => "customer",
            Actor::Shopkeeper => "shopkeeper",
            Actor::Robot => "robot",
        }
    }
}

/// A recognized utterance that ended at the action's time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Speech {
    /// The recognizer's hypothesis, errors included.
    pub text: String,
    /// Absent when the edge extracted none; the learner then extracts its own.
    #[serde(default)]
    pub keywords: Option<Vec<String>>,
}

/// Where a participant is: stopped `at` a landmark, or moving `from` one
/// `to` another (`to` unknown while the estimate is not yet confident).
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SpatialState {
    /// The landmark where the participant stands; `None` while moving.
    pub at: Option<String>,
    /// While moving: the last landmark left; `None` when stopped.
    pub from: Option<String>,
    /// While moving: the target (the customer's online estimate, a clerk's
    /// actual destination); `None` when stopped or not yet known.
    pub to: Option<String>,
}

impl SpatialState {
    /// Stopped at landmark `at`.
    pub fn stopped(at: &str) -> Self {
        Self {
            at: Some(at.to_owned()),
            from: None,
            to: None,
        }
    }

    /// Moving from landmark `from` towards `to` (`None`: target unknown).
    pub fn moving(from: &str, to: Option<&str>) -> Self {
        Self {
            at: None,
            from: Some(from.to_owned()),
            to: to.map(str::to_owned),
        }
    }

    /// Moving means not stopped `at` a landmark.
    pub fn is_moving(&self) -> bool {
        self.at.is_none()
    }

    /// Every landmark this state names, for checks against the header.
    pub fn landmarks(&self) -> impl Iterator<Item = (&'static str, &str)> {
        [("at", &self.at), ("from", &self.from), ("to", &self.to)]
            .into_iter()
            .filter_map(|(k, v)| v.as_deref().map(|v| (k, v)))
    }
}

/// The kind of spatial formation of customer and clerk.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum FormationKind {
    /// Both at the same product.
    PresentObject,
    /// Within 1.5 m of each other, not at a product.
    FaceToFace,
    /// The clerk at the service counter, the customer not.
    Waiting,
    /// None of the three.
    None,
}

impl FormationKind {
    /// Every kind, in declaration order.
    pub const ALL: [FormationKind; 4] = [
        FormationKind::PresentObject,
        FormationKind::FaceToFace,
        FormationKind::Waiting,
        FormationKind::None,
    ];

    /// Position in [`FormationKind::ALL`] (0..4): a confusion-matrix row
    /// or column, an encoder's one-hot slot.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The JSON spelling, e.g. `present_object`.
    pub fn as_str(self) -> &'static str {
        match self {
            FormationKind::PresentObject => "present_object",
            FormationKind::FaceToFace => "face_to_face",
            FormationKind::Waiting => "waiting",
            FormationKind::None => "none",
        }
    }
}

/// A formation and its target (the product for `present_object`).
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Formation {
    /// Which formation.
    pub kind: FormationKind,
    /// The product (a header landmark) for `present_object`; `None` for
    /// every other kind.
    pub target: Option<String>,
}

impl Formation {
    /// No formation, no target.
    pub fn none() -> Self {
        Self {
            kind: FormationKind::None,
            target: None,
        }
    }

    /// Presenting `product` (both at its display).
    pub fn present(product: &str) -> Self {
        Self {
            kind: FormationKind::PresentObject,
            target: Some(product.to_owned()),
        }
    }

    /// Face to face, no target.
    pub fn face_to_face() -> Self {
        Self::of(FormationKind::FaceToFace)
    }

    /// The clerk waiting at the counter, no target.
    pub fn waiting() -> Self {
        Self::of(FormationKind::Waiting)
    }

    /// A formation of `kind` without a target.
    pub fn of(kind: FormationKind) -> Self {
        Self { kind, target: None }
    }
}

/// One (intent, topic, product) meaning: what an utterance means, used by
/// simulators and evaluators, never by the learner.
#[derive(
    Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, schemars::JsonSchema,
)]
pub struct Meaning {
    /// The speech act, in the simulator's vocabulary.
    pub intent: String,
    /// What it is about (a catalog feature), `None` for e.g. a greeting.
    #[serde(default)]
    pub topic: Option<String>,
    /// The product it concerns, `None` when none.
    #[serde(default)]
    pub product: Option<String>,
}

/// The closed-loop simulator's judgement of an action, so anyone can
/// recount the online figures from the record alone.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Verdict {
    /// Customer action: it was answered acceptably. Robot action: it was an
    /// acceptable response.
    pub acceptable: bool,
    /// Robot action: it followed a customer yield (proactive behaviour).
    #[serde(default)]
    pub after_yield: bool,
}

/// Ground truth a simulator attaches to an action. Architecture invariant:
/// nothing reads this except evaluation.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Truth {
    /// What the speaker meant to do.
    #[serde(default)]
    pub intent: Option<String>,
    /// What the speaker meant it to be about.
    #[serde(default)]
    pub topic: Option<String>,
    /// The product the speaker meant.
    #[serde(default)]
    pub product: Option<String>,
    /// The utterance before speech-recognition noise.
    #[serde(default)]
    pub clean_text: Option<String>,
    /// On clerk actions: every meaning that would have been a correct
    /// response at that moment.
    #[serde(default)]
    pub acceptable: Vec<Meaning>,
    /// Written by the closed-loop simulator only.
    #[serde(default)]
    pub verdict: Option<Verdict>,
}

/// One action line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Action {
    /// Seconds, the header's epoch; within `[started, ended]`, never decreasing.
    pub t: f64,
    /// Who acted.
    pub actor: Actor,
    /// The utterance that ended at `t`, `None` for a movement alone.
    pub speech: Option<Speech>,
    /// This action starts a movement towards a new target (required when
    /// `speech` is `None`).
    pub moved: bool,
    /// The customer's spatial state at `t`.
    pub customer: SpatialState,
    /// The clerk's spatial state at `t`, a robot's included.
    pub shopkeeper: SpatialState,
    /// The formation of customer and clerk at `t`.
    pub formation: Formation,
    /// On clerk and robot actions: the formation reached when the movement
    /// this action starts ends. Always `None` on customer actions.
    pub target_formation: Option<Formation>,
    /// Simulator ground truth; the learner strips it.
    #[serde(default)]
    pub truth: Option<Truth>,
}

/// A whole record: the header and its actions in time order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Session {
    /// Line 1.
    pub header: SessionHeader,
    /// Lines 2.., in time order.
    pub actions: Vec<Action>,
}

impl Session {
    /// The record without any ground truth: what a learner may see.
    pub fn without_truth(&self) -> Session {
        let mut s = self.clone();
        for a in &mut s.actions {
            a.truth = None;
        }
        s
    }
}
