//! The session runner: one customer's visit, served by any [`Clerk`], on a
//! simulated clock faster than real time. It walks the bodies, turns
//! speech into recognized text, feeds each side what it perceives, writes
//! the record from the true states and lets the judge score the clerk.
//!
//! The run's state and its tick are here; what each side does in a tick is
//! beside it: `customer_turn.rs` (the customer's utterance ending, its next
//! move) and `clerk_turn.rs` (the clerk's utterance ending, its decision).

mod clerk_turn;
mod customer_turn;

use hri_shared::config::StoreLayout;
use hri_shared::record::{Action, Actor, Meaning, Session, SessionHeader, Source};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::clerk::{Clerk, Goal, Heard};
use crate::customer::Customer;
use crate::interpret::Interpreter;
use crate::mcap_out::{Frame, SensorLog};
use crate::measures::{Judge, Measures};
use crate::params::SimParams;
use crate::walk::{Pose, Walker, normal};
use crate::world::{DOOR, Role, SERVICE_COUNTER, is_display, stand_point};

/// The simulated clock of session `index` starts here (any epoch will do;
/// a fixed one keeps output identical across runs).
pub const EPOCH: f64 = 1_750_000_000.0;

/// One finished visit.
#[derive(Debug, Clone)]
pub struct SessionOutput {
    /// The visit's record, with truth on every action.
    pub session: Session,
    /// The sensor log, `None` unless the visit asked for one.
    pub log: Option<SensorLog>,
    /// The judge's counts (verdicts on the clerk's actions).
    pub measures: Measures,
}

struct Utterance<G> {
    clean: String,
    text: String,
    meaning: Option<Meaning>,
    extra: Vec<String>,
    t_start: f64,
    t_end: f64,
    then_go: Option<G>,
}

/// The random stream of session `index` under `seed`.
pub fn session_rng(seed: u64, index: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index.wrapping_mul(4).wrapping_add(stream));
    rng
}

fn speed(p: &SimParams, rng: &mut ChaCha8Rng) -> f64 {
    (p.walk_speed + p.walk_speed_sd * normal(rng)).clamp(p.walk_speed_range.0, p.walk_speed_range.1)
}

/// Everything a visit runs on except its clerk: the shop, the rates, the
/// coder of robot speech, and which visit of which seed it is.
#[derive(Clone, Copy)]
pub struct Visit<'a> {
    /// The shop: layout and catalog.
    pub store: &'a StoreLayout,
    /// Rates of noise, walking and talk.
    pub params: &'a SimParams,
    /// The coder that reads a robot's speech (a human clerk's meaning is known).
    pub interpreter: &'a Interpreter,
    /// The run's seed; with `index` it selects the visit's random streams.
    pub seed: u64,
    /// Which visit of the run: its session id and its start time derive from it.
    pub index: u64,
    /// Also keep the sensor log.
    pub logs: bool,
}

impl<'a> Visit<'a> {
    /// Visit `index` of `seed`, without a sensor log.
    pub fn new(
        store: &'a StoreLayout,
        params: &'a SimParams,
        interpreter: &'a Interpreter,
        seed: u64,
        index: u64,
    ) -> Self {
        Self {
            store,
            params,
            interpreter,
            seed,
            index,
            logs: false,
        }
    }
}

/// Runs `visit` with `clerk`.
pub fn run_session(visit: &Visit<'_>, clerk: &mut dyn Clerk) -> SessionOutput {
    let mut run = SessionRun::new(visit, clerk);
    while run.step(clerk) {}
    run.finish(clerk)
}

/// One visit in progress, advanced one simulated tick at a time by
/// [`SessionRun::step`]: the bodies walk, utterances that end become
/// actions, then the customer and the clerk each perceive and act.
pub struct SessionRun<'a> {
    visit: Visit<'a>,
    rng: ChaCha8Rng,
    t0: f64,
    t: f64,
    actor: Actor,
    /// A simulated human demonstrator (else a robot).
    human: bool,
    /// The clerk may be handed the true meanings of what it hears.
    clerk_hears_truth: bool,
    /// The clerk may be handed the true scene.
    clerk_sees_truth: bool,
    customer: Customer,
    customer_body: Walker,
    clerk_body: Walker,
    clerk_speed: f64,
    judge: Judge,
    actions: Vec<Action>,
    log: Option<SensorLog>,
    customer_utterance: Option<Utterance<String>>,
    clerk_utterance: Option<Utterance<Goal>>,
    /// Customer utterances that ended this tick, for the clerk.
    heard: Vec<Heard>,
    /// The clerk action that ended this tick and whether it was acceptable, for the customer.
    clerk_act: Option<(Option<Meaning>, bool)>,
    customer_moved: Option<Meaning>,
    customer_present: bool,
    last_place: Option<String>,
    exit_t: Option<f64>,
}

