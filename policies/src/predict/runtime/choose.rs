//! The decision from the model's outputs: the rules that turn class
//! probabilities into one action and its wording, apart from how the
//! probabilities are computed.

use super::{Chosen, Decision, Runtime};
use crate::predict::answer::{AnswerModel, damp_repeats};
use crate::predict::answer_form::weigh_forms;
use crate::predict::choice::{
    closed, factored_choice, plain_choice, present_first, repeats, speaks,
};
use crate::predict::memory::Memory;

impl Runtime {
    /// The decision from the model's outputs: the answer model's reweighing
    /// at a customer trigger, the no-repeat rule, the wording in context.
    pub(super) fn choose(
        &self,
        mut probs: Vec<f32>,
        attention: Option<Vec<f32>>,
        memory: &Memory,
        cue: Cue<'_>,
    ) -> (Vec<f32>, Decision) {
        let Cue {
            after_yield,
            content,
            asked,
            compares,
        } = cue;
        if let Some((m, scores)) = &content {
            m.reweigh(&mut probs, scores, |c| {
                m.label(self.model.cluster_of_class(c))
            });
            // An answer repeats a fact as often as clerks do where the
            // customer said what this one said (the learned factor).
            if self.decode.answer_repeat {
                damp_repeats(
                    &mut probs,
                    m.repeat,
                    |c| repeats(&self.model.space, c, memory),
                    |c| speaks(&self.model.space, c),
                );
            }
        }
        if let (Some(q), Some(asked)) = (compares, asked.as_deref()) {
            let space = &self.model.space;
            weigh_forms(
                &mut probs,
                q,
                |c| {
                    let a = space.action(c)?;
                    let k = space.clusters.get(a.cluster? as usize)?;
                    k.answer_of_form(a.target.target.as_deref(), asked, compares)
                        .map(|w| w.compares)
                },
                |c| speaks(space, c),
            );
        }
        // Facts are not repeated about the same product where the robot
        // takes the initiative. Answers are not masked: the memory holds
        // what the robot said, right or wrong, and masking it in answers
        // keeps the robot from ever giving the answer it got wrong before
        // (measured in the closed loop, store-c, 50 visits: 35.7 % with
        // answers masked, 43.4 % without).
        // On its own initiative the robot presents a product before it
        // describes it (a description of a camera nobody named is a non
        // sequitur to the customer looking at it).
        // A visit the robot has closed stays closed on its side: a
        // customer who lingers in silence after the goodbye is left
        // alone, not greeted, followed or told more.
        if after_yield && self.decode.stay_closed && closed(&self.model.space, memory) {
            probs.iter_mut().skip(1).for_each(|p| *p = 0.0);
        }
        let mut open = None;
        if after_yield && self.decode.introduce_first {
            let mut p = probs.clone();
            present_first(&self.model.space, &mut p, memory);
            open = Some(p);
        }
        let none = Memory::new();
        let memory = if self.decode.no_repeat && after_yield {
            memory
        } else {
            &none
        };
        let after_yield = after_yield && self.decode.context_wording;
        let ps = open.as_deref().unwrap_or(&probs);
        let (class, probability) = if self.decode.factored {
            factored_choice(&self.model.space, ps, memory)
        } else {
            plain_choice(&self.model.space, ps, memory)
        };
        let chosen = self.model.space.action(class).map(|a| {
            let cluster = a
                .cluster
                .and_then(|c| self.model.space.clusters.get(c as usize).map(|k| (c, k)));
            let product = a.target.target.as_deref();
            let wording = cluster.map(|(_, k)| {
                let retrieved = asked
                    .as_deref()
                    .and_then(|q| k.answer_of_form(product, q, compares))
                    .map(|a| (a.wording.text.as_str(), &a.wording.source));
                if let Some(w) = retrieved {
                    w
                } else if self.decode.context_wording {
                    k.wording_at(product, after_yield)
                } else {
                    k.wording(false)
                }
            });
            Chosen {
                cluster: cluster.map(|(c, _)| c),
                text: wording.map(|(t, _)| t.to_owned()),
                source: wording.map(|(_, s)| s.clone()),
                target: a.target.to_formation(),
                delay: self.model.delays.delay(class),
            }
        });
        let d = Decision {
            class,
            probability: probability.max(0.0),
            attention,
            chosen,
        };
        (probs, d)
    }
}

/// What the trigger tells the decode beyond the probabilities: whether it
/// is a yield, the answer model with its scores for the customer's words,
/// and those words as a retrieval vector.
pub(super) struct Cue<'a> {
    pub(super) after_yield: bool,
    pub(super) content: Option<(&'a AnswerModel, Vec<f32>)>,
    pub(super) asked: Option<Vec<(u32, f32)>>,
    /// The probability that the answer asked for names another product.
    pub(super) compares: Option<f32>,
}
