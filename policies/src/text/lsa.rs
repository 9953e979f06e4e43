//! The fitted LSA text model: vocabulary, IDF and SVD basis, turning any
//! utterance into a dense vector (thesis 2.4.2.1; 3.4.2 for fixed dims).

use std::collections::HashMap;

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::TextError;
use super::ngram::ngrams;
use super::svd::{full_spectrum, randomized_svd, share_dim};
use super::tfidf::Tfidf;
use super::tokenize::stems;

/// How many LSA dimensions to keep.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Dim {
    /// Smallest k whose singular values reach this share of their total
    /// (ch. 2: 0.5). Needs the full spectrum: exact only for small corpora.
    Share(f64),
    /// A fixed size (ch. 3: 1000 for utterances, 200 for keywords), clamped
    /// to the rank bound min(distinct documents, terms).
    Fixed(usize),
}

/// Fitting parameters for [`TextModel`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TextConfig {
    /// Shortest word n-gram counted as a term.
    pub ngram_min: usize,
    /// Longest word n-gram counted as a term.
    pub ngram_max: usize,
    /// Terms in fewer documents are dropped; 2 keeps one-off ASR errors out
    /// of a fleet-sized vocabulary (1 reproduces the thesis' TF-IDF sizes).
    pub min_df: usize,
    /// How many LSA dimensions are kept.
    pub dim: Dim,
    /// Extra random probes beyond the kept dimension.
    pub oversample: usize,
    /// Power iterations; 4 separates the slowly decaying TF-IDF spectrum.
    pub power_iters: usize,
    /// Largest smaller side of the TF-IDF matrix for which `Dim::Share`
    /// computes the full spectrum (a dense Gram eigenproblem).
    pub share_exact_max: usize,
    /// Most distinct documents the vocabulary and basis are fitted on;
    /// above it, a seeded sample of this many (each with its count). The
    /// SVD's dense factors are terms x dims and documents x dims in f64,
    /// which at a fleet's 200,000 distinct utterances is gigabytes; 50,000
    /// documents estimate a few hundred directions and the IDF well, and
    /// every utterance is still embedded. 0: no bound.
    #[serde(default = "default_max_docs")]
    pub max_docs: usize,
}

fn default_max_docs() -> usize {
    50_000
}

impl Default for TextConfig {
    fn default() -> Self {
        Self {
            ngram_min: 1,
            ngram_max: 3,
            min_df: 2,
            dim: Dim::Share(0.5),
            oversample: 10,
            power_iters: 4,
            share_exact_max: 4000,
            max_docs: default_max_docs(),
        }
    }
}

/// A fitted LSA model. `basis` is terms x dim, row-major, so embedding a
/// sparse TF-IDF row touches only the rows of its known terms.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TextModel {
    ngram_min: usize,
    ngram_max: usize,
    tfidf: Tfidf,
    dim: usize,
    basis: Vec<f32>,
    singular_values: Vec<f32>,
    /// Share of the summed singular values the kept ones hold, when known.
    share: Option<f64>,
}

impl TextModel {
    /// Fits on raw ASR utterances. Identical analysed utterances are
    /// collapsed with weights first (exact: see `Tfidf::matrix`).
    pub fn fit(docs: &[&str], cfg: &TextConfig, rng: &mut impl Rng) -> Result<Self, TextError> {
        let terms = docs
            .iter()
            .map(|d| ngrams(&stems(d), cfg.ngram_min, cfg.ngram_max));
        Self::fit_terms(terms, cfg, rng)
    }

