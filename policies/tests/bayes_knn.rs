//! Naive Bayes with gain-ratio weights and the k-d tree baseline, checked
//! against what can be computed by hand or by brute force.

use std::ops::Range;

use hri_policies::bayes::{NaiveBayes, NbConfig, NbError, gain_ratio};
use hri_policies::knn::KdTree;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn gain_ratio_matches_the_textbook_weather_outlook() {
    // Quinlan's play-tennis data, feature "outlook": sunny 2 yes / 3 no,
    // overcast 4 / 0, rain 3 / 2. Gain 0.2467, split info 1.5774.
    let table = [[2.0, 4.0, 3.0], [3.0, 0.0, 2.0]];
    let gr = gain_ratio(2, 3, |c, v| table[c][v]);
    assert!((gr - 0.2467 / 1.5774).abs() < 1e-3, "{gr}");
    assert_eq!(
        gain_ratio(2, 1, |c, _| [5.0, 3.0][c]),
        0.0,
        "a constant feature tells nothing"
    );
}

/// Label = dimension 0 (binary) xor nothing; dimension 1 continuous noise.
fn planted(n: usize, rng: &mut ChaCha8Rng) -> (Vec<f32>, Vec<u32>) {
    let mut x = Vec::new();
    let mut y = Vec::new();
    for _ in 0..n {
        let label = rng.random_range(0..3u32);
        x.push(if label == 0 { 1.0 } else { 0.0 });
        x.push(label as f32 + rng.random_range(-0.3..0.3)); // informative, continuous
        x.push(rng.random_range(0.0..1.0)); // noise
        y.push(label);
    }
    (x, y)
}

#[test]
fn naive_bayes_learns_and_weights_informative_features() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let (x, y) = planted(600, &mut rng);
    let nb = NaiveBayes::fit(&x, 3, &y, 3, &NbConfig::default()).unwrap();
    let (tx, ty) = planted(300, &mut rng);
    let correct = ty
        .iter()
        .enumerate()
        .filter(|(i, l)| {
            let p = nb.predict_proba(&tx[i * 3..i * 3 + 3]);
            let best = p
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .unwrap()
                .0;
            best as u32 == **l
        })
        .count();
    assert!(correct as f64 / 300.0 > 0.9, "accuracy {correct}/300");
    let w = nb.weights();
    assert!(w[1] > w[2] && w[0] > w[2], "noise weighs least: {w:?}");
}

#[test]
fn groups_share_one_weight_and_probabilities_sum_to_one() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let (x, y) = planted(200, &mut rng);
    let cfg = NbConfig {
        groups: vec![Range { start: 0, end: 2 }],
        ..NbConfig::default()
    };
    let nb = NaiveBayes::fit(&x, 3, &y, 4, &cfg).unwrap();
    assert_eq!(nb.weights()[0], nb.weights()[1]);
    let p = nb.predict_proba(&[f32::NAN, 99.0, -5.0]);
    assert_eq!(p.len(), 4);
    assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-5);
    // Class 3 never occurs: smoothing keeps it possible but least likely.
    assert!(p[3] > 0.0 && p[3] < p.iter().take(3).copied().fold(0.0, f32::max));
}

#[test]
fn bad_training_input_is_a_typed_error() {
    assert_eq!(
        NaiveBayes::fit(&[], 3, &[], 2, &NbConfig::default()),
        Err(NbError::Empty)
    );
    assert!(matches!(
        NaiveBayes::fit(&[0.0; 5], 3, &[0, 1], 2, &NbConfig::default()),
        Err(NbError::Shape { .. })
    ));
    assert!(matches!(
        NaiveBayes::fit(&[0.0; 3], 3, &[7], 2, &NbConfig::default()),
        Err(NbError::Label { .. })
    ));
    let cfg = NbConfig {
        groups: vec![Range { start: 2, end: 9 }],
        ..NbConfig::default()
    };
    assert!(matches!(
        NaiveBayes::fit(&[0.0; 3], 3, &[0], 2, &cfg),
        Err(NbError::Group { .. })
    ));
}

#[test]
fn kd_tree_agrees_with_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for dim in [1, 3, 40] {
        let n = 500;
        let pts: Vec<f32> = (0..n * dim).map(|_| rng.random_range(-1.0..1.0)).collect();
        let tree = KdTree::build(&pts, dim);
        assert_eq!(tree.len(), n);
        for _ in 0..50 {
            let q: Vec<f32> = (0..dim).map(|_| rng.random_range(-1.2..1.2)).collect();
            let brute = (0..n)
                .map(|i| {
                    (
                        i,
                        pts[i * dim..(i + 1) * dim]
                            .iter()
                            .zip(&q)
                            .map(|(a, b)| (a - b) * (a - b))
                            .sum::<f32>(),
                    )
                })
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
                .unwrap();
            let got = tree.nearest(&q).unwrap();
            assert_eq!(got.0, brute.0, "dim {dim}");
            assert!((got.1 - brute.1).abs() < 1e-5);
        }
    }
}

#[test]
fn kd_tree_degenerate_inputs() {
    assert_eq!(KdTree::build(&[], 4).nearest(&[0.0; 4]), None);
    let same = KdTree::build(&[1.0; 200], 2);
    assert_eq!(
        same.nearest(&[1.0, 1.0]),
        Some((0, 0.0)),
        "ties go to the first example"
    );
    let t = KdTree::build(&[0.0, 0.0, 5.0, f32::NAN], 2);
    assert_eq!(
        t.nearest(&[4.0, 0.0]).unwrap().0,
        1,
        "NaN coordinates count as 0"
    );
    assert_eq!(
        t.nearest(&[f32::NAN]).unwrap().0,
        0,
        "a short or NaN query never panics"
    );
}
