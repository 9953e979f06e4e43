//! The learner never reads the simulator's truth: two session stores with
//! the same records, one with every action's truth replaced by nonsense,
//! go through the whole learner path (store, selection, held-out
//! partition, fit, score, gate, registry) and come out with the same run
//! record and the same bundle bytes. `fit` strips truth itself, so only
//! the path around it can leak; this is where a leak would show.

use hri_fleet::Registry;
use hri_fleet::SessionStore;
use hri_fleet::Trigger;
use hri_fleet::gate::GateRule;
use hri_fleet::train::{self, LearnConfig, RunRecord};
use hri_policies::predict::{FitConfig, PredictorKind};
use hri_policies::text::Dim;
use hri_shared::config::StoreLayout;
use hri_shared::record::{Meaning, Session, Truth, Verdict};
use hri_sim::SimParams;

fn sessions(n: u64, seed: u64) -> Vec<Session> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/stores/store-a.toml"
    );
    let store = StoreLayout::load(path.as_ref()).unwrap();
    hri_sim::human_sessions(&store, &SimParams::default(), n, seed)
}

/// Every field of every truth set, and set wrong.
fn poisoned(s: &Session) -> Session {
    let mut s = s.clone();
    let wrong = || Some("poison".to_owned());
    for a in &mut s.actions {
        a.truth = Some(Truth {
            intent: wrong(),
            topic: wrong(),
            product: wrong(),
            clean_text: Some("poison poison poison".into()),
            acceptable: vec![Meaning {
                intent: "poison".into(),
                topic: wrong(),
                product: wrong(),
            }],
            verdict: Some(Verdict {
                acceptable: true,
                after_yield: true,
            }),
        });
    }
    s
}

/// One training run on `records`, stored in a fresh learner directory:
/// the run record (without its wall-clock duration) and the bundle.
fn learn(dir: &std::path::Path, records: &[Session]) -> (RunRecord, Vec<u8>) {
    let store = SessionStore::open(dir).unwrap();
    for s in records {
        store.put("robot-1", s).unwrap();
    }
    let registry = Registry::open(dir).unwrap();
    let mut fit = FitConfig::new(PredictorKind::Dnn3Am);
    fit.customer_text.dim = Dim::Fixed(24);
    fit.clerk_text.dim = Dim::Fixed(24);
    fit.keywords.lsa.dim = Dim::Fixed(16);
    fit.train.max_epochs = 10;
    let cfg = LearnConfig {
        fit,
        seed: 7,
        gate: GateRule {
            max_drop: 0.0,
            min_points: 0,
            alpha: 0.05,
        },
        ..LearnConfig::default()
    };
    let mut rec = train::run(
        &store,
        &registry,
        &cfg,
        None,
        "run-1",
        Trigger::Command,
        0.0,
    )
    .unwrap();
    let bundle = registry
        .get(rec.version.as_deref().expect("promoted"))
        .unwrap();
    rec.duration_secs = 0.0;
    (rec, bundle)
}

#[test]
fn poisoned_truth_changes_no_run_record_and_no_bundle() {
    let clean = sessions(30, 41);
    assert!(
        clean
            .iter()
            .flat_map(|s| &s.actions)
            .all(|a| a.truth.is_some()),
        "the simulator writes truth on every action"
    );
    let bad: Vec<Session> = clean.iter().map(poisoned).collect();
    assert_ne!(clean, bad);
    let dir = tempfile::tempdir().unwrap();
    let (rec_a, bundle_a) = learn(&dir.path().join("clean"), &clean);
    let (rec_b, bundle_b) = learn(&dir.path().join("poisoned"), &bad);
    assert!(rec_a.promoted, "{}", rec_a.reason);
    assert!(rec_a.data.held_out > 0, "nothing held out to score on");
    assert!(rec_a.candidate.is_some(), "the candidate was not scored");
    assert_eq!(rec_a, rec_b, "truth changed the run record");
    assert!(bundle_a == bundle_b, "truth changed the bundle");
}
