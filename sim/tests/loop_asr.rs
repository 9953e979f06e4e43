//! The recognizer's rates, the interpreter's accuracy on the clerks' own
//! noisy utterances, a robot served through text only, and sensor logs.

use std::path::Path;

use hri_shared::config::StoreLayout;
use hri_shared::record::{self, Actor};
use hri_sim::meaning::matches;
use hri_sim::phrases::words;
use hri_sim::write_mcap;
use hri_sim::{AsrAccuracy, nonsense_chance, recognize};
use hri_sim::{
    AsrParams, Clerk, Decision, Heard, Interpreter, Measures, Perception, SimParams, Visit,
    run_session,
};
use hri_sim::{human_clerk, human_session};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn store() -> StoreLayout {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/stores/store-a.toml");
    StoreLayout::load(&p).expect("store layout")
}

/// Clean clerk utterances and their true meanings from simulated sessions.
fn utterances(
    s: &StoreLayout,
    clerk_only: bool,
) -> Vec<(String, hri_shared::record::Meaning, Option<String>)> {
    let params = SimParams::default();
    let interp = Interpreter::new(&s.catalog);
    let mut v = Vec::new();
    for i in 0..60 {
        let o = human_session(s, &params, &interp, 21, i, false);
        for a in &o.session.actions {
            if a.speech.is_none() || (clerk_only && a.actor != Actor::Shopkeeper) {
                continue;
            }
            let Some(t) = &a.truth else { continue };
            let (Some(intent), Some(clean)) = (&t.intent, &t.clean_text) else {
                continue;
            };
            let m = hri_shared::record::Meaning {
                intent: intent.clone(),
                topic: t.topic.clone(),
                product: t.product.clone(),
            };
            let at = a.shopkeeper.at.clone().or(a.customer.at.clone());
            v.push((clean.clone(), m, at));
        }
    }
    v
}

#[test]
fn asr_rates_are_near_the_thesis() {
    let s = store();
    let mut acc = AsrAccuracy::default();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let utts = utterances(&s, false);
    let (mut lost, mut expected, mut variance) = (0usize, 0.0, 0.0);
    for (clean, _, _) in &utts {
        let heard = recognize(clean, &AsrParams::default(), &mut rng);
        acc.add(clean, &heard);
        // Lost whole: not one word of what was said came back.
        let said = words(clean);
        lost += usize::from(!words(&heard).iter().any(|w| said.contains(w)));
        let p = nonsense_chance(&AsrParams::default(), said.len());
        expected += p;
        variance += p * (1.0 - p);
    }
    // Some utterances are lost whole, short ones more often; the rest of
    // the lost meaning goes through word errors (sentence-level
    // correctness is in `tests/speech.rs`). Counted from the outputs; the
    // band is the one set with issue 12 (5-12 %).
    let n = utts.len() as f64;
    let nonsense = lost as f64 / n;
    eprintln!(
        "lost whole: {lost} of {} utterances ({nonsense:.3}); the parameters expect {:.1}",
        utts.len(),
        expected
    );
    assert!(
        (0.05..=0.12).contains(&nonsense),
        "{lost} of {} recognized utterances lost whole ({nonsense:.3}); the band set with issue 12 is 5-12 %",
        utts.len()
    );
    // And the recognizer does what its parameters say (within 4 sigma).
    assert!(
        (lost as f64 - expected).abs() <= 4.0 * variance.sqrt(),
        "{lost} lost whole, {expected:.1} +- {:.1} expected",
        variance.sqrt()
    );
    let p = AsrParams::default();
    assert!(nonsense_chance(&p, 2) > nonsense_chance(&p, 12));
    let (w, u) = (acc.word_accuracy(), acc.utterance_accuracy());
    eprintln!(
        "word accuracy {w:.3}, utterance accuracy {u:.3} over {} utterances",
        acc.utterances
    );
    assert!((0.75..=0.80).contains(&w), "word accuracy {w}");
    assert!((0.30..=0.40).contains(&u), "utterance accuracy {u}");
    let mut perfect = AsrAccuracy::default();
    perfect.add(
        "how many colors does this camera come in",
        &recognize(
            "how many colors does this camera come in",
            &AsrParams::perfect(),
            &mut rng,
        ),
    );
    assert_eq!(perfect.word_accuracy(), 1.0);
}

#[test]
fn the_interpreter_recovers_clerk_meanings() {
    let s = store();
    let interp = Interpreter::new(&s.catalog);
    let utts = utterances(&s, true);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let (mut clean_ok, mut noisy_ok) = (0, 0);
    for (clean, m, at) in &utts {
        let cur = at.as_deref();
        clean_ok += usize::from(interp.interpret(clean).is_some_and(|x| matches(&x, m, cur)));
        let noisy = recognize(clean, &AsrParams::default(), &mut rng);
        noisy_ok += usize::from(
            interp
                .interpret(&noisy)
                .is_some_and(|x| matches(&x, m, cur)),
        );
    }
    let n = utts.len() as f64;
    let (c, z) = (clean_ok as f64 / n, noisy_ok as f64 / n);
    eprintln!(
        "interpreter accuracy: clean {c:.3}, with ASR noise {z:.3} over {} utterances",
        utts.len()
    );
    assert!(c > 0.9, "clean {c}");
    assert!(z > 0.6, "noisy {z}");
    assert_eq!(interp.interpret("bingo toast"), None);
}

