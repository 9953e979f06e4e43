//! The typical utterance of a cluster (thesis 2.4.2.1): the member whose
//! term-frequency vector has the highest summed cosine similarity to the
//! other members, and how coherent the cluster is around it.
//!
//! Terms here are the surface words (lower-cased, stop words kept, not
//! stemmed) and their bigrams: the robot speaks the surface form, so "how
//! may I help you" should beat "how me I help you" even though both stem
//! to the same content words. With unit TF vectors t_i and the cluster sum
//! S = Σ w_j t_j, the similarity sum of i to all other members is
//! t_i·S − 1, so a cluster of any size costs one pass over its members.

use std::collections::{HashMap, HashSet};

use super::tokenize::tokens;

/// Unit-normalised sparse TF vectors over a vocabulary local to one call.
pub struct TfVectors {
    /// One vector per text, (term, weight) pairs sorted by term.
    pub rows: Vec<Vec<(usize, f64)>>,
    /// Terms in the call's vocabulary.
    pub vocab_len: usize,
}

/// Word-count vectors of `texts`, for picking a cluster's typical utterance by its words rather
/// than its meaning vector.
pub fn tf_vectors(texts: &[&str]) -> TfVectors {
    let mut vocab: HashMap<String, usize> = HashMap::new();
    let mut rows = Vec::with_capacity(texts.len());
    for t in texts {
        let w = tokens(t);
        let mut terms: Vec<String> = w.clone();
        terms.extend(w.windows(2).map(|p| p.join(" ")));
        let mut idx: Vec<usize> = terms
            .into_iter()
            .map(|t| {
                let next = vocab.len();
                *vocab.entry(t).or_insert(next)
            })
            .collect();
        idx.sort_unstable();
        let mut row: Vec<(usize, f64)> = Vec::new();
        for j in idx {
            match row.last_mut() {
                Some((k, c)) if *k == j => *c += 1.0,
                _ => row.push((j, 1.0)),
            }
        }
        let norm = row.iter().map(|(_, c)| c * c).sum::<f64>().sqrt();
        for (_, c) in &mut row {
            *c /= norm;
        }
        rows.push(row);
    }
    TfVectors {
        rows,
        vocab_len: vocab.len(),
    }
}

