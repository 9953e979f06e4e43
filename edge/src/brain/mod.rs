//! The robot's decision loop: from what it perceives (recognized speech,
//! tracked positions, the time) to what it says, where it goes and where it
//! points, with a trained model bundle deciding (ch. 2.4.4, 3.4).
//!
//! Time is an argument of every call: the live agent and the closed-loop
//! simulator drive the same code with their clocks.

mod act;
mod command;
mod config;
mod history;
mod percept;
mod world;

#[cfg(test)]
mod tests;

use hri_policies::abstraction::motion_state;
use hri_policies::actions::Side;
use hri_policies::motion::{self, Person, Point, TargetEstimator, TrackSample};
use hri_policies::predict::{Chosen, Memory, NO_ACTION, PredictError, Runtime, StepCache};
use hri_shared::record::{Action, Actor, Formation, SpatialState, Speech};

pub use command::{Command, DecisionLog, LoggedStep, Trigger};
pub use config::BrainConfig;
pub use history::History;
pub use percept::{Change, PersonTrack, TrackParams};
pub use world::{Product, WALL_MARGIN, World};

use history::{Step, inputs};

/// A customer utterance as the recognizer delivered it.
#[derive(Debug, Clone, PartialEq)]
pub struct Utterance {
    /// The recognizer's hypothesis.
    pub text: String,
    /// When the utterance ended, seconds on the sensor clock.
    pub t_end: f64,
}

/// What the robot perceives at one tick.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation<'a> {
    /// Now, seconds on the sensor clock.
    pub t: f64,
    /// Customer utterances that ended since the last tick.
    pub heard: &'a [Utterance],
    /// The tracked customer, `None` while nobody is there.
    pub customer: Option<motion::Pose>,
    /// The robot's own pose, map frame (m, rad).
    pub me: motion::Pose,
    /// The robot is driving.
    pub moving: bool,
    /// The robot is still speaking.
    pub speaking: bool,
    /// The customer is speaking (voice activity).
    pub customer_speaking: bool,
    /// Everyone else the tracker sees: bystanders a pointing gesture must
    /// not be mistaken for (ch. 4).
    pub others: &'a [Point],
}

/// What one tick produced.
#[derive(Debug, Default)]
pub struct Output {
    /// Commands for the robot's body, in order.
    pub commands: Vec<Command>,
    /// Decisions made this tick, for the log.
    pub decisions: Vec<DecisionLog>,
    /// The robot acted this tick: the index of its action in the visit
    /// (`None` when the commands are only a re-planned goal).
    pub acted: Option<usize>,
    /// Decision points where the model failed; the robot did nothing there.
    pub errors: Vec<PredictError>,
}

/// A decision waiting for its delay.
#[derive(Debug, Clone, PartialEq)]
pub struct Pending {
    /// When to act, seconds on the sensor clock.
    pub due: f64,
    /// The robot action decided on.
    pub chosen: Chosen,
    /// What prompted the decision.
    pub trigger: Trigger,
    /// History length when decided: a walk merged into the triggering
    /// utterance re-decides only while nothing else happened.
    pub actions: usize,
}

/// A goal relative to the customer, re-planned while driving.
#[derive(Debug, Clone, PartialEq)]
struct Drive {
    target: motion::Formation,
    goal: motion::Pose,
    next: f64,
    started: bool,
}

/// The robot's decision loop: live abstraction of the customer's actions, the
/// model's decisions at customer actions and yields, the learned delay, and the
/// goals and gestures that carry a decision out. A model swap keeps the visit's
/// history.
pub struct Brain {
    world: World,
    cfg: BrainConfig,
    runtime: Runtime,
    previous: Option<Runtime>,
    generation: u32,
    estimator: Option<TargetEstimator>,
    history: History,
    customer: Option<PersonTrack>,
    my_stop: Option<String>,
    my_goal: Option<Point>,
    pending: Option<Pending>,
    /// The robot's last action ended at this time and the customer has not
    /// acted since: a yield is due one threshold later.
    watch_from: Option<f64>,
    /// The robot's utterance: (said at, heard itself speaking).
    speech: Option<(f64, bool)>,
    last_utterance: Option<(f64, usize)>,
    drive: Option<Drive>,
    /// What the robot has said in this visit (speech clusters).
    memory: Memory,
    /// The visit's steps as the deciding model encoded them: a step is
    /// encoded once, not in each of the three decisions that see it.
    steps: StepCache,
}

impl Brain {
    /// `estimator`: the customer's motion-target estimator from a motion
    /// calibration; without one the target is the landmark ahead.
    pub fn new(
        runtime: Runtime,
        world: World,
        cfg: BrainConfig,
        estimator: Option<TargetEstimator>,
    ) -> Self {
        let yields = runtime.model().yields;
        Self {
            world,
            cfg,
            runtime,
            previous: None,
            generation: 0,
            estimator,
            history: History::new(yields),
            customer: None,
            my_stop: None,
            my_goal: None,
            pending: None,
            watch_from: None,
            speech: None,
            last_utterance: None,
            drive: None,
            memory: Memory::new(),
            steps: StepCache::new(),
        }
    }

