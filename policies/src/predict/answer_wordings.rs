//! Stage 4c of [`super::fit`]: what the robot says when it answers, per
//! cluster the members said in answer to a customer, each with what it
//! answered.

use super::answer_form::AnswerForm;
use super::fit::Examples;
use super::model::Model;
use super::source::Utterances;
use super::{AnswerWording, RobotAction, SourceRef, Wording};
use crate::actions::{self, Response, StepKind};
use std::collections::BTreeMap;

use crate::text::{Vocabulary, most_typical_in, stems, tf_vectors};

/// Stage 4c: every cluster's answers with the customer utterance each
/// answered, in the answer model's retrieval space (see
/// [`super::SpeechCluster::answer_like`]). A wording with a likely
/// misrecognition of a catalog word is left out. Nothing without a
/// retrieval.
pub(super) fn answer_wordings(
    utterances: &Utterances,
    ex: &Examples,
    model: &mut Model,
    vocabulary: &[String],
) {
    let Some(retrieval) = model.answer.as_ref().and_then(|m| m.retrieval.as_ref()) else {
        return;
    };
    let corpus = utterances.clerk();
    let vocab = Vocabulary::new(vocabulary.iter().cloned(), &corpus);
    let mut answers: Vec<Vec<AnswerWording>> = vec![Vec::new(); model.space.clusters.len()];
    // Per cluster, the question each answer answered.
    let mut questions: Vec<Vec<&str>> = vec![Vec::new(); model.space.clusters.len()];
    for e in &ex.examples {
        let Some(RobotAction {
            cluster: Some(c),
            target,
        }) = &e.action
        else {
            continue;
        };
        let (steps, _) = &ex.sets[e.session];
        let st = steps[e.dp.trigger];
        let (StepKind::Action(i), actions::Side::Customer) = (st.kind, st.side) else {
            continue;
        };
        let Response::Clerk { first, last, .. } = e.dp.response else {
            continue;
        };
        let si = e.session;
        let Some(asked) = utterances.speech(si, i) else {
            continue;
        };
        let Some((ai, said)) =
            (first..=last).find_map(|j| utterances.clerk_speech(si, j).map(|t| (j, t)))
        else {
            continue;
        };
        let text = asked;
        let asked = retrieval.query(asked);
        if asked.is_empty() || vocab.suspect(said) {
            continue;
        }
        if let Some(list) = answers.get_mut(*c as usize) {
            questions[*c as usize].push(text);
            list.push(AnswerWording {
                wording: Wording {
                    text: said.to_owned(),
                    source: SourceRef {
                        session: utterances.session_ids[si].clone(),
                        index: ai,
                    },
                },
                product: target.target.clone(),
                asked,
                compares: false,
            });
        }
    }
    let words = product_words(&answers);
    let others = names_other(&answers, &words);
    let forms: Vec<(&str, Option<&str>, bool)> = answers
        .iter()
        .zip(&questions)
        .zip(&others)
        .flat_map(|((a, q), o)| {
            a.iter()
                .zip(q)
                .zip(o)
                .map(|((a, q), o)| (*q, a.product.as_deref(), *o))
        })
        .collect();
    let form = AnswerForm::fit(&forms, words);
    if let Some(m) = model.answer.as_mut() {
        m.form = form;
    }
    for ((k, mut a), o) in model.space.clusters.iter_mut().zip(answers).zip(others) {
        clean_answers(&mut a, &o);
        for (a, o) in a.iter_mut().zip(&o) {
            a.compares = *o;
        }
        k.answers = a;
    }
}

/// A word whose answers fall at one product with at least this share
/// belongs to that product (as in `answer_facts`).
const PRODUCT_SHARE: f32 = 0.7;

/// Answers (at known products) below which a word's product is not judged.
const MIN_SEEN: f32 = 3.0;

/// Per cluster and answer: whether it names a word of a product other
/// than the one it was said at: a comparison ("302 grams whereas the
/// nikon has 1415"), where a plain statement names only its own. Which
/// words belong to one product is learned from every cluster's answers.
fn names_other(answers: &[Vec<AnswerWording>], words: &BTreeMap<String, String>) -> Vec<Vec<bool>> {
    answers
        .iter()
        .map(|list| {
            list.iter()
                .map(|a| {
                    a.product.as_deref().is_some_and(|here| {
                        stems(&a.wording.text)
                            .iter()
                            .any(|w| words.get(w).is_some_and(|p| p != here))
                    })
                })
                .collect()
        })
        .collect()
}

/// The stems that belong to one product: said in answers at one product
/// at least [`PRODUCT_SHARE`] of at least [`MIN_SEEN`] times.
fn product_words(answers: &[Vec<AnswerWording>]) -> BTreeMap<String, String> {
    let mut at: BTreeMap<String, BTreeMap<&str, f32>> = BTreeMap::new();
    for a in answers.iter().flatten() {
        let Some(p) = a.product.as_deref() else {
            continue;
        };
        for w in stems(&a.wording.text) {
            *at.entry(w).or_default().entry(p).or_default() += 1.0;
        }
    }
    at.iter()
        .filter_map(|(w, by)| {
            let total: f32 = by.values().sum();
            let (p, top) = by
                .iter()
                .fold(("", 0f32), |b, (p, n)| if *n > b.1 { (*p, *n) } else { b });
            (total >= MIN_SEEN && top / total >= PRODUCT_SHARE).then(|| (w.clone(), p.to_owned()))
        })
        .collect()
}

