//! The encoded vectors of recent history steps, kept between decisions.
//!
//! A live decision encodes the last three steps, and the next decision
//! shares two of them: encoding a step is the costly part of the decision
//! outside the net (tokenizing, stemming and projecting its words into LSA
//! space, its keywords), so the edge keeps what it encoded. A step is
//! found again only by an equal copy of everything the encoder could read
//! (the whole action, its side and kind), so the vectors and decisions are
//! those an uncached encoding gives, whatever the encoder reads.

use hri_shared::record::Action;

use super::encoder::{Encoder, StepInput};
use crate::actions::Side;

/// Steps kept: the window's three, the yield derived from the last, and
/// the ones just before (a walk merged into an utterance re-decides it).
const KEPT: usize = 8;

/// What a step was, owned, so a later step compares equal only when it
/// would encode the same.
#[derive(Debug, Clone, PartialEq)]
enum Key {
    Action(Side, Action),
    Yield(Side, Option<Action>),
}

impl Key {
    fn of(step: StepInput<'_>) -> Option<Key> {
        match step {
            StepInput::Action { side, action } => Some(Key::Action(side, action.clone())),
            StepInput::Yield { side, after } => Some(Key::Yield(side, after.cloned())),
            // Padding is all zeros but a flag: nothing to save.
            StepInput::Pad => None,
        }
    }

    fn is(&self, step: StepInput<'_>) -> bool {
        match (self, step) {
            (Key::Action(s, a), StepInput::Action { side, action }) => *s == side && a == action,
            (Key::Yield(s, a), StepInput::Yield { side, after }) => {
                *s == side && a.as_ref() == after
            }
            _ => false,
        }
    }
}

/// Encoded steps of one model's recent decisions. Belongs to one
/// [`super::Runtime`]: whoever swaps the model clears it
/// ([`StepCache::clear`]); a cache filled by a model of another width is
/// never read (its vectors do not fit).
#[derive(Debug, Clone, Default)]
pub struct StepCache {
    entries: Vec<(Key, Vec<f32>)>,
    /// The slot the next new step replaces, oldest first.
    next: usize,
    hits: u64,
    misses: u64,
}

impl StepCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// Forgets every step (a new visit, another model).
    pub fn clear(&mut self) {
        self.entries.clear();
        self.next = 0;
    }

    /// Steps found already encoded and steps encoded, since the cache was
    /// made.
    pub fn counts(&self) -> (u64, u64) {
        (self.hits, self.misses)
    }

    /// Encodes `step` with `encoder` (the deciding model's) ahead of the
    /// decision that will read it, unless it is kept already: the edge
    /// does this for the robot's own action as it acts, so the next
    /// decision, at the customer's reply, encodes only the reply.
    pub fn warm(&mut self, encoder: &Encoder, step: StepInput<'_>) {
        let dim = encoder.dim();
        if self
            .entries
            .iter()
            .any(|(k, v)| v.len() == dim && k.is(step))
        {
            return;
        }
        let mut out = vec![0f32; dim];
        self.encode(step, &mut out, |s, o| encoder.encode(s, o));
        // Warming is not a decision's lookup.
        self.misses -= u64::from(Key::of(step).is_some());
    }

    /// Writes `step`'s vector into `out`: the kept copy when the step was
    /// encoded before at this width, else `encode(step, out)`, kept.
    pub(crate) fn encode(
        &mut self,
        step: StepInput<'_>,
        out: &mut [f32],
        encode: impl FnOnce(StepInput<'_>, &mut [f32]),
    ) {
        if let Some((_, v)) = self
            .entries
            .iter()
            .find(|(k, v)| v.len() == out.len() && k.is(step))
        {
            self.hits += 1;
            out.copy_from_slice(v);
            return;
        }
        encode(step, out);
        let Some(key) = Key::of(step) else { return };
        self.misses += 1;
        if self.entries.len() < KEPT {
            self.entries.push((key, out.to_vec()));
        } else {
            let slot = &mut self.entries[self.next];
            slot.0 = key;
            slot.1.clear();
            slot.1.extend_from_slice(out);
            self.next = (self.next + 1) % KEPT;
        }
    }
}
