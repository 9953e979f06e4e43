//! The body of a model bundle: everything the edge needs to go from an
//! utterance and spatial states to a robot action with its text, delay and
//! formation.

use serde::{Deserialize, Serialize};

use super::answer::AnswerModel;
use super::space::{FormationKey, SourceRef};
use super::{ActionSpace, Encoder, PredictError, PredictorKind, Retrieval};
use crate::actions::DelayTable;
use crate::bayes::NaiveBayes;
use crate::knn::KdTree;

/// Bump when the postcard layout of [`Model`] changes (2: clusters carry
/// a centroid, context wordings and the fact flag; the encoder a memory
/// slot; 3: the answer model over the customer's words; 4: the answer
/// model's retrieval expert and which expert it uses, and the retrieval
/// core).
pub const BODY_SCHEMA: u16 = 5;

/// The predictor proper.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Core {
    Bayes(NaiveBayes),
    /// An exported network, run by tract on the edge.
    Onnx(Vec<u8>),
    Knn {
        tree: KdTree,
        responses: Vec<KnnResponse>,
    },
    Retrieval(Retrieval),
}

/// A training example's clerk response, replayed verbatim by the
/// nearest-neighbour baseline (`None` text: move only; `None` target: no
/// action).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KnnResponse {
    pub text: Option<String>,
    pub source: Option<SourceRef>,
    pub target: Option<FormationKey>,
    pub delay: f64,
}

/// An input with the probabilities the trainer saw for it, so a receiver
/// can check that its runtime computes the same thing before using it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Golden {
    pub x: Vec<f32>,
    pub probs: Vec<f32>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Model {
    pub predictor: PredictorKind,
    /// Whether the model was trained with derived yields (ch. 3) or on
    /// customer-clerk pairs only (ch. 2).
    pub yields: bool,
    pub yield_threshold: f64,
    pub encoder: Encoder,
    pub space: ActionSpace,
    pub delays: DelayTable,
    pub core: Core,
    /// What the customer's words say the reply is about (see
    /// [`super::answer`]); `None` for the nearest-neighbour baseline and
    /// for data without customer speech before a reply.
    pub answer: Option<AnswerModel>,
    pub golden: Vec<Golden>,
}

impl Model {
    pub fn to_body(&self) -> Vec<u8> {
        hri_shared::encode::postcard(self)
    }

    pub fn from_body(schema: u16, body: &[u8]) -> Result<Self, PredictError> {
        if schema != BODY_SCHEMA {
            return Err(PredictError::Body(format!(
                "body schema {schema} cannot be read by this build, which reads {BODY_SCHEMA}"
            )));
        }
        postcard::from_bytes(body).map_err(|e| PredictError::Body(e.to_string()))
    }

    /// The speech cluster a clerk utterance belongs to: the nearest
    /// centroid by cosine in the clustering's space (clerk LSA ⊕
    /// keywords); `None` for an utterance with no known word.
    pub fn cluster_of_text(&self, text: &str) -> Option<u32> {
        let mut v = self.encoder.clerk_text().embed(text);
        v.extend(self.encoder.keywords().vector(text));
        nearest_centroid(&v, &self.space.clusters)
    }

    /// The speech cluster class `class` says (`None`: waiting, or moving
    /// without a word).
    pub fn cluster_of_class(&self, class: u32) -> Option<u32> {
        self.space.action(class).and_then(|a| a.cluster)
    }

    /// Steps of history the core reads.
    pub fn steps(&self) -> usize {
        self.predictor.steps()
    }
}

/// Index of the cluster whose centroid is most cosine-similar to `v`
/// (ties: the lower index); `None` for a zero or non-finite `v`.
pub fn nearest_centroid(v: &[f32], clusters: &[super::SpeechCluster]) -> Option<u32> {
    let n = v.iter().map(|x| x * x).sum::<f32>().sqrt();
    if !(n.is_finite() && n > 0.0) {
        return None;
    }
    let mut best: Option<(u32, f32)> = None;
    for (i, c) in clusters.iter().enumerate() {
        if c.centroid.len() != v.len() || c.centroid.iter().all(|x| *x == 0.0) {
            continue;
        }
        let cos: f32 = v.iter().zip(&c.centroid).map(|(a, b)| a * b).sum::<f32>() / n;
        if best.is_none_or(|(_, b)| cos > b) {
            best = Some((i as u32, cos));
        }
    }
    best.map(|(i, _)| i)
}
