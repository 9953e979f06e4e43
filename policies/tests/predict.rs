//! The learner end to end on simulated sessions: fit, bundle, load, decide,
//! evaluate; refusing broken bundles. That the learner never reads truth
//! is shown on the whole fleet path, in `tests/tests/truth_blind.rs`.

mod common;

use hri_policies::predict::{FitConfig, PredictError, PredictorKind, Runtime, evaluate, fit};
use hri_shared::bundle::BundleError;

/// Small and fast: tiny LSA, few epochs.
fn config(kind: PredictorKind) -> FitConfig {
    let mut c = common::tiny(kind);
    c.net.hidden = vec![32];
    c.net.head_hidden = vec![32];
    // Enough steps that a tiny net learns more than "no action".
    c.train.max_epochs = 40;
    c.train.batch = 32;
    c.train.lr = 5e-3;
    c
}

#[test]
fn every_predictor_fits_loads_and_decides() {
    let train = common::sessions(24, 1);
    let test = common::sessions(4, 2);
    for kind in PredictorKind::ALL {
        let (manifest, bytes) = fit(&train, &config(kind), &mut |_| {}).unwrap();
        assert_eq!(manifest.predictor, kind.as_str());
        assert!(
            manifest.classes > 10,
            "{kind:?}: {} classes",
            manifest.classes
        );
        let (m2, rt) = Runtime::load(&bytes).unwrap();
        assert_eq!(m2, manifest);
        let ev = evaluate(&rt, &test).unwrap();
        assert!(!ev.is_empty());
        let acted = ev.iter().filter(|e| e.line.predicted.is_some()).count();
        assert!(acted > 0, "{kind:?} never acts");
        if kind == PredictorKind::Dnn3Am {
            let a = ev
                .iter()
                .find_map(|e| e.line.predicted.as_ref()?.attention.clone())
                .unwrap();
            assert_eq!(a.len(), 3);
            assert!((a.iter().sum::<f32>() - 1.0).abs() < 1e-4);
        } else {
            assert!(ev.iter().all(|e| {
                e.line
                    .predicted
                    .as_ref()
                    .is_none_or(|p| p.attention.is_none())
            }));
        }
    }
}

#[test]
fn the_same_seed_gives_the_same_bundle() {
    let train = common::sessions(10, 4);
    let (_, a) = fit(&train, &config(PredictorKind::Dnn1), &mut |_| {}).unwrap();
    let (_, b) = fit(&train, &config(PredictorKind::Dnn1), &mut |_| {}).unwrap();
    assert!(a == b);
}

#[test]
fn broken_bundles_are_refused_with_a_reason() {
    let (_, bytes) = fit(
        &common::sessions(8, 5),
        &config(PredictorKind::Nb1),
        &mut |_| {},
    )
    .unwrap();
    let err = |b: &[u8]| {
        Runtime::load(b)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    assert!(
        err(&bytes[..bytes.len() / 2]).contains("truncated bundle"),
        "{}",
        err(&bytes[..bytes.len() / 2])
    );
    let mut flipped = bytes.clone();
    let last = flipped.len() - 1;
    flipped[last] ^= 0xff;
    assert!(matches!(
        Runtime::load(&flipped),
        Err(PredictError::Bundle(BundleError::HashMismatch { .. }))
    ));
    let mut other = bytes.clone();
    // Format 2 is the signed container; 9 is one no build reads.
    other[8] = 9;
    assert!(
        err(&other).contains("bundle format 9 cannot be read"),
        "{}",
        err(&other)
    );
    assert!(err(b"not a bundle").contains("not a model bundle"));
}

#[test]
fn agreement_prefers_the_model_trained_on_more_data() {
    // Exact-action accuracy scores a model against its own action space,
    // so a model that knows fewer actions can look better; agreement does
    // not depend on the action space.
    let held = common::sessions(8, 21);
    let score = |n: u64| {
        let (_, bytes) = fit(
            &common::sessions(n, 20),
            &config(PredictorKind::Nn),
            &mut |_| {},
        )
        .unwrap();
        let (_, rt) = Runtime::load(&bytes).unwrap();
        let ev = evaluate(&rt, &held).unwrap();
        let agree = ev.iter().filter(|e| e.agrees).count() as f64 / ev.len() as f64;
        let exact = ev.iter().filter(|e| e.exact).count() as f64 / ev.len() as f64;
        (agree, exact)
    };
    let (small, small_exact) = score(4);
    let (large, large_exact) = score(30);
    eprintln!(
        "agreement 4 sessions {small:.3} (exact {small_exact:.3}), 30 sessions {large:.3} (exact {large_exact:.3})"
    );
    assert!(
        large > small,
        "30 sessions agree {large:.3}, 4 sessions {small:.3}"
    );
}
