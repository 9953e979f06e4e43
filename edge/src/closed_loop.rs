//! The robot in the simulated shop: [`RobotClerk`] puts a [`Brain`] behind
//! the simulator's clerk interface, and [`run_robot`] serves many visits,
//! writing human-robot records with the judge's verdicts.

use std::path::{Path, PathBuf};

use hri_shared::config::StoreLayout;
use hri_shared::record::{Actor, Session};
use hri_sim::{Clerk, Decision, Goal, Interpreter, Measures, Perception, Say, SimParams, Visit};

use crate::brain::{Brain, Command, DecisionLog, Observation, Utterance};

/// Counts of what the robot did, beyond what the judge measures.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RobotStats {
    /// Decisions made (including to do nothing).
    pub decisions: usize,
    /// Of those, after a customer yield.
    pub yield_decisions: usize,
    /// Decisions that became an action (speech or movement).
    pub actions: usize,
    /// Pointing gestures.
    pub points: usize,
    /// Goals changed while driving (a new `GoTo`).
    pub replans: usize,
    /// Decision points where the model failed.
    pub errors: usize,
}

/// A robot clerk: perceives only what sensors give.
pub struct RobotClerk {
    brain: Brain,
    id: String,
    /// Counts over every visit served.
    pub stats: RobotStats,
    /// Decision logs of the current visit, when kept.
    pub log: Option<Vec<DecisionLog>>,
}

impl RobotClerk {
    /// A robot named `id` in records, deciding with `brain`.
    pub fn new(brain: Brain, id: &str) -> Self {
        Self {
            brain,
            id: id.to_owned(),
            stats: RobotStats::default(),
            log: None,
        }
    }

    /// The robot's decision loop.
    pub fn brain(&self) -> &Brain {
        &self.brain
    }

    /// The decision loop, to swap its model between visits.
    pub fn brain_mut(&mut self) -> &mut Brain {
        &mut self.brain
    }
}

impl Clerk for RobotClerk {
    fn actor(&self) -> Actor {
        Actor::Robot
    }

    fn id(&self) -> String {
        self.id.clone()
    }

    fn reset(&mut self) {
        self.brain.reset();
        if let Some(l) = &mut self.log {
            l.clear();
        }
    }

    fn tick(&mut self, p: &Perception<'_>) -> Decision {
        let heard: Vec<Utterance> = p
            .heard
            .iter()
            .map(|h| Utterance {
                text: h.text.clone(),
                t_end: h.t_end,
            })
            .collect();
        let out = self.brain.tick(&Observation {
            others: &[],
            t: p.t,
            heard: &heard,
            customer: p.customer,
            me: p.me,
            moving: p.moving,
            speaking: p.speaking,
            customer_speaking: p.customer_speaking,
        });
        self.stats.decisions += out.decisions.len();
        self.stats.yield_decisions += out
            .decisions
            .iter()
            .filter(|d| d.trigger == crate::brain::Trigger::Yield)
            .count();
        self.stats.errors += out.errors.len();
        if let Some(l) = &mut self.log {
            l.extend(out.decisions.iter().cloned());
        }
        let mut d = Decision::nothing();
        for c in out.commands {
            match c {
                Command::Say { text } => {
                    d.say = Some(Say {
                        text,
                        meaning: None,
                        extra: Vec::new(),
                    })
                }
                // The simulator counts every new goal as a clerk action, so
                // only an action's own goal reaches it; re-plans are counted.
                Command::GoTo { x, y, .. } if out.acted.is_some() => {
                    d.go = Some(Goal::Point { x, y })
                }
                Command::GoTo { .. } => self.stats.replans += 1,
                Command::Point { .. } => self.stats.points += 1,
            }
        }
        self.stats.actions += usize::from(out.acted.is_some());
        d
    }
}

/// A record file of the closed loop could not be written.
#[derive(Debug, thiserror::Error)]
#[error("{}: {source}", path.display())]
pub struct WriteError {
    /// The file or folder.
    pub path: PathBuf,
    /// Why.
    pub source: std::io::Error,
}

