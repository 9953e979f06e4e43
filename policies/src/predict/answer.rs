//! What the customer's words say the answer is about: a multinomial naive
//! Bayes over the stems (and stem pairs) of a customer utterance, with the
//! clerk's reply as the label (its speech cluster, or [`AnswerModel::none`]
//! for a reply without words).
//!
//! The joint state vector carries the customer's speech as a dense LSA
//! vector, where the one word that names the feature asked about ("what
//! kind of glass is on the front") weighs as much as the talk around it
//! ("I mostly take pictures of markets"). The predictors learn little from
//! it: shuffling the customer's words cost DNN-3-AM under 3 points. This
//! model reads the words themselves. At decode time its per-word
//! likelihood, tempered by a weight chosen on held-out decision points,
//! multiplies the core's class probabilities (a product of experts: the
//! core knows where the customer is and what was said before, this model
//! knows what they asked).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::text::ngram::ngrams;
use crate::text::tokenize::stems;

/// Additive smoothing of the word counts.
const ALPHA: f32 = 0.5;

/// Weights tried for the likelihood (0 leaves the core alone).
pub const WEIGHTS: [f32; 9] = [0.0, 0.1, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0];

/// Dampings tried: the summed log likelihood of `n` terms is divided by
/// `n^damping` (0: the naive Bayes sum, overconfident for long turns; 1:
/// the mean per term, where one feature word drowns in the chatter).
pub const DAMPINGS: [f32; 3] = [0.0, 0.5, 1.0];

/// The fitted model; labels `0..clusters` are speech clusters, label
/// `clusters` is "no words".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnswerModel {
    terms: BTreeMap<String, u32>,
    labels: usize,
    /// `log p(term | label)`, row-major `[label][term]`.
    log_like: Vec<f32>,
    /// How much the damped log likelihood counts against the core's log
    /// probabilities (chosen on held-out points when fitting).
    pub weight: f32,
    /// See [`DAMPINGS`] (chosen with the weight).
    pub damping: f32,
}

/// The terms of an utterance: content-word stems and their pairs.
pub fn terms(text: &str) -> Vec<String> {
    ngrams(&stems(text), 1, 2)
}

impl AnswerModel {
    /// Fits on `(customer utterance, label)` pairs; `clusters` is the
    /// number of speech clusters (the "no words" label comes after them).
    /// Terms seen in fewer than two utterances are left out (a one-off
    /// misrecognition says nothing about the next utterance). `None` when
    /// no term remains.
    pub fn fit(examples: &[(&str, u32)], clusters: usize) -> Option<Self> {
        let labels = clusters + 1;
        let mut df: BTreeMap<String, usize> = BTreeMap::new();
        let docs: Vec<(Vec<String>, usize)> = examples
            .iter()
            .map(|(t, l)| (terms(t), (*l as usize).min(clusters)))
            .collect();
        for (ts, _) in &docs {
            let mut u: Vec<&String> = ts.iter().collect();
            u.sort();
            u.dedup();
            for t in u {
                *df.entry(t.clone()).or_default() += 1;
            }
        }
        let terms: BTreeMap<String, u32> = df
            .into_iter()
            .filter(|(_, n)| *n >= 2)
            .enumerate()
            .map(|(i, (t, _))| (t, i as u32))
            .collect();
        if terms.is_empty() {
            return None;
        }
        let v = terms.len();
        let mut counts = vec![0f32; labels * v];
        for (ts, l) in &docs {
            for t in ts {
                if let Some(&i) = terms.get(t) {
                    counts[l * v + i as usize] += 1.0;
                }
            }
        }
        for l in 0..labels {
            let row = &mut counts[l * v..(l + 1) * v];
            let total: f32 = row.iter().sum::<f32>() + ALPHA * v as f32;
            row.iter_mut().for_each(|c| *c = ((*c + ALPHA) / total).ln());
        }
        Some(Self {
            terms,
            labels,
            log_like: counts,
            weight: 0.0,
            damping: 1.0,
        })
    }

    /// The "no words" label.
    pub fn none(&self) -> u32 {
        (self.labels - 1) as u32
    }

    /// The log likelihood of the known terms of `text` under each label,
    /// damped by the model's [`AnswerModel::damping`] and shifted so the
    /// best label has 0; `None` when no term is known.
    pub fn scores(&self, text: &str) -> Option<Vec<f32>> {
        self.scores_damped(text, self.damping)
    }

    /// [`AnswerModel::scores`] with an explicit damping (for choosing one).
    pub fn scores_damped(&self, text: &str, damping: f32) -> Option<Vec<f32>> {
        let idx: Vec<usize> = terms(text)
            .iter()
            .filter_map(|t| self.terms.get(t).map(|&i| i as usize))
            .collect();
        if idx.is_empty() {
            return None;
        }
        let v = self.terms.len();
        let n = (idx.len() as f32).powf(damping);
        let mut s: Vec<f32> = (0..self.labels)
            .map(|l| idx.iter().map(|&i| self.log_like[l * v + i]).sum::<f32>() / n)
            .collect();
        let top = s.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        s.iter_mut().for_each(|x| *x -= top);
        Some(s)
    }

    /// Multiplies class probabilities by the tempered likelihood of each
    /// class's label and renormalizes. `label_of` maps a class to its
    /// label. Leaves `probs` alone when the weight is 0 or nothing is known.
    pub fn reweigh(&self, probs: &mut [f32], scores: &[f32], label_of: impl Fn(u32) -> u32) {
        reweigh(probs, scores, self.weight, label_of);
    }
}

/// [`AnswerModel::reweigh`] with an explicit weight (for choosing one).
pub fn reweigh(probs: &mut [f32], scores: &[f32], weight: f32, label_of: impl Fn(u32) -> u32) {
    if weight == 0.0 {
        return;
    }
    let mut total = 0f32;
    for (c, p) in probs.iter_mut().enumerate() {
        let s = scores
            .get(label_of(c as u32) as usize)
            .copied()
            .unwrap_or(0.0);
        *p = p.max(0.0) * (weight * s).exp();
        total += *p;
    }
    if total > 0.0 && total.is_finite() {
        probs.iter_mut().for_each(|p| *p /= total);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_feature_word_decides_among_the_chatter() {
        // Label 0: battery answers, 1: lens answers; the talk around the
        // question is the same for both.
        let ex = [
            ("i take pictures of markets how long does the battery last", 0),
            ("for a trip to italy what about the battery", 0),
            ("the battery is it good i take pictures of birds", 0),
            ("i take pictures of markets what lens does it have", 1),
            ("for a trip to italy what about the lens", 1),
            ("the lens is it good i take pictures of birds", 1),
        ];
        let m = AnswerModel::fit(&ex, 2).unwrap();
        let s = m
            .scores_damped("i mostly take pictures of markets and the battery", 1.0)
            .unwrap();
        assert_eq!(s[0], 0.0);
        assert!(s[1] < 0.0, "{s:?}");
        assert!(m.scores("zzz qqq").is_none());
        let mut p = vec![0.2, 0.4, 0.4];
        reweigh(&mut p, &s, 8.0, |c| if c == 0 { 2 } else { c - 1 });
        assert!(p[1] > p[2], "{p:?}");
        assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-5);
    }
}
