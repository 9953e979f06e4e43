//! The answer's form: does the clerk's reply name another product (a
//! comparison, "302 grams whereas the nikon has 1415") or state the fact
//! of the product at hand? One speech cluster holds one fact in both
//! forms, and the answer model's labels join them (its experts weigh a
//! word by how much it moves the *fact*, so "compared to" and "better
//! than", said before every fact, weigh nothing there). Which form the
//! customer asked for is this model's: a naive Bayes over the customer's
//! terms, and one term more when the question names a word of a product
//! other than the one at hand, labelled by the form of the clerk's reply.
//! Closed loop before it (cameras a + b -> c, seed 5): 74 feature
//! questions answered by a comparison, 60 comparisons by a feature.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::answer::terms;
use crate::text::stems;

/// Additive smoothing of the term counts per form.
const ALPHA: f32 = 0.5;

/// Dampings tried (the summed log ratio of `n` terms is divided by
/// `n^damping`), chosen by leave-one-out log loss on the training pairs.
const DAMPINGS: [f32; 3] = [0.0, 0.5, 1.0];

/// The term added when the question names another product's word.
const NAMES_OTHER: &str = "\u{1}names another product";

/// The fitted model of the reply's form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnswerForm {
    /// Stems that belong to one product (learned from the clerks'
    /// answers, see `answer_wordings`), and that product.
    product_words: BTreeMap<String, String>,
    /// `log p(term | comparison) - log p(term | statement)`.
    log_ratio: BTreeMap<String, f32>,
    /// The prior log odds of a comparison.
    prior: f32,
    /// See [`DAMPINGS`].
    damping: f32,
}

/// The terms of a question asked at `here`: its stems and stem pairs,
/// and [`NAMES_OTHER`] when a stem belongs to another product.
fn features(text: &str, here: Option<&str>, words: &BTreeMap<String, String>) -> Vec<String> {
    let mut t = terms(text);
    let other = here.is_some_and(|h| {
        stems(text)
            .iter()
            .any(|w| words.get(w).is_some_and(|p| p != h))
    });
    if other {
        t.push(NAMES_OTHER.to_owned());
    }
    t
}

impl AnswerForm {
    /// Fits on `(customer utterance, product at hand, the reply names
    /// another product)`. Terms seen in fewer than two questions are
    /// left out. `None` when one form never occurs (nothing to tell).
    pub fn fit(
        examples: &[(&str, Option<&str>, bool)],
        product_words: BTreeMap<String, String>,
    ) -> Option<Self> {
        let docs: Vec<(Vec<String>, bool)> = examples
            .iter()
            .map(|(t, h, c)| {
                let mut f = features(t, *h, &product_words);
                f.sort();
                f.dedup();
                (f, *c)
            })
            .collect();
        let n_cmp = docs.iter().filter(|d| d.1).count();
        if n_cmp == 0 || n_cmp == docs.len() {
            return None;
        }
        let mut df: BTreeMap<&str, [f32; 2]> = BTreeMap::new();
        for (f, c) in &docs {
            for t in f {
                df.entry(t.as_str()).or_default()[usize::from(*c)] += 1.0;
            }
        }
        df.retain(|_, n| n[0] + n[1] >= 2.0);
        let known_terms =
            |f: &[String]| f.iter().filter(|t| df.contains_key(t.as_str())).count() as f32;
        let mut tot = [0f32; 2];
        for (f, c) in &docs {
            tot[usize::from(*c)] += known_terms(f);
        }
        let v = df.len() as f32;
        let ratio = |n: [f32; 2], tot: [f32; 2]| {
            ((n[1] + ALPHA) / (tot[1] + ALPHA * v)).ln()
                - ((n[0] + ALPHA) / (tot[0] + ALPHA * v)).ln()
        };
        let prior_of = |c: [f32; 2]| ((c[1] + 1.0) / (c[0] + 1.0)).ln();
        let counts = [(docs.len() - n_cmp) as f32, n_cmp as f32];
        // Leave-one-out log loss per damping: each question's own counts
        // taken out of the model that judges it.
        let mut best = (f64::INFINITY, 1.0f32);
        for &d in &DAMPINGS {
            let mut loss = 0f64;
            for (f, c) in &docs {
                let mut own = tot;
                own[usize::from(*c)] = (own[usize::from(*c)] - known_terms(f)).max(0.0);
                let mut cn = counts;
                cn[usize::from(*c)] -= 1.0;
                let known: Vec<f32> = f
                    .iter()
                    .filter_map(|t| df.get(t.as_str()))
                    .map(|n| {
                        let mut n = *n;
                        n[usize::from(*c)] -= 1.0;
                        ratio(n, own)
                    })
                    .collect();
                let z = prior_of(cn) + damped(&known, d);
                let p = 1.0 / (1.0 + (-f64::from(z)).exp());
                let p = if *c { p } else { 1.0 - p };
                loss -= p.max(1e-9).ln();
            }
            if loss < best.0 - 1e-9 {
                best = (loss, d);
            }
        }
        let log_ratio = df
            .iter()
            .map(|(t, n)| ((*t).to_owned(), ratio(*n, tot)))
            .collect();
        Some(Self {
            product_words,
            log_ratio,
            prior: prior_of(counts),
            damping: best.1,
        })
    }

