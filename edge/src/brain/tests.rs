//! The brain on scripted perceptions, with a tiny model fitted on
//! simulated sessions (shared by the tests of this binary).

use std::sync::OnceLock;

use hri_policies::motion::Pose;
use hri_policies::predict::{FitConfig, PredictorKind, Runtime, fit};
use hri_policies::text::Dim;
use hri_shared::config::StoreLayout;
use hri_shared::record::{Actor, Session};
use hri_sim::SimParams;

use super::*;

pub(crate) fn store() -> StoreLayout {
    let p = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/stores/store-a.toml"
    );
    StoreLayout::load(p.as_ref()).expect("store-a loads")
}

pub(crate) fn sessions(n: u64, seed: u64) -> Vec<Session> {
    let store = store();
    hri_sim::human_sessions(&store, &SimParams::default(), n, seed)
}

/// Small and fast: tiny LSA, few epochs.
pub(crate) fn config(kind: PredictorKind, yields: bool) -> FitConfig {
    let mut c = FitConfig::new(kind);
    c.yields = yields;
    c.customer_text.dim = Dim::Fixed(24);
    c.clerk_text.dim = Dim::Fixed(24);
    c.keywords.lsa.dim = Dim::Fixed(16);
    c.net.hidden = vec![32];
    c.net.head_hidden = vec![32];
    c.train.max_epochs = 8;
    c.train.batch = 64;
    c
}

/// Bundles fitted once: (NB-3 with yields, NB-1 without). Naive Bayes
/// learns from 30 sessions in no time; a network that small barely moves.
pub(crate) fn bundles() -> &'static (Vec<u8>, Vec<u8>) {
    static B: OnceLock<(Vec<u8>, Vec<u8>)> = OnceLock::new();
    B.get_or_init(|| {
        let train = sessions(30, 11);
        let am = fit(&train, &config(PredictorKind::Nb3, true), &mut |_| {})
            .expect("nb-3 fits")
            .1;
        let nb = fit(&train, &config(PredictorKind::Nb1, false), &mut |_| {})
            .expect("nb-1 fits")
            .1;
        (am, nb)
    })
}

pub(crate) fn runtime(bytes: &[u8]) -> Runtime {
    Runtime::load(bytes).expect("bundle loads").1
}

/// A scripted shop: the customer stands at the canon display, the robot
/// beside them; the robot's speech lasts as long as the simulator's.
struct Script {
    brain: Brain,
    t: f64,
    speaking_until: f64,
    said: Vec<(f64, String)>,
    decisions: Vec<DecisionLog>,
}

const DT: f64 = 0.05;

impl Script {
    fn new(bytes: &[u8], yields: bool) -> Self {
        let cfg = BrainConfig {
            yields,
            ..BrainConfig::default()
        };
        Self::with(runtime(bytes), cfg)
    }

    fn with(rt: Runtime, cfg: BrainConfig) -> Self {
        let mut s = Script {
            brain: Brain::new(rt, World::from_store(&store()), cfg, None),
            t: 100.0,
            speaking_until: 0.0,
            said: Vec::new(),
            decisions: Vec::new(),
        };
        s.run(1.0);
        s
    }

    fn tick(&mut self, heard: &[Utterance]) -> Output {
        self.t += DT;
        let out = self.brain.tick(&Observation {
            others: &[],
            t: self.t,
            heard,
            customer: Some(Pose {
                x: 7.1,
                y: 3.0,
                theta: 0.0,
            }),
            me: Pose {
                x: 7.1,
                y: 3.7,
                theta: -1.57,
            },
            moving: false,
            speaking: self.t < self.speaking_until,
            customer_speaking: false,
        });
        for c in &out.commands {
            if let Command::Say { text } = c {
                self.said.push((self.t, text.clone()));
                self.speaking_until = self.t + text.split_whitespace().count() as f64 / 3.4;
            }
        }
        self.decisions.extend(out.decisions.iter().cloned());
        out
    }

    fn hear(&mut self, text: &str) -> Output {
        let u = [Utterance {
            text: text.to_owned(),
            t_end: self.t + DT,
        }];
        self.tick(&u)
    }

    fn run(&mut self, secs: f64) {
        let end = self.t + secs;
        while self.t < end {
            self.tick(&[]);
        }
    }
}

/// Customer utterances of the training data the model answers with an
/// action, with the decision it makes on each (fresh brain, same scene).
fn answered(bytes: &[u8], n: usize) -> Vec<(String, DecisionLog)> {
    let mut texts: Vec<String> = sessions(30, 11)
        .iter()
        .flat_map(|s| s.actions.iter())
        .filter(|a| a.actor == Actor::Customer)
        .filter_map(|a| a.speech.as_ref().map(|s| s.text.clone()))
        .collect();
    texts.sort();
    texts.dedup();
    let mut out = Vec::new();
    for text in texts {
        let mut s = Script::new(bytes, true);
        let o = s.hear(&text);
        if let Some(d) = o.decisions.first().filter(|d| d.due.is_some()) {
            out.push((text, d.clone()));
        }
        if out.len() == n {
            break;
        }
    }
    out
}

