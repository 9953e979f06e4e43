//! The answer model laid out for deciding, built once when a model is
//! loaded: the same scores as [`AnswerModel::scores`], read from tables
//! ordered the way one decision reads them.
//!
//! A decision reads the naive Bayes likelihoods of the few terms the
//! customer said, for every label: stored label-major (as the bundle
//! keeps them) those are a handful of floats in every row of a table of
//! megabytes, one cache miss each on an edge whose caches the sensor
//! stream has just filled; term-major they are a few contiguous rows. The
//! retrieval's cosine to every stored customer utterance is a walk over
//! thousands of small vectors; only the utterances that share a term with
//! the one heard can score above 0, and an inverted index visits only
//! those. The customer's words are tokenized once for both experts and for
//! the wording retrieval. Sums are taken in the order the model's own code
//! takes them, so every score is bit for bit the model's (tested below).

use super::answer::{AnswerModel, terms};
use super::answer_retrieval::AnswerRetrieval;

/// Decision-time tables of one [`AnswerModel`].
#[derive(Debug, Clone)]
pub(crate) struct AnswerIndex {
    labels: usize,
    /// `log p(term | label)`, term-major `[term][label]`.
    by_term: Vec<f32>,
    /// Per retrieval term, the training rows that have it and their value
    /// there, rows ascending.
    postings: Vec<Vec<(u32, f32)>>,
    /// Each training row's label.
    row_labels: Vec<u32>,
}

/// A customer utterance as both experts read it.
pub(crate) struct Heard {
    /// The answer model's terms of the utterance.
    pub terms: Vec<String>,
}

impl Heard {
    /// Tokenizes `text` once (stems and stem pairs, [`terms`]).
    pub fn new(text: &str) -> Self {
        Self { terms: terms(text) }
    }
}

impl AnswerIndex {
    /// The tables of `m` (its naive Bayes transposed, its retrieval's
    /// rows inverted).
    pub fn new(m: &AnswerModel) -> Self {
        let (index, labels, log_like) = m.likelihoods();
        let v = index.len();
        let mut by_term = vec![0f32; v * labels];
        for l in 0..labels {
            for i in 0..v {
                by_term[i * labels + l] = log_like[l * v + i];
            }
        }
        let (mut postings, mut row_labels) = (Vec::new(), Vec::new());
        if let Some(r) = &m.retrieval {
            postings = vec![Vec::new(); r.term_count()];
            for (row, (terms, label)) in r.rows().enumerate() {
                for &(t, x) in terms {
                    if let Some(p) = postings.get_mut(t as usize) {
                        p.push((row as u32, x));
                    }
                }
                row_labels.push(label);
            }
        }
        Self {
            labels,
            by_term,
            postings,
            row_labels,
        }
    }

    /// [`AnswerModel::scores`] of the utterance `heard` (of `m`, the
    /// model these tables were built from).
    pub fn scores(&self, m: &AnswerModel, heard: &Heard) -> Option<Vec<f32>> {
        let bayes = self.bayes(m, &heard.terms)?;
        let vote = m
            .retrieval
            .as_ref()
            .and_then(|r| self.retrieval_scores(r, &heard.terms));
        Some(m.combine(&bayes, vote.as_deref()))
    }

    /// [`AnswerModel::scores_damped`] at the model's damping.
    fn bayes(&self, m: &AnswerModel, ts: &[String]) -> Option<Vec<f32>> {
        let (index, _, _) = m.likelihoods();
        let idx: Vec<usize> = ts
            .iter()
            .filter_map(|t| index.get(t).map(|&i| i as usize))
            .collect();
        if idx.is_empty() {
            return None;
        }
        let n = (idx.len() as f32).powf(m.damping);
        // `Iterator::sum` of f32 starts at -0.0.
        let mut s = vec![-0.0f32; self.labels];
        for &i in &idx {
            let row = &self.by_term[i * self.labels..(i + 1) * self.labels];
            s.iter_mut().zip(row).for_each(|(a, x)| *a += x);
        }
        s.iter_mut().for_each(|x| *x /= n);
        let top = s.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        s.iter_mut().for_each(|x| *x -= top);
        Some(s)
    }

    /// [`AnswerRetrieval::scores`], the cosines summed over the shared
    /// terms only.
    fn retrieval_scores(&self, r: &AnswerRetrieval, ts: &[String]) -> Option<Vec<f32>> {
        let q = r.vector(ts);
        if q.is_empty() {
            return None;
        }
        let mut acc = vec![0f32; self.row_labels.len()];
        for &(t, x) in &q {
            for &(row, y) in self.postings.get(t as usize).into_iter().flatten() {
                acc[row as usize] += x * y;
            }
        }
        let sims: Vec<(f32, u32)> = acc
            .iter()
            .zip(&self.row_labels)
            .filter(|(s, _)| **s > 0.0)
            .map(|(s, l)| (*s, *l))
            .collect();
        r.vote(sims)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A model where both experts have something to say.
    fn model() -> AnswerModel {
        let ex: Vec<(&str, u32)> = vec![
            ("how long does the battery last", 0),
            ("what about the battery life", 0),
            ("battery on this one", 0),
            ("how heavy is it", 1),
            ("is it heavy to carry", 1),
            ("what does it weigh", 1),
            ("how does the screen compare to the nikon", 2),
            ("is the screen better than the nikon", 2),
            ("the screen here", 3),
            ("how is the screen", 3),
            ("thanks bye", 9),
            ("ok thanks", 9),
        ];
        let mut m = AnswerModel::fit(&ex, &[0, 1, 2, 3]).expect("a model");
        m.bayes_weight = 1.5;
        m.retrieval_weight = 2.0;
        m.damping = 0.5;
        m
    }

    #[test]
    fn the_tables_give_the_models_scores_bit_for_bit() {
        let m = model();
        let ix = AnswerIndex::new(&m);
        let heard = [
            "how long does the battery last on the nikon",
            "is the screen heavy",
            "how is the screen compared to the nikon",
            "thanks",
            "nothing known here at all",
            "battery battery screen",
        ];
        let mut some = 0;
        for h in heard {
            let want = m.scores(h);
            let got = ix.scores(&m, &Heard::new(h));
            let bits = |v: &Option<Vec<f32>>| {
                v.as_ref()
                    .map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
            };
            assert_eq!(bits(&got), bits(&want), "{h}");
            some += usize::from(want.is_some());
        }
        assert!(some >= 4, "the texts must reach the experts");
        // Both experts at once: a retrieval-only model differs.
        let mut r = m.clone();
        r.retrieval_weight = 0.0;
        assert_ne!(r.scores(heard[0]), m.scores(heard[0]));
    }
}
