//! The step sequence and decision points of one session.

use hri_shared::record::Session;

use super::HISTORY;

/// Which side of the interaction a step belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// The customer's steps, on which the robot decides.
    Customer,
    /// The clerk's steps, which the robot learns to take.
    Clerk,
}

/// A step is a real action of the record or a derived yield.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepKind {
    /// Index of the action in the record.
    Action(usize),
    /// The side let the turn pass. `after` is the action it follows (the
    /// other side's last action), `None` before the first action.
    Yield {
        /// The other side's last action, `None` before the first.
        after: Option<usize>,
    },
}

/// One step of the interaction: what the predictor's history is made of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Whose step it is.
    pub side: Side,
    /// An action of the record, or a yield.
    pub kind: StepKind,
    /// When the step happened; a yield happens one yield threshold after
    /// the action it follows, or at the next action if that comes sooner.
    pub t: f64,
}

impl Step {
    /// The record index the evaluation output uses for this step: the
    /// action itself, or for a yield the action it follows.
    pub fn index(&self) -> Option<usize> {
        match self.kind {
            StepKind::Action(i) => Some(i),
            StepKind::Yield { after } => after,
        }
    }

    /// True for a derived yield (no action of the record behind it).
    pub fn is_yield(&self) -> bool {
        matches!(self.kind, StepKind::Yield { .. })
    }
}

/// How turns are read from the record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TurnModel {
    /// Ch. 2: customer actions only; a run of clerk actions after one is
    /// merged into one response; a customer action followed by another
    /// gets "no action". No yields.
    Pairs,
    /// Ch. 3: two actions in a row from one side imply a yield of the
    /// other side between them, so steps alternate customer, clerk,
    /// customer, ... and every customer step (a yield included) is a
    /// decision point.
    Yields,
}

/// The alternating step sequence of a session (ch. 3 fig. 3.5). It starts
/// on the customer's side: a session whose first action is the clerk's
/// starts with a customer yield.
pub fn steps(session: &Session, yield_threshold: f64) -> Vec<Step> {
    let mut out: Vec<Step> = Vec::with_capacity(session.actions.len() * 2);
    let mut last: Option<(Side, usize, f64)> = None;
    for (i, a) in session.actions.iter().enumerate() {
        let side = if a.actor.is_clerk() {
            Side::Clerk
        } else {
            Side::Customer
        };
        let expected = match last {
            None => Side::Customer,
            Some((s, _, _)) => other(s),
        };
        if side != expected {
            let (after, t) = match last {
                None => (None, a.t),
                Some((_, j, tj)) => (Some(j), (tj + yield_threshold).min(a.t)),
            };
            out.push(Step {
                side: expected,
                kind: StepKind::Yield { after },
                t,
            });
        }
        out.push(Step {
            side,
            kind: StepKind::Action(i),
            t: a.t,
        });
        last = Some((side, i, a.t));
    }
    out
}

fn other(s: Side) -> Side {
    match s {
        Side::Customer => Side::Clerk,
        Side::Clerk => Side::Customer,
    }
}

/// What followed a decision point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Response {
    /// The clerk did nothing before the customer acted again (or the
    /// session ended).
    NoAction,
    /// The clerk acted: `first` is the action that answers; under
    /// [`TurnModel::Pairs`] a run of clerk actions is merged and `last` is
    /// the run's end (its target formation is where the clerk ends up).
    Clerk {
        /// The answering action's record index.
        first: usize,
        /// The record index of the run's last clerk action (`first` outside [`TurnModel::Pairs`]).
        last: usize,
        /// Seconds from the trigger to `first`: what the delay table learns.
        delay: f64,
    },
}

/// One training example or evaluation point: a customer step, the history
/// that ends with it, and the clerk's response.
#[derive(Debug, Clone, PartialEq)]
pub struct DecisionPoint {
    /// Index into the step sequence of the trigger.
    pub trigger: usize,
    /// Step indices, oldest first, the trigger last; `None` pads the
    /// beginning of a session.
    pub history: [Option<usize>; HISTORY],
    /// What the clerk did next: the training label.
    pub response: Response,
}

/// Decision points of a session under a turn model, with the steps they
/// index into.
pub fn decision_points(
    session: &Session,
    model: TurnModel,
    yield_threshold: f64,
) -> (Vec<Step>, Vec<DecisionPoint>) {
    match model {
        TurnModel::Yields => {
            let st = steps(session, yield_threshold);
            let dps = (0..st.len())
                .filter(|&k| st[k].side == Side::Customer)
                .map(|k| {
                    let response = match st.get(k + 1) {
                        Some(Step {
                            kind: StepKind::Action(j),
                            ..
                        }) => Response::Clerk {
                            first: *j,
                            last: *j,
                            delay: (session.actions[*j].t - st[k].t).max(0.0),
                        },
                        _ => Response::NoAction,
                    };
                    DecisionPoint {
                        trigger: k,
                        history: history_of(k),
                        response,
                    }
                })
                .collect();
            (st, dps)
        }
        TurnModel::Pairs => {
            let st: Vec<Step> = session
                .actions
                .iter()
                .enumerate()
                .map(|(i, a)| Step {
                    side: if a.actor.is_clerk() {
                        Side::Clerk
                    } else {
                        Side::Customer
                    },
                    kind: StepKind::Action(i),
                    t: a.t,
                })
                .collect();
            let mut dps = Vec::new();
            for k in 0..st.len() {
                if st[k].side != Side::Customer {
                    continue;
                }
                let run: Vec<usize> = (k + 1..st.len())
                    .take_while(|&j| st[j].side == Side::Clerk)
                    .collect();
                let response = match (run.first(), run.last()) {
                    (Some(&f), Some(&l)) => Response::Clerk {
                        first: f,
                        last: l,
                        delay: (st[f].t - st[k].t).max(0.0),
                    },
                    _ => Response::NoAction,
                };
                dps.push(DecisionPoint {
                    trigger: k,
                    history: history_of(k),
                    response,
                });
            }
            (st, dps)
        }
    }
}

fn history_of(k: usize) -> [Option<usize>; HISTORY] {
    std::array::from_fn(|h| (k + h + 1).checked_sub(HISTORY))
}
