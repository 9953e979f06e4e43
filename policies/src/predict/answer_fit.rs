//! Stage 4b of [`super::fit`]: fitting the answer model and choosing, on
//! points neither model trained on, how much it counts.

use std::collections::BTreeMap;

use super::answer::{
    AnswerModel, DAMPINGS, GROUPINGS, REPEATS, damp_repeats, groups as answer_groups,
};
use super::answer_facts::{fact_groups, fact_vectors};
use super::answer_pool::{
    Pool, PoolClasses, PoolPoint, best_weights, expected_agreement, log_core,
};
use super::choice::{repeats, speaks};
use super::fit::Examples;
use super::fit::memory_horizon;
use super::memory::{Memory, Said};
use super::model::{Core, Model};
use super::source::Utterances;
use super::{PredictError, Runtime};
use crate::actions::{self, StepKind};

/// Cosines of fact vectors at or above which two clusters share a label.
const FACT_GROUPINGS: [f32; 4] = [0.8, 0.6, 0.5, 0.4];

/// Stage 4b: the answer model over the customer's words
/// ([`super::answer`]), and how much it counts: the experts' weights of
/// most expected agreement with the clerk's answer (its speech cluster,
/// or no words: the model has no say in where to stand) on held-out
/// decision points, the net's validation points, which neither the net
/// nor this model trained on (see [`super::answer_pool`]).
/// Without held-out points (naive Bayes, the nearest neighbour) there is
/// nothing to choose the weights on, and the model is left out.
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
    let classes = model.space.classes();
    let said: Vec<u32> = (0..classes as u32)
        .map(|c| model.cluster_of_class(c).unwrap_or(u32::MAX))
        .collect();
    let held_pairs: Vec<&(usize, &str, u32)> =
        pairs.iter().filter(|(n, _, _)| held.contains(n)).collect();
    let mut core = Vec::with_capacity(held_pairs.len());
    for &&(n, _, _) in &held_pairs {
        rows.row(n, &mut row);
        let p = rt.probabilities(&row)?.0;
        core.push(p.iter().map(|&v| log_core(v)).collect::<Vec<f32>>());
    }
    let truth: Vec<u32> = held_pairs
        .iter()
        .map(|&&(n, _, _)| said[ex.labels[n] as usize])
        .collect();
    // (grouping, damping) -> the experts' weights of most expected
    // agreement, on the points where the customer said a known term (the
    // same points for every grouping: the terms do not depend on the
    // labels).
    let mut best: Option<(f64, usize, usize, [f64; 2])> = None;
    let mut chosen_points = Vec::new();
    for (g, (_, group_of)) in groupings.iter().enumerate() {
        let Some(probe) = fit_on(&|n| !held.contains(&n), group_of) else {
            continue;
        };
        let view = Probe::new(&probe, model, &held_pairs);
        let pc = PoolClasses {
            label: &view.label,
            said: &said,
        };
        for (d, &damping) in DAMPINGS.iter().enumerate() {
            let bayes = view.bayes(&held_pairs, damping);
            let at: Vec<usize> = (0..held_pairs.len())
                .filter(|&i| bayes[i].is_some())
                .collect();
            let pts = pool_points(&at, &core, &bayes, &view.votes, &truth);
            let masses: Vec<_> = pts
                .iter()
                .map(|pt| pc.by_label(pt, probe.none() as usize + 1))
                .collect();
            let (weights, agreement) = best_weights(&masses);
            if best.is_none_or(|b| agreement > b.0 + 1e-12) {
                best = Some((agreement, g, d, weights));
                chosen_points = at;
            }
        }
    }
    let Some((expected_after, g, d, weights)) = best else {
        return Ok((None, report));
    };
    let pool = Pool {
        power: 1.0,
        weights,
    };
    let group_of = &groupings[g].1;
    let damping = DAMPINGS[d];
    let Some(probe) = fit_on(&|n| !held.contains(&n), group_of) else {
        return Ok((None, report));
    };
    let view = Probe::new(&probe, model, &held_pairs);
    let pc = PoolClasses {
        label: &view.label,
        said: &said,
    };
    let bayes = view.bayes(&held_pairs, damping);
    let pts = pool_points(&chosen_points, &core, &bayes, &view.votes, &truth);
    let masses: Vec<_> = pts
        .iter()
        .map(|pt| pc.by_label(pt, probe.none() as usize + 1))
        .collect();
    let (loss_before, _, _) = pc.loss(&pts, Pool::CORE);
    let (loss_after, _, _) = pc.loss(&pts, pool);
    let (cooled, _) = pc.fit(&pts, false);
    let right = |p: Pool| {
        pts.iter()
            .filter(|pt| said[argmax(&pc.pooled(pt, p)) as usize] == pt.truth)
            .count()
    };
    let n = pts.len().max(1) as f64;
    report.insert("answer_points".into(), pts.len() as f64);
    report.insert("answer_bayes_weight".into(), weights[0]);
    report.insert("answer_retrieval_weight".into(), weights[1]);
    report.insert("answer_damping".into(), f64::from(damping));
    // Positive: the meaning cosine; negative: the fact cosine.
    report.insert("answer_grouping".into(), groupings[g].0);
    // The criterion, then the argmax's count and the log loss beside it.
    report.insert(
        "answer_expected_before".into(),
        expected_agreement(&masses, [0.0, 0.0]),
    );
    report.insert("answer_expected_after".into(), expected_after);
    report.insert("answer_val_before".into(), right(Pool::CORE) as f64 / n);
    report.insert("answer_val_after".into(), right(pool) as f64 / n);
    report.insert("answer_loss_before".into(), loss_before);
    report.insert("answer_loss_after".into(), loss_after);
    // Below 1: the core is overconfident on its held-out answers.
    report.insert("answer_cooled_power".into(), cooled.power);
    report.insert(
        "answer_labels".into(),
        group_of.iter().map(|g| *g as f64 + 1.0).fold(0.0, f64::max),
    );
    let pooled: Vec<(usize, Vec<f32>)> = chosen_points
        .iter()
        .zip(&pts)
        .map(|(&i, pt)| (i, pc.pooled(pt, pool)))
        .collect();
    let held_out = HeldOut {
        utterances,
        ex,
        model,
        pairs: &held_pairs,
    };
    let (repeat, agree, expected) = held_out.repeat_factor(&pooled);
    report.insert("answer_val_repeat".into(), agree as f64 / n);
    report.insert("answer_expected_repeat".into(), expected);
    report.insert("answer_repeat".into(), f64::from(repeat));
    let Some(mut m) = fit_on(&|_| true, group_of) else {
        return Ok((None, report));
    };
    m.bayes_weight = pool.weights[0] as f32;
    m.retrieval_weight = pool.weights[1] as f32;
    m.damping = damping;
    m.repeat = repeat;
    Ok((Some(m), report))
}

