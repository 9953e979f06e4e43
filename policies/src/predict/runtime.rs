//! Running a model: from a three-step history to a decision, the same code
//! on the edge, in evaluation and in the closed-loop simulator.

use hri_shared::bundle::{self, Manifest};
use hri_shared::record::{Formation, FormationKind};

use super::answer_index::{AnswerIndex, Heard};
use super::encoder::StepInput;
use super::memory::Memory;
use super::model::{Core, Model};
use super::space::SourceRef;
use super::step_cache::StepCache;
use super::{NO_ACTION, PredictError};
use crate::actions::{HISTORY, Side};
use crate::nn::onnx::OnnxPredictor;

mod choose;
use choose::Cue;

/// How far a runtime may drift from the trainer's golden probabilities
/// (tract and the training code agree to ~1e-6; this leaves room for
/// another CPU's float kernels, not for a different model).
const GOLDEN_TOLERANCE: f32 = 1e-4;

/// What the robot should do, if anything.
#[derive(Debug, Clone, PartialEq)]
pub struct Decision {
    /// 0 is "no action".
    pub class: u32,
    /// The predictor's probability of `class`.
    pub probability: f32,
    /// Attention over the history steps, oldest first (DNN-3-AM only).
    pub attention: Option<Vec<f32>>,
    /// What to do, `None` for "no action".
    pub chosen: Option<Chosen>,
}

/// The chosen action of a decision, worded and placed.
#[derive(Debug, Clone, PartialEq)]
pub struct Chosen {
    /// The speech cluster said, `None` for a move-only action.
    pub cluster: Option<u32>,
    /// What to say: the cluster's typical utterance (or, for the
    /// nearest-neighbour baseline, the matched clerk's words).
    pub text: Option<String>,
    /// Where the words came from in the training data.
    pub source: Option<SourceRef>,
    /// Where the robot goes (or stays) while it acts.
    pub target: Formation,
    /// Seconds to wait before acting (the delay table).
    pub delay: f64,
}

/// A bundle's model ready to decide: decoded, its network loaded in tract, its golden outputs
/// checked.
pub struct Runtime {
    model: Model,
    onnx: Option<OnnxPredictor>,
    decode: Decode,
    /// The answer model's decision-time tables, built once here.
    answers: Option<AnswerIndex>,
}

/// How probabilities become a decision; the defaults are the method, the
/// switches are its ablations (each measured in the closed loop).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Decode {
    /// Choose wait / move / which cluster first (see [`factored_choice`]);
    /// off (the default): the plain argmax over classes.
    pub factored: bool,
    /// Never say again, after a customer yield, a fact the session has
    /// about the same product.
    pub no_repeat: bool,
    /// In an answer, a fact the session has about the same product is
    /// damped by the answer model's learned factor
    /// ([`super::answer::AnswerModel::repeat`]).
    pub answer_repeat: bool,
    /// Say the wording of the trigger's context; off: the typical.
    pub context_wording: bool,
    /// The customer's words reweigh the core's probabilities (the answer
    /// model, [`super::answer`]).
    pub content: bool,
    /// An answer is said in the wording of the member that answered the
    /// nearest past customer utterance
    /// ([`super::SpeechCluster::answer_like`]); off: the context's.
    pub retrieval: bool,
    /// After a customer yield, a product the visit has not presented is
    /// presented before it is described ([`super::SpeechCluster::opens`],
    /// [`super::choice::present_first`]).
    pub introduce_first: bool,
    /// After a customer yield, the robot waits once it has said a cluster
    /// that closes visits ([`super::SpeechCluster::closes`]).
    pub stay_closed: bool,
    /// At a customer utterance, the answer takes the form the customer's
    /// words ask for (a comparison or a statement, see
    /// [`super::answer_form`]).
    pub answer_form: bool,
}

impl Default for Decode {
    fn default() -> Self {
        // The factored choice is off by default: in the closed loop on the
        // simulator it changed nothing measurable (32.2 % vs 32.9 %), and
        // with a small naive Bayes it answers every backchannel.
        Self {
            factored: false,
            no_repeat: true,
            context_wording: true,
            content: true,
            retrieval: true,
            // On: with presenting clusters learned from what clerks say
            // first on their own initiative at a product, and the share of
            // a description moved onto the presentation, the closed-loop
            // grid (two domains, four models, two seeds) went from 47.8 to
            // 50.7 % (`--ablate introduce-first` is the "before").
            introduce_first: true,
            stay_closed: true,
            answer_repeat: true,
            answer_form: true,
        }
    }
}

impl Runtime {
    /// Verifies a bundle (format, hash, body schema, golden inputs) and
    /// makes it runnable.
    pub fn load(bytes: &[u8]) -> Result<(Manifest, Runtime), PredictError> {
        let (manifest, body) = bundle::decode(bytes)?;
        let model = Model::from_body(manifest.body_schema, body)?;
        let rt = Runtime::from_model(model)?;
        rt.check_golden()?;
        Ok((manifest, rt))
    }