/// Serves `sessions` visits of `store` with `clerk`; with `out`, writes
/// each as `NNNNN.jsonl` (source human-robot, verdicts on every action).
/// `each` sees every finished session.
pub fn run_robot(
    store: &StoreLayout,
    params: &SimParams,
    clerk: &mut RobotClerk,
    sessions: u64,
    seed: u64,
    out: Option<&Path>,
    mut each: impl FnMut(u64, &Session),
) -> Result<Measures, WriteError> {
    let io = |path: &Path| {
        let path = path.to_owned();
        move |source| WriteError { path, source }
    };
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
    }
    let interp = Interpreter::new(&store.catalog);
    let mut total = Measures::default();
    for index in 0..sessions {
        let o = hri_sim::run_session(&Visit::new(store, params, &interp, seed, index), clerk);
        total.add(&o.measures);
        if let Some(dir) = out {
            let path = dir.join(format!("{index:05}.jsonl"));
            hri_shared::record::write_session_file(&path, &o.session).map_err(io(&path))?;
        }
        each(index + 1, &o.session);
    }
    Ok(total)
}

/// What the judge's verdicts do not count directly: how often the robot
/// repeated a fact the visit already had, and how many customer actions it
/// left without any answer. Read from a closed-loop record's truth (the
/// evaluator's view), never by the learner.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LoopStats {
    /// Robot utterances with a known meaning.
    pub robot_utterances: usize,
    /// Robot utterances stating a fact (a feature, a comparison, an
    /// introduction) whose meaning the clerk side already said in the visit.
    pub repeated_facts: usize,
    /// Customer actions with truth.
    pub customer_actions: usize,
    /// Customer actions judged unanswered with no robot action before the
    /// customer's next one.
    pub unanswered: usize,
}

/// Intents that state a fact, the ones a repetition is wrong for.
const FACT_INTENTS: &[&str] = &["feature", "compare", "introduce"];

impl LoopStats {
    /// The counts of one closed-loop record (from its truth).
    pub fn of(session: &Session) -> Self {
        let mut s = LoopStats::default();
        let mut told: Vec<(&str, Option<&str>, Option<&str>)> = Vec::new();
        let acts = &session.actions;
        for (i, a) in acts.iter().enumerate() {
            let Some(t) = &a.truth else { continue };
            if a.actor.is_clerk() {
                let Some(intent) = t.intent.as_deref() else {
                    continue;
                };
                if a.speech.is_none() {
                    continue;
                }
                let m = (intent, t.topic.as_deref(), t.product.as_deref());
                if a.actor == Actor::Robot {
                    s.robot_utterances += 1;
                    if FACT_INTENTS.contains(&intent) && told.contains(&m) {
                        s.repeated_facts += 1;
                    }
                }
                told.push(m);
            } else {
                s.customer_actions += 1;
                let wrong = t.verdict.as_ref().is_some_and(|v| !v.acceptable);
                let answered = acts.get(i + 1).is_some_and(|n| n.actor.is_clerk());
                s.unanswered += usize::from(wrong && !answered);
            }
        }
        s
    }

    /// Adds another session's counts.
    pub fn add(&mut self, o: &LoopStats) {
        self.robot_utterances += o.robot_utterances;
        self.repeated_facts += o.repeated_facts;
        self.customer_actions += o.customer_actions;
        self.unanswered += o.unanswered;
    }

    /// Repeated facts over robot utterances.
    pub fn repeated_share(&self) -> f64 {
        ratio(self.repeated_facts, self.robot_utterances)
    }

    /// Unanswered customer actions over all customer actions.
    pub fn unanswered_share(&self) -> f64 {
        ratio(self.unanswered, self.customer_actions)
    }
}

fn ratio(a: usize, b: usize) -> f64 {
    if b == 0 { 0.0 } else { a as f64 / b as f64 }
}
