//! Naive Bayes against correlated dimensions: a fact written into many
//! dimensions must count once, so that a broad, frequent class (the
//! clerk's "no action") can win on its prior; absent terms give no
//! evidence; and the held-out evidence scale lets many independent weak
//! dimensions still decide.

use std::ops::Range;

use hri_policies::bayes::{NaiveBayes, NbConfig};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn argmax(p: &[f32]) -> usize {
    p.iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map_or(0, |(i, _)| i)
}

/// Class 0 (80 %) shows the indicator 40 % of the time, class 1 (20 %)
/// always; the indicator is copied into `copies` dimensions. By Bayes on
/// the one real fact, P(0 | on) = 0.32 / (0.32 + 0.2) = 0.62.
fn copied_indicator(copies: usize, rng: &mut ChaCha8Rng) -> (Vec<f32>, Vec<u32>) {
    let mut x = Vec::new();
    let mut y = Vec::new();
    for _ in 0..1000 {
        let label = u32::from(rng.random_bool(0.2));
        let on = label == 1 || rng.random_bool(0.4);
        x.extend(std::iter::repeat_n(if on { 1.0 } else { 0.0 }, copies));
        y.push(label);
    }
    (x, y)
}

#[test]
fn a_fact_copied_into_many_dimensions_does_not_drown_the_prior() {
    let copies = 20;
    let (x, y) = copied_indicator(copies, &mut ChaCha8Rng::seed_from_u64(4));
    let cfg = NbConfig {
        groups: vec![Range {
            start: 0,
            end: copies,
        }],
        ..NbConfig::default()
    };
    let nb = NaiveBayes::fit(&x, copies, &y, 2, &cfg).unwrap();
    let on = vec![1.0; copies];
    let p = nb.predict_proba(&on);
    // Summing 20 copies gave class 1 odds of about 0.4^-20 : 4 and it won.
    assert_eq!(argmax(&p), 0, "the prior must win: {p:?}");
    assert_eq!(argmax(&nb.predict_proba(&vec![0.0; copies])), 0);
}

#[test]
fn an_absent_term_is_no_evidence() {
    // Dimension 0..3 continuous (an utterance vector), 3 binary.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut x = Vec::new();
    let mut y = Vec::new();
    for _ in 0..400 {
        let label = rng.random_range(0..3u32);
        let silent = label == 2 && rng.random_bool(0.9);
        for _ in 0..3 {
            x.push(if silent {
                0.0
            } else {
                label as f32 + rng.random_range(-0.4..0.4f32) + 0.5
            });
        }
        x.push(if label == 0 { 1.0 } else { 0.0 });
        y.push(label);
    }
    let groups: Vec<Range<usize>> = vec![Range { start: 0, end: 3 }];
    let nb = NaiveBayes::fit(
        &x,
        4,
        &y,
        3,
        &NbConfig {
            groups,
            ..NbConfig::default()
        },
    )
    .unwrap();
    let silence = [0.0, 0.0, 0.0, 0.0];
    for c in 0..3 {
        let (_, terms) = nb.contributions(&silence, c).unwrap();
        assert!(terms.iter().all(|&t| t == 0.0), "class {c}: {terms:?}");
    }
    assert!(nb.contributions(&silence, 3).is_none());
    // With no term present the prior alone decides: classes are balanced,
    // so the probabilities are near a third each.
    let p = nb.predict_proba(&silence);
    assert!(p.iter().all(|&q| (q - 1.0 / 3.0).abs() < 0.1), "{p:?}");
    // A present utterance still tells the classes apart (class 2 mostly
    // stays silent, so speaking is evidence against it).
    assert_eq!(argmax(&nb.predict_proba(&[1.7, 1.7, 1.7, 0.0])), 1);
    assert_eq!(argmax(&nb.predict_proba(&[0.5, 0.5, 0.5, 1.0])), 0);
}

/// 40 independent weak indicators in one feature: each says 0.7 / 0.3.
fn weak_votes(n: usize, rng: &mut ChaCha8Rng) -> (Vec<f32>, Vec<u32>) {
    let mut x = Vec::new();
    let mut y = Vec::new();
    for _ in 0..n {
        let label = u32::from(rng.random_bool(0.2));
        let p = if label == 1 { 0.7 } else { 0.3 };
        x.extend((0..40).map(|_| if rng.random_bool(p) { 1.0 } else { 0.0 }));
        y.push(label);
    }
    (x, y)
}

