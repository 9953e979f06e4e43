//! The standard ROS 2 messages the bridge speaks, as serde types laid out
//! field for field like their `.msg` files (CDR follows declaration order),
//! each with the type description its hash is computed from.

use serde::{Deserialize, Serialize, de::DeserializeOwned};

use crate::type_hash::{FieldType as F, MissingType, TypeDescription, type_hash};

/// A ROS 2 message type this crate can encode, decode and announce.
pub trait RosMessage: Serialize + DeserializeOwned {
    /// Its description; its references are in [`KNOWN`].
    const TYPE: TypeDescription;

    /// `RIHS01_<sha256>` of the type.
    fn type_hash() -> Result<String, MissingType> {
        type_hash(&Self::TYPE, KNOWN)
    }
}

/// `builtin_interfaces/msg/Time`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Time {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds past `sec`, `< 1e9`.
    pub nanosec: u32,
}

impl Time {
    /// Seconds as a stamp; negative or huge times saturate.
    pub fn from_secs(t: f64) -> Self {
        let t = if t.is_finite() { t.max(0.0) } else { 0.0 };
        let sec = t.floor().min(i32::MAX as f64);
        let nanosec = ((t - sec) * 1e9).round().clamp(0.0, 999_999_999.0);
        Self {
            sec: sec as i32,
            nanosec: nanosec as u32,
        }
    }

    /// The stamp in seconds.
    pub fn secs(&self) -> f64 {
        f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
    }
}

/// `std_msgs/msg/Header`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Header {
    /// When the data was taken (here: the sensor clock of the tick).
    pub stamp: Time,
    /// The frame of the coordinates (`map` for everything hri sends).
    pub frame_id: String,
}

/// `std_msgs/msg/String`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct StringMsg {
    /// The text.
    pub data: String,
}

/// `geometry_msgs/msg/Point`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Point {
    /// Metres.
    pub x: f64,
    /// Metres.
    pub y: f64,
    /// Metres.
    pub z: f64,
}

/// `geometry_msgs/msg/Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// Imaginary x.
    pub x: f64,
    /// Imaginary y.
    pub y: f64,
    /// Imaginary z.
    pub z: f64,
    /// Real part.
    pub w: f64,
}

impl Quaternion {
    /// A rotation of `theta` radians about the vertical axis.
    pub fn yaw(theta: f64) -> Self {
        let h = theta / 2.0;
        Self {
            x: 0.0,
            y: 0.0,
            z: h.sin(),
            w: h.cos(),
        }
    }

    /// The heading (rotation about the vertical axis), radians.
    pub fn heading(&self) -> f64 {
        let Self { x, y, z, w } = *self;
        (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
    }
}

/// `geometry_msgs/msg/Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Where.
    pub position: Point,
    /// Facing which way.
    pub orientation: Quaternion,
}

/// `geometry_msgs/msg/PoseStamped`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The pose.
    pub pose: Pose,
}

/// `geometry_msgs/msg/PointStamped`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The point.
    pub point: Point,
}

/// `people_msgs/msg/Person` (the ROS 2 port of the `people` stack): one
/// tracked person.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Person {
    /// The tracker's id of the person.
    pub name: String,
    /// Where, in the header's frame.
    pub position: Point,
    /// How fast, m/s.
    pub velocity: Point,
    /// The tracker's confidence, 0..1.
    pub reliability: f64,
    /// Keys of free-form tags (hri reads `role` and `theta`).
    pub tagnames: Vec<String>,
    /// Values of the tags, by index.
    pub tags: Vec<String>,
}

impl Person {
    /// The value of tag `name`, if present.
    pub fn tag(&self, name: &str) -> Option<&str> {
        let i = self.tagnames.iter().position(|t| t == name)?;
        self.tags.get(i).map(String::as_str)
    }
}

/// `people_msgs/msg/People`: everyone a tracker sees in one frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct People {
    /// Stamp and frame of the frame.
    pub header: Header,
    /// The people.
    pub people: Vec<Person>,
}

/// `geometry_msgs/msg/Vector3`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `geometry_msgs/msg/Transform`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    /// Where the child frame's origin is, in the parent frame.
    pub translation: Vector3,
    /// How the child frame is turned.
    pub rotation: Quaternion,
}

/// `geometry_msgs/msg/TransformStamped`: one edge of the TF tree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped {
    /// Stamp, and the parent frame as `frame_id`.
    pub header: Header,
    /// The child frame (REP-155: `person_<id>` for a tracked person).
    pub child_frame_id: String,
    /// Parent to child.
    pub transform: Transform,
}

/// `tf2_msgs/msg/TFMessage`, what `/tf` carries.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct TfMessage {
    /// The transforms of one broadcast.
    pub transforms: Vec<TransformStamped>,
}

/// `hri_msgs/msg/IdsList` (REP-155): the ids currently tracked, e.g. on
/// `/humans/persons/tracked`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct IdsList {
    /// When the list was made.
    pub header: Header,
    /// The ids.
    pub ids: Vec<String>,
}

/// `hri_msgs/msg/LiveSpeech` (REP-155, hri_msgs 2.x for ROS 2): one
/// recognition result of a voice, on `/humans/voices/<id>/speech`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct LiveSpeech {
    /// When the result was produced.
    pub header: Header,
    /// A partial hypothesis while the voice speaks.
    pub incremental: String,
    /// The final hypothesis of an utterance (empty in incremental results).
    pub r#final: String,
    /// Confidence of `final`, 0..1.
    pub confidence: f64,
    /// `en_GB` style.
    pub locale: String,
    /// Deprecated by hri_msgs in favour of `locale`; still in the type.
    pub language: String,
}