    /// The model deciding now.
    pub fn runtime(&self) -> &Runtime {
        &self.runtime
    }

    /// The loop's tunables.
    pub fn config(&self) -> &BrainConfig {
        &self.cfg
    }

    /// The visit's history as the model sees it.
    pub fn history(&self) -> &History {
        &self.history
    }

    /// The decision waiting for its delay, `None` when nothing is due.
    pub fn pending(&self) -> Option<&Pending> {
        self.pending.as_ref()
    }

    /// The speech clusters said in this visit.
    pub fn memory(&self) -> &Memory {
        &self.memory
    }

    /// The model generation: 0 for the first, +1 per swap.
    pub fn generation(&self) -> u32 {
        self.generation
    }

    /// Whether yields are decided on: asked for and the model knows them.
    pub fn yields_on(&self) -> bool {
        self.cfg.yields && self.runtime.model().yields
    }

    /// A new visit: history, tracks and plans start over; the model stays.
    pub fn reset(&mut self) {
        self.history = History::new(self.runtime.model().yields);
        self.customer = None;
        self.my_stop = None;
        self.my_goal = None;
        self.pending = None;
        self.watch_from = None;
        self.speech = None;
        self.last_utterance = None;
        self.drive = None;
        self.memory = Memory::new();
        self.steps.clear();
    }

    /// Installs a new model between two ticks; the pending decision and
    /// the history stay, the old model is kept for [`Brain::rollback`].
    pub fn swap_model(&mut self, runtime: Runtime) {
        let old = std::mem::replace(&mut self.runtime, runtime);
        self.previous = Some(old);
        self.steps.clear();
        self.generation += 1;
    }

    /// Goes back to the model before the last swap; false when there is none.
    pub fn rollback(&mut self) -> bool {
        match self.previous.take() {
            Some(p) => {
                self.runtime = p;
                self.steps.clear();
                self.generation += 1;
                true
            }
            None => false,
        }
    }

    fn customer_state(&self) -> (SpatialState, Option<Point>) {
        match &self.customer {
            Some(c) => (c.state(&self.world.landmarks), c.position()),
            None => (
                SpatialState {
                    at: None,
                    from: None,
                    to: None,
                },
                None,
            ),
        }
    }

    fn own_state(&self, o: &Observation<'_>) -> SpatialState {
        percept::own_state(
            &self.world.landmarks,
            o.me.pos(),
            o.moving,
            self.my_stop.as_deref(),
            self.my_goal,
        )
    }

    /// A record action of `actor` now, with the perceived states.
    fn action(&self, o: &Observation<'_>, actor: Actor, text: Option<&str>) -> Action {
        let (customer, cpos) = self.customer_state();
        let shopkeeper = self.own_state(o);
        let formation = match cpos {
            Some(cp) => motion::formation(
                Person {
                    state: &motion_state(&customer),
                    pos: cp,
                },
                Person {
                    state: &motion_state(&shopkeeper),
                    pos: o.me.pos(),
                },
                &self.world.landmarks,
                &self.cfg.formation,
            ),
            None => Formation::none(),
        };
        Action {
            t: o.t,
            actor,
            speech: text.map(|t| Speech {
                text: t.to_owned(),
                keywords: None,
            }),
            moved: false,
            customer,
            shopkeeper,
            formation,
            target_formation: None,
            truth: None,
        }
    }

    /// One tick of the loop.
    pub fn tick(&mut self, o: &Observation<'_>) -> Output {
        let mut out = Output::default();
        let change = self.perceive(o);
        if !o.moving {
            self.my_stop = percept::nearest(&self.world.landmarks, o.me.pos());
        }
        if let Some((said, heard_self)) = self.speech {
            if o.speaking {
                self.speech = Some((said, true));
            } else if heard_self || o.t - said > 0.5 {
                self.speech = None;
                self.watch_from = Some(o.t);
            }
        }
        for u in o.heard {
            let a = self.action(o, Actor::Customer, Some(&u.text));
            let i = self.history.push(Side::Customer, a);
            self.last_utterance = Some((o.t, i));
            self.decide(o.t, Trigger::Customer, &mut out);
        }
        if change == Change::StartedMoving {
            self.customer_walks(o, &mut out);
        }
        self.consider_yield(o, &mut out);
        if self
            .pending
            .as_ref()
            .is_some_and(|p| o.t >= p.due && !o.speaking && !o.customer_speaking)
            && let Some(p) = self.pending.take()
        {
            self.execute(o, p, &mut out);
        } else {
            self.replan(o, &mut out);
        }
        out
    }

    fn perceive(&mut self, o: &Observation<'_>) -> Change {
        let Some(c) = o.customer else {
            self.customer = None;
            return Change::None;
        };
        // The estimator (a whole motion calibration) is copied once per
        // customer, not per frame: a copy each tick was most of a tick and
        // pushed the model's weights out of the caches before a decision.
        let (params, estimator) = (self.cfg.track, &self.estimator);
        let track = self
            .customer
            .get_or_insert_with(|| PersonTrack::new(params, estimator.clone()));
        track.push(TrackSample::new(o.t, c.x, c.y), &self.world.landmarks)
    }