impl<'a> SessionRun<'a> {
    /// The customer at the door, the clerk at the service counter.
    pub fn new(visit: &Visit<'a>, clerk: &mut dyn Clerk) -> Self {
        let (store, params) = (visit.store, visit.params);
        let mut rng = session_rng(visit.seed, visit.index, 0);
        let t0 = EPOCH + visit.index as f64 * 1000.0;
        let actor = clerk.actor();
        let human = actor == Actor::Shopkeeper;
        let clerk_hears_truth = clerk.hears_truth();
        let clerk_sees_truth = clerk.sees_truth();
        clerk.reset();
        let customer = Customer::sample(store, params, &mut rng);
        let (door, door_f) = stand_point(store, DOOR, Role::Customer, &mut rng);
        let customer_body = Walker::new(
            DOOR,
            Pose {
                x: door.0,
                y: door.1,
                theta: door_f.unwrap_or(1.57),
            },
        );
        let (ctr, ctr_f) = stand_point(store, SERVICE_COUNTER, Role::Clerk, &mut rng);
        let clerk_body = Walker::new(
            SERVICE_COUNTER,
            Pose {
                x: ctr.0,
                y: ctr.1,
                theta: ctr_f.unwrap_or(0.0),
            },
        );
        let clerk_speed = if human {
            speed(params, &mut rng)
        } else {
            params.robot_speed
        };
        Self {
            visit: *visit,
            rng,
            t0,
            t: t0,
            actor,
            human,
            clerk_hears_truth,
            clerk_sees_truth,
            customer,
            customer_body,
            clerk_body,
            clerk_speed,
            judge: Judge::new(params.yield_after),
            actions: Vec::new(),
            log: visit.logs.then(SensorLog::default),
            customer_utterance: None,
            clerk_utterance: None,
            heard: Vec::new(),
            clerk_act: None,
            customer_moved: None,
            customer_present: true,
            last_place: None,
            exit_t: None,
        }
    }

    /// Advances one tick; `false` once the visit is over.
    pub fn step(&mut self, clerk: &mut dyn Clerk) -> bool {
        let params = self.visit.params;
        if self.t >= self.t0 + params.max_session {
            return false;
        }
        self.t += params.dt.max(0.01);
        let arrived = self.move_bodies();
        self.end_customer_utterance();
        self.end_clerk_utterance();
        if self.customer_present {
            self.customer_turn(arrived);
        }
        self.clerk_turn(clerk);
        if let Some(l) = &mut self.log {
            l.frames.push(Frame {
                t: self.t,
                customer: self.customer_present.then_some(self.customer_body.pose),
                clerk: self.clerk_body.pose,
            });
        }
        let settled = !self.clerk_body.is_moving()
            && self.clerk_body.last == SERVICE_COUNTER
            && self.clerk_utterance.is_none();
        !self
            .exit_t
            .is_some_and(|e| settled && self.t > e + 1.0 || self.t > e + 15.0)
    }

    /// Walks both bodies one tick; whether the customer arrived somewhere.
    fn move_bodies(&mut self) -> bool {
        let (store, t, dt) = (self.visit.store, self.t, self.visit.params.dt.max(0.01));
        let arrived = self.customer_present && self.customer_body.step(t, dt, &mut self.rng);
        self.clerk_body.step(t, dt, &mut self.rng);
        if arrived && self.customer_body.last == DOOR && self.customer.is_leaving() {
            self.customer_present = false;
            self.exit_t = Some(t);
        }
        let body = &self.customer_body;
        let place = body.goal().unwrap_or(&body.last).to_owned();
        if self.last_place.as_ref() != Some(&place) {
            self.judge
                .ctx
                .customer_place(Some(&place), is_display(store, &place));
            self.last_place = Some(place);
        }
        self.judge.tick(t, store, self.customer_utterance.is_some());
        arrived
    }

    /// Closes the visit: open actions judged, the record and log written.
    pub fn finish(mut self, clerk: &dyn Clerk) -> SessionOutput {
        let (store, seed, index) = (self.visit.store, self.visit.seed, self.visit.index);
        self.judge.finish(&mut self.actions);
        let human = self.human;
        // Verdicts belong to closed-loop (robot) records; human-human data carries none.
        if human {
            for a in &mut self.actions {
                if let Some(tr) = &mut a.truth {
                    tr.verdict = None;
                }
            }
        }
        let ended = self
            .actions
            .last()
            .map(|a| a.t)
            .unwrap_or(self.t)
            .max(self.t);
        let session = Session {
            header: SessionHeader {
                record: Default::default(),
                session: format!("{}/sim-{seed}/{index:05}", store.store),
                store: store.store.clone(),
                robot: (!human).then(|| clerk.id()),
                source: if human {
                    Source::HumanHuman
                } else {
                    Source::HumanRobot
                },
                demonstrator: human.then(|| clerk.id()),
                started: self.t0,
                ended,
                landmarks: store.landmark_ids(),
            },
            actions: self.actions,
        };
        if let Some(l) = &mut self.log {
            l.session = session.header.session.clone();
            l.store = store.store.clone();
            l.begin = self.t0;
            l.end = ended;
            l.clerk_role = self.actor.as_str();
            l.seed = seed;
            l.index = index;
        }
        SessionOutput {
            measures: self.judge.measures,
            session,
            log: self.log,
        }
    }
}
