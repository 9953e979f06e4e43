//! Speech abstraction: tokens, stems, n-grams, TF-IDF, LSA and utterance clustering (thesis ch. 2.4.2).
//!
//! Pipeline: [`tokens`] (stop words, Porter2 [`stems`]) -> [`ngrams`] (1..3) ->
//! [`Tfidf`] -> [`randomized_svd`] (randomized truncated SVD) = [`TextModel`].
//! [`KeywordModel`] adds the separate keyword vector of ch. 3.
//! [`cluster_utterances`] groups clerk utterances and picks each
//! cluster's typical utterance ([`typical`]); [`typical_agreement`] scores that against
//! known meanings. Fitted models derive serde so they go into a bundle.

// Private parts, one path per item (the ripgrep crates' shape), read as
// `text::cluster_utterances`, `text::stems`. `synth` stays a namespace: the
// synthetic utterances of tests and benches, kept apart from the method.
mod cluster;
#[cfg(test)]
mod cluster_tests;
mod cut;
mod eval;
mod keywords;
mod linkage;
mod lsa;
mod micro;
mod ngram;
mod speakable;
mod stopwords;
mod svd;
pub mod synth;
mod tfidf;
mod tokenize;
mod typical;

pub use cluster::{Cluster, ClusterConfig, Clustering, cluster_utterances};
pub use cut::{CutConfig, dynamic_cut};
pub use eval::{TypicalAgreement, typical_agreement};
pub use keywords::{KeywordConfig, KeywordModel};
pub use linkage::{Merge, average_linkage};
pub use lsa::{Dim, TextConfig, TextModel};
pub use micro::spherical_kmeans;
pub use ngram::ngrams;
pub use stopwords::is_stop_word;
pub use svd::{Truncated, dense_matmul, full_spectrum, randomized_svd, share_dim};
pub use tfidf::{Csr, Tfidf};
pub use tokenize::{stems, tokens};
pub use typical::{
    TfVectors, Vocabulary, most_typical_in, tf_vectors, typical, wording, wording_in,
};

/// What can go wrong fitting or applying the speech models.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TextError {
    /// Nothing to fit on.
    #[error("no documents to fit on")]
    NoDocuments,
    /// Every term was dropped by `min_df`.
    #[error("no term occurs in at least min_df = {min_df} documents")]
    EmptyVocabulary {
        /// The config's `min_df`.
        min_df: usize,
    },
    /// A config value out of range (which one, in words).
    #[error("invalid text config: {0}")]
    InvalidConfig(String),
    #[error(
        "Dim::Share needs the full spectrum, computed exactly only when the smaller side of the \
         {rows} x {cols} TF-IDF matrix is at most share_exact_max = {limit}; use Dim::Fixed"
    )]
    /// `Dim::Share` asked of a matrix too large for the exact spectrum it needs.
    ShareSpectrumTooLarge {
        /// Documents.
        rows: usize,
        /// Terms.
        cols: usize,
        /// `share_exact_max`.
        limit: usize,
    },
    /// The SVD failed (faer's reason).
    #[error("linear algebra failed: {0}")]
    Numerical(String),
    /// Texts and their vectors do not pair up.
    #[error("{texts} texts but {vectors} vectors")]
    LengthMismatch {
        /// Texts given.
        texts: usize,
        /// Vectors given.
        vectors: usize,
    },
    /// A vector of another width than the first.
    #[error("vector {index} has {got} dims, expected {expected}")]
    RaggedVectors {
        /// Its position.
        index: usize,
        /// Its width.
        got: usize,
        /// The first vector's width.
        expected: usize,
    },
}