#[test]
fn held_out_rows_scale_up_evidence_that_averaging_understates() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let (x, y) = weak_votes(1000, &mut rng);
    let fit = |holdout| {
        let cfg = NbConfig {
            groups: vec![Range { start: 0, end: 40 }],
            holdout,
            ..NbConfig::default()
        };
        NaiveBayes::fit(&x, 40, &y, 2, &cfg).unwrap()
    };
    let (tx, ty) = weak_votes(500, &mut rng);
    let accuracy = |nb: &NaiveBayes| {
        ty.iter()
            .enumerate()
            .filter(|(i, l)| argmax(&nb.predict_proba(&tx[i * 40..(i + 1) * 40])) == **l as usize)
            .count() as f64
            / ty.len() as f64
    };
    let (scaled, flat) = (fit(0.2), fit(0.0));
    assert!(scaled.weights()[0] > flat.weights()[0]);
    // The prior alone would give 0.8; all 40 votes give about 0.99.
    assert!(accuracy(&scaled) > 0.95, "{}", accuracy(&scaled));
    assert!(accuracy(&flat) < accuracy(&scaled));
}

/// The clerk acts at 60 % of the points, choosing among 20 actions that
/// no feature tells apart; 10 weak indicators in one feature say whether
/// the clerk acts (each on with 0.65 where the clerk acts, 0.35 where
/// not), so acting and waiting overlap.
const VOTES: usize = 10;

fn acting_votes(n: usize, rng: &mut ChaCha8Rng) -> (Vec<f32>, Vec<u32>) {
    let mut x = Vec::new();
    let mut y = Vec::new();
    for _ in 0..n {
        let acts = rng.random_bool(0.6);
        let label = if acts { rng.random_range(1..=20u32) } else { 0 };
        let p = if acts { 0.65 } else { 0.35 };
        x.extend((0..VOTES).map(|_| if rng.random_bool(p) { 1.0 } else { 0.0 }));
        y.push(label);
    }
    (x, y)
}

#[test]
fn the_evidence_scale_chosen_by_exact_accuracy_idles_and_by_act_rate_acts_like_the_clerk() {
    use hri_policies::bayes::ScaleCriterion;
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let (x, y) = acting_votes(3000, &mut rng);
    let (tx, ty) = acting_votes(1000, &mut rng);
    let fit = |criterion| {
        let cfg = NbConfig {
            groups: vec![Range {
                start: 0,
                end: VOTES,
            }],
            criterion,
            ..NbConfig::default()
        };
        NaiveBayes::fit(&x, VOTES, &y, 21, &cfg).unwrap()
    };
    // (share of points given an action, share of the clerk's actions
    // acted on, share of the clerk's waits acted on)
    let rates = |nb: &NaiveBayes| {
        let (mut acts, mut on_acted, mut on_waited) = (0, 0, 0);
        for (i, &l) in ty.iter().enumerate() {
            let a = argmax(&nb.predict_proba(&tx[i * VOTES..(i + 1) * VOTES])) != 0;
            acts += usize::from(a);
            on_acted += usize::from(a && l != 0);
            on_waited += usize::from(a && l == 0);
        }
        let acted = ty.iter().filter(|&&l| l != 0).count();
        (
            acts as f64 / ty.len() as f64,
            on_acted as f64 / acted as f64,
            on_waited as f64 / (ty.len() - acted) as f64,
        )
    };
    // Exactly right is "no action" at 40 % of the points and a guessed
    // action at 60 % / 20 = 3 %: exact accuracy keeps the robot silent.
    let exact = rates(&fit(ScaleCriterion::Exact));
    assert!(exact.0 < 0.05, "exact: {exact:?}");
    // Acting as often as the clerk: acting where the votes say so.
    let act = rates(&fit(ScaleCriterion::ActRate));
    assert!((act.0 - 0.6).abs() < 0.1, "act rate: {act:?}");
    assert!(act.1 > 0.8 && act.2 < 0.3, "act rate: {act:?}");
    let balanced = rates(&fit(ScaleCriterion::Balanced));
    assert!(
        balanced.1 > 0.8 && balanced.2 < 0.3,
        "balanced: {balanced:?}"
    );
}