#[test]
fn a_question_gets_the_answer_after_the_learned_delay() {
    let (am, _) = bundles();
    let found = answered(am, 1);
    let (q, d) = found.first().expect("the model answers some question");
    let due = d.due.expect("due");
    let rt = runtime(am);
    // The learned delay, capped at the yield threshold.
    let class_delay = rt
        .model()
        .delays
        .delay(d.class)
        .min(rt.model().yield_threshold);
    let text = d.text.clone().unwrap_or_default();
    let expect = (class_delay - text.split_whitespace().count() as f64 / 3.4).max(0.0);
    assert!((due - d.t - expect).abs() < 1e-9, "{due} {} {expect}", d.t);
    let mut s = Script::new(am, true);
    let t0 = s.t + DT;
    s.hear(q);
    s.run(due - d.t + 1.0);
    let (at, said) = s.said.first().expect("the robot answered");
    if !text.is_empty() {
        assert_eq!(said, &text);
    }
    assert!(
        *at >= t0 + expect - 1e-9,
        "answered too early: {at} < {}",
        t0 + expect
    );
    assert!(*at < t0 + expect + 2.0 * DT, "answered late: {at}");
    assert_eq!(s.brain.history().actions(), 2);
}

#[test]
fn a_second_question_during_the_delay_replaces_the_first() {
    let (am, _) = bundles();
    let found = answered(am, 40);
    // Two questions whose decisions differ (in what or when), the first
    // leaving time to ask the second while it waits.
    let pair = found.iter().find_map(|(q1, d1)| {
        found.iter().find_map(|(q2, d2)| {
            let (e1, e2) = (d1.due? - d1.t, d2.due? - d2.t);
            let differ = d1.text != d2.text || (e2 - e1).abs() > 0.5;
            (differ && e1 > 0.4 && e2 > 0.4).then(|| (q1.clone(), q2.clone(), e1))
        })
    });
    let (q1, q2, e1) = pair.unwrap_or_else(|| {
        let seen: Vec<_> = found.iter().map(|(q, d)| (q, &d.text, d.due)).collect();
        panic!("no two distinct decisions in {seen:?}")
    });
    let mut s = Script::new(am, true);
    s.hear(&q1);
    let first = s.brain.pending().cloned().expect("first decision pending");
    s.run(e1 / 2.0);
    assert!(s.said.is_empty());
    s.hear(&q2);
    let log = s.decisions.last().cloned().expect("second decision logged");
    let second = s.brain.pending().cloned();
    if second.is_none() && log.due.is_some_and(|due| due <= s.t) {
        // The second decision was due at once (its learned delay is shorter
        // than its speaking time) and ran in the same tick: what was said
        // is the second decision, never the replaced first one.
        assert_eq!(s.said.len(), 1, "{:?}", s.said);
        if let Some(t) = &log.text {
            assert_eq!(&s.said[0].1, t);
        }
        s.run(first.due - s.t + 0.5);
        assert_eq!(s.said.len(), 1, "the replaced decision ran: {:?}", s.said);
        return;
    }
    if log.due.is_none() {
        // The second decision was to do nothing: the answer owed stays.
        assert_eq!(second.as_ref(), Some(&first));
        return;
    }
    assert_eq!(second.as_ref().map(|p| p.due), log.due);
    assert_eq!(log.history[2].text.as_deref(), Some(q2.as_str()));
    assert_eq!(log.history[0].text.as_deref(), Some(q1.as_str()));
    let Some(p) = second else {
        panic!("a decision to act is pending until it runs: {log:?}");
    };
    assert_ne!((p.due, &p.chosen.text), (first.due, &first.chosen.text));
    s.run(first.due.max(p.due) - s.t + 0.5);
    assert_eq!(s.said.len(), 1, "{:?}", s.said);
    let (at, text) = &s.said[0];
    assert!(
        (at - p.due).abs() < 2.0 * DT,
        "acted at {at}, second due {}",
        p.due
    );
    if let Some(t) = &p.chosen.text {
        assert_eq!(text, t);
    }
}

/// Acts on a question, then stays silent for twice the yield threshold.
fn silence_after_action(bytes: &[u8], yields: bool) -> Vec<DecisionLog> {
    let (am, _) = bundles();
    let (q, d) = answered(am, 1).pop().expect("an answered question");
    let mut s = Script::new(bytes, yields);
    s.hear(&q);
    s.run(d.due.unwrap_or(d.t) - d.t + 1.0);
    let thr = s.brain.runtime().model().yield_threshold;
    s.run(3.0 + 2.0 * thr);
    s.decisions
}

