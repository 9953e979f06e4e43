//! Stage 4b of [`super::fit`]: fitting the answer model and choosing, on
//! points neither model trained on, how much it counts.

use std::collections::BTreeMap;

use super::answer::{
    AnswerModel, DAMPINGS, Expert, GROUPINGS, REPEATS, WEIGHTS, damp_repeats,
    groups as answer_groups, reweigh,
};
use super::answer_facts::{fact_groups, fact_vectors};
use super::choice::{repeats, speaks};
use super::fit::Examples;
use super::fit::memory_horizon;
use super::memory::{Memory, Said};
use super::model::{Core, Model};
use super::source::Utterances;
use super::{AnswerWording, PredictError, RobotAction, Runtime, SourceRef, Wording};
use crate::actions::{self, Response, StepKind};
use crate::text::Vocabulary;

/// Cosines of fact vectors at or above which two clusters share a label.
const FACT_GROUPINGS: [f32; 4] = [0.8, 0.6, 0.5, 0.4];

/// Stage 4b: the answer model over the customer's words
/// ([`super::answer`]), and how much it counts: the weight that makes
/// the most held-out decision points (the net's validation points, which
/// neither the net nor this model trained on) agree with what the clerk's
/// answer said (its speech cluster, or no words: the model has no say in
/// where to stand).
/// Without held-out points (naive Bayes, the nearest neighbour) there is
/// nothing to choose the weight on, and the model is left out.
pub(super) fn answer_stage(
    utterances: &Utterances,
    ex: &Examples,
    model: &Model,
    rows: &super::rows::StepRows,
    val_idx: &[usize],
) -> Result<(Option<AnswerModel>, BTreeMap<String, f64>), PredictError> {
    let mut report = BTreeMap::new();
    if val_idx.is_empty() || !matches!(model.core, Core::Onnx(_)) {
        return Ok((None, report));
    }
    let clusters = ex.space.clusters.len();
    // (example, customer text, label) for decision points after customer speech.
    let pairs: Vec<(usize, &str, u32)> = ex
        .examples
        .iter()
        .enumerate()
        .filter_map(|(n, e)| {
            let (steps, _) = &ex.sets[e.session];
            let st = steps[e.dp.trigger];
            let StepKind::Action(i) = st.kind else {
                return None;
            };
            let text = utterances.speech(e.session, i)?;
            (st.side == actions::Side::Customer).then_some(())?;
            let label = e
                .action
                .as_ref()
                .and_then(|a| a.cluster)
                .unwrap_or(clusters as u32);
            Some((n, text, label))
        })
        .collect();
    let held: std::collections::BTreeSet<usize> = val_idx.iter().copied().collect();
    let fit_on = |keep: &dyn Fn(usize) -> bool, group_of: &[u32]| {
        let v: Vec<(&str, u32)> = pairs
            .iter()
            .filter(|(n, _, _)| keep(*n))
            .map(|(_, t, l)| (*t, *l))
            .collect();
        AnswerModel::fit(&v, group_of)
    };
    let centroids: Vec<&[f32]> = ex
        .space
        .clusters
        .iter()
        .map(|c| c.centroid.as_slice())
        .collect();
    // The label sets tried: clusters joined by meaning (their centroids),
    // or by the fact they state at any product (see `answer_facts`).
    let facts = fact_vectors(utterances, ex);
    let groupings: Vec<(f64, Vec<u32>)> = GROUPINGS
        .iter()
        .map(|&g| (f64::from(g), answer_groups(&centroids, g)))
        .chain(
            FACT_GROUPINGS
                .iter()
                .map(|&g| (-f64::from(g), fact_groups(&facts, g))),
        )
        .collect();
    let rt = Runtime::from_model(model.clone())?;
    let mut row = vec![0f32; rows.width()];
    // What a class says: its cluster, or (MAX) no words.
    let said = |c: u32| model.cluster_of_class(c).unwrap_or(u32::MAX);
    let held_pairs: Vec<&(usize, &str, u32)> =
        pairs.iter().filter(|(n, _, _)| held.contains(n)).collect();
    let mut core = Vec::with_capacity(held_pairs.len());
    for &&(n, _, _) in &held_pairs {
        rows.row(n, &mut row);
        core.push(rt.probabilities(&row)?.0);
    }
    // The scorers tried: the naive Bayes at each damping, the retrieval.
    let scorers: Vec<(Expert, f32)> = DAMPINGS
        .iter()
        .map(|&d| (Expert::Bayes, d))
        .chain([(Expert::Retrieval, 1.0)])
        .collect();
    // (grouping, scorer, weight) -> points whose decided cluster agrees
    // with the clerk's, and the log loss of the clerk's cluster.
    let dims = (groupings.len(), scorers.len(), WEIGHTS.len());
    let cell = |g: usize, d: usize, k: usize| (g * dims.1 + d) * dims.2 + k;
    let mut right = vec![0usize; dims.0 * dims.1 * dims.2];
    let mut loss = vec![0f64; right.len()];
    let mut points = vec![0usize; dims.0];
    for (g, (_, group_of)) in groupings.iter().enumerate() {
        let Some(probe) = fit_on(&|n| !held.contains(&n), group_of) else {
            continue;
        };
        for (&&(n, text, _), probs) in held_pairs.iter().zip(&core) {
            if probe.scores(text).is_none() {
                continue;
            }
            let truth = said(ex.labels[n]);
            points[g] += 1;
            for (d, &(expert, damping)) in scorers.iter().enumerate() {
                let scores = probe.scores_of(expert, text, damping).unwrap_or_default();
                for (k, &w) in WEIGHTS.iter().enumerate() {
                    let mut p = probs.clone();
                    reweigh(&mut p, &scores, w, |c| {
                        probe.label(model.cluster_of_class(c))
                    });
                    let top = p
                        .iter()
                        .enumerate()
                        .fold(
                            (0, f32::NEG_INFINITY),
                            |b, (c, &v)| {
                                if v > b.1 { (c, v) } else { b }
                            },
                        );
                    right[cell(g, d, k)] += usize::from(said(top.0 as u32) == truth);
                    let on_truth: f32 = p
                        .iter()
                        .enumerate()
                        .filter(|(c, _)| said(*c as u32) == truth)
                        .map(|(_, v)| v)
                        .sum();
                    loss[cell(g, d, k)] -= f64::from(on_truth.max(1e-9)).ln();
                }
            }
        }
    }
    // The triple with the most answers agreeing, the lower log loss among
    // those (with a few hundred points, counts tie across weights); weight
    // 0 when nothing beats the core alone. Log loss alone is not the
    // criterion: the net is overconfident on points it did not train on,
    // so the loss favours weights too light to change a decision (measured
    // in the closed loop, store-c, 50 visits: weight 0.1 by loss, 29.2 %;
    // 0.5 by agreement, 43.4 %).
    let mut best = (0, 0, 0);
    for g in 0..dims.0 {
        for d in 0..dims.1 {
            for k in 0..dims.2 {
                let (r, b) = (right[cell(g, d, k)], right[cell(best.0, best.1, best.2)]);
                let lighter = loss[cell(g, d, k)] < loss[cell(best.0, best.1, best.2)] - 1e-9;
                if r > b || (r == b && lighter) {
                    best = (g, d, k);
                }
            }
        }
    }
    let n = points[best.0].max(1) as f64;
    let at = |k: usize| cell(best.0, best.1, k);
    report.insert("answer_points".into(), points[best.0] as f64);
    report.insert("answer_weight".into(), WEIGHTS[best.2] as f64);
    report.insert("answer_damping".into(), scorers[best.1].1 as f64);
    report.insert(
        "answer_retrieval".into(),
        f64::from(u8::from(scorers[best.1].0 == Expert::Retrieval)),
    );
    // Positive: the meaning cosine; negative: the fact cosine.
    report.insert("answer_grouping".into(), groupings[best.0].0);
    report.insert("answer_val_before".into(), right[at(0)] as f64 / n);
    report.insert("answer_val_after".into(), right[at(best.2)] as f64 / n);
    report.insert("answer_loss_before".into(), loss[at(0)] / n);
    report.insert("answer_loss_after".into(), loss[at(best.2)] / n);
    let group_of = &groupings[best.0].1;
    report.insert(
        "answer_labels".into(),
        group_of.iter().map(|g| *g as f64 + 1.0).fold(0.0, f64::max),
    );
    let (expert, damping) = scorers[best.1];
    let repeat = fit_on(&|n| !held.contains(&n), group_of).map_or(1.0, |probe| {
        let held = HeldOut {
            utterances,
            ex,
            model,
            pairs: &held_pairs,
            core: &core,
        };
        let (factor, agree) = held.repeat_factor(&probe, expert, damping, WEIGHTS[best.2]);
        report.insert("answer_val_repeat".into(), agree as f64 / n);
        factor
    });
    report.insert("answer_repeat".into(), f64::from(repeat));
    let Some(mut m) = fit_on(&|_| true, group_of) else {
        return Ok((None, report));
    };
    m.weight = WEIGHTS[best.2];
    m.damping = damping;
    m.expert = expert;
    m.repeat = repeat;
    Ok((Some(m), report))
}

