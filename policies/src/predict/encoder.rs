//! The joint state vector of one history step (ch. 2.4.3.3, 3.4.4): the
//! utterance (LSA of customer or clerk speech, and keywords), both
//! participants' spatial states, the formation and its target, and which
//! kind of step it is.
//!
//! The last slot is the session memory (see `memory`), written apart by
//! [`Encoder::encode_memory`] into the decision step only.
//!
//! Landmarks are one-hot over the sorted union of every training store's
//! landmarks, so the same vector means the same thing in every store; a
//! landmark the model never saw encodes as zeros rather than failing.

use std::collections::BTreeSet;

use hri_shared::record::{Action, Formation, FormationKind, Session, SpatialState};
use serde::{Deserialize, Serialize};

use crate::actions::Side;
use crate::text::{KeywordModel, TextModel};

/// Flags that say what a step is; a padding step (before the session's
/// first actions) is all zeros but its flag.
const FLAGS: usize = 4;
const FLAG_CUSTOMER: usize = 0;
const FLAG_CLERK: usize = 1;
const FLAG_YIELD: usize = 2;
const FLAG_PAD: usize = 3;

/// What one step is, for encoding: a real action, a yield (encoded with
/// the spatial state of the action it follows, and no speech), or padding.
#[derive(Debug, Clone, Copy)]
pub enum StepInput<'a> {
    /// A real action of the record.
    Action {
        /// Whose action.
        side: Side,
        /// The action.
        action: &'a Action,
    },
    /// A derived yield.
    Yield {
        /// Who let the turn pass.
        side: Side,
        /// The action it follows, whose spatial state it keeps.
        after: Option<&'a Action>,
    },
    /// Before the session's first actions.
    Pad,
}

/// Turns history steps into joint state vectors, with the text models fitted on the training data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Encoder {
    landmarks: Vec<String>,
    customer_text: TextModel,
    clerk_text: TextModel,
    keywords: KeywordModel,
    /// Width of the session-memory slot (one per speech cluster), after
    /// the flags; 0 for none.
    memory: usize,
}

impl Encoder {
    /// An encoder without a session-memory slot.
    pub fn new(
        landmarks: Vec<String>,
        customer_text: TextModel,
        clerk_text: TextModel,
        keywords: KeywordModel,
    ) -> Self {
        Self {
            landmarks,
            customer_text,
            clerk_text,
            keywords,
            memory: 0,
        }
    }

    /// The encoder with a session-memory slot of `width` (the number of
    /// speech clusters).
    pub fn with_memory(mut self, width: usize) -> Self {
        self.memory = width;
        self
    }

    /// Width of the session-memory slot.
    pub fn memory_width(&self) -> usize {
        self.memory
    }

    /// Writes the memory into one step's vector (`dim()` values): a 1 for
    /// every cluster said; clusters beyond the slot are ignored.
    pub fn encode_memory(&self, said: impl IntoIterator<Item = u32>, out: &mut [f32]) {
        let m0 = self.dim() - self.memory;
        for c in said {
            if let Some(v) = out
                .get_mut(m0 + c as usize)
                .filter(|_| (c as usize) < self.memory)
            {
                *v = 1.0;
            }
        }
    }

    /// The sorted landmark union of a set of sessions.
    pub fn landmarks_of(sessions: &[Session]) -> Vec<String> {
        let set: BTreeSet<&str> = sessions
            .iter()
            .flat_map(|s| s.header.landmarks.iter().map(String::as_str))
            .collect();
        set.into_iter().map(str::to_owned).collect()
    }

    /// The sorted landmark ids the one-hot slots stand for.
    pub fn landmarks(&self) -> &[String] {
        &self.landmarks
    }

    /// The LSA space of customer utterances.
    pub fn customer_text(&self) -> &TextModel {
        &self.customer_text
    }

    /// The LSA space of clerk utterances.
    pub fn clerk_text(&self) -> &TextModel {
        &self.clerk_text
    }

    /// The keyword model.
    pub fn keywords(&self) -> &KeywordModel {
        &self.keywords
    }

    fn l(&self) -> usize {
        self.landmarks.len()
    }

    /// Width of one step's vector.
    pub fn dim(&self) -> usize {
        let l = self.l();
        self.customer_text.dim() + self.clerk_text.dim() + self.keywords.dim()
            + 2 * 3 * l // customer and clerk: at, from, to
            + 2 * (FormationKind::ALL.len() + l) // formation and target formation
            + FLAGS
            + self.memory
    }

    /// Writes the step's vector into `out` (`dim()` values; cleared first).
    pub fn encode(&self, step: StepInput<'_>, out: &mut [f32]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        let (dc, dk, dw) = (
            self.customer_text.dim(),
            self.clerk_text.dim(),
            self.keywords.dim(),
        );
        let l = self.l();
        let spatial0 = dc + dk + dw;
        let formation0 = spatial0 + 6 * l;
        let target0 = formation0 + FormationKind::ALL.len() + l;
        let flags0 = target0 + FormationKind::ALL.len() + l;
        let (side, action, speech) = match step {
            StepInput::Pad => {
                out[flags0 + FLAG_PAD] = 1.0;
                return;
            }
            StepInput::Action { side, action } => (side, Some(action), action.speech.as_ref()),
            StepInput::Yield { side, after } => {
                out[flags0 + FLAG_YIELD] = 1.0;
                (side, after, None)
            }
        };
        out[flags0
            + if side == Side::Customer {
                FLAG_CUSTOMER
            } else {
                FLAG_CLERK
            }] = 1.0;
        if let Some(sp) = speech {
            let (slot, v) = match side {
                Side::Customer => (0, self.customer_text.embed(&sp.text)),
                Side::Clerk => (dc, self.clerk_text.embed(&sp.text)),
            };
            copy_finite(&v, &mut out[slot..slot + v.len()]);
            let k = self.keywords.vector(&sp.text);
            copy_finite(&k, &mut out[dc + dk..dc + dk + k.len().min(dw)]);
        }
        let Some(a) = action else { return };
        self.spatial(&a.customer, &mut out[spatial0..spatial0 + 3 * l]);
        self.spatial(&a.shopkeeper, &mut out[spatial0 + 3 * l..spatial0 + 6 * l]);
        self.formation(&a.formation, &mut out[formation0..target0]);
        if side == Side::Clerk
            && matches!(step, StepInput::Action { .. })
            && let Some(tf) = &a.target_formation
        {
            self.formation(tf, &mut out[target0..flags0]);
        }
    }

    fn index(&self, landmark: &str) -> Option<usize> {
        self.landmarks
            .binary_search_by(|l| l.as_str().cmp(landmark))
            .ok()
    }

    fn spatial(&self, s: &SpatialState, out: &mut [f32]) {
        let l = self.l();
        for (k, v) in [&s.at, &s.from, &s.to].into_iter().enumerate() {
            if let Some(i) = v.as_deref().and_then(|v| self.index(v)) {
                out[k * l + i] = 1.0;
            }
        }
    }

    fn formation(&self, f: &Formation, out: &mut [f32]) {
        let kinds = FormationKind::ALL.len();
        if let Some(k) = FormationKind::ALL.iter().position(|k| *k == f.kind) {
            out[k] = 1.0;
        }
        if let Some(i) = f.target.as_deref().and_then(|t| self.index(t)) {
            out[kinds + i] = 1.0;
        }
    }
}

fn copy_finite(src: &[f32], dst: &mut [f32]) {
    for (d, s) in dst.iter_mut().zip(src) {
        *d = if s.is_finite() { *s } else { 0.0 };
    }
}
