//! Judging offline predictions the way the thesis's coders did: is the
//! predicted action's meaning one of the acceptable responses recorded in
//! the simulator's truth? Works on the evaluation output format, so any
//! predictor's lines can be judged.

use std::collections::BTreeMap;

use hri_shared::config::Catalog;
use hri_shared::eval::{EvalLine, Trigger};
use hri_shared::record::{FormationKind, Meaning, Session};

use crate::Interpreter;
use crate::meaning::{any_matches, clerk, customer, meaning, wait_ok};

/// The verdict on one decision point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Judged {
    /// The prediction was acceptable in its context.
    pub correct: bool,
    /// After a yield or a backchannel (the clerk had to take initiative),
    /// rather than after a question or request.
    pub proactive: bool,
}

/// Knows what utterances mean: from the truth of reference (training)
/// sessions when a prediction names its source, else by interpreting the
/// text like a human coder.
pub struct Judge {
    interpreter: Interpreter,
    sources: BTreeMap<(String, usize), Meaning>,
}

impl Judge {
    /// A judge that knows the true meanings of `reference`'s clerk utterances (by
    /// session id and action index).
    pub fn new(catalog: &Catalog, reference: &[Session]) -> Self {
        let mut sources = BTreeMap::new();
        for s in reference {
            for (i, a) in s.actions.iter().enumerate() {
                if let Some(t) = &a.truth
                    && let Some(intent) = &t.intent
                {
                    sources.insert(
                        (s.header.session.clone(), i),
                        meaning(intent, t.topic.as_deref(), t.product.as_deref()),
                    );
                }
            }
        }
        Self {
            interpreter: Interpreter::new(catalog),
            sources,
        }
    }

    /// What the predicted action means; a move without words means going
    /// to the customer's product (or nothing in particular).
    pub fn predicted_meaning(&self, line: &EvalLine) -> Option<Meaning> {
        let p = line.predicted.as_ref()?;
        if let Some(src) = &p.source
            && let Some(m) = self.sources.get(&(src.session.clone(), src.index))
        {
            return Some(m.clone());
        }
        match &p.text {
            Some(t) => self.interpreter.interpret(t),
            None => Some(meaning(
                clerk::FOLLOW,
                None,
                p.target_formation.target.as_deref(),
            )),
        }
    }

    /// Judges a line against the session it came from (with truth).
    /// `None` when the session carries no truth to judge by.
    pub fn judge(&self, line: &EvalLine, session: &Session) -> Option<Judged> {
        let trigger_truth = match line.trigger {
            Trigger::Customer => session.actions.get(line.index)?.truth.as_ref(),
            Trigger::Yield => None,
        };
        let proactive = line.trigger == Trigger::Yield
            || trigger_truth.and_then(|t| t.intent.as_deref()) == Some(customer::BACKCHANNEL);
        let correct = match (&line.predicted, &line.actual) {
            (None, None) => true,
            (Some(_), None) => false,
            (pred, Some(actual)) => {
                let truth = session.actions.get(actual.index)?.truth.as_ref()?;
                match pred {
                    None => wait_ok(&truth.acceptable),
                    Some(_) => {
                        let current = session
                            .actions
                            .get(line.index)
                            .filter(|a| a.formation.kind == FormationKind::PresentObject)
                            .and_then(|a| a.formation.target.as_deref());
                        self.predicted_meaning(line)
                            .is_some_and(|m| any_matches(&m, &truth.acceptable, current))
                    }
                }
            }
        };
        Some(Judged { correct, proactive })
    }
}