/// A robot that decides as a human clerk would, but through text both
/// ways: the simulator hands it no true meaning, it understands the
/// customer from the recognizer's words with the interpreter, and it
/// speaks text alone, which the simulator interprets to judge it. It is
/// handed the scene (where people stand and walk), which a robot's
/// tracker gives it.
struct TextOnly<'a> {
    clerk: hri_sim::HumanClerk,
    interp: &'a Interpreter,
    /// Customer utterances heard, and how many came with a meaning.
    heard: usize,
    handed_meaning: usize,
}

impl Clerk for TextOnly<'_> {
    fn actor(&self) -> Actor {
        Actor::Robot
    }
    fn id(&self) -> String {
        "robot-text".into()
    }
    fn sees_truth(&self) -> bool {
        true
    }
    fn reset(&mut self) {
        self.clerk.reset();
    }
    fn tick(&mut self, p: &Perception<'_>) -> Decision {
        self.heard += p.heard.len();
        self.handed_meaning += p.heard.iter().filter(|h| h.meaning.is_some()).count();
        let understood: Vec<Heard> = p
            .heard
            .iter()
            .map(|h| Heard {
                meaning: self.interp.interpret_customer(&h.text),
                ..h.clone()
            })
            .collect();
        let mut d = self.clerk.tick(&Perception {
            heard: &understood,
            ..p.clone()
        });
        if let Some(s) = &mut d.say {
            s.meaning = None;
        }
        d
    }
}

#[test]
fn a_text_only_robot_is_judged_through_the_interpreter() {
    let s = store();
    let params = SimParams::default();
    let interp = Interpreter::new(&s.catalog);
    let (mut m, mut human) = (Measures::default(), Measures::default());
    let (mut heard, mut handed) = (0, 0);
    for i in 0..30 {
        let visit = Visit::new(&s, &params, &interp, 9, i);
        let mut robot = TextOnly {
            clerk: human_clerk(&s, &params, 9, i),
            interp: &interp,
            heard: 0,
            handed_meaning: 0,
        };
        let o = run_session(&visit, &mut robot);
        assert!(record::validate(&o.session).is_empty());
        m.add(&o.measures);
        (heard, handed) = (heard + robot.heard, handed + robot.handed_meaning);
        human.add(&run_session(&visit, &mut human_clerk(&s, &params, 9, i)).measures);
    }
    assert!(heard > 100, "{heard} customer utterances heard");
    assert_eq!(
        handed, 0,
        "the simulator handed a text-only robot true meanings"
    );
    // It decides like the human on what the interpreter makes of the
    // recognizer's words, and is judged on what the interpreter makes of
    // its own: both ways' misses are the difference to the human.
    let (r, h) = (m.behaviour_correctness(), human.behaviour_correctness());
    eprintln!(
        "text-only robot: behaviour {r:.3} ({:.3} of the human's {h:.3}), proactivity {:.3}",
        r / h,
        m.proactivity()
    );
    assert!(
        r < h,
        "robot {r:.3}, human {h:.3}: hearing text cost nothing"
    );
    // A regression floor: measured 0.860 of the human (0.842 / 0.979).
    assert!(
        r / h >= 0.83,
        "{:.3} of the human; it was 0.860 when this floor was set: {m:?}",
        r / h
    );
}

#[test]
fn sensor_logs_are_mcap_and_deterministic() {
    let s = store();
    let params = SimParams::default();
    let interp = Interpreter::new(&s.catalog);
    let bytes = |i| {
        let o = human_session(&s, &params, &interp, 4, i, true);
        let mut buf = std::io::Cursor::new(Vec::new());
        write_mcap(o.log.as_ref().expect("log"), &params.tracker, &mut buf).expect("mcap");
        (buf.into_inner(), o.session)
    };
    let (a, sess) = bytes(0);
    let (b, sess2) = bytes(0);
    assert_eq!(a, b);
    assert_eq!(sess, sess2);
    // Logging does not change the record.
    let plain = human_session(&s, &params, &interp, 4, 0, false).session;
    assert_eq!(plain, sess);
    let mut topics = std::collections::BTreeMap::new();
    let mut frames = 0;
    for msg in mcap::MessageStream::new(&a).expect("stream") {
        let msg = msg.expect("message");
        assert_eq!(msg.channel.message_encoding, "json");
        assert_eq!(
            msg.channel.schema.as_ref().map(|s| s.encoding.as_str()),
            Some("jsonschema")
        );
        let v: serde_json::Value = serde_json::from_slice(&msg.data).expect("json body");
        if msg.channel.topic == "/hri/tracks" {
            frames += 1;
            assert!(v["people"].is_array());
        }
        *topics.entry(msg.channel.topic.clone()).or_insert(0) += 1;
    }
    for t in ["/hri/session", "/hri/tracks", "/hri/speech", "/hri/truth"] {
        assert!(topics.get(t).copied().unwrap_or(0) > 0, "{t}: {topics:?}");
    }
    let secs = sess.header.ended - sess.header.started;
    assert!(
        (frames as f64 - 20.0 * secs).abs() < 0.05 * 20.0 * secs + 5.0,
        "{frames} frames in {secs} s"
    );
}
