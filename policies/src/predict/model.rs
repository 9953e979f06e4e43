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
/// core; 5: clusters' `closes`; 6: the answer model's `repeat` factor;
/// 7: the answer model's weight per expert, no `expert`; 8: clusters'
/// `opens` counted on the clerk's own initiative, as a lower bound, which
/// the decode now acts on; 7 and 8 landed together).
pub const BODY_SCHEMA: u16 = 9;

/// The predictor proper.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Core {
    /// Naive Bayes (NB-1, NB-3).
    Bayes(NaiveBayes),
    /// An exported network, run by tract on the edge.
    Onnx(Vec<u8>),
    /// The nearest-neighbour baseline: training contexts and what the clerk did after each.
    Knn {
        /// The training contexts' raw features.
        tree: KdTree,
        /// The clerk's response to each, in the tree's order.
        responses: Vec<KnnResponse>,
    },
    /// Slot-by-slot retrieval of the nearest training context.
    Retrieval(Retrieval),
}

/// A training example's clerk response, replayed verbatim by the
/// nearest-neighbour baseline (`None` text: move only; `None` target: no
/// action).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KnnResponse {
    /// What the clerk said.
    pub text: Option<String>,
    /// Where it was said in the training data.
    pub source: Option<SourceRef>,
    /// Where the clerk went.
    pub target: Option<FormationKey>,
    /// Seconds the clerk took to respond.
    pub delay: f64,
}

/// An input with the probabilities the trainer saw for it, so a receiver
/// can check that its runtime computes the same thing before using it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Golden {
    /// One encoded input.
    pub x: Vec<f32>,
    /// The class probabilities the learner computed for it.
    pub probs: Vec<f32>,
}

/// Everything a robot needs to decide, as one bundle body: the encoder, the action space, the
/// delays and the predictor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Model {
    /// Which predictor `core` is.
    pub predictor: PredictorKind,
    /// Whether the model was trained with derived yields (ch. 3) or on
    /// customer-clerk pairs only (ch. 2).
    pub yields: bool,
    /// Seconds of silence after which a side is taken to yield its turn.
    pub yield_threshold: f64,
    /// Turns a history of steps into the predictor's input.
    pub encoder: Encoder,
    /// The classes and what each makes the robot do.
    pub space: ActionSpace,
    /// How long to wait before each class's action.
    pub delays: DelayTable,
    /// The predictor proper.
    pub core: Core,
    /// What the customer's words say the reply is about (see
    /// [`super::answer`]); `None` for the nearest-neighbour baseline and
    /// for data without customer speech before a reply.
    pub answer: Option<AnswerModel>,
    /// Inputs with their expected outputs, checked when the bundle is loaded.
    pub golden: Vec<Golden>,
}

impl Model {
    /// The bundle body (postcard, schema [`BODY_SCHEMA`]).
    pub fn to_body(&self) -> Vec<u8> {
        hri_shared::encode::postcard(self)
    }

    /// Decodes a bundle body, refusing a schema this build cannot read.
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
