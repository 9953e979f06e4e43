//! A second shop domain (issue 13): a catalog's `[domain]` table makes the
//! simulator speak of bikes without a line of bike code, its coder still
//! understands every clean utterance, its history-dependent clerks act on
//! more than the last step, and a catalog without `[domain]` gives the
//! records it gave before domains existed.

use std::path::Path;

use hri_shared::config::StoreLayout;
use hri_shared::record::{Actor, Meaning, Session};
use hri_sim::phrases::words;
use hri_sim::{Interpreter, SimParams, generate, human_sessions, same_meaning};

fn layout(rel: &str) -> StoreLayout {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../configs")
        .join(rel);
    StoreLayout::load(&p).expect("store layout")
}

const BIKES: [&str; 3] = [
    "domains/bikes/store-1.toml",
    "domains/bikes/store-2.toml",
    "domains/bikes/store-3.toml",
];

fn truth(a: &hri_shared::record::Action) -> Option<Meaning> {
    let t = a.truth.as_ref()?;
    Some(Meaning {
        intent: t.intent.clone()?,
        topic: t.topic.clone(),
        product: t.product.clone(),
    })
}

fn bike_visits(n: u64) -> Vec<(StoreLayout, Vec<Session>)> {
    BIKES
        .iter()
        .map(|rel| {
            let s = layout(rel);
            let v = human_sessions(&s, &SimParams::default(), n, 11);
            (s, v)
        })
        .collect()
}

/// Every clean clerk and customer utterance of the bike shops reads as
/// its true meaning: the domain's words are as unambiguous to the coder
/// as the camera shop's.
#[test]
fn the_coder_understands_the_bike_shops() {
    let all = bike_visits(30);
    let mut n = 0;
    let mut wrong = Vec::new();
    for (s, sessions) in &all {
        let coder = Interpreter::new(&s.catalog);
        for a in sessions.iter().flat_map(|s| &s.actions) {
            let (Some(m), Some(clean)) = (
                truth(a),
                a.truth.as_ref().and_then(|t| t.clean_text.clone()),
            ) else {
                continue;
            };
            n += 1;
            let said = if a.actor == Actor::Customer {
                coder.interpret_customer(&clean)
            } else {
                coder.interpret(&clean)
            };
            if !said.as_ref().is_some_and(|x| same_meaning(x, &m)) {
                wrong.push(format!("{clean:?}: meant {m:?}, read {said:?}"));
            }
        }
    }
    assert!(n >= 1_000, "{n} utterances");
    assert!(
        wrong.is_empty(),
        "{} of {n} utterances misread:\n{}",
        wrong.len(),
        wrong[..wrong.len().min(20)].join("\n")
    );
}

/// The bike catalog's open word classes name no feature and no product.
#[test]
fn the_bike_words_name_nothing() {
    let s = layout(BIKES[0]);
    let coder = Interpreter::new(&s.catalog);
    let d = s.catalog.domain();
    assert!(d.words.len() >= 6, "the domain gives its own pools");
    for (pool, ws) in &d.words {
        for w in ws {
            let t = words(w);
            assert_eq!(
                coder.first_feature(&t),
                None,
                "{pool}: {w:?} names a feature"
            );
            assert_eq!(
                coder.first_product(&t),
                None,
                "{pool}: {w:?} names a product"
            );
        }
    }
}

/// No camera word is left in the bike shops' speech, and the camera
/// shop's talk of cameras is still there.
#[test]
fn the_domain_decides_the_nouns() {
    let bikes = bike_visits(10);
    let camera = human_sessions(
        &layout("stores/store-a.toml"),
        &SimParams::default(),
        10,
        11,
    );
    let said = |v: &[Session], w: &str| {
        v.iter()
            .flat_map(|s| &s.actions)
            .filter_map(|a| a.truth.as_ref()?.clean_text.clone())
            .filter(|t| words(t).iter().any(|x| x == w))
            .count()
    };
    for (_, v) in &bikes {
        for w in ["camera", "cameras", "photograph", "pictures"] {
            assert_eq!(said(v, w), 0, "{w:?} in a bike shop");
        }
        assert!(said(v, "bike") > 0);
    }
    assert!(said(&camera, "camera") > 0);
}

/// History-dependent clerks: after a customer asked the same feature of
/// two bikes, the clerk's move on its own initiative is to compare them;
/// camera clerks (no `history`) never compare unasked.
#[test]
fn history_dependent_clerks_compare_what_was_asked_twice() {
    let unasked_compares = |v: &[Session]| {
        let mut n = 0;
        for s in v {
            for w in s.actions.windows(2) {
                let (Some(a), Some(b)) = (truth(&w[0]), truth(&w[1])) else {
                    continue;
                };
                if w[1].actor == Actor::Shopkeeper
                    && b.intent == "compare"
                    && !(w[0].actor == Actor::Customer && a.intent == "compare")
                {
                    n += 1;
                }
            }
        }
        n
    };
    let bikes: usize = bike_visits(30)
        .iter()
        .map(|(_, v)| unasked_compares(v))
        .sum();
    let camera = human_sessions(
        &layout("stores/store-a.toml"),
        &SimParams::default(),
        30,
        11,
    );
    assert!(
        bikes >= 5,
        "{bikes} proactive comparisons in 90 bike visits"
    );
    assert_eq!(unasked_compares(&camera), 0);
}

/// FNV-1a over the bytes of every record file `generate` writes.
fn digest(dir: &Path) -> u64 {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .expect("records")
        .map(|e| e.expect("entry").path())
        .collect();
    files.sort();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for f in files {
        for b in std::fs::read(&f).expect("record") {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

/// The camera catalog has no `[domain]`: store-a's records for seed 3 are
/// byte for byte those of the simulator before domains (the digest was
/// taken with that build's `hri sim --store configs/stores/store-a.toml
/// --sessions 3 --seed 3`).
#[test]
fn camera_records_are_unchanged_by_domains() {
    let dir = tempfile::tempdir().expect("tempdir");
    let s = layout("stores/store-a.toml");
    generate(&s, &SimParams::default(), 3, 3, dir.path(), false, |_| {}).expect("generate");
    assert_eq!(digest(dir.path()), CAMERA_DIGEST);
}

const CAMERA_DIGEST: u64 = 0x17f7_2f52_7b4b_98ee;
