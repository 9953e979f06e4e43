//! The offline evaluation output, version 1 (`docs/evaluation.md`): one
//! JSON line per decision point, so anyone can judge predictions with their
//! own ground truth without reading the model.

use serde::{Deserialize, Serialize};

use crate::record::Formation;

pub const EVAL_V1: &str = "hri.eval/1";

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum EvalVersion {
    #[default]
    #[serde(rename = "hri.eval/1")]
    V1,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Trigger {
    Customer,
    Yield,
}

/// A training utterance: session id and action index.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Source {
    pub session: String,
    pub index: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Predicted {
    pub cluster: Option<u32>,
    pub text: Option<String>,
    pub source: Option<Source>,
    pub target_formation: Formation,
    pub delay: f64,
    pub probability: f32,
    /// Only for attention models; absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attention: Option<Vec<f32>>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Actual {
    pub index: usize,
    pub text: Option<String>,
    pub target_formation: Formation,
}

/// One line of `hri eval` output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalLine {
    pub eval: EvalVersion,
    pub session: String,
    /// The trigger's action index; for a yield, the clerk action it follows.
    pub index: usize,
    pub t: f64,
    pub trigger: Trigger,
    /// Action indices that formed the input, oldest first.
    pub history: Vec<usize>,
    pub predicted: Option<Predicted>,
    pub actual: Option<Actual>,
}
