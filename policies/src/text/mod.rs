//! Speech abstraction: tokens, stems, n-grams, TF-IDF, LSA and utterance clustering (thesis ch. 2.4.2).
//!
//! Pipeline: [`tokenize`] (stop words, Porter2 stems) -> [`ngram`] (1..3) ->
//! [`tfidf`] -> [`svd`] (randomized truncated SVD) = [`lsa::TextModel`].
//! [`keywords::KeywordModel`] adds the separate keyword vector of ch. 3.
//! [`cluster::cluster_utterances`] groups clerk utterances and picks each
//! cluster's typical utterance ([`typical`]); [`eval`] scores that against
//! known meanings. Fitted models derive serde so they go into a bundle.

pub mod cluster;
#[cfg(test)]
mod cluster_tests;
pub mod cut;
pub mod eval;
pub mod keywords;
pub mod linkage;
pub mod lsa;
pub mod micro;
pub mod ngram;
pub mod stopwords;
pub mod svd;
pub mod synth;
pub mod tfidf;
pub mod tokenize;
pub mod typical;

pub use cluster::{Cluster, ClusterConfig, Clustering, cluster_utterances};
pub use eval::{TypicalAgreement, typical_agreement};
pub use keywords::{KeywordConfig, KeywordModel};
pub use lsa::{Dim, TextConfig, TextModel};

/// What can go wrong fitting or applying the speech models.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TextError {
    #[error("no documents to fit on")]
    NoDocuments,
    #[error("no term occurs in at least min_df = {min_df} documents")]
    EmptyVocabulary { min_df: usize },
    #[error("invalid text config: {0}")]
    InvalidConfig(String),
    #[error(
        "Dim::Share needs the full spectrum, computed exactly only when the smaller side of the \
         {rows} x {cols} TF-IDF matrix is at most share_exact_max = {limit}; use Dim::Fixed"
    )]
    ShareSpectrumTooLarge {
        rows: usize,
        cols: usize,
        limit: usize,
    },
    #[error("linear algebra failed: {0}")]
    Numerical(String),
    #[error("{texts} texts but {vectors} vectors")]
    LengthMismatch { texts: usize, vectors: usize },
    #[error("vector {index} has {got} dims, expected {expected}")]
    RaggedVectors {
        index: usize,
        got: usize,
        expected: usize,
    },
}
