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
//! likelihood and the retrieval's vote, each tempered by a weight, and
//! the core's class probabilities are multiplied (a product of experts:
//! the core knows where the customer is and what was said before, this
//! model knows what they asked); the weights are chosen on held-out
//! decision points (see [`super::answer_pool`]).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::answer_form::AnswerForm;
use super::answer_retrieval::AnswerRetrieval;
use crate::text::ngrams;
use crate::text::stems;

/// Additive smoothing of the word counts.
const ALPHA: f32 = 0.5;

/// Dampings tried: the summed log likelihood of `n` terms is divided by
/// `n^damping` (0: the naive Bayes sum, overconfident for long turns; 1:
/// the mean per term, where one feature word drowns in the chatter).
pub const DAMPINGS: [f32; 3] = [0.0, 0.5, 1.0];

/// Factors tried for a class that says again a fact the session already
/// has about its product, at a customer's action (1 leaves it alone, 0
/// never repeats). Clerks seldom repeat a fact unless asked for it again;
/// how seldom, against what the customer's words ask, is the data's to
/// say (chosen on held-out points, see [`AnswerModel::repeat`]).
pub const REPEATS: [f32; 6] = [1.0, 0.5, 0.25, 0.1, 0.03, 0.0];

/// Cosines at or above which two clusters' centroids share a label, tried
/// when fitting (above 1: every cluster its own label).
pub const GROUPINGS: [f32; 4] = [1.1, 0.8, 0.6, 0.4];

/// The fitted model. Labels are groups of speech clusters, then "no
/// words": one fact is a cluster per product ("the canon's battery lasts
/// 235 shots", "the sony's 260"), and the customer's words ("how long does
/// the battery last") tell the fact, not the product; a label per cluster
/// would split the few examples of each fact between its products.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnswerModel {
    terms: BTreeMap<String, u32>,
    labels: usize,
    /// The label of each speech cluster.
    group_of: Vec<u32>,
    /// `log p(term | label)`, row-major `[label][term]`.
    log_like: Vec<f32>,
    /// How much the damped log likelihood counts (chosen on held-out
    /// points with the retrieval's weight, see [`super::answer_pool`]).
    pub bayes_weight: f32,
    /// See [`DAMPINGS`] (chosen with the weights).
    pub damping: f32,
    /// The nearest past customer utterances' replies, over the same
    /// labels (see [`AnswerRetrieval`]).
    pub retrieval: Option<AnswerRetrieval>,
    /// How much the retrieval's log vote counts (fitted with the naive
    /// Bayes's weight: both experts speak at once).
    pub retrieval_weight: f32,
    /// What a class that repeats a fact the session has about its product
    /// is multiplied by after the reweighing (see [`REPEATS`]; chosen on
    /// held-out points after the weight). After a yield the decode never
    /// repeats; an answer may, when the customer asks again.
    pub repeat: f32,
    /// Whether the reply names another product, from the customer's words
    /// (see [`AnswerForm`]); fitted with the answers' wordings.
    pub form: Option<AnswerForm>,
}

/// The terms of an utterance: content-word stems and their pairs.
pub fn terms(text: &str) -> Vec<String> {
    ngrams(&stems(text), 1, 2)
}

impl AnswerModel {
    /// Fits on `(customer utterance, cluster of the reply)` pairs, a
    /// cluster `>= group_of.len()` meaning no words; `group_of` gives each
    /// cluster's label (see [`groups`]). Terms seen in fewer than two
    /// utterances are left out (a one-off misrecognition says nothing
    /// about the next utterance). `None` when no term remains.
    pub fn fit(examples: &[(&str, u32)], group_of: &[u32]) -> Option<Self> {
        let groups = group_of.iter().map(|g| *g as usize + 1).max().unwrap_or(0);
        let labels = groups + 1;
        let clusters = groups;
        let mut df: BTreeMap<String, usize> = BTreeMap::new();
        let docs: Vec<(Vec<String>, usize)> = examples
            .iter()
            .map(|(t, c)| {
                let l = group_of.get(*c as usize).map_or(clusters, |g| *g as usize);
                (terms(t), l)
            })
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
        let retrieval = AnswerRetrieval::fit(&docs, labels);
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
            row.iter_mut()
                .for_each(|c| *c = ((*c + ALPHA) / total).ln());
        }
        Some(Self {
            terms,
            labels,
            group_of: group_of.to_vec(),
            log_like: counts,
            bayes_weight: 0.0,
            damping: 1.0,
            retrieval,
            retrieval_weight: 0.0,
            repeat: 1.0,
            form: None,
        })
    }

    /// The term index, the labels and `log p(term | label)` row-major
    /// `[label][term]`, for the decision-time tables
    /// ([`super::answer_index::AnswerIndex`]).
    pub(super) fn likelihoods(&self) -> (&BTreeMap<String, u32>, usize, &[f32]) {
        (&self.terms, self.labels, &self.log_like)
    }

    /// The "no words" label.
    pub fn none(&self) -> u32 {
        (self.labels - 1) as u32
    }

    /// The label of a reply: its cluster's group, or "no words".
    pub fn label(&self, cluster: Option<u32>) -> u32 {
        cluster
            .and_then(|c| self.group_of.get(c as usize).copied())
            .unwrap_or(self.none())
    }

    /// What the customer's words say of each label: the naive Bayes's
    /// damped log likelihood and the retrieval's log vote (each shifted so
    /// its best label has 0), weighted by the model's weights and summed;
    /// `None` when no term is known.
    pub fn scores(&self, text: &str) -> Option<Vec<f32>> {
        let bayes = self.scores_damped(text, self.damping)?;
        Some(self.combine(&bayes, self.retrieval_scores(text).as_deref()))
    }

    /// The experts' scores per label weighted and summed (a label the
    /// retrieval has no vote for gets 0 from it).
    pub(super) fn combine(&self, bayes: &[f32], vote: Option<&[f32]>) -> Vec<f32> {
        bayes
            .iter()
            .enumerate()
            .map(|(l, b)| {
                let r = vote.and_then(|v| v.get(l)).copied().unwrap_or(0.0);
                self.bayes_weight * b + self.retrieval_weight * r
            })
            .collect()
    }

    /// The retrieval's log vote per label (see [`AnswerRetrieval::scores`]).
    pub fn retrieval_scores(&self, text: &str) -> Option<Vec<f32>> {
        self.retrieval.as_ref()?.scores(text)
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

    /// Multiplies class probabilities by `exp` of their label's
    /// [`AnswerModel::scores`] and renormalizes. `label_of` maps a class
    /// to its label.
    pub fn reweigh(&self, probs: &mut [f32], scores: &[f32], label_of: impl Fn(u32) -> u32) {
        pool(probs, scores, 1.0, label_of);
    }
}