/// What a grouping's answer model, fitted without the held-out points,
/// says at them: each class's label and the retrieval's votes (the naive
/// Bayes' scores depend on the damping too, [`Probe::bayes`]). The search
/// and the report of its choice read it the same way.
struct Probe<'a> {
    probe: &'a AnswerModel,
    label: Vec<u32>,
    votes: Vec<Option<Vec<f32>>>,
}

impl<'a> Probe<'a> {
    fn new(probe: &'a AnswerModel, model: &Model, held: &[&(usize, &str, u32)]) -> Self {
        let label = (0..model.space.classes() as u32)
            .map(|c| probe.label(model.cluster_of_class(c)))
            .collect();
        let votes = held
            .iter()
            .map(|&&(_, text, _)| probe.retrieval_scores(text))
            .collect();
        Self {
            probe,
            label,
            votes,
        }
    }

    /// The naive Bayes' scores at each held-out point, at `damping`.
    fn bayes(&self, held: &[&(usize, &str, u32)], damping: f32) -> Vec<Option<Vec<f32>>> {
        held.iter()
            .map(|&&(_, text, _)| self.probe.scores_damped(text, damping))
            .collect()
    }
}

/// The pool's view of the held-out points `at`.
fn pool_points<'a>(
    at: &[usize],
    core: &'a [Vec<f32>],
    bayes: &'a [Option<Vec<f32>>],
    votes: &'a [Option<Vec<f32>>],
    truth: &[u32],
) -> Vec<PoolPoint<'a>> {
    at.iter()
        .map(|&i| PoolPoint {
            log_core: &core[i],
            scores: [
                bayes[i].as_deref().unwrap_or(&[]),
                votes[i].as_deref().unwrap_or(&[]),
            ],
            truth: truth[i],
        })
        .collect()
}

/// The held-out answer points.
struct HeldOut<'a> {
    utterances: &'a Utterances,
    ex: &'a Examples,
    model: &'a Model,
    pairs: &'a [&'a (usize, &'a str, u32)],
}

impl HeldOut<'_> {
    /// The factor of [`REPEATS`] for classes repeating a fact of the
    /// point's session memory (what the clerk side said before it) of
    /// most expected agreement with the clerk's answer over the held-out
    /// points (`pooled`: each point's index in `pairs` and its pooled
    /// probabilities), the lighter damping among equals. Returns it with
    /// its agreeing points and its expected agreement.
    fn repeat_factor(&self, pooled: &[(usize, Vec<f32>)]) -> (f32, usize, f64) {
        let model = self.model;
        let said = |c: u32| model.cluster_of_class(c).unwrap_or(u32::MAX);
        let mut right = [0usize; REPEATS.len()];
        let mut expected = [0f64; REPEATS.len()];
        let mut memories: BTreeMap<usize, Vec<Option<Said>>> = BTreeMap::new();
        for (i, p) in pooled {
            let n = self.pairs[*i].0;
            let e = &self.ex.examples[n];
            let list = memories
                .entry(e.session)
                .or_insert_with(|| self.utterances.clerk_said(model, e.session));
            let memory = Memory::before(list, memory_horizon(&self.ex.sets[e.session].0, &e.dp));
            let truth = said(self.ex.labels[n]);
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
                expected[r] += f64::from(on_truth);
            }
        }
        let best = (0..REPEATS.len()).fold(0, |b, r| {
            if expected[r] > expected[b] + 1e-9 {
                r
            } else {
                b
            }
        });
        let n = pooled.len().max(1) as f64;
        (REPEATS[best], right[best], expected[best] / n)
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