#[test]
fn silence_after_the_robots_action_is_a_yield_only_with_yields_on() {
    let (am, nb) = bundles();
    let on = silence_after_action(am, true);
    let yields: Vec<_> = on.iter().filter(|d| d.trigger == Trigger::Yield).collect();
    assert!(!yields.is_empty(), "{on:?}");
    let y = yields[0];
    assert_eq!(y.history.last().map(|h| h.kind), Some("yield"));
    assert_eq!(y.history[1].side, Some("clerk"));
    let off = silence_after_action(am, false);
    assert!(off.iter().all(|d| d.trigger == Trigger::Customer));
    // A model trained without yields never decides on one.
    if runtime(nb).model().yields {
        panic!("nb-1 was fitted without yields");
    }
    let nb_on = silence_after_action(nb, true);
    assert!(nb_on.iter().all(|d| d.trigger == Trigger::Customer));
}

#[test]
fn a_model_swap_between_decisions_keeps_the_pending_one() {
    let (am, nb) = bundles();
    // A decision due at once runs in the tick it is made and is never
    // pending, so take one with a learned delay.
    let (q, d) = answered(am, 40)
        .into_iter()
        .find(|(_, d)| d.due.is_some_and(|due| due > d.t))
        .expect("a question answered after a delay");
    let mut s = Script::new(am, true);
    s.hear(&q);
    let before = s.brain.pending().cloned().expect("pending");
    s.brain.swap_model(runtime(nb));
    assert_eq!(s.brain.generation(), 1);
    assert_eq!(s.brain.pending(), Some(&before));
    assert!(!s.brain.yields_on(), "the swapped-in model has no yields");
    s.run(before.due - s.t + 0.5);
    assert_eq!(s.said.len(), 1, "{:?}", s.said);
    if let Some(text) = &d.text {
        assert_eq!(&s.said[0].1, text);
    }
    // The next decision is the new model's.
    s.hear(&q);
    assert_eq!(s.decisions.last().map(|d| d.model_generation), Some(1));
    assert!(s.brain.rollback());
    assert!(s.brain.yields_on());
    assert!(!s.brain.rollback(), "only one model is kept for rollback");
}

#[test]
fn the_delay_is_capped_near_the_yield_threshold() {
    let (am, _) = bundles();
    let rt = runtime(am);
    let cap = rt.model().yield_threshold;
    for (_, d) in answered(am, 20) {
        let due = d.due.expect("due");
        assert!(due - d.t <= cap + 1e-9, "waits {} > {cap}", due - d.t);
    }
}

#[test]
fn a_pending_answer_survives_a_backchannel() {
    let (am, _) = bundles();
    // The delay scripted: every answer waits 5 s, uncapped, time enough
    // for the customer to say something before it is due.
    let model = {
        let mut m = runtime(am).model().clone();
        m.delays.per_class.clear();
        m.delays.fallback = 5.0;
        m
    };
    // And what the robot makes of the backchannel: a model whose every
    // neighbour waited (the tiny model answers everything).
    let silent = || {
        let mut m = model.clone();
        let w = m.steps() * m.encoder.dim();
        m.core = hri_policies::predict::Core::Knn {
            tree: hri_policies::knn::KdTree::build(&vec![0.0; w], w),
            responses: vec![hri_policies::predict::KnnResponse {
                text: None,
                source: None,
                target: None,
                delay: 0.0,
            }],
        };
        m.answer = None;
        Runtime::from_model(m).expect("runtime")
    };
    let keep = BrainConfig {
        cap_delay: false,
        ..BrainConfig::default()
    };
    // A question answered with a short utterance (a long one is said at
    // once: the delay runs to the end of the answer).
    let (q, _) = answered(am, 20)
        .into_iter()
        .find(|(_, d)| {
            d.text
                .as_ref()
                .is_none_or(|t| t.split_whitespace().count() < 10)
        })
        .expect("a question answered briefly");
    let serve = |cfg: BrainConfig| {
        let mut s = Script::with(Runtime::from_model(model.clone()).expect("runtime"), cfg);
        s.hear(&q);
        let first = s.brain.pending().cloned().expect("an answer pending");
        assert!(first.due - s.t > 1.0, "due in {}", first.due - s.t);
        s.run(0.5);
        s.brain.swap_model(silent());
        s.hear("uh huh");
        let log = s.decisions.last().cloned().expect("logged");
        assert_eq!(log.class, NO_ACTION, "{log:?}");
        (s, first)
    };
    let (mut s, first) = serve(keep);
    assert_eq!(s.brain.pending(), Some(&first));
    s.run(first.due - s.t + 0.5);
    assert_eq!(s.said.len(), 1, "{:?}", s.said);
    assert!((s.said[0].0 - first.due).abs() < 2.0 * DT);
    if let Some(t) = &first.chosen.text {
        assert_eq!(&s.said[0].1, t);
    }
    // The ablation: the same backchannel drops the answer owed.
    let (mut s, first) = serve(BrainConfig {
        keep_pending: false,
        ..keep
    });
    assert!(s.brain.pending().is_none());
    s.run(first.due - s.t + 0.5);
    assert!(s.said.is_empty(), "{:?}", s.said);
}
