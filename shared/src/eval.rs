//! The offline evaluation output, version 1 (`docs/evaluation.md`): one
//! JSON line per decision point, so anyone can judge predictions with their
//! own ground truth without reading the model.

use serde::{Deserialize, Serialize};

use crate::record::Formation;

/// The only `eval` value this version reads and writes.
pub const EVAL_V1: &str = "hri.eval/1";

/// The `eval` field of a line; one variant, so serde rejects another version.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum EvalVersion {
    /// `hri.eval/1`, the only version.
    #[default]
    #[serde(rename = "hri.eval/1")]
    V1,
}

/// What made a decision point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Trigger {
    /// A customer action.
    Customer,
    /// A customer yield derived from two clerk actions in a row (or the
    /// opening of a session that starts with the clerk).
    Yield,
}

/// A training utterance: session id and action index.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Source {
    /// The session id of the training record.
    pub session: String,
    /// 0-based action index in it, header not counted.
    pub index: usize,
}

/// The action the predictor chose (not "no action").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Predicted {
    /// The speech cluster chosen, `None` for a move-only action.
    pub cluster: Option<u32>,
    /// The cluster's typical utterance, `None` when move-only.
    pub text: Option<String>,
    /// The training utterance that is that typical utterance, if known.
    pub source: Option<Source>,
    /// The formation the robot goes to.
    pub target_formation: Formation,
    /// Seconds the robot waits before acting (the delay table).
    pub delay: f64,
    /// The chosen class's probability.
    pub probability: f32,
    /// Attention weights over the steps, oldest first. Only for attention
    /// models; absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attention: Option<Vec<f32>>,
}

/// What the clerk really did next.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Actual {
    /// Action index of the answer's first clerk action.
    pub index: usize,
    /// The answer's first utterance, `None` if it only moved.
    pub text: Option<String>,
    /// The record's target formation of the answer's last action, or the
    /// one derived from the following actions when the record has none.
    pub target_formation: Formation,
}

/// One line of `hri eval` output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalLine {
    /// Always `hri.eval/1`.
    pub eval: EvalVersion,
    /// The held-out session's id.
    pub session: String,
    /// The trigger's action index; for a yield, the clerk action it follows.
    pub index: usize,
    /// Seconds, the record's clock: the trigger's time, or a yield's
    /// derived time.
    pub t: f64,
    /// A customer action or a yield.
    pub trigger: Trigger,
    /// Action indices that formed the input, oldest first, at most 3.
    pub history: Vec<usize>,
    /// `None`: the predictor chose "no action".
    pub predicted: Option<Predicted>,
    /// `None`: the clerk did nothing next.
    pub actual: Option<Actual>,
}