/// Labels for clusters whose centroids (unit vectors) are linked by a
/// cosine of at least `min_cos`, through any chain of such links; labels
/// numbered by first member. Returns each cluster's label.
pub fn groups(centroids: &[&[f32]], min_cos: f32) -> Vec<u32> {
    let n = centroids.len();
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for i in 0..n {
        for j in i + 1..n {
            let (a, b) = (centroids[i], centroids[j]);
            if a.len() != b.len() || a.is_empty() {
                continue;
            }
            let cos: f32 = a.iter().zip(b).map(|(x, y)| x * y).sum();
            if cos >= min_cos {
                let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
                parent[ri.max(rj)] = ri.min(rj);
            }
        }
    }
    let mut label = vec![u32::MAX; n];
    let mut next = 0u32;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let r = root(&mut parent, i);
        if label[r] == u32::MAX {
            label[r] = next;
            next += 1;
        }
        out.push(label[r]);
    }
    out
}

/// Multiplies by `factor` the probability of every class `repeats` says
/// would repeat a fact, then scales the speaking classes (`speaks`) back
/// to the total they had: the factor changes what the robot says, never
/// whether it answers. Renormalizing over every class instead moved the
/// damped mass onto silence and left more customers unanswered (closed
/// loop, store-c seed 6: 8.3 -> 9.9 %). Nothing changes when `factor` is 1
/// or every speaking class would repeat.
pub fn damp_repeats(
    probs: &mut [f32],
    factor: f32,
    repeats: impl Fn(u32) -> bool,
    speaks: impl Fn(u32) -> bool,
) {
    if factor == 1.0 {
        return;
    }
    let (mut spoken, mut repeated) = (0f32, 0f32);
    for (c, p) in probs.iter().enumerate() {
        if speaks(c as u32) {
            spoken += p.max(0.0);
            if repeats(c as u32) {
                repeated += p.max(0.0);
            }
        }
    }
    let kept = spoken - repeated + factor * repeated;
    if kept <= 0.0 || !(spoken / kept).is_finite() {
        return;
    }
    let scale = spoken / kept;
    for (c, p) in probs.iter_mut().enumerate() {
        if speaks(c as u32) {
            *p *= scale * if repeats(c as u32) { factor } else { 1.0 };
        }
    }
}

/// `probs` raised to `power`, times `exp` of each class's label score,
/// renormalized (computed in logs, so a class the core nearly rules out
/// keeps its order at a low power). Nothing changes at power 1 with no
/// scores.
pub fn pool(probs: &mut [f32], scores: &[f32], power: f32, label_of: impl Fn(u32) -> u32) {
    let z: Vec<f64> = probs
        .iter()
        .enumerate()
        .map(|(c, &p)| {
            let s = scores
                .get(label_of(c as u32) as usize)
                .copied()
                .unwrap_or(0.0);
            f64::from(power) * f64::from(super::answer_pool::log_core(p.max(0.0))) + f64::from(s)
        })
        .collect();
    let top = z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !top.is_finite() {
        return;
    }
    let e: Vec<f64> = z.iter().map(|v| (v - top).exp()).collect();
    let total: f64 = e.iter().sum();
    for (p, v) in probs.iter_mut().zip(e) {
        *p = (v / total) as f32;
    }
}

/// Multiplies class probabilities by `exp(weight x score)` of their
/// label and renormalizes (one expert at power 1).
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