/// The held-out answer points with the core's probabilities at each.
struct HeldOut<'a> {
    utterances: &'a Utterances,
    ex: &'a Examples,
    model: &'a Model,
    pairs: &'a [&'a (usize, &'a str, u32)],
    core: &'a [Vec<f32>],
}

impl HeldOut<'_> {
    /// The factor of [`REPEATS`] for classes repeating a fact of the
    /// point's session memory (what the clerk side said before it) that
    /// makes the most held-out answers agree with the clerk's, after the
    /// chosen reweighing; the lower log loss of the clerk's label among
    /// equals. Returns it with its agreeing points.
    fn repeat_factor(
        &self,
        probe: &AnswerModel,
        expert: Expert,
        damping: f32,
        weight: f32,
    ) -> (f32, usize) {
        let model = self.model;
        let said = |c: u32| model.cluster_of_class(c).unwrap_or(u32::MAX);
        let mut right = [0usize; REPEATS.len()];
        let mut loss = [0f64; REPEATS.len()];
        let mut memories: BTreeMap<usize, Vec<Option<Said>>> = BTreeMap::new();
        for (&&(n, text, _), probs) in self.pairs.iter().zip(self.core) {
            let Some(scores) = probe.scores_of(expert, text, damping) else {
                continue;
            };
            let e = &self.ex.examples[n];
            let list = memories
                .entry(e.session)
                .or_insert_with(|| self.utterances.clerk_said(model, e.session));
            let memory = Memory::before(list, memory_horizon(&self.ex.sets[e.session].0, &e.dp));
            let truth = said(self.ex.labels[n]);
            let mut p = probs.clone();
            reweigh(&mut p, &scores, weight, |c| {
                probe.label(model.cluster_of_class(c))
            });
            for (r, &factor) in REPEATS.iter().enumerate() {
                let mut q = p.clone();
                damp_repeats(
                    &mut q,
                    factor,
                    |c| repeats(&model.space, c, &memory),
                    |c| speaks(&model.space, c),
                );
                right[r] += usize::from(said(argmax(&q)) == truth);
                let on_truth: f32 = q
                    .iter()
                    .enumerate()
                    .filter(|(c, _)| said(*c as u32) == truth)
                    .map(|(_, v)| v)
                    .sum();
                loss[r] -= f64::from(on_truth.max(1e-9)).ln();
            }
        }
        // Most answers agreeing, then the lower log loss of the clerk's
        // label: clerks who never repeat where the core would leave no
        // decision to change, but their loss still says how rare it is.
        let best = (0..REPEATS.len()).fold(0, |b, r| {
            let lighter = loss[r] < loss[b] - 1e-9;
            if right[r] > right[b] || (right[r] == right[b] && lighter) {
                r
            } else {
                b
            }
        });
        (REPEATS[best], right[best])
    }
}

/// The likeliest class (the first among equals).
fn argmax(p: &[f32]) -> u32 {
    p.iter()
        .enumerate()
        .fold(
            (0, f32::NEG_INFINITY),
            |b, (c, &v)| if v > b.1 { (c, v) } else { b },
        )
        .0 as u32
}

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
        let asked = retrieval.query(asked);
        if asked.is_empty() || vocab.suspect(said) {
            continue;
        }
        if let Some(list) = answers.get_mut(*c as usize) {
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
            });
        }
    }
    for (k, a) in model.space.clusters.iter_mut().zip(answers) {
        k.answers = a;
    }
}