    /// A runtime for a model already decoded (its golden outputs not checked).
    pub fn from_model(model: Model) -> Result<Runtime, PredictError> {
        let onnx = match &model.core {
            Core::Onnx(bytes) => Some(OnnxPredictor::load(bytes)?),
            _ => None,
        };
        let answers = model.answer.as_ref().map(AnswerIndex::new);
        Ok(Runtime {
            model,
            onnx,
            decode: Decode::default(),
            answers,
        })
    }

    /// Sets how decisions are decoded.
    pub fn set_decode(&mut self, decode: Decode) {
        self.decode = decode;
    }

    /// How decisions are decoded now.
    pub fn decode(&self) -> Decode {
        self.decode
    }

    /// The model it decides with.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Width of one input: the steps the core reads times the step width.
    pub fn input_width(&self) -> usize {
        self.model.steps() * self.model.encoder.dim()
    }

    /// Encodes the last `steps()` of a history (oldest first).
    pub fn encode(&self, history: &[StepInput<'_>; HISTORY]) -> Vec<f32> {
        let mut x = vec![0f32; self.input_width()];
        self.encode_steps(history, &mut x);
        x
    }

    /// Encodes a history with the session memory in its decision step.
    pub fn encode_with(&self, history: &[StepInput<'_>; HISTORY], memory: &Memory) -> Vec<f32> {
        let mut x = vec![0f32; self.input_width()];
        self.encode_into(history, memory, &mut x);
        x
    }

    /// [`Self::encode_with`] into `x` (zeroed, [`Self::input_width`] long),
    /// such as the model's own input tensor.
    pub fn encode_into(&self, history: &[StepInput<'_>; HISTORY], memory: &Memory, x: &mut [f32]) {
        self.encode_cached(history, memory, x, None);
    }

    /// [`Self::encode_into`], the steps looked up in `cache` first.
    fn encode_cached(
        &self,
        history: &[StepInput<'_>; HISTORY],
        memory: &Memory,
        x: &mut [f32],
        cache: Option<&mut StepCache>,
    ) {
        match cache {
            None => self.encode_steps(history, x),
            Some(cache) => {
                let dim = self.model.encoder.dim();
                let steps = self.model.steps();
                for (k, inp) in history[HISTORY - steps..].iter().enumerate() {
                    cache.encode(*inp, &mut x[k * dim..(k + 1) * dim], |s, out| {
                        self.model.encoder.encode(s, out)
                    });
                }
            }
        }
        let dim = self.model.encoder.dim();
        if let Some(last) = x.len().checked_sub(dim) {
            self.model
                .encoder
                .encode_memory(memory.clusters(), &mut x[last..]);
        }
    }

    fn encode_steps(&self, history: &[StepInput<'_>; HISTORY], x: &mut [f32]) {
        let dim = self.model.encoder.dim();
        let steps = self.model.steps();
        for (k, inp) in history[HISTORY - steps..].iter().enumerate() {
            self.model
                .encoder
                .encode(*inp, &mut x[k * dim..(k + 1) * dim]);
        }
    }

    /// Class probabilities and attention for one encoded input. The
    /// nearest-neighbour baseline has no probabilities: its vector is
    /// one-hot on nothing (empty).
    pub fn probabilities(&self, x: &[f32]) -> Result<(Vec<f32>, Option<Vec<f32>>), PredictError> {
        match (&self.model.core, &self.onnx) {
            (Core::Bayes(nb), _) => Ok((nb.predict_proba(x), None)),
            (Core::Onnx(_), Some(p)) => Ok(p.predict(x, 1)?),
            _ => Ok((Vec::new(), None)),
        }
    }

    /// The decision for a history with nothing said yet.
    pub fn decide(&self, history: &[StepInput<'_>; HISTORY]) -> Result<Decision, PredictError> {
        Ok(self.decide_in(history, &Memory::new())?.1)
    }

    /// The decision for a history in a session that has `memory`, and the
    /// probabilities it came from (the edge logs both). The memory is an
    /// input of the model; after a customer yield it also masks the facts
    /// already said, and the robot speaks the cluster's proactive wording.
    pub fn decide_in(
        &self,
        history: &[StepInput<'_>; HISTORY],
        memory: &Memory,
    ) -> Result<(Vec<f32>, Decision), PredictError> {
        self.decide_in_with(history, memory, None)
    }

    /// [`Self::decide_in`] with the steps encoded by earlier decisions
    /// taken from `cache` (the edge's, cleared when its model changes): the
    /// same decision, most of the encoding skipped.
    pub fn decide_in_cached(
        &self,
        history: &[StepInput<'_>; HISTORY],
        memory: &Memory,
        cache: &mut StepCache,
    ) -> Result<(Vec<f32>, Decision), PredictError> {
        self.decide_in_with(history, memory, Some(cache))
    }

    fn decide_in_with(
        &self,
        history: &[StepInput<'_>; HISTORY],
        memory: &Memory,
        cache: Option<&mut StepCache>,
    ) -> Result<(Vec<f32>, Decision), PredictError> {
        let after_yield = matches!(history[HISTORY - 1], StepInput::Yield { .. });
        // The customer's words, tokenized once for both experts and the
        // wording retrieval.
        let heard = match history[HISTORY - 1] {
            StepInput::Action {
                side: Side::Customer,
                action,
            } if self.decode.content || self.decode.retrieval => self
                .model
                .answer
                .as_ref()
                .zip(self.answers.as_ref())
                .zip(action.speech.as_ref())
                .map(|((m, ix), sp)| (m, ix, Heard::new(&sp.text))),
            _ => None,
        };
        let content = heard
            .as_ref()
            .filter(|_| self.decode.content)
            .and_then(|(m, ix, h)| ix.scores(m, h).map(|s| (*m, s)));
        let asked = heard
            .as_ref()
            .filter(|_| self.decode.retrieval)
            .and_then(|(m, _, h)| m.retrieval.as_ref().map(|r| r.vector(&h.terms)));
        let compares = match history[HISTORY - 1] {
            StepInput::Action {
                side: Side::Customer,
                action,
            } if self.decode.answer_form && asked.is_some() => self
                .model
                .answer
                .as_ref()
                .and_then(|m| m.form.as_ref())
                .zip(action.speech.as_ref())
                .map(|(f, sp)| {
                    let here = (action.formation.kind == FormationKind::PresentObject)
                        .then_some(action.formation.target.as_deref())
                        .flatten();
                    f.compares(&sp.text, here)
                }),
            _ => None,
        };
        let cue = Cue {
            after_yield,
            content,
            asked,
            compares,
        };
        // The batch-1 plan, the encoder writing straight into its input.
        if let (Core::Onnx(_), Some(p)) = (&self.model.core, &self.onnx) {
            let (probs, attention) =
                p.predict_one_with(|x| self.encode_cached(history, memory, x, cache))?;
            return Ok(self.choose(probs, attention, memory, cue));
        }
        let mut x = vec![0f32; self.input_width()];
        self.encode_cached(history, memory, &mut x, cache);
        self.decide_full(&x, memory, cue)
    }

    /// The decision for an input already encoded, with no memory.
    pub fn decide_encoded(&self, x: &[f32]) -> Result<Decision, PredictError> {
        Ok(self.decide_with_probabilities(x)?.1)
    }

    /// The decision for an encoded input, with no memory, as an answer.
    pub fn decide_with_probabilities(
        &self,
        x: &[f32],
    ) -> Result<(Vec<f32>, Decision), PredictError> {
        self.decide_full(
            x,
            &Memory::new(),
            Cue {
                after_yield: false,
                content: None,
                asked: None,
                compares: None,
            },
        )
    }

    fn decide_full(
        &self,
        x: &[f32],
        memory: &Memory,
        cue: Cue<'_>,
    ) -> Result<(Vec<f32>, Decision), PredictError> {
        let replayed = match &self.model.core {
            Core::Knn { tree, responses } => {
                Some(tree.nearest(x).and_then(|(i, _)| responses.get(i)))
            }
            Core::Retrieval(r) => Some(r.nearest(x)),
            _ => None,
        };
        if let Some(r) = replayed {
            let chosen = r.and_then(|r| {
                r.target.as_ref().map(|t| Chosen {
                    cluster: None,
                    text: r.text.clone(),
                    source: r.source.clone(),
                    target: t.to_formation(),
                    delay: r.delay,
                })
            });
            let class = if chosen.is_some() { 1 } else { NO_ACTION };
            return Ok((
                Vec::new(),
                Decision {
                    class,
                    probability: 1.0,
                    attention: None,
                    chosen,
                },
            ));
        }
        let (probs, attention) = self.probabilities(x)?;
        Ok(self.choose(probs, attention, memory, cue))
    }

    /// Checks this runtime against the trainer's recorded outputs.
    pub fn check_golden(&self) -> Result<(), PredictError> {
        for (index, g) in self.model.golden.iter().enumerate() {
            let (probs, _) = self.probabilities(&g.x)?;
            for (class, (e, p)) in g
                .probs
                .iter()
                .zip(probs.iter().chain(std::iter::repeat(&f32::NAN)))
                .enumerate()
            {
                // NaN is never close.
                let close = (e - p).abs() <= GOLDEN_TOLERANCE;
                if !close {
                    return Err(PredictError::Golden {
                        index,
                        class,
                        expected: *e,
                        got: *p,
                    });
                }
            }
        }
        Ok(())
    }
}
