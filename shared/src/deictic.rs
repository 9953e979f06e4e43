//! The deictic scene file format "hri.deictic/1" (`docs/deictic-scene.md`):
//! one reference the robot is about to make, and the model's answer.
//!
//! Only the format lives here; the model that fills [`DeicticOutput`] is
//! `hri_policies::deictic`. Every struct denies unknown fields so a typo in a
//! hand-written scene is an error rather than a silently ignored key.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// The only scene version this build reads.
pub const SCENE_VERSION: &str = "hri.deictic/1";

/// A deictic scene file, input of `hri deictic --scene`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Always [`SCENE_VERSION`]; [`parse_scene`] rejects anything else.
    pub scene: String,
    /// The robot's pose; the pointing cones have their apex here.
    pub robot: PoseJson,
    /// The person the robot talks to.
    pub listener: PointJson,
    /// Who or what the robot refers to.
    pub referent: ReferentJson,
    /// Everyone the tracker sees, the referent included, the listener and
    /// the robot excluded.
    #[serde(default)]
    pub people: Vec<PersonJson>,
    /// Openness of the conversation, which sets the social cost.
    pub conversation: Conversation,
    /// Table 4.3 overrides; absent: all defaults.
    #[serde(default)]
    pub params: ParamOverrides,
}

/// A pose in the map frame (metres, radians).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseJson {
    /// Metres.
    pub x: f64,
    /// Metres.
    pub y: f64,
    /// Heading, radians.
    pub theta: f64,
}

/// A position in the map frame (metres).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointJson {
    /// Metres.
    pub x: f64,
    /// Metres.
    pub y: f64,
}

/// A tracked person.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PersonJson {
    /// Tracker id; the referent's id marks the referent itself.
    pub id: String,
    /// Metres, map frame.
    pub x: f64,
    /// Metres, map frame.
    pub y: f64,
}

/// What the robot refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReferentKind {
    /// A person: the social cost of the conversation applies.
    Person,
    /// A product or landmark: no social cost, `known` and `name` ignored.
    Object,
}

/// The referent of the reference.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferentJson {
    /// Person or object.
    pub kind: ReferentKind,
    /// Tracker id (person) or landmark id (object).
    pub id: String,
    /// Metres, map frame.
    pub x: f64,
    /// Metres, map frame.
    pub y: f64,
    /// Whether the listener knows the referent (then the name is used).
    #[serde(default)]
    pub known: bool,
    /// The name to say; required (non-empty) when `known`.
    #[serde(default)]
    pub name: Option<String>,
    /// Describable attributes, e.g. `"badge": "blue"`, `"near": "coffee_shop"`.
    #[serde(default)]
    pub attributes: BTreeMap<String, String>,
}

/// Openness of the conversation (thesis 4.4.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Conversation {
    /// Harmless if the referent notices (e.g. "which friend took the bus?"):
    /// social cost `beta_open`.
    Open,
    /// Hurtful if the referent notices (e.g. gossip): social cost
    /// `beta_closed`, much larger.
    Closed,
}

/// The three pointing gestures, least conspicuous first.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Pointing {
    /// Gaze only (cone half-angle `theta_gaze`, 90 degrees by default).
    Gaze,
    /// Casual pointing (`theta_casual`, 60 degrees by default).
    Casual,
    /// Precise pointing (`theta_precise`, 15 degrees by default).
    Precise,
}

/// Overrides of the table 4.3 parameters; `None` keeps the default.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParamOverrides {
    /// Search effort per second of visual search (default 0.013).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub w1: Option<f64>,
    /// Reaction time per distraction for a named known referent, s (0.03).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_k: Option<f64>,
    /// Reaction time per distraction, unknown referent with a descriptive term, s (0.07).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_ud: Option<f64>,
    /// Reaction time per distraction, unknown referent without a term, s (0.3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_u: Option<f64>,
    /// Environmental distraction per radian of cone (8.5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau: Option<f64>,
    /// Social cost in an open conversation (0.273).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta_open: Option<f64>,
    /// Social cost in a closed conversation (30).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta_closed: Option<f64>,
    /// Referent width, metres (0.25).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub w_ref: Option<f64>,
    /// Listening effort with a descriptive term (0.011).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_desc: Option<f64>,
    /// Listening effort without one (0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_nodesc: Option<f64>,
    /// Gaze cone half-angle, radians (pi/2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_gaze: Option<f64>,
    /// Casual pointing cone half-angle, radians (pi/3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_casual: Option<f64>,
    /// Precise pointing cone half-angle, radians (pi/12).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_precise: Option<f64>,
}

/// Output of `hri deictic --scene`: the choice and all six evaluations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeicticOutput {
    /// The behaviour with the highest utility (ties: the less conspicuous).
    pub choice: ChoiceJson,
    /// All six, gaze without term first, then gaze with, casual without, ...
    pub behaviours: Vec<BehaviourJson>,
}

