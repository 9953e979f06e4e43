//! Online measures from the truth, as the thesis's coders judged them:
//! behaviour correctness (customer actions and yields answered
//! acceptably), proactivity (yields followed by an acceptable proactive
//! action) and ASR correctness (the interpreted meaning of the recognized
//! customer utterance is its true meaning).

use hri_shared::config::StoreLayout;
use hri_shared::record::{Action, Meaning, Verdict};
use serde::{Deserialize, Serialize};

use crate::context::Context;
use crate::meaning::{any_matches, wait_ok};

/// Counts over one or many sessions.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Measures {
    /// Customer actions the clerk had to answer.
    pub customer_actions: usize,
    /// Of those, answered acceptably.
    pub customer_ok: usize,
    /// Customer yields (silence past the threshold after a clerk action).
    pub yields: usize,
    /// Of those, followed by an acceptable proactive clerk action.
    pub yields_ok: usize,
    /// Clerk actions judged.
    pub clerk_actions: usize,
    /// Of those, acceptable.
    pub clerk_ok: usize,
    /// Customer utterances interpreted from the recognized text.
    pub asr_utterances: usize,
    /// Of those, interpreted as their true meaning.
    pub asr_ok: usize,
}

fn share(a: usize, b: usize) -> f64 {
    if b == 0 { 0.0 } else { a as f64 / b as f64 }
}

impl Measures {
    /// Adds another visit's (or run's) counts, so measures sum over sessions.
    pub fn add(&mut self, o: &Measures) {
        self.customer_actions += o.customer_actions;
        self.customer_ok += o.customer_ok;
        self.yields += o.yields;
        self.yields_ok += o.yields_ok;
        self.clerk_actions += o.clerk_actions;
        self.clerk_ok += o.clerk_ok;
        self.asr_utterances += o.asr_utterances;
        self.asr_ok += o.asr_ok;
    }

    /// Acceptable answers to customer actions and yields over all of them (table
    /// 3.2); 0 when there were none.
    pub fn behaviour_correctness(&self) -> f64 {
        share(
            self.customer_ok + self.yields_ok,
            self.customer_actions + self.yields,
        )
    }

    /// Acceptable proactive actions over yields; 0 when there were none.
    pub fn proactivity(&self) -> f64 {
        share(self.yields_ok, self.yields)
    }

    /// Correctly interpreted recognized utterances over all; 0 when there were none.
    pub fn asr_correctness(&self) -> f64 {
        share(self.asr_ok, self.asr_utterances)
    }
}

#[derive(Debug, Clone, PartialEq)]
enum YieldState {
    Idle,
    /// A clerk action ended at this time; the customer has not acted since.
    Watching(f64),
    /// The customer stayed silent past the threshold; acceptable then.
    Yielded(Vec<Meaning>),
}

/// The evaluator of one visit: keeps its own history from true customer
/// meanings and the clerk's (interpreted) meanings, and fills verdicts.
#[derive(Debug, Clone)]
pub struct Judge {
    /// The interaction history the verdicts are judged against.
    pub ctx: Context,
    open: Option<(usize, Vec<Meaning>)>,
    state: YieldState,
    yield_after: f64,
    /// What the verdicts so far add up to.
    pub measures: Measures,
}

impl Judge {
    /// A judge that counts a yield after `yield_after` seconds of customer silence.
    pub fn new(yield_after: f64) -> Self {
        Self {
            ctx: Context::default(),
            open: None,
            state: YieldState::Idle,
            yield_after,
            measures: Measures::default(),
        }
    }

    fn verdict(actions: &mut [Action], i: usize, acceptable: bool, after_yield: bool) {
        if let Some(truth) = actions.get_mut(i).and_then(|a| a.truth.as_mut()) {
            truth.verdict = Some(Verdict {
                acceptable,
                after_yield,
            });
        }
    }

    fn close_open(&mut self, actions: &mut [Action]) {
        if let Some((i, acc)) = self.open.take() {
            let ok = wait_ok(&acc);
            self.measures.customer_ok += usize::from(ok);
            Self::verdict(actions, i, ok, false);
        }
    }

    fn close_yield(&mut self) {
        if let YieldState::Yielded(acc) = std::mem::replace(&mut self.state, YieldState::Idle) {
            self.measures.yields += 1;
            self.measures.yields_ok += usize::from(wait_ok(&acc));
        }
    }

    /// Time passes: a silence past the threshold becomes a yield. A
    /// customer who has begun to speak has taken the turn, though the
    /// utterance becomes an action only when it ends (ch. 3.4.3: a yield is
    /// not beginning to speak or move within the threshold).
    pub fn tick(&mut self, t: f64, store: &StoreLayout, customer_speaking: bool) {
        if customer_speaking && matches!(self.state, YieldState::Watching(_)) {
            self.state = YieldState::Idle;
        }
        if let YieldState::Watching(te) = self.state
            && t >= te + self.yield_after
        {
            self.state = YieldState::Yielded(self.ctx.acceptable(store));
        }
    }

    /// Customer action `i` (already pushed) with meaning `m`.
    pub fn customer(&mut self, i: usize, m: &Meaning, store: &StoreLayout, actions: &mut [Action]) {
        self.close_open(actions);
        self.close_yield();
        self.state = YieldState::Idle;
        self.ctx.on_customer(m);
        self.measures.customer_actions += 1;
        self.open = Some((i, self.ctx.acceptable(store)));
    }

    /// Clerk action `i` with meaning `m` that ends at `t_end`; returns
    /// what was acceptable and whether `m` was.
    pub fn clerk(
        &mut self,
        i: usize,
        m: Option<&Meaning>,
        extra: &[String],
        t_end: f64,
        store: &StoreLayout,
        actions: &mut [Action],
    ) -> (Vec<Meaning>, bool) {
        let acc = self.ctx.acceptable(store);
        let ok = m.is_some_and(|m| any_matches(m, &acc, self.ctx.product.as_deref()));
        let after_yield = self.open.is_none() && !matches!(self.state, YieldState::Idle);
        if let Some((j, _)) = self.open.take() {
            self.measures.customer_ok += usize::from(ok);
            Self::verdict(actions, j, ok, false);
        }
        if after_yield {
            self.measures.yields += 1;
            self.measures.yields_ok += usize::from(ok);
        }
        self.measures.clerk_actions += 1;
        self.measures.clerk_ok += usize::from(ok);
        Self::verdict(actions, i, ok, after_yield);
        if let Some(m) = m {
            self.ctx.on_clerk(m, extra);
        } else {
            // Unintelligible: whatever was asked is still open for the customer, not for the judge.
            self.ctx.request = None;
        }
        self.state = YieldState::Watching(t_end);
        (acc, ok)
    }

    /// The visit is over: unanswered actions and yields count as they stand.
    pub fn finish(&mut self, actions: &mut [Action]) {
        self.close_open(actions);
        self.close_yield();
    }
}
