//! What past customers who spoke alike were answered: the nearest
//! training customer utterances, their words weighted by how much each
//! word tells about the reply, vote for the label of the clerk's reply
//! (the labels of [`super::answer`]).
//!
//! Two things the naive Bayes over the same terms gets wrong, on long
//! turns with one content word in chatter: (1) a rare chatter word ("on a
//! trip to norway") is as strong evidence as the feature word, since both
//! are seen a few times; here a word counts by how far the replies of the
//! utterances that have it move from the replies overall (a word said
//! before every kind of reply weighs nothing, however rare), and (2) a
//! multinomial likelihood never counts a word's absence, so a question
//! naming only a feature scores a comparison of that feature as high as
//! its plain answer; a cosine between whole utterances does count it (a
//! comparison question also names the other product and the comparing,
//! and is farther from the plain question).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::answer::terms;

/// Prior weight (in utterances) each term's reply distribution is shrunk
/// with towards the replies overall: a word seen twice with one reply
/// tells less than one seen fifty times.
const SHRINK: f32 = 4.0;

/// Neighbours that vote.
pub const NEIGHBOURS: usize = 12;

/// Prior weight (in votes) of the overall reply distribution in the vote.
const VOTE_PRIOR: f32 = 0.5;

/// The answer model's retrieval: the training replies whose customer utterances share most terms
/// with the one heard vote on the reply.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnswerRetrieval {
    terms: BTreeMap<String, u32>,
    /// How much each term tells about the reply (nats).
    weight: Vec<f32>,
    /// Each training utterance as a unit vector of weighted term counts.
    rows: Vec<Vec<(u32, f32)>>,
    labels: Vec<u32>,
    /// The replies overall (shares over labels).
    prior: Vec<f32>,
}

impl AnswerRetrieval {
    /// `docs`: the terms of each training utterance and the label of its
    /// reply (`< labels`). Terms of fewer than two utterances are left
    /// out. `None` when no term remains.
    pub fn fit(docs: &[(Vec<String>, usize)], labels: usize) -> Option<Self> {
        let mut prior = vec![0f32; labels];
        for (_, l) in docs {
            prior[*l] += 1.0;
        }
        let n = docs.len().max(1) as f32;
        prior.iter_mut().for_each(|p| *p /= n);
        // Per term: how many utterances of each label have it.
        let mut per_term: BTreeMap<&str, BTreeMap<usize, f32>> = BTreeMap::new();
        for (ts, l) in docs {
            let mut u: Vec<&str> = ts.iter().map(String::as_str).collect();
            u.sort_unstable();
            u.dedup();
            for t in u {
                *per_term.entry(t).or_default().entry(*l).or_default() += 1.0;
            }
        }
        let mut terms = BTreeMap::new();
        let mut weight = Vec::new();
        for (t, by_label) in per_term {
            let df: f32 = by_label.values().sum();
            if df < 2.0 {
                continue;
            }
            // KL(p(label | term) || p(label)), p(label | term) shrunk
            // towards the prior by SHRINK utterances; labels the term
            // never saw keep their prior mass and add nothing.
            let z = df + SHRINK;
            let mut kl = 0f32;
            let mut seen_prior = 0f32;
            for (&l, &c) in &by_label {
                let p = (c + SHRINK * prior[l]) / z;
                kl += p * (p / prior[l]).ln();
                seen_prior += prior[l];
            }
            let rest = SHRINK * (1.0 - seen_prior) / z;
            if rest > 0.0 && seen_prior < 1.0 {
                kl += rest * (rest / (1.0 - seen_prior)).ln();
            }
            terms.insert(t.to_owned(), weight.len() as u32);
            weight.push(kl.max(0.0));
        }
        if terms.is_empty() {
            return None;
        }
        let mut r = Self {
            terms,
            weight,
            rows: Vec::new(),
            labels: Vec::new(),
            prior,
        };
        for (ts, l) in docs {
            let v = r.vector(ts);
            if !v.is_empty() {
                r.rows.push(v);
                r.labels.push(*l as u32);
            }
        }
        Some(r)
    }

    /// The retrieval vector of an utterance (see `Self::vector`).
    pub fn query(&self, text: &str) -> Vec<(u32, f32)> {
        self.vector(&terms(text))
    }

    /// The weighted, unit-length term vector of an utterance's terms,
    /// sorted by term; empty when no known term has weight.
    pub(super) fn vector(&self, ts: &[String]) -> Vec<(u32, f32)> {
        let mut v: BTreeMap<u32, f32> = BTreeMap::new();
        for t in ts {
            if let Some(&i) = self.terms.get(t) {
                *v.entry(i).or_default() += self.weight[i as usize];
            }
        }
        let norm = v.values().map(|x| x * x).sum::<f32>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return Vec::new();
        }
        v.into_iter().map(|(i, x)| (i, x / norm)).collect()
    }

    /// The log of each label's share of the neighbours' votes (each
    /// neighbour votes its cosine, the overall replies a little), shifted
    /// so the best label has 0; `None` when no known term is in `text`.
    pub fn scores(&self, text: &str) -> Option<Vec<f32>> {
        let q = self.vector(&terms(text));
        if q.is_empty() {
            return None;
        }
        let sims: Vec<(f32, u32)> = self
            .rows
            .iter()
            .zip(&self.labels)
            .map(|(r, &l)| (dot(&q, r), l))
            .filter(|(s, _)| *s > 0.0)
            .collect();
        self.vote(sims)
    }

    /// The scores of [`Self::scores`] from the cosines above 0 of the
    /// query to the training rows, with their rows' labels, in row order.
    pub(super) fn vote(&self, mut sims: Vec<(f32, u32)>) -> Option<Vec<f32>> {
        if sims.is_empty() {
            return None;
        }
        sims.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        sims.truncate(NEIGHBOURS);
        let total: f32 = sims.iter().map(|(s, _)| s).sum();
        let mut votes: Vec<f32> = self.prior.iter().map(|p| p * VOTE_PRIOR).collect();
        for (s, l) in &sims {
            votes[*l as usize] += s;
        }
        let z = total + VOTE_PRIOR;
        let mut out: Vec<f32> = votes.iter().map(|v| (v / z).max(1e-9).ln()).collect();
        let top = out.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        out.iter_mut().for_each(|x| *x -= top);
        Some(out)
    }

    /// Each training row (unit vector sorted by term) with its reply's
    /// label, for the decision-time index
    /// ([`super::answer_index::AnswerIndex`]).
    pub(super) fn rows(&self) -> impl Iterator<Item = (&[(u32, f32)], u32)> {
        self.rows
            .iter()
            .map(Vec::as_slice)
            .zip(self.labels.iter().copied())
    }

    /// Terms the retrieval knows.
    pub(super) fn term_count(&self) -> usize {
        self.weight.len()
    }

    /// How much `term` (a stem, or two joined by a space) tells about the
    /// reply; 0 for an unknown term.
    pub fn term_weight(&self, term: &str) -> f32 {
        self.terms
            .get(term)
            .map_or(0.0, |&i| self.weight[i as usize])
    }
}

/// Dot product of two sparse vectors sorted by index (the cosine, for
/// unit vectors).
pub fn dot<I: Ord>(a: &[(I, f32)], b: &[(I, f32)]) -> f32 {
    let (mut i, mut j, mut s) = (0, 0, 0f32);
    while i < a.len() && j < b.len() {
        match a[i].0.cmp(&b[j].0) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                s += a[i].1 * b[j].1;
                i += 1;
                j += 1;
            }
        }
    }
    s
}