    /// Fits on documents already turned into terms (the keyword model forms
    /// n-grams per keyword phrase, not across phrases).
    pub(crate) fn fit_terms(
        docs: impl IntoIterator<Item = Vec<String>>,
        cfg: &TextConfig,
        rng: &mut impl Rng,
    ) -> Result<Self, TextError> {
        validate(cfg)?;
        let mut unique = collapse(docs);
        if unique.is_empty() {
            return Err(TextError::NoDocuments);
        }
        if cfg.max_docs > 0 && unique.len() > cfg.max_docs {
            let mut keep = rand::seq::index::sample(rng, unique.len(), cfg.max_docs).into_vec();
            keep.sort_unstable();
            let mut all = std::mem::take(&mut unique).into_iter().enumerate();
            unique = keep
                .into_iter()
                .filter_map(|k| all.find(|(i, _)| *i == k).map(|(_, d)| d))
                .collect();
        }
        let tfidf = Tfidf::fit(&unique, cfg.min_df)?;
        let a = tfidf.matrix(&unique);
        let rank_bound = a.nrows.min(a.ncols);
        let (k, share) = match cfg.dim {
            Dim::Fixed(n) => (n.min(rank_bound), None),
            Dim::Share(s) => {
                let spec = full_spectrum(&a, cfg.share_exact_max)?;
                let k = share_dim(&spec, s).min(rank_bound);
                let total: f64 = spec.iter().sum();
                let kept: f64 = spec[..k].iter().sum();
                (k, Some(if total > 0.0 { kept / total } else { 0.0 }))
            }
        };
        let t = randomized_svd(&a, k, cfg.oversample, cfg.power_iters, rng)?;
        let dim = t.v.ncols();
        let mut basis = Vec::with_capacity(tfidf.len() * dim);
        for i in 0..tfidf.len() {
            basis.extend((0..dim).map(|c| t.v[(i, c)] as f32));
        }
        Ok(Self {
            ngram_min: cfg.ngram_min,
            ngram_max: cfg.ngram_max,
            tfidf,
            dim,
            basis,
            singular_values: t.singular_values.iter().map(|&s| s as f32).collect(),
            share,
        })
    }

    /// The LSA vector of `text` (its TF-IDF row times the basis, as
    /// scikit-learn's `TruncatedSVD.transform`). Words never seen in fitting
    /// are ignored; a text with no known term maps to the zero vector.
    pub fn embed(&self, text: &str) -> Vec<f32> {
        self.embed_terms(&ngrams(&stems(text), self.ngram_min, self.ngram_max))
    }

    pub(crate) fn embed_terms(&self, terms: &[String]) -> Vec<f32> {
        let mut out = vec![0.0f32; self.dim];
        for (j, x) in self.tfidf.row(terms) {
            let row = &self.basis[j * self.dim..(j + 1) * self.dim];
            for (o, b) in out.iter_mut().zip(row) {
                *o += x as f32 * b;
            }
        }
        out
    }

    /// Width of the utterance vectors.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Terms kept in the TF-IDF vocabulary.
    pub fn vocabulary_len(&self) -> usize {
        self.tfidf.len()
    }

    /// The kept singular values, largest first (what `Dim::Share` cut on).
    pub fn singular_values(&self) -> &[f32] {
        &self.singular_values
    }

    /// Share of the cumulated singular values kept (only for `Dim::Share`).
    pub fn share(&self) -> Option<f64> {
        self.share
    }

    /// The TF-IDF weighting the vectors are built on.
    pub fn tfidf(&self) -> &Tfidf {
        &self.tfidf
    }
}

fn validate(cfg: &TextConfig) -> Result<(), TextError> {
    let bad = |m: &str| Err(TextError::InvalidConfig(m.into()));
    if cfg.ngram_min == 0 || cfg.ngram_min > cfg.ngram_max {
        return bad("need 1 <= ngram_min <= ngram_max");
    }
    match cfg.dim {
        Dim::Share(s) if !(s > 0.0 && s <= 1.0) => bad("Dim::Share must be in (0, 1]"),
        Dim::Fixed(0) => bad("Dim::Fixed must be at least 1"),
        _ => Ok(()),
    }
}

