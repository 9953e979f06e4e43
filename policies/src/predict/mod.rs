//! From records to a trained behaviour predictor and back to a robot
//! action: the joint state encoder, the robot action space, fitting every
//! predictor of table 3.1 into one model bundle, and the runtime that turns
//! a three-step history into a decision.

pub mod answer;
mod answer_facts;
mod answer_fit;
pub mod answer_form;
mod answer_index;
mod answer_pool;
mod answer_retrieval;
mod answer_wordings;
mod choice;
pub mod compare;
mod encoder;
mod eval;
mod fit;
mod fit_config;
mod memory;
mod model;
mod points;
mod retrieval;
mod rows;
mod runtime;
mod source;
mod space;
mod step_cache;
mod wordings;

pub use answer_retrieval::AnswerRetrieval;
pub use choice::{CLOSER, OPENER, factored_choice, plain_choice, present_first, repeats, speaks};
pub use encoder::{Encoder, StepInput};
pub use eval::{Evaluated, evaluate};
pub use fit::{Progress, fit, fit_from, history_inputs, memory_horizon, training_set};
pub use fit_config::FitConfig;
pub use memory::{Memory, Said};
pub use model::{BODY_SCHEMA, Core, Golden, KnnResponse, Model, nearest_centroid};
pub use retrieval::Retrieval;
pub use runtime::{Chosen, Decision, Decode, Runtime};
pub use source::SessionSource;
pub use space::{
    ActionSpace, AnswerWording, FormationKey, NO_ACTION, ProductWording, RobotAction, SourceRef,
    SpeechCluster, Wording, target_formation,
};
pub use step_cache::StepCache;

use serde::{Deserialize, Serialize};

/// The predictors compared in ch. 3.5 (table 3.1) plus ch. 2's baseline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum PredictorKind {
    /// Naive Bayes on the last step (ch. 3.5's NB-1).
    Nb1,
    /// Naive Bayes on the last three steps (NB-3).
    Nb3,
    /// A feed-forward network on the last step (DNN-1).
    Dnn1,
    /// A feed-forward network on the last three steps (DNN-3).
    Dnn3,
    /// DNN-3 with the attention over steps and the session memory (DNN-3-AM, the thesis' proposed
    /// model).
    Dnn3Am,
    /// Nearest neighbour over raw features, replaying the matched clerk
    /// action verbatim (ch. 2.5.1, "without abstraction").
    Nn,
    /// The nearest training context, slot by slot (the customer's words,
    /// spatial state, memory), replaying that clerk's next action
    /// ([`Retrieval`]).
    Retrieval,
}

impl PredictorKind {
    /// Every kind, in table 3.1's order.
    pub const ALL: [PredictorKind; 7] = [
        PredictorKind::Nb1,
        PredictorKind::Nb3,
        PredictorKind::Dnn1,
        PredictorKind::Dnn3,
        PredictorKind::Dnn3Am,
        PredictorKind::Nn,
        PredictorKind::Retrieval,
    ];

    /// The name configs, bundles and evaluation lines use (`nb-1`, `dnn-3-am`, ...).
    pub fn as_str(self) -> &'static str {
        match self {
            PredictorKind::Nb1 => "nb-1",
            PredictorKind::Nb3 => "nb-3",
            PredictorKind::Dnn1 => "dnn-1",
            PredictorKind::Dnn3 => "dnn-3",
            PredictorKind::Dnn3Am => "dnn-3-am",
            PredictorKind::Nn => "nn",
            PredictorKind::Retrieval => "retrieval",
        }
    }

    /// The kind of an [`Self::as_str`] name.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.as_str() == s)
    }

    /// History steps the predictor reads (the last ones of the three).
    pub fn steps(self) -> usize {
        match self {
            PredictorKind::Nb1
            | PredictorKind::Dnn1
            | PredictorKind::Nn
            | PredictorKind::Retrieval => 1,
            _ => crate::actions::HISTORY,
        }
    }
}

/// Why a predictor could not be fitted, encoded or loaded.
#[derive(Debug, thiserror::Error)]
pub enum PredictError {
    /// Nothing to learn from (which part, in words).
    #[error("no training data: {0}")]
    NoData(String),
    /// The speech models could not be fitted.
    #[error("text model: {0}")]
    Text(#[from] crate::text::TextError),
    /// A naive Bayes model could not be fitted.
    #[error("naive Bayes: {0}")]
    Bayes(#[from] crate::bayes::NbError),
    /// A network could not be trained, exported or run.
    #[error("network: {0}")]
    Net(#[from] crate::nn::NnError),
    /// The bundle's container is damaged or of another format.
    #[error("model bundle: {0}")]
    Bundle(#[from] hri_shared::bundle::BundleError),
    /// A session source could not give its sessions (the caller's words).
    #[error("reading sessions: {0}")]
    Source(String),
    /// The bundle's body does not decode as a model.
    #[error("model body: {0}")]
    Body(String),
    #[error(
        "golden input {index} gives {got} where the bundle recorded {expected} (class {class})"
    )]
    /// The loaded model does not reproduce the bundle's golden output: the runtime would decide
    /// otherwise than the learner evaluated.
    Golden {
        /// The golden input.
        index: usize,
        /// The output class compared.
        class: usize,
        /// Its probability as recorded in the bundle.
        expected: f32,
        /// Its probability as computed now.
        got: f32,
    },
}
