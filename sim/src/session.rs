//! The session runner: one customer's visit, served by any [`Clerk`], on a
//! simulated clock faster than real time. It walks the bodies, turns
//! speech into recognized text, feeds each side what it perceives, writes
//! the record from the true states and lets the judge score the clerk.

use hri_shared::config::StoreLayout;

use crate::world::{DOOR, SERVICE_COUNTER};
use hri_shared::record::{Actor, Meaning, Session, SessionHeader, Source};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::asr::recognize;
use crate::clerk::{Clerk, Goal, Heard, Perception, Scene};
use crate::customer::{Customer, CustomerObs};
use crate::interpret::Interpreter;
use crate::mcap_out::{Frame, SensorLog, SpeechMsg, TruthMsg};
use crate::meaning::{clerk as k, meaning};
use crate::measures::{Judge, Measures, meaning_preserved};
use crate::params::SimParams;
use crate::phrases::customer_text;
use crate::record_out::{ActionSpec, action};
use crate::walk::{Pose, Walker, normal};
use crate::world::{Role, is_display, nearest_landmark, stand_point};

/// The simulated clock of session `index` starts here (any epoch will do;
/// a fixed one keeps output identical across runs).
pub const EPOCH: f64 = 1_750_000_000.0;

/// One finished visit.
#[derive(Debug, Clone)]
pub struct SessionOutput {
    pub session: Session,
    pub log: Option<SensorLog>,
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

/// Runs visit `index` of `seed` with `clerk`; `logs` also keeps the sensor log.
pub fn run_session(
    store: &StoreLayout,
    params: &SimParams,
    interpreter: &Interpreter,
    clerk: &mut dyn Clerk,
    seed: u64,
    index: u64,
    logs: bool,
) -> SessionOutput {
    let mut rng = session_rng(seed, index, 0);
    let t0 = EPOCH + index as f64 * 1000.0;
    let actor = clerk.actor();
    let human = actor == Actor::Shopkeeper;
    let truth = clerk.hears_truth();
    clerk.reset();
    let mut customer = Customer::sample(store, params, &mut rng);
    let (door, door_f) = stand_point(store, DOOR, Role::Customer, &mut rng);
    let mut cw = Walker::new(
        DOOR,
        Pose {
            x: door.0,
            y: door.1,
            theta: door_f.unwrap_or(1.57),
        },
    );
    let (ctr, ctr_f) = stand_point(store, SERVICE_COUNTER, Role::Clerk, &mut rng);
    let mut kw = Walker::new(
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
    let mut judge = Judge::new(params.yield_after);
    let mut actions = Vec::new();
    let mut log = logs.then(SensorLog::default);
    let mut c_utt: Option<Utterance<String>> = None;
    let mut k_utt: Option<Utterance<Goal>> = None;
    let mut heard: Vec<Heard> = Vec::new();
    let mut clerk_act: Option<(Option<Meaning>, bool)> = None;
    let mut customer_moved: Option<Meaning> = None;
    let mut present = true;
    let mut last_place: Option<String> = None;
    let mut t = t0;
    let mut exit_t = None;
    let rate = params.speech_rate.max(0.5);
    let dt = params.dt.max(0.01);
    while t < t0 + params.max_session {
        t += dt;
        let c_arrived = present && cw.step(t, dt, &mut rng);
        kw.step(t, dt, &mut rng);
        if c_arrived && cw.last == DOOR && customer.is_leaving() {
            present = false;
            exit_t = Some(t);
        }
        let place = cw.goal().unwrap_or(&cw.last).to_owned();
        if last_place.as_ref() != Some(&place) {
            judge
                .ctx
                .customer_place(Some(&place), is_display(store, &place));
            last_place = Some(place);
        }
        judge.tick(t, store, c_utt.is_some());
        // Utterances that end now become actions.
        if let Some(u) = c_utt.take_if(|u| t >= u.t_end) {
            let moved = match &u.then_go {
                Some(to) => {
                    let (pt, f) = stand_point(store, to, Role::Customer, &mut rng);
                    cw.go(to, pt, f, speed(params, &mut rng), &mut rng)
                }
                None => false,
            };
            let m = u
                .meaning
                .clone()
                .unwrap_or_else(|| meaning("unknown", None, None));
            actions.push(action(
                ActionSpec {
                    t,
                    actor: Actor::Customer,
                    text: Some(u.text.clone()),
                    clean: Some(u.clean.clone()),
                    moved,
                    meaning: Some(&m),
                },
                store,
                &cw,
                &kw,
            ));
            let i = actions.len() - 1;
            judge.customer(i, &m, store, &mut actions);
            judge.measures.asr_utterances += 1;
            judge.measures.asr_ok += usize::from(meaning_preserved(&u.clean, &u.text));
            heard.push(Heard {
                text: u.text.clone(),
                t_start: u.t_start,
                t_end: u.t_end,
                meaning: truth.then(|| m.clone()),
            });
            if let Some(l) = &mut log {
                l.speech.push(SpeechMsg {
                    t_start: u.t_start,
                    t_end: u.t_end,
                    role: "customer",
                    text: u.text.clone(),
                });
                l.truth.push(TruthMsg::new(t, "customer", &m, &u.clean));
            }
        }
        if let Some(u) = k_utt.take_if(|u| t >= u.t_end) {
            let moved = match &u.then_go {
                Some(g) => go_clerk(store, &mut kw, g, clerk_speed, &mut rng),
                None => false,
            };
            let ok = clerk_action(
                store,
                &mut judge,
                &mut actions,
                actor,
                t,
                Some((&u.text, &u.clean)),
                moved,
                u.meaning.as_ref(),
                &u.extra,
                &cw,
                &kw,
            );
            clerk_act = Some((u.meaning.clone(), ok));
            if let Some(l) = &mut log {
                l.speech.push(SpeechMsg {
                    t_start: u.t_start,
                    t_end: u.t_end,
                    role: actor.as_str(),
                    text: u.text.clone(),
                });
                if let Some(m) = &u.meaning {
                    l.truth.push(TruthMsg::new(t, actor.as_str(), m, &u.clean));
                }
            }
        }
        // The customer perceives and acts.
        if present {
            let at = (!cw.is_moving()).then_some(cw.last.as_str());
            let act = {
                let ca = clerk_act.as_ref().map(|(m, ok)| (m.as_ref(), *ok));
                let near = cw.pose.dist(&kw.pose) < 2.0 || kw.destination() == cw.destination();
                let obs = CustomerObs {
                    t,
                    clerk_act: ca,
                    clerk_speaking: k_utt.is_some(),
                    speaking: c_utt.is_some(),
                    clerk_near: near,
                    at,
                    arrived: c_arrived,
                };
                customer.tick(&obs, store, params, &mut rng)
            };
            clerk_act = None;
            if let Some(m) = act.say {
                if c_utt.is_none() {
                    let clean = customer_text(&m, &store.catalog, customer.advanced, &mut rng);
                    let text = recognize(&clean, &params.asr, &mut rng);
                    let dur = clean.split_whitespace().count() as f64 / rate;
                    c_utt = Some(Utterance {
                        clean,
                        text,
                        meaning: Some(m),
                        extra: Vec::new(),
                        t_start: t,
                        t_end: t + dur,
                        then_go: act.go,
                    });
                }
            } else if let Some(to) = act.go {
                let (pt, f) = stand_point(store, &to, Role::Customer, &mut rng);
                if cw.go(&to, pt, f, speed(params, &mut rng), &mut rng) {
                    let m = act
                        .walk_meaning
                        .unwrap_or_else(|| meaning("walk", None, Some(&to)));
                    actions.push(action(
                        ActionSpec {
                            t,
                            actor: Actor::Customer,
                            text: None,
                            clean: None,
                            moved: true,
                            meaning: Some(&m),
                        },
                        store,
                        &cw,
                        &kw,
                    ));
                    let i = actions.len() - 1;
                    judge.ctx.customer_place(Some(&to), is_display(store, &to));
                    last_place = Some(to.clone());
                    judge.customer(i, &m, store, &mut actions);
                    customer_moved = Some(m);
                }
            }
        }
        // The clerk perceives and acts.
        let scene = truth.then(|| Scene {
            customer: cw.state(),
            clerk: kw.state(),
            customer_moved: customer_moved.take(),
        });
        customer_moved = None;
        let dec = clerk.tick(&Perception {
            t,
            heard: &heard,
            customer: present.then_some(cw.pose),
            me: kw.pose,
            speaking: k_utt.is_some(),
            customer_speaking: c_utt.is_some(),
            moving: kw.is_moving(),
            scene: scene.as_ref(),
        });
        heard.clear();
        if let Some(say) = dec.say.filter(|s| !s.text.trim().is_empty()) {
            if k_utt.is_none() {
                let meaning = if human {
                    say.meaning.clone()
                } else {
                    interpreter.interpret(&say.text)
                };
                let text = if human {
                    recognize(&say.text, &params.asr, &mut rng)
                } else {
                    say.text.clone()
                };
                let dur = say.text.split_whitespace().count() as f64 / rate;
                k_utt = Some(Utterance {
                    clean: say.text,
                    text,
                    meaning,
                    extra: say.extra,
                    t_start: t,
                    t_end: t + dur,
                    then_go: dec.go,
                });
            }
        } else if let Some(g) = dec.go
            && go_clerk(store, &mut kw, &g, clerk_speed, &mut rng)
        {
            let to = kw.destination().to_owned();
            let m = if is_display(store, &to) {
                meaning(k::FOLLOW, None, Some(&to))
            } else {
                meaning(k::FOLLOW, None, None)
            };
            let ok = clerk_action(
                store,
                &mut judge,
                &mut actions,
                actor,
                t,
                None,
                true,
                Some(&m),
                &[],
                &cw,
                &kw,
            );
            clerk_act = Some((Some(m), ok));
        }
        if let Some(l) = &mut log {
            l.frames.push(Frame {
                t,
                customer: present.then_some(cw.pose),
                clerk: kw.pose,
            });
        }
        let settled = !kw.is_moving() && kw.last == SERVICE_COUNTER && k_utt.is_none();
        if let Some(e) = exit_t
            && (settled && t > e + 1.0 || t > e + 15.0)
        {
            break;
        }
    }
    judge.finish(&mut actions);
    // Verdicts belong to closed-loop (robot) records; human-human data carries none.
    if human {
        for a in &mut actions {
            if let Some(tr) = &mut a.truth {
                tr.verdict = None;
            }
        }
    }
    let ended = actions.last().map(|a| a.t).unwrap_or(t).max(t);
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
            started: t0,
            ended,
            landmarks: store.landmark_ids(),
        },
        actions,
    };
    if let Some(l) = &mut log {
        l.session = session.header.session.clone();
        l.store = store.store.clone();
        l.begin = t0;
        l.end = ended;
        l.clerk_role = actor.as_str();
        l.seed = seed;
        l.index = index;
    }
    SessionOutput {
        measures: judge.measures,
        session,
        log,
    }
}

