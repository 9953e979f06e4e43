//! Offline evaluation (`docs/evaluation.md`): run a model over every decision
//! point of held-out sessions and say what it predicted next to what the
//! clerk did.
//!
//! Scoring against ground truth is left to a judge passed in, so this
//! module never interprets `truth` itself.

use hri_shared::eval::{Actual, EvalLine, EvalVersion, Predicted, Source, Trigger};
use hri_shared::record::Session;

use super::fit::{history_inputs, memory_horizon, training_set};
use super::memory::Memory;
use super::space::{FormationKey, RobotAction, target_formation};
use super::{PredictError, Runtime};
use crate::actions::{Response, StepKind};
use crate::text::stems;

/// One evaluated decision point.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluated {
    /// The line `hri eval` writes for it (`hri.eval/1`).
    pub line: EvalLine,
    /// Index of the session in the evaluated slice.
    pub session: usize,
    /// The trigger's action index (`None` for a yield).
    pub trigger_action: Option<usize>,
    /// The clerk's action that answered, if any.
    pub actual_action: Option<usize>,
    /// The predicted class equals the actual action mapped into the model's
    /// action space (its nearest speech cluster and its target formation),
    /// or both are "no action".
    pub exact: bool,
    /// A judgement that does not depend on the model's own action space, so
    /// two models can be compared on it: both did nothing, or both acted
    /// with the same target formation and (where either speaks) texts whose
    /// stems overlap with a cosine of at least `AGREE_COSINE`.
    pub agrees: bool,
}

/// Stem-overlap cosine above which a predicted and an actual utterance
/// count as saying the same thing (ASR noise keeps paraphrases near 0.5).
pub const AGREE_COSINE: f64 = 0.5;

/// Evaluates every decision point, in session order.
pub fn evaluate(rt: &Runtime, sessions: &[Session]) -> Result<Vec<Evaluated>, PredictError> {
    let model = rt.model();
    let mut out = Vec::new();
    for (si, (steps, dps)) in training_set(sessions, model.yields, model.yield_threshold)
        .iter()
        .enumerate()
    {
        let s = &sessions[si];
        let said = Memory::clerk_said(model, s);
        for dp in dps {
            let history = history_inputs(s, steps, dp);
            let memory = Memory::before(&said, memory_horizon(steps, dp));
            let (_, decision) = rt.decide_in(&history, &memory)?;
            let trig = steps[dp.trigger];
            let (trigger, trigger_action) = match trig.kind {
                StepKind::Action(i) => (Trigger::Customer, Some(i)),
                StepKind::Yield { .. } => (Trigger::Yield, None),
            };
            let actual_action = match dp.response {
                Response::Clerk { first, .. } => Some(first),
                Response::NoAction => None,
            };
            let actual = match dp.response {
                Response::NoAction => None,
                Response::Clerk { first, last, .. } => Some(Actual {
                    index: first,
                    text: (first..=last)
                        .find_map(|i| s.actions[i].speech.as_ref().map(|sp| sp.text.clone())),
                    target_formation: target_formation(s, last),
                }),
            };
            let actual_class = actual.as_ref().map(|a| {
                let cluster = a.text.as_deref().and_then(|t| model.cluster_of_text(t));
                let cluster = cluster.filter(|&c| model.space.clusters[c as usize].speakable);
                model.space.class_of(&RobotAction {
                    cluster,
                    target: FormationKey::from(&a.target_formation),
                })
            });
            let exact = match (&decision.chosen, actual_class) {
                (None, None) => true,
                (Some(_), Some(Some(c))) => c == decision.class,
                _ => false,
            };
            let agrees = match (&decision.chosen, &actual) {
                (None, None) => true,
                (Some(c), Some(a)) => {
                    c.target == a.target_formation
                        && match (c.text.as_deref(), a.text.as_deref()) {
                            (None, None) => true,
                            (Some(p), Some(q)) => stem_cosine(p, q) >= AGREE_COSINE,
                            _ => false,
                        }
                }
                _ => false,
            };
            let predicted = decision.chosen.as_ref().map(|c| Predicted {
                cluster: c.cluster,
                text: c.text.clone(),
                source: c.source.as_ref().map(|r| Source {
                    session: r.session.clone(),
                    index: r.index,
                }),
                target_formation: c.target.clone(),
                delay: c.delay,
                probability: decision.probability,
                attention: decision.attention.clone(),
            });
            let history: Vec<usize> = dp
                .history
                .iter()
                .flatten()
                .filter_map(|&k| steps[k].index())
                .collect();
            out.push(Evaluated {
                line: EvalLine {
                    eval: EvalVersion::V1,
                    session: s.header.session.clone(),
                    index: trig.index().unwrap_or(0),
                    t: trig.t,
                    trigger,
                    history,
                    predicted,
                    actual,
                },
                session: si,
                trigger_action,
                actual_action,
                exact,
                agrees,
            });
        }
    }
    Ok(out)
}

/// Cosine of the stem counts of two texts.
fn stem_cosine(a: &str, b: &str) -> f64 {
    use std::collections::BTreeMap;
    let count = |t: &str| {
        let mut m: BTreeMap<String, f64> = BTreeMap::new();
        for s in stems(t) {
            *m.entry(s).or_default() += 1.0;
        }
        m
    };
    let (x, y) = (count(a), count(b));
    let dot: f64 = x.iter().filter_map(|(k, v)| y.get(k).map(|w| v * w)).sum();
    let norm = |m: &BTreeMap<String, f64>| m.values().map(|v| v * v).sum::<f64>().sqrt();
    let d = norm(&x) * norm(&y);
    if d > 0.0 { dot / d } else { 0.0 }
}
