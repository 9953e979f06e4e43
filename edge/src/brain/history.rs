//! The last steps of the interaction as the learner saw them in training:
//! record actions built live, with the yields ch. 3.4.3 derives between
//! two actions of one side, so a live history encodes like a recorded one.

use hri_policies::actions::{HISTORY, Side};
use hri_policies::predict::StepInput;
use hri_shared::record::Action;

/// One step of the live history.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// Who acted (or yielded).
    pub side: Side,
    /// Position of the action in this visit (0-based), or for a yield of
    /// the action it follows.
    pub index: Option<usize>,
    /// An action or a yield.
    pub kind: Kind,
}

/// What a step is: what training saw, an action or a derived yield.
#[derive(Debug, Clone, PartialEq)]
pub enum Kind {
    /// An action built live, as a record would hold it.
    Action(Box<Action>),
    /// The side let the turn pass after `after` (the other side's action).
    Yield {
        /// The action passed over, `None` at the visit's start.
        after: Option<Box<Action>>,
    },
}

impl Step {
    /// The step's action, `None` for a yield.
    pub fn action(&self) -> Option<&Action> {
        match &self.kind {
            Kind::Action(a) => Some(a),
            Kind::Yield { .. } => None,
        }
    }

    /// The step as the predictor's encoder reads it.
    pub fn input(&self) -> StepInput<'_> {
        match &self.kind {
            Kind::Action(a) => StepInput::Action {
                side: self.side,
                action: a,
            },
            Kind::Yield { after } => StepInput::Yield {
                side: self.side,
                after: after.as_deref(),
            },
        }
    }

    /// The step's recognized utterance, `None` for a yield or a silent action.
    pub fn text(&self) -> Option<&str> {
        self.action()
            .and_then(|a| a.speech.as_ref())
            .map(|s| s.text.as_str())
    }
}

/// The last [`HISTORY`] steps and the count of actions so far.
#[derive(Debug, Clone, Default)]
pub struct History {
    steps: Vec<Step>,
    actions: usize,
    /// Derive yields (a model trained on ch. 3 steps) or keep raw actions
    /// (ch. 2 pairs).
    yields: bool,
}

fn other(s: Side) -> Side {
    match s {
        Side::Customer => Side::Clerk,
        Side::Clerk => Side::Customer,
    }
}

impl History {
    /// An empty history; `yields` derives yield steps (a ch. 3 model) or keeps raw actions (ch. 2).
    pub fn new(yields: bool) -> Self {
        Self {
            steps: Vec::new(),
            actions: 0,
            yields,
        }
    }

    /// The kept steps, oldest first (at most [`HISTORY`]).
    pub fn steps(&self) -> &[Step] {
        &self.steps
    }

    /// Actions pushed in this visit (yields not counted).
    pub fn actions(&self) -> usize {
        self.actions
    }

    /// The last step, if any.
    pub fn last(&self) -> Option<&Step> {
        self.steps.last()
    }

    fn keep(&mut self, s: Step) {
        self.steps.push(s);
        if self.steps.len() > HISTORY {
            self.steps.remove(0);
        }
    }

    /// Appends an action; under yields, a yield of the other side goes
    /// first when this side acted last (or, for the clerk, nobody has).
    pub fn push(&mut self, side: Side, action: Action) -> usize {
        if self.yields {
            let expected = self.last().map_or(Side::Customer, |l| other(l.side));
            if side != expected {
                let y = self.pending_yield(expected);
                self.keep(y);
            }
        }
        let index = self.actions;
        self.actions += 1;
        self.keep(Step {
            side,
            index: Some(index),
            kind: Kind::Action(Box::new(action)),
        });
        index
    }

    /// The yield `side` makes now, after the last step's action.
    pub fn pending_yield(&self, side: Side) -> Step {
        let last = self.last();
        Step {
            side,
            index: last.and_then(|l| l.index),
            kind: Kind::Yield {
                after: last.and_then(|l| l.action().cloned().map(Box::new)),
            },
        }
    }

    /// Replaces the last action's spatial states (a walk that began just
    /// after the utterance belongs to the same action, as in the records).
    pub fn last_action_mut(&mut self) -> Option<&mut Action> {
        match self.steps.last_mut().map(|s| &mut s.kind) {
            Some(Kind::Action(a)) => Some(a),
            _ => None,
        }
    }

    /// The three steps a decision reads, oldest first, padded at the front,
    /// with `extra` (a yield being considered) as the newest.
    pub fn window<'a>(&'a self, extra: Option<&'a Step>) -> [Option<&'a Step>; HISTORY] {
        let all: Vec<&Step> = self.steps.iter().chain(extra).collect();
        let skip = all.len().saturating_sub(HISTORY);
        let tail = &all[skip..];
        let pad = HISTORY - tail.len();
        std::array::from_fn(|i| i.checked_sub(pad).map(|j| tail[j]))
    }
}

/// The encoder's inputs for a window.
pub fn inputs<'a>(w: &[Option<&'a Step>; HISTORY]) -> [StepInput<'a>; HISTORY] {
    w.map(|s| s.map_or(StepInput::Pad, Step::input))
}