/// The chosen behaviour and what the robot says with it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChoiceJson {
    /// The gesture.
    pub pointing: Pointing,
    /// Whether the reference term is descriptive.
    pub descriptive: bool,
    /// The reference term: a known person's name, a descriptive term, or a
    /// plain term such as "that person".
    pub utterance: String,
}

/// Every term of the model for one behaviour.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BehaviourJson {
    /// The gesture.
    pub pointing: Pointing,
    /// With a descriptive term.
    pub descriptive: bool,
    /// D_h: people inside the cone, the referent included (>= 1).
    pub d_h: u32,
    /// D_e = tau (2 theta - theta_referent), floored at 0.
    pub d_e: f64,
    /// D_T = D_h + D_e.
    pub d_t: f64,
    /// Reaction time per distraction, seconds (t_k, t_ud or t_u).
    pub t_reaction: f64,
    /// 1 - (w1 t_reaction D_T + listening effort).
    pub understandability: f64,
    /// -(1 / D_T) beta; 0 for objects.
    pub social_utility: f64,
    /// Understandability + social utility.
    pub utility: f64,
}

/// Why a scene text is not a version-1 deictic scene.
#[derive(Debug, thiserror::Error)]
pub enum SceneFormatError {
    /// Not JSON of a scene (a missing, mistyped or unknown field).
    #[error("not a deictic scene: {0}")]
    Json(#[from] serde_json::Error),
    /// A `scene` value other than [`SCENE_VERSION`].
    #[error("unsupported scene version {found:?}, expected {SCENE_VERSION:?}")]
    Version {
        /// The `scene` value in the file.
        found: String,
    },
}

/// Parses a scene, checking the version before the body so a file of
/// another version gets a version error, not a confusing field error.
pub fn parse_scene(text: &str) -> Result<SceneFile, SceneFormatError> {
    #[derive(Deserialize)]
    struct Header {
        scene: String,
    }
    let header: Header = serde_json::from_str(text)?;
    if header.scene != SCENE_VERSION {
        return Err(SceneFormatError::Version {
            found: header.scene,
        });
    }
    Ok(serde_json::from_str(text)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC_EXAMPLE: &str = r#"{"scene": "hri.deictic/1",
 "robot": {"x": 0.0, "y": 0.0, "theta": 0.0},
 "listener": {"x": 0.8, "y": -0.5},
 "referent": {"kind": "person", "id": "p7", "x": 5.72, "y": 0.0,
              "known": false, "name": null,
              "attributes": {"badge": "blue", "near": "coffee_shop"}},
 "people": [{"id": "p1", "x": 3.0, "y": 2.0}, {"id": "p7", "x": 5.72, "y": 0.0}],
 "conversation": "open",
 "params": {}}"#;

    #[test]
    fn spec_example_parses() {
        let scene = parse_scene(SPEC_EXAMPLE).expect("spec example is valid");
        assert_eq!(scene.referent.kind, ReferentKind::Person);
        assert_eq!(scene.people.len(), 2);
        assert_eq!(scene.conversation, Conversation::Open);
        assert_eq!(scene.referent.attributes["badge"], "blue");
        assert_eq!(scene.params, ParamOverrides::default());
    }

    #[test]
    fn other_versions_are_rejected_by_name() {
        let text = SPEC_EXAMPLE.replace("hri.deictic/1", "hri.deictic/2");
        let err = parse_scene(&text).unwrap_err();
        assert!(matches!(err, SceneFormatError::Version { .. }));
        let msg = err.to_string();
        assert!(msg.contains("hri.deictic/2") && msg.contains("hri.deictic/1"));
    }

    #[test]
    fn unknown_parameter_is_an_error() {
        let text = SPEC_EXAMPLE.replace(r#""params": {}"#, r#""params": {"w2": 1.0}"#);
        let msg = parse_scene(&text).unwrap_err().to_string();
        assert!(msg.contains("w2"), "{msg}");
    }

    #[test]
    fn output_uses_spec_names() {
        let out = DeicticOutput {
            choice: ChoiceJson {
                pointing: Pointing::Casual,
                descriptive: true,
                utterance: "the person with the blue badge".into(),
            },
            behaviours: vec![BehaviourJson {
                pointing: Pointing::Gaze,
                descriptive: false,
                d_h: 6,
                d_e: 26.33,
                d_t: 32.33,
                t_reaction: 0.3,
                understandability: 0.874,
                social_utility: -0.0084,
                utility: 0.866,
            }],
        };
        let v = serde_json::to_value(&out).expect("serializable");
        assert_eq!(v["choice"]["pointing"], "casual");
        assert_eq!(v["behaviours"][0]["pointing"], "gaze");
        assert_eq!(v["behaviours"][0]["d_h"], 6);
        let back: DeicticOutput = serde_json::from_value(v).expect("round trip");
        assert_eq!(back, out);
    }
}
