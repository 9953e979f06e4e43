//! The simulator speaks like a real shop (issue 12): utterance lengths,
//! distinct utterances and a vocabulary that keeps growing, in the bands of
//! a real camera shop's data; a recognizer whose errors keep meaning the
//! way real ones do (table 2.6, ch. 2.6); and a coder that understands
//! every utterance the simulated people can say.

use std::path::Path;

use hri_shared::config::StoreLayout;
use hri_shared::record::{self, Actor, Meaning, RecordStats, Session};
use hri_sim::human_sessions;
use hri_sim::phrases::{lexicon, words};
use hri_sim::same_meaning;
use hri_sim::{Interpreter, SimParams};

fn store(name: &str) -> StoreLayout {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/stores")
        .join(name);
    StoreLayout::load(&p).expect("store layout")
}

const STORES: [&str; 3] = ["store-a.toml", "store-b.toml", "store-c.toml"];

/// 200 visits of each store, store by store (seed 11, as the other bands).
fn visits(n: u64) -> Vec<(StoreLayout, Vec<Session>)> {
    STORES
        .iter()
        .map(|name| {
            let s = store(name);
            let v = human_sessions(&s, &SimParams::default(), n, 11);
            (s, v)
        })
        .collect()
}

fn truth(a: &record::Action) -> Option<Meaning> {
    let t = a.truth.as_ref()?;
    Some(Meaning {
        intent: t.intent.clone()?,
        topic: t.topic.clone(),
        product: t.product.clone(),
    })
}

/// Every band of the issue on 200 visits per store: words per utterance,
/// distinct share, vocabulary and its growth, and the recognizer's three
/// figures; then the same seed gives the same bytes.
#[test]
fn speech_falls_in_the_bands_of_a_real_shop() {
    let all = visits(200);
    let mut st = RecordStats::default();
    for (s, sessions) in &all {
        let coder = Interpreter::new(&s.catalog);
        for sess in sessions {
            st.add(sess);
            for a in &sess.actions {
                let (Some(sp), Some(m)) = (&a.speech, truth(a)) else {
                    continue;
                };
                let said = if a.actor == Actor::Customer {
                    coder.interpret_customer(&sp.text)
                } else {
                    coder.interpret(&sp.text)
                };
                st.add_understood(a.actor, said.is_some_and(|x| same_meaning(&x, &m)));
            }
        }
    }
    eprint!("{}", st.table());
    let clerk = st.words_per_utterance(Actor::Shopkeeper);
    let cust = st.words_per_utterance(Actor::Customer);
    assert!((15.0..=24.0).contains(&clerk), "clerk words {clerk}");
    assert!((8.0..=14.0).contains(&cust), "customer words {cust}");
    let d = st.distinct_share(Actor::Shopkeeper);
    assert!(d >= 0.8, "distinct clerk share {d}");
    let v2500 = st.vocabulary(Actor::Shopkeeper, Some(2_500)).unwrap_or(0);
    assert!(
        v2500 >= 1_000,
        "clerk vocabulary in 2,500 utterances {v2500}"
    );
    let all_asr = st.asr.values().fold((0, 0, 0, 0), |a, c| {
        (
            a.0 + c.words,
            a.1 + c.errors,
            a.2 + c.utterances,
            a.3 + c.wrong_utterances,
        )
    });
    let word_acc = 1.0 - all_asr.1 as f64 / all_asr.0 as f64;
    let utt_acc = 1.0 - all_asr.3 as f64 / all_asr.2 as f64;
    // ASR correctness as the thesis measured it: on customer speech.
    let sentence = st.asr[&Actor::Customer]
        .sentence_correctness()
        .unwrap_or(0.0);
    assert!(
        (0.75..=0.80).contains(&word_acc),
        "word accuracy {word_acc}"
    );
    assert!(
        (0.30..=0.40).contains(&utt_acc),
        "utterance accuracy {utt_acc}"
    );
    assert!(
        (0.72..=0.82).contains(&sentence),
        "sentence-level ASR correctness {sentence}"
    );
    // Same seed, same bytes.
    let again = human_sessions(&all[0].0, &SimParams::default(), 20, 11);
    let bytes = |v: &[Session]| v.iter().map(record::write_session).collect::<String>();
    assert_eq!(bytes(&again), bytes(&all[0].1[..20]));
}