fn go_clerk(
    store: &StoreLayout,
    kw: &mut Walker,
    g: &Goal,
    speed: f64,
    rng: &mut ChaCha8Rng,
) -> bool {
    let (to, pt, f) = match g {
        Goal::Landmark(l) if store.landmark(l).is_some() => {
            let (pt, f) = stand_point(store, l, Role::Clerk, rng);
            (l.clone(), pt, f)
        }
        Goal::Landmark(_) => return false,
        Goal::Point { x, y } => {
            let p = Pose {
                x: x.clamp(0.0, store.size.width),
                y: y.clamp(0.0, store.size.depth),
                theta: 0.0,
            };
            (nearest_landmark(store, &p).to_owned(), (p.x, p.y), None)
        }
    };
    kw.go(&to, pt, f, speed, rng)
}

#[allow(clippy::too_many_arguments)]
fn clerk_action(
    store: &StoreLayout,
    judge: &mut Judge,
    actions: &mut Vec<hri_shared::record::Action>,
    actor: Actor,
    t: f64,
    speech: Option<(&str, &str)>,
    moved: bool,
    m: Option<&Meaning>,
    extra: &[String],
    cw: &Walker,
    kw: &Walker,
) -> bool {
    let spec = ActionSpec {
        t,
        actor,
        text: speech.map(|s| s.0.to_owned()),
        clean: speech.map(|s| s.1.to_owned()),
        moved,
        meaning: m,
    };
    actions.push(action(spec, store, cw, kw));
    let i = actions.len() - 1;
    let (acc, ok) = judge.clerk(i, m, extra, t, store, actions);
    if let Some(tr) = actions[i].truth.as_mut() {
        tr.acceptable = acc;
    }
    ok
}
