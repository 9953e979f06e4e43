//! What a fit is asked for: the predictor and the settings of every model
//! it needs, all seeded. The learner keeps it in each training run's
//! record, so a run says how its candidate was made.

use serde::{Deserialize, Serialize};

use super::PredictorKind;
use crate::bayes::NbConfig;
use crate::nn::{self, NetConfig};
use crate::text::{ClusterConfig, KeywordConfig, TextConfig};

/// What to fit into one bundle: the predictor and every model it needs, all seeded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitConfig {
    /// Which predictor of table 3.1 to train.
    pub predictor: PredictorKind,
    /// Ch. 3 yields (default) or ch. 2 pairs.
    pub yields: bool,
    /// The LSA space of customer utterances.
    pub customer_text: TextConfig,
    /// The LSA space of clerk utterances (what the clusters are cut in).
    pub clerk_text: TextConfig,
    /// The keyword half of the utterance vector.
    pub keywords: KeywordConfig,
    /// How clerk utterances become speech clusters.
    pub cluster: ClusterConfig,
    /// Naive Bayes settings (NB-1, NB-3).
    pub nb: NbConfig,
    /// Network shape (DNN-1, DNN-3, DNN-3-AM).
    pub net: NetConfig,
    /// How the network is trained (epochs, learning rate, batches).
    pub train: nn::TrainConfig,
    /// Seeds every random draw of fitting: the same data and config give the same bundle.
    pub seed: u64,
    /// The bundle's version, as the registry and rollout name it.
    pub version: String,
    /// Words of the shop's catalog (product and feature names, lower
    /// case): a wording that has a likely recognition error of one of them
    /// is never chosen as what the robot says. Empty: no check.
    #[serde(default)]
    pub vocabulary: Vec<String>,
    /// A speech cluster is a fact, never said twice in a visit, when at
    /// most this share of the training visits that have it have it twice.
    #[serde(default = "default_fact_repeat_share")]
    pub fact_repeat_share: f64,
}

fn default_fact_repeat_share() -> f64 {
    0.2
}

impl FitConfig {
    /// The defaults for `predictor`, as the thesis trained it.
    pub fn new(predictor: PredictorKind) -> Self {
        Self {
            predictor,
            yields: true,
            customer_text: TextConfig::default(),
            clerk_text: TextConfig::default(),
            keywords: KeywordConfig::default(),
            cluster: ClusterConfig::default(),
            nb: NbConfig::default(),
            net: NetConfig::default(),
            train: nn::TrainConfig::default(),
            seed: 0,
            version: "dev".into(),
            vocabulary: Vec::new(),
            fact_repeat_share: default_fact_repeat_share(),
        }
    }
}
