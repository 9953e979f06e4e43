//! Local keyword extraction (RAKE) and the keyword LSA vector: the stand-in
//! for the cloud keyword service of thesis 2.4.2.1 / 3.4.2 (200 dims there).
//!
//! RAKE (Rose et al. 2010): candidate phrases are maximal runs of content
//! words between stop words; a word scores degree / frequency over the fit
//! corpus, a phrase the sum of its words. It needs no model or network and
//! keeps multi-word keys ("large memory size" vs "large lcd size") apart.

use rand::Rng;
use rust_stemmers::{Algorithm, Stemmer};
use serde::{Deserialize, Serialize};

use super::TextError;
use super::lsa::{Dim, TextConfig, TextModel};
use super::ngram::ngrams;
use super::stopwords::is_stop_word;
use super::tokenize::tokens;

/// Fitting parameters of [`KeywordModel`], the keyword half of the utterance vector (ch. 2.4.2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KeywordConfig {
    /// Keyword phrases kept per utterance, best first.
    pub max_keywords: usize,
    /// LSA over the keyword phrases; n-grams never cross two phrases.
    pub lsa: TextConfig,
}

impl Default for KeywordConfig {
    fn default() -> Self {
        Self {
            max_keywords: 3,
            lsa: TextConfig {
                dim: Dim::Fixed(200),
                ..TextConfig::default()
            },
        }
    }
}

/// Fitted keyword extractor plus the LSA model of its output.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KeywordModel {
    rake: Rake,
    lsa: TextModel,
}

/// RAKE word scores learnt from the fit corpus.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Rake {
    /// (stem, RAKE score), sorted by stem.
    word_scores: Vec<(String, f32)>,
    max_keywords: usize,
    ngram_min: usize,
    ngram_max: usize,
}

/// Candidate phrases of one utterance, as stems.
fn phrases(text: &str) -> Vec<Vec<String>> {
    let stemmer = Stemmer::create(Algorithm::English);
    let mut out = Vec::new();
    let mut cur: Vec<String> = Vec::new();
    for t in tokens(text) {
        if is_stop_word(&t) {
            if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
        } else {
            cur.push(stemmer.stem(&t).into_owned());
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

impl KeywordModel {
    /// Fits the keyword extractor and its LSA space on `docs`; `rng` seeds the randomized SVD.
    pub fn fit(docs: &[&str], cfg: &KeywordConfig, rng: &mut impl Rng) -> Result<Self, TextError> {
        if cfg.max_keywords == 0 {
            return Err(TextError::InvalidConfig(
                "max_keywords must be at least 1".into(),
            ));
        }
        let all: Vec<Vec<Vec<String>>> = docs.iter().map(|d| phrases(d)).collect();
        let mut stats: std::collections::BTreeMap<&str, (f64, f64)> = Default::default();
        for p in all.iter().flatten() {
            for w in p {
                let e = stats.entry(w.as_str()).or_insert((0.0, 0.0));
                e.0 += 1.0;
                e.1 += p.len() as f64;
            }
        }
        let word_scores = stats
            .into_iter()
            .map(|(w, (f, d))| (w.to_string(), (d / f) as f32))
            .collect();
        let rake = Rake {
            word_scores,
            max_keywords: cfg.max_keywords,
            ngram_min: cfg.lsa.ngram_min,
            ngram_max: cfg.lsa.ngram_max,
        };
        let terms = all.into_iter().map(|p| rake.terms_of(p));
        let lsa = TextModel::fit_terms(terms, &cfg.lsa, rng)?;
        Ok(Self { rake, lsa })
    }

    /// The utterance's keyword phrases (stems, space-joined), best first.
    pub fn keywords(&self, text: &str) -> Vec<String> {
        self.rake
            .select(phrases(text))
            .into_iter()
            .map(|p| p.join(" "))
            .collect()
    }

    /// LSA vector of the keywords; zero when none is known.
    pub fn vector(&self, text: &str) -> Vec<f32> {
        self.lsa.embed_terms(&self.rake.terms_of(phrases(text)))
    }

    /// Width of the keyword vector.
    pub fn dim(&self) -> usize {
        self.lsa.dim()
    }
}

impl Rake {
    fn score(&self, word: &str) -> f64 {
        // An unseen word scores as a one-word phrase seen once.
        match self
            .word_scores
            .binary_search_by(|(w, _)| w.as_str().cmp(word))
        {
            Ok(i) => self.word_scores[i].1 as f64,
            Err(_) => 1.0,
        }
    }

    fn select(&self, mut ps: Vec<Vec<String>>) -> Vec<Vec<String>> {
        ps.dedup();
        let mut scored: Vec<(f64, usize, Vec<String>)> = Vec::new();
        for (i, p) in ps.into_iter().enumerate() {
            if scored.iter().any(|(_, _, q)| *q == p) {
                continue;
            }
            let s = p.iter().map(|w| self.score(w)).sum();
            scored.push((s, i, p));
        }
        scored.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        scored
            .into_iter()
            .take(self.max_keywords)
            .map(|(_, _, p)| p)
            .collect()
    }

    fn terms_of(&self, ps: Vec<Vec<String>>) -> Vec<String> {
        self.select(ps)
            .iter()
            .flat_map(|p| ngrams(p, self.ngram_min, self.ngram_max))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    const DOCS: &[&str] = &[
        "i am looking for a camera with large memory size",
        "i am looking for a camera with large lcd size",
        "the memory card is sold separately",
        "the lcd screen can be tilted",
        "this camera has a large lcd",
        "memory size is sixteen gigabytes",
    ];

    fn model() -> KeywordModel {
        let cfg = KeywordConfig {
            max_keywords: 2,
            lsa: TextConfig {
                min_df: 1,
                dim: Dim::Fixed(4),
                ..TextConfig::default()
            },
        };
        KeywordModel::fit(DOCS, &cfg, &mut ChaCha8Rng::seed_from_u64(0)).unwrap()
    }

    #[test]
    fn extracts_multiword_phrases_best_first() {
        let m = model();
        let k = m.keywords("I am looking for a camera with large memory size");
        assert_eq!(k[0], "larg memori size");
        assert_eq!(k.len(), 2);
        assert_ne!(
            k,
            m.keywords("I am looking for a camera with large LCD size")
        );
        assert!(m.keywords("the a of").is_empty());
    }

    #[test]
    fn vectors_separate_lexically_close_requests_and_tolerate_unseen_words() {
        let m = model();
        let a = m.vector("camera with large memory size");
        let b = m.vector("camera with large lcd size");
        assert_eq!(a.len(), m.dim());
        assert_ne!(a, b);
        assert_eq!(m.vector("zebra quantum"), vec![0.0; m.dim()]);
        assert_eq!(m.vector(""), vec![0.0; m.dim()]);
    }
}