/// Index into `members` of the typical one, and the coherence: its mean
/// TF cosine similarity to the other utterances (0 for a lone utterance:
/// nothing corroborates it). `weights[i]` is how many identical texts
/// member `i` stands for. Ties go to the heavier, then the earlier member.
pub fn typical(
    members: &[usize],
    weights: &[f64],
    tf: &TfVectors,
    scratch: &mut Vec<f64>,
) -> (usize, f64) {
    scratch.resize(tf.vocab_len, 0.0);
    let total: f64 = members.iter().map(|&m| weights[m]).sum();
    for &m in members {
        for &(j, v) in &tf.rows[m] {
            scratch[j] += weights[m] * v;
        }
    }
    let mut best = (0usize, f64::NEG_INFINITY, 0.0f64);
    for (k, &m) in members.iter().enumerate() {
        let row = &tf.rows[m];
        let dot: f64 = row.iter().map(|&(j, v)| v * scratch[j]).sum();
        let own = if row.is_empty() { 0.0 } else { 1.0 };
        let sum = dot - own;
        let better = sum > best.1 + 1e-9 || ((sum - best.1).abs() <= 1e-9 && weights[m] > best.2);
        if better {
            best = (k, sum, weights[m]);
        }
    }
    for &m in members {
        for &(j, _) in &tf.rows[m] {
            scratch[j] = 0.0;
        }
    }
    let coherence = if total > 1.0 {
        (best.1 / (total - 1.0)).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (best.0, coherence)
}

/// The wording to speak among `texts` (one cluster's members in one
/// context): the most central by TF cosine, leaving out any that
/// [`Vocabulary::suspect`] flags; `None` for no texts. When every text is
/// suspect, the most central.
pub fn wording(texts: &[&str], vocabulary: &Vocabulary) -> Option<usize> {
    if texts.is_empty() {
        return None;
    }
    let tf = tf_vectors(texts);
    let members: Vec<usize> = (0..texts.len()).collect();
    let weights = vec![1.0; texts.len()];
    let mut scratch = Vec::new();
    let allowed: Vec<usize> = members
        .iter()
        .copied()
        .filter(|&i| !vocabulary.suspect(texts[i]))
        .collect();
    let pool = if allowed.is_empty() { members } else { allowed };
    let pool = vocabulary.best_attested(texts, &pool);
    let (k, _) = typical(&pool, &weights, &tf, &mut scratch);
    Some(pool[k])
}

/// The wording to speak in one context: among `context` (indices into
/// `texts`, a cluster's members said in that context), the one most like
/// the context's members and the whole cluster together (each context
/// member counts twice), leaving out what [`Vocabulary::suspect`] flags.
/// A context of a few members has a garbled one as often as a clean one;
/// measured against the whole cluster, the garbled one loses, while the
/// context's own form ("it is also only 14 kilograms" after a pause) still
/// wins over the answer form. `None` for an empty context.
pub fn wording_in(texts: &[&str], context: &[usize], vocabulary: &Vocabulary) -> Option<usize> {
    if context.is_empty() {
        return None;
    }
    let tf = tf_vectors(texts);
    let allowed: Vec<usize> = context
        .iter()
        .copied()
        .filter(|&i| !vocabulary.suspect(texts[i]))
        .collect();
    let pool = if allowed.is_empty() {
        context.to_vec()
    } else {
        allowed
    };
    let pool = vocabulary.best_attested(texts, &pool);
    most_typical_among(&tf, &tf.total(), context, &pool)
}

/// [`wording_in`] over vectors already made and without a vocabulary: the
/// member of `context` most like the context and the whole set together.
/// `total` is [`TfVectors::total`], made once for many contexts, so a
/// context costs its own size, not the set's.
pub fn most_typical_in(tf: &TfVectors, total: &[f64], context: &[usize]) -> Option<usize> {
    most_typical_among(tf, total, context, context)
}

/// The one typicality score: a member's cosine to the whole set plus its
/// cosines to the context's members (the context counts twice), less its
/// cosine to itself in both; the best of `candidates` (members of
/// `context`) wins.
fn most_typical_among(
    tf: &TfVectors,
    total: &[f64],
    context: &[usize],
    candidates: &[usize],
) -> Option<usize> {
    let mut near = vec![0f64; tf.vocab_len];
    for &c in context {
        for &(j, v) in &tf.rows[c] {
            near[j] += v;
        }
    }
    let score = |i: usize| -> f64 {
        let row = &tf.rows[i];
        let dot: f64 = row.iter().map(|&(j, v)| v * (total[j] + near[j])).sum();
        dot - if row.is_empty() { 0.0 } else { 2.0 }
    };
    best_scored(candidates, score)
}

impl TfVectors {
    /// The sum of every row (see [`most_typical_in`]).
    pub fn total(&self) -> Vec<f64> {
        let mut sum = vec![0f64; self.vocab_len];
        for row in &self.rows {
            for &(j, v) in row {
                sum[j] += v;
            }
        }
        sum
    }
}

/// The first of `candidates` with the highest score (a later one must
/// beat it by more than rounding).
fn best_scored(candidates: &[usize], score: impl Fn(usize) -> f64) -> Option<usize> {
    candidates
        .iter()
        .copied()
        .fold(None, |best: Option<(usize, f64)>, i| {
            let s = score(i);
            match best {
                Some((_, b)) if b >= s - 1e-9 => best,
                _ => Some((i, s)),
            }
        })
        .map(|(i, _)| i)
}

/// The catalog's words (product and feature names) and the places they
/// are said in, learned from a corpus of utterances: a word outside the
/// vocabulary said, somewhere in the corpus, exactly where a vocabulary
/// word is said (same neighbours on both sides) is likely the
/// recognizer's error for it. A recurring confusion ("canon" heard as
/// "cannon", "color" as "kara") is frequent, so frequency cannot tell it
/// from the real word; its context can.
///
/// It also knows which word triples the corpus says in more than one
/// utterance ([`Vocabulary::attested`]): a clerk's phrasing is said again,
/// by other clerks and in other visits, while an ASR garble ("thank you
/// coming in today", "what i do for you today we have i'm a few new") makes
/// triples nobody else says.
#[derive(Debug, Clone, Default)]
pub struct Vocabulary {
    words: HashSet<String>,
    slots: HashSet<(String, String)>,
    /// Word triples (sentence ends marked) -> how many utterances say them.
    triples: HashMap<String, u32>,
}

impl Vocabulary {
    /// `words` lower case; `corpus`: the utterances whose contexts count.
    pub fn new(words: impl IntoIterator<Item = String>, corpus: &[&str]) -> Self {
        let words: HashSet<String> = words.into_iter().map(|w| w.to_lowercase()).collect();
        let mut slots = HashSet::new();
        let mut triples: HashMap<String, u32> = HashMap::new();
        for t in corpus {
            let w = tokens(t);
            if !words.is_empty() {
                for (i, x) in w.iter().enumerate() {
                    if words.contains(x) {
                        slots.insert(slot(&w, i));
                    }
                }
            }
            let own: HashSet<String> = word_triples(&w).into_iter().collect();
            for k in own {
                *triples.entry(k).or_default() += 1;
            }
        }
        Self {
            words,
            slots,
            triples,
        }
    }

    /// The share of `text`'s word triples (its first and last words
    /// marked as such) that at least one other utterance of the corpus
    /// says too; `text` is one of the corpus's utterances. 1 for a text
    /// too short to have any, and for an empty corpus (nothing to attest).
    pub fn attested(&self, text: &str) -> f64 {
        if self.triples.is_empty() {
            return 1.0;
        }
        let w = tokens(text);
        let (mut all, mut seen) = (0usize, 0usize);
        for k in word_triples(&w) {
            all += 1;
            seen += usize::from(self.triples.get(&k).is_some_and(|&n| n >= 2));
        }
        if all == 0 {
            1.0
        } else {
            seen as f64 / all as f64
        }
    }

    /// The members of `pool` (indices into `texts`) whose phrasing is the
    /// best attested ([`Self::attested`]): typicality counts shared words
    /// and cannot see their order, so a garble that keeps most of a
    /// phrasing's words in a broken order ("what can i do you today")
    /// scores like the phrasing itself; among the best attested it decides.
    pub fn best_attested(&self, texts: &[&str], pool: &[usize]) -> Vec<usize> {
        let shares: Vec<f64> = pool.iter().map(|&i| self.attested(texts[i])).collect();
        let best = shares.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        pool.iter()
            .zip(&shares)
            .filter(|&(_, &s)| s >= best - 1e-9)
            .map(|(&i, _)| i)
            .collect()
    }

    /// True without catalog words: then nothing is flagged as suspect.
    pub fn is_empty(&self) -> bool {
        self.words.is_empty()
    }

    /// Whether `text` has a content word outside the vocabulary in a place
    /// where the corpus says a vocabulary word.
    pub fn suspect(&self, text: &str) -> bool {
        if self.words.is_empty() {
            return false;
        }
        let w = tokens(text);
        w.iter().enumerate().any(|(i, t)| {
            !self.words.contains(t) && !is_stop(t) && self.slots.contains(&slot(&w, i))
        })
    }
}

/// A sentence's word triples, its ends marked, each as one key.
fn word_triples(w: &[String]) -> Vec<String> {
    if w.is_empty() {
        return Vec::new();
    }
    let padded: Vec<&str> = std::iter::once("<s>")
        .chain(w.iter().map(String::as_str))
        .chain(std::iter::once("</s>"))
        .collect();
    padded.windows(3).map(|t| t.join(" ")).collect()
}

fn slot(w: &[String], i: usize) -> (String, String) {
    let prev = if i == 0 { "<s>" } else { w[i - 1].as_str() };
    let next = w.get(i + 1).map_or("</s>", String::as_str);
    (prev.to_owned(), next.to_owned())
}

fn is_stop(t: &str) -> bool {
    super::stopwords::is_stop_word(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picks_the_member_most_like_the_rest() {
        let texts = [
            "how may i help you",
            "how may i help you today",
            "how me i help you",
            "may i help you",
            "yeah mazzy ball night",
        ];
        let tf = tf_vectors(&texts);
        let members: Vec<usize> = (0..texts.len()).collect();
        let (k, coh) = typical(&members, &[1.0; 5], &tf, &mut Vec::new());
        assert_eq!(texts[k], "how may i help you");
        assert!(coh > 0.4 && coh < 1.0, "{coh}");
    }

    #[test]
    fn duplicates_weigh_in_and_nonsense_is_incoherent() {
        let texts = ["may i help you", "can i help you"];
        let tf = tf_vectors(&texts);
        let (k, coh) = typical(&[0, 1], &[1.0, 4.0], &tf, &mut Vec::new());
        assert_eq!(k, 1);
        assert!(coh > 0.5);
        let junk = [
            "yeah mazzy s ball night hours 515",
            "lens include north florida",
            "kara",
        ];
        let tf = tf_vectors(&junk);
        let (_, coh) = typical(&[0, 1, 2], &[1.0; 3], &tf, &mut Vec::new());
        assert!(coh < 0.05, "{coh}");
        let (_, lone) = typical(&[0], &[1.0], &tf, &mut Vec::new());
        assert_eq!(lone, 0.0);
    }

    #[test]
    fn a_recurring_misrecognition_of_a_catalog_word_is_never_the_wording() {
        // "kara" is how the recognizer often hears "color"; as a duplicate
        // it would be the most central wording. "the color is" is said
        // elsewhere in the corpus, not among these texts.
        let texts = [
            "this kara is red",
            "this kara is red",
            "this kara is red",
            "this color is red",
            "yes this color is red",
        ];
        let corpus = ["i like this color is it red", "kara soda"];
        let vocab = Vocabulary::new(["color".to_string(), "red".to_string()], &corpus);
        let bad: Vec<bool> = texts.iter().map(|t| vocab.suspect(t)).collect();
        assert_eq!(bad, [true, true, true, false, false]);
        assert!(!vocab.suspect("kara soda"), "a word of its own context");
        let k = wording(&texts, &vocab).unwrap();
        assert_eq!(texts[k], "this color is red");
        // Without a vocabulary nothing is suspect: the duplicates win.
        let k = wording(&texts, &Vocabulary::default()).unwrap();
        assert_eq!(texts[k], "this kara is red");
    }
}