/// The fields every hri_msgs release's `LiveSpeech` starts with (ROS 1
/// and early ROS 2 releases end after `confidence`): what the bridge
/// decodes, so a publisher of either layout is understood.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct LiveSpeechCore {
    /// As [`LiveSpeech::header`].
    pub header: Header,
    /// As [`LiveSpeech::incremental`].
    pub incremental: String,
    /// As [`LiveSpeech::final`].
    pub r#final: String,
    /// As [`LiveSpeech::confidence`].
    pub confidence: f64,
}

const TIME: TypeDescription = TypeDescription {
    name: "builtin_interfaces/msg/Time",
    fields: &[("sec", F::Int32), ("nanosec", F::Uint32)],
};
const HEADER: TypeDescription = TypeDescription {
    name: "std_msgs/msg/Header",
    fields: &[
        ("stamp", F::Nested("builtin_interfaces/msg/Time")),
        ("frame_id", F::String),
    ],
};
const POINT: TypeDescription = TypeDescription {
    name: "geometry_msgs/msg/Point",
    fields: &[("x", F::Float64), ("y", F::Float64), ("z", F::Float64)],
};
const QUATERNION: TypeDescription = TypeDescription {
    name: "geometry_msgs/msg/Quaternion",
    fields: &[
        ("x", F::Float64),
        ("y", F::Float64),
        ("z", F::Float64),
        ("w", F::Float64),
    ],
};
const POSE: TypeDescription = TypeDescription {
    name: "geometry_msgs/msg/Pose",
    fields: &[
        ("position", F::Nested("geometry_msgs/msg/Point")),
        ("orientation", F::Nested("geometry_msgs/msg/Quaternion")),
    ],
};
const PERSON: TypeDescription = TypeDescription {
    name: "people_msgs/msg/Person",
    fields: &[
        ("name", F::String),
        ("position", F::Nested("geometry_msgs/msg/Point")),
        ("velocity", F::Nested("geometry_msgs/msg/Point")),
        ("reliability", F::Float64),
        ("tagnames", F::StringSeq),
        ("tags", F::StringSeq),
    ],
};

const VECTOR3: TypeDescription = TypeDescription {
    name: "geometry_msgs/msg/Vector3",
    fields: &[("x", F::Float64), ("y", F::Float64), ("z", F::Float64)],
};
const TRANSFORM: TypeDescription = TypeDescription {
    name: "geometry_msgs/msg/Transform",
    fields: &[
        ("translation", F::Nested("geometry_msgs/msg/Vector3")),
        ("rotation", F::Nested("geometry_msgs/msg/Quaternion")),
    ],
};
const TRANSFORM_STAMPED: TypeDescription = TypeDescription {
    name: "geometry_msgs/msg/TransformStamped",
    fields: &[
        ("header", F::Nested("std_msgs/msg/Header")),
        ("child_frame_id", F::String),
        ("transform", F::Nested("geometry_msgs/msg/Transform")),
    ],
};

/// Every type description the bridge knows, for looking up references.
pub const KNOWN: &[TypeDescription] = &[
    TIME,
    HEADER,
    POINT,
    QUATERNION,
    POSE,
    PERSON,
    StringMsg::TYPE,
    PoseStamped::TYPE,
    PointStamped::TYPE,
    People::TYPE,
    VECTOR3,
    TRANSFORM,
    TRANSFORM_STAMPED,
    TfMessage::TYPE,
    IdsList::TYPE,
    LiveSpeech::TYPE,
];

impl RosMessage for StringMsg {
    const TYPE: TypeDescription = TypeDescription {
        name: "std_msgs/msg/String",
        fields: &[("data", F::String)],
    };
}

impl RosMessage for PoseStamped {
    const TYPE: TypeDescription = TypeDescription {
        name: "geometry_msgs/msg/PoseStamped",
        fields: &[
            ("header", F::Nested("std_msgs/msg/Header")),
            ("pose", F::Nested("geometry_msgs/msg/Pose")),
        ],
    };
}

impl RosMessage for PointStamped {
    const TYPE: TypeDescription = TypeDescription {
        name: "geometry_msgs/msg/PointStamped",
        fields: &[
            ("header", F::Nested("std_msgs/msg/Header")),
            ("point", F::Nested("geometry_msgs/msg/Point")),
        ],
    };
}

impl RosMessage for People {
    const TYPE: TypeDescription = TypeDescription {
        name: "people_msgs/msg/People",
        fields: &[
            ("header", F::Nested("std_msgs/msg/Header")),
            ("people", F::NestedSeq("people_msgs/msg/Person")),
        ],
    };
}

impl RosMessage for TfMessage {
    const TYPE: TypeDescription = TypeDescription {
        name: "tf2_msgs/msg/TFMessage",
        fields: &[(
            "transforms",
            F::NestedSeq("geometry_msgs/msg/TransformStamped"),
        )],
    };
}

impl RosMessage for IdsList {
    const TYPE: TypeDescription = TypeDescription {
        name: "hri_msgs/msg/IdsList",
        fields: &[
            ("header", F::Nested("std_msgs/msg/Header")),
            ("ids", F::StringSeq),
        ],
    };
}

impl RosMessage for LiveSpeech {
    const TYPE: TypeDescription = TypeDescription {
        name: "hri_msgs/msg/LiveSpeech",
        fields: &[
            ("header", F::Nested("std_msgs/msg/Header")),
            ("incremental", F::String),
            ("final", F::String),
            ("confidence", F::Float64),
            ("locale", F::String),
            ("language", F::String),
        ],
    };
}