/// The vocabulary keeps growing as the data grow, as real speech does:
/// more word types at 10,000 clerk utterances than at 2,500.
#[test]
fn the_clerks_vocabulary_keeps_growing() {
    let mut st = RecordStats::default();
    let mut seed = 100;
    while st.texts.get(&Actor::Shopkeeper).map_or(0, Vec::len) < 10_000 {
        for name in STORES {
            for sess in human_sessions(&store(name), &SimParams::default(), 100, seed) {
                st.add(&sess);
            }
        }
        seed += 1;
    }
    let a = st.vocabulary(Actor::Shopkeeper, Some(2_500)).unwrap_or(0);
    let b = st.vocabulary(Actor::Shopkeeper, Some(10_000)).unwrap_or(0);
    eprintln!("clerk vocabulary: {a} word types at 2,500 utterances, {b} at 10,000");
    assert!(a >= 1_000, "{a} at 2,500");
    assert!(b > a + a / 10, "{b} at 10,000 vs {a} at 2,500");
}

/// The judge understands every utterance the simulated clerks and
/// customers say: 2,000 of each, sampled over stores and visits, map to
/// their true meanings.
#[test]
fn the_coder_understands_every_clean_utterance() {
    let all = visits(60);
    for actor in [Actor::Shopkeeper, Actor::Customer] {
        let mut pool: Vec<(String, Meaning, &Interpreter)> = Vec::new();
        let coders: Vec<Interpreter> = all
            .iter()
            .map(|(s, _)| Interpreter::new(&s.catalog))
            .collect();
        for ((_, sessions), coder) in all.iter().zip(&coders) {
            for a in sessions.iter().flat_map(|s| &s.actions) {
                let (Some(m), Some(clean)) = (
                    truth(a),
                    a.truth.as_ref().and_then(|t| t.clean_text.clone()),
                ) else {
                    continue;
                };
                if a.actor == actor {
                    pool.push((clean, m, coder));
                }
            }
        }
        assert!(pool.len() >= 2_000, "{} utterances", pool.len());
        let step = pool.len() as f64 / 2_000.0;
        let mut wrong = Vec::new();
        for i in 0..2_000 {
            let (text, m, coder) = &pool[(i as f64 * step) as usize];
            let said = if actor == Actor::Customer {
                coder.interpret_customer(text)
            } else {
                coder.interpret(text)
            };
            if !said.as_ref().is_some_and(|x| same_meaning(x, m)) {
                wrong.push(format!("{text:?}: meant {m:?}, read {said:?}"));
            }
        }
        assert!(
            wrong.is_empty(),
            "{} of 2,000 {} utterances misread:\n{}",
            wrong.len(),
            actor.as_str(),
            wrong[..wrong.len().min(15)].join("\n")
        );
    }
}

/// The open word classes carry colour, not meaning: none of their words
/// names a feature or a product to the coder.
#[test]
fn open_word_classes_name_no_feature_or_product() {
    let s = store("store-a.toml");
    let coder = Interpreter::new(&s.catalog);
    for pool in [
        lexicon::PLACES,
        lexicon::OCCASIONS,
        lexicon::SUBJECTS,
        lexicon::ACTIVITIES,
        lexicon::PEOPLE,
        lexicon::PRAISE,
        lexicon::ADVERBS,
        lexicon::TIMES,
        lexicon::BUYERS,
        lexicon::CLERK_OPENERS,
        lexicon::HEDGES,
        lexicon::FALSE_STARTS,
        lexicon::CUSTOMER_FILLERS,
    ] {
        for w in pool {
            let t = words(w);
            assert_eq!(coder.first_feature(&t), None, "{w:?} names a feature");
            assert_eq!(coder.first_product(&t), None, "{w:?} names a product");
        }
    }
}