    /// The probability that the reply to `text`, asked at `here`, names
    /// another product.
    pub fn compares(&self, text: &str, here: Option<&str>) -> f32 {
        let known: Vec<f32> = features(text, here, &self.product_words)
            .iter()
            .filter_map(|t| self.log_ratio.get(t).copied())
            .collect();
        let z = self.prior + damped(&known, self.damping);
        1.0 / (1.0 + (-z).exp())
    }
}

fn damped(ratios: &[f32], damping: f32) -> f32 {
    if ratios.is_empty() {
        return 0.0;
    }
    ratios.iter().sum::<f32>() / (ratios.len() as f32).powf(damping)
}

/// Multiplies every speaking class by the probability of the form its
/// answer would take (`form_of`: `Some(true)` a comparison, `None` when
/// unknown, left alone), then scales the speaking classes back to the
/// total they had: the form changes what the robot says, never whether
/// it answers.
pub fn weigh_forms(
    probs: &mut [f32],
    compares: f32,
    form_of: impl Fn(u32) -> Option<bool>,
    speaks: impl Fn(u32) -> bool,
) {
    let (mut before, mut after) = (0f32, 0f32);
    for (c, p) in probs.iter_mut().enumerate() {
        if !speaks(c as u32) {
            continue;
        }
        before += p.max(0.0);
        match form_of(c as u32) {
            Some(true) => *p *= compares,
            Some(false) => *p *= 1.0 - compares,
            None => {}
        }
        after += p.max(0.0);
    }
    if after <= 0.0 || !(before / after).is_finite() {
        return;
    }
    let scale = before / after;
    for (c, p) in probs.iter_mut().enumerate() {
        if speaks(c as u32) {
            *p *= scale;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words() -> BTreeMap<String, String> {
        [("nikon", "nikon"), ("coolpix", "nikon"), ("sony", "sony")]
            .iter()
            .map(|(w, p)| ((*w).to_owned(), (*p).to_owned()))
            .collect()
    }

    #[test]
    fn a_question_naming_another_product_or_asking_better_is_a_comparison() {
        let ex: Vec<(&str, Option<&str>, bool)> = vec![
            ("how heavy is it", Some("sony"), false),
            ("what about the weight", Some("sony"), false),
            ("how long does the battery last", Some("nikon"), false),
            ("tell me about the battery", Some("sony"), false),
            ("what about the zoom", Some("nikon"), false),
            ("is it lighter than the nikon", Some("sony"), true),
            ("which is better the coolpix or this", Some("sony"), true),
            ("better battery than the sony", Some("nikon"), true),
            ("is the zoom better than the nikon", Some("sony"), true),
        ];
        let f = AnswerForm::fit(&ex, words()).unwrap();
        assert!(f.compares("how is the battery compared to the nikon", Some("sony")) > 0.5);
        assert!(f.compares("what about the battery", Some("sony")) < 0.5);
        // The same product word at its own product asks a plain question.
        assert!(
            f.compares("the coolpix battery", Some("nikon"))
                < f.compares("the coolpix battery", Some("sony"))
        );
    }

    #[test]
    fn forms_move_what_is_said_not_whether() {
        let mut p = vec![0.4, 0.3, 0.3];
        weigh_forms(
            &mut p,
            0.9,
            |c| [None, Some(false), Some(true)][c as usize],
            |c| c > 0,
        );
        assert!((p[0] - 0.4).abs() < 1e-6);
        assert!(p[2] > p[1] * 8.0);
        assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-5);
    }
}