    fn customer_walks(&mut self, o: &Observation<'_>, out: &mut Output) {
        let (state, _) = self.customer_state();
        let merge = self.last_utterance.is_some_and(|(tu, i)| {
            o.t - tu <= self.cfg.merge_window && self.history.actions() == i + 1
        });
        if merge {
            if let Some(a) = self.history.last_action_mut() {
                a.customer = state;
                a.moved = true;
            }
            // Still waiting to answer the utterance: answer it as a walk-away.
            if self
                .pending
                .as_ref()
                .is_some_and(|p| p.actions == self.history.actions())
            {
                self.decide(o.t, Trigger::Customer, out);
            }
            return;
        }
        let mut a = self.action(o, Actor::Customer, None);
        a.moved = true;
        self.history.push(Side::Customer, a);
        self.decide(o.t, Trigger::Customer, out);
    }

    fn consider_yield(&mut self, o: &Observation<'_>, out: &mut Output) {
        let Some(te) = self.watch_from else { return };
        if !self.yields_on() || self.pending.is_some() || o.customer_speaking || o.speaking {
            return;
        }
        if o.t < te + self.runtime.model().yield_threshold {
            return;
        }
        self.watch_from = None;
        let y = self.history.pending_yield(Side::Customer);
        self.decide_with(o.t, Trigger::Yield, Some(&y), out);
    }

    /// Seconds from the decision to the start of the action: the learned
    /// delay less the time to say the utterance, and never more than the
    /// yield threshold (a clerk who waits longer has let the turn go, and
    /// a long mean delay, inflated by a few slow answers, would leave the
    /// customer's question unanswered until they speak again).
    fn lead_time(&self, c: &Chosen) -> f64 {
        let words = c
            .text
            .as_deref()
            .map_or(0, |t| t.split_whitespace().count());
        let speaking = if self.cfg.speech_rate > 0.0 {
            words as f64 / self.cfg.speech_rate
        } else {
            0.0
        };
        let cap = if self.cfg.cap_delay {
            self.runtime.model().yield_threshold
        } else {
            f64::INFINITY
        };
        let d = c.delay.min(cap) - speaking;
        if d.is_finite() { d.max(0.0) } else { 0.0 }
    }

    /// Encodes the history's steps now, off the decision path: the robot
    /// just acted, and the customer's reply will be decided on with these
    /// steps before it (the step cache then encodes only the reply).
    fn warm_steps(&mut self) {
        let encoder = &self.runtime.model().encoder;
        for s in self.history.steps() {
            self.steps.warm(encoder, s.input());
        }
    }

    fn decide(&mut self, t: f64, trigger: Trigger, out: &mut Output) {
        // The customer acted: no yield is coming for the robot's last action.
        self.watch_from = None;
        self.decide_with(t, trigger, None, out);
    }

    fn decide_with(&mut self, t: f64, trigger: Trigger, extra: Option<&Step>, out: &mut Output) {
        let w = self.history.window(extra);
        let result = self
            .runtime
            .decide_in_cached(&inputs(&w), &self.memory, &mut self.steps);
        let (probs, d) = match result {
            Ok(r) => r,
            Err(e) => {
                out.errors.push(e);
                return;
            }
        };
        let mut top: Vec<(u32, f32)> = probs
            .iter()
            .enumerate()
            .map(|(c, &p)| (c as u32, p))
            .collect();
        // The k best, then in order: a full sort of every class (800 in
        // the thesis's space) was a tenth of a decision. The order is
        // total (ties by class), so the k are the ones the sort gave.
        let best = |a: &(u32, f32), b: &(u32, f32)| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0));
        if self.cfg.top_k < top.len() {
            top.select_nth_unstable_by(self.cfg.top_k, best);
            top.truncate(self.cfg.top_k);
        }
        top.sort_by(best);
        let chosen = d.chosen.clone().filter(|_| d.class != NO_ACTION);
        let due = chosen.as_ref().map(|c| t + self.lead_time(c));
        out.decisions.push(DecisionLog {
            t,
            trigger,
            history: w.iter().map(|s| act::logged(*s)).collect(),
            top,
            attention: d.attention.clone(),
            class: d.class,
            probability: d.probability,
            text: chosen.as_ref().and_then(|c| c.text.clone()),
            target: chosen.as_ref().map(|c| c.target.clone()),
            due,
            model_generation: self.generation,
        });
        // A newer decision to act replaces the one waiting (ch. 2.4.4.2);
        // a decision to do nothing (a backchannel, a pause) does not drop
        // an answer still owed to the customer.
        match chosen.zip(due) {
            Some((chosen, due)) => {
                self.pending = Some(Pending {
                    due,
                    chosen,
                    trigger,
                    actions: self.history.actions(),
                })
            }
            None if trigger == Trigger::Customer && self.cfg.keep_pending => {}
            None => self.pending = None,
        }
    }
}