/// How many answers, the member's own among them, that were said to the
/// customer utterances nearest its own lend it their wording.
const ANSWER_NEIGHBOURS: usize = 5;

/// Each answer keeps what it answered and takes the wording of its
/// neighbourhood's most typical member (see [`crate::text::wording_in`]):
/// the answers at its product, of its own form (naming another product,
/// as comparisons do, or not; see [`names_other`]), whose customer
/// utterances are nearest its own. The retrieval picks one member, and a single member is often a
/// misrecognized or garbled wording ("this camel about does i'll thousand
/// photos") that the vocabulary check cannot see, since no catalog word
/// is in it; the customer hears nothing they can read. Without the form
/// kept, a statement in a cluster of mostly comparisons took a comparison's
/// wording (feature questions answered by comparisons, cameras seed 5:
/// 75 -> 163). Measured against the whole cluster the garbled
/// member loses to a clean neighbour.
fn clean_answers(answers: &mut [AnswerWording], compares: &[bool]) {
    if answers.len() < 2 {
        return;
    }
    let wordings: Vec<Wording> = answers.iter().map(|a| a.wording.clone()).collect();
    let texts: Vec<&str> = wordings.iter().map(|w| w.text.as_str()).collect();
    let tf = tf_vectors(&texts);
    let total = tf.total();
    let picked: Vec<usize> = (0..answers.len())
        .map(|i| {
            let mut near: Vec<(f32, usize)> = (0..answers.len())
                .filter(|&j| {
                    j != i && answers[j].product == answers[i].product && compares[j] == compares[i]
                })
                .map(|j| {
                    let s = super::answer_retrieval::dot(&answers[j].asked, &answers[i].asked);
                    (s, j)
                })
                .filter(|(s, _)| *s > 0.0)
                .collect();
            near.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
            let context: Vec<usize> = std::iter::once(i)
                .chain(near.iter().take(ANSWER_NEIGHBOURS - 1).map(|(_, j)| *j))
                .collect();
            most_typical_in(&tf, &total, &context).unwrap_or(i)
        })
        .collect();
    for (a, j) in answers.iter_mut().zip(picked) {
        a.wording = wordings[j].clone();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn answer(text: &str, product: &str, asked: &[(u32, f32)]) -> AnswerWording {
        AnswerWording {
            wording: Wording {
                text: text.into(),
                source: SourceRef {
                    session: "s".into(),
                    index: 0,
                },
            },
            product: Some(product.into()),
            asked: asked.to_vec(),
            compares: false,
        }
    }

    #[test]
    fn a_garbled_answer_takes_a_clean_neighbours_wording_and_keeps_its_form() {
        // Term 0: "heavy" questions, term 1: "lighter than" questions.
        let heavy = [(0, 1.0)];
        let lighter = [(1, 1.0)];
        let mut a = vec![
            answer("this one weighs 302 grams", "canon", &heavy),
            answer("this one weighs 302 grams", "canon", &heavy),
            answer("this one me in at three hundred two crams", "canon", &heavy),
            answer("this one weighs 302 grams", "canon", &heavy),
            answer(
                "this one has 302 grams whereas the nikon has 1415 grams",
                "canon",
                &lighter,
            ),
            answer(
                "this one has 302 grams whereas the nikon has 1415 grams",
                "canon",
                &lighter,
            ),
            answer("the sony weighs 250 grams", "sony", &heavy),
        ];
        let compares = [false, false, false, false, true, true, false];
        clean_answers(&mut a, &compares);
        assert_eq!(
            a[2].wording.text, "this one weighs 302 grams",
            "the garbled one is replaced"
        );
        assert_eq!(
            a[2].asked,
            heavy.to_vec(),
            "it still answers what it answered"
        );
        assert!(
            a[4].wording.text.contains("whereas"),
            "a comparison keeps its form"
        );
        assert_eq!(
            a[6].wording.text, "the sony weighs 250 grams",
            "another product keeps its own"
        );
    }

    #[test]
    fn a_comparison_names_another_products_words() {
        let q = [(0, 1.0)];
        let cluster = vec![
            answer("the coolpix weighs 1415 grams", "nikon", &q),
            answer("the coolpix weighs 1415 grams", "nikon", &q),
            answer("the coolpix weighs 1415 grams", "nikon", &q),
            answer("the powershot weighs 302 grams", "canon", &q),
            answer("the powershot weighs 302 grams", "canon", &q),
            answer("302 grams here whereas the coolpix has 1415", "canon", &q),
        ];
        let cluster = [cluster];
        let o = names_other(&cluster, &product_words(&cluster));
        assert_eq!(o[0], vec![false, false, false, false, false, true]);
    }
}