/// Distinct term lists with how often each occurs, in first-seen order;
/// a repeat is counted and dropped as it comes.
fn collapse(docs: impl IntoIterator<Item = Vec<String>>) -> Vec<(Vec<String>, f64)> {
    let mut index: HashMap<String, usize> = HashMap::new();
    let mut out: Vec<(Vec<String>, f64)> = Vec::new();
    for d in docs {
        let key = d.join("\u{1f}");
        match index.get(&key) {
            Some(&i) => out[i].1 += 1.0,
            None => {
                index.insert(key, out.len());
                out.push((d, 1.0));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    const DOCS: &[&str] = &[
        "this camera shoots video",
        "the camera can shoot full hd video",
        "this lens is interchangeable",
        "the lenses are interchangeable",
        "the battery lasts all day",
        "battery life is about a day",
        "this camera shoots video",
    ];

    fn cos(a: &[f32], b: &[f32]) -> f32 {
        let d: f32 = a.iter().zip(b).map(|(x, y)| x * y).sum();
        let n = |v: &[f32]| v.iter().map(|x| x * x).sum::<f32>().sqrt();
        d / (n(a) * n(b))
    }

    fn cfg(dim: Dim) -> TextConfig {
        TextConfig {
            min_df: 1,
            dim,
            ..TextConfig::default()
        }
    }

    #[test]
    fn a_corpus_over_the_bound_is_fitted_on_a_sample_of_it() {
        let fit = |max_docs| {
            let c = TextConfig {
                max_docs,
                ..cfg(Dim::Fixed(2))
            };
            TextModel::fit(DOCS, &c, &mut ChaCha8Rng::seed_from_u64(3)).unwrap()
        };
        // Six distinct documents: a bound of six changes nothing.
        let all = fit(0);
        assert_eq!(fit(6), all);
        let sample = fit(3);
        assert!(sample.vocabulary_len() < all.vocabulary_len());
        assert_eq!(sample, fit(3), "the sample is seeded");
        // Every document is still embedded, with the words the sample knows.
        assert_eq!(sample.embed("this camera shoots video").len(), 2);
    }

    #[test]
    fn similar_meanings_are_close_and_unseen_words_are_harmless() {
        let m =
            TextModel::fit(DOCS, &cfg(Dim::Fixed(3)), &mut ChaCha8Rng::seed_from_u64(0)).unwrap();
        assert_eq!(m.dim(), 3);
        let v = m.embed("does it shoot video");
        let l = m.embed("are these lenses interchangeable");
        let b = m.embed("how long does the battery last");
        assert!(cos(&v, &m.embed("camera video")) > 0.9);
        assert!(cos(&v, &l).abs() < 0.3);
        assert!(cos(&l, &b).abs() < 0.3);
        // Unseen words: no panic, zero vector, or only the known part.
        assert_eq!(m.embed("zebra quantum xylophone"), vec![0.0; 3]);
        assert_eq!(m.embed(""), vec![0.0; 3]);
        let mixed = m.embed("zebra battery");
        assert!(cos(&mixed, &b) > 0.9);
    }

    #[test]
    fn share_rule_picks_a_dimension_and_reports_its_share() {
        let m = TextModel::fit(
            DOCS,
            &cfg(Dim::Share(0.5)),
            &mut ChaCha8Rng::seed_from_u64(0),
        )
        .unwrap();
        let share = m.share().unwrap();
        assert!(
            share >= 0.5 && m.dim() >= 1 && m.dim() < 6,
            "{share} {}",
            m.dim()
        );
    }

    #[test]
    fn seeded_fit_is_deterministic_and_round_trips_postcard() {
        let c = cfg(Dim::Fixed(4));
        let a = TextModel::fit(DOCS, &c, &mut ChaCha8Rng::seed_from_u64(9)).unwrap();
        let b = TextModel::fit(DOCS, &c, &mut ChaCha8Rng::seed_from_u64(9)).unwrap();
        assert_eq!(a, b);
        let bytes = postcard::to_allocvec(&a).unwrap();
        let back: TextModel = postcard::from_bytes(&bytes).unwrap();
        assert_eq!(back, a);
    }

    #[test]
    fn bad_inputs_give_typed_errors() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let c = TextConfig::default();
        assert_eq!(
            TextModel::fit(&[], &c, &mut rng),
            Err(TextError::NoDocuments)
        );
        let bad = TextConfig {
            ngram_min: 3,
            ngram_max: 1,
            ..c.clone()
        };
        assert!(matches!(
            TextModel::fit(DOCS, &bad, &mut rng),
            Err(TextError::InvalidConfig(_))
        ));
        let nan = TextConfig {
            dim: Dim::Share(f64::NAN),
            ..c.clone()
        };
        assert!(matches!(
            TextModel::fit(DOCS, &nan, &mut rng),
            Err(TextError::InvalidConfig(_))
        ));
        let empty = TextModel::fit(&["", "the a"], &c, &mut rng);
        assert!(matches!(empty, Err(TextError::EmptyVocabulary { .. })));
    }
}
