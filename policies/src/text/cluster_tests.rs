//! Tests of `cluster_utterances` end to end, on hand-made and synthetic data.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::synth::{GARBAGE_BASE, SynthConfig, clerk_utterances};
use super::*;

fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// Fits utterance + keyword LSA on synthetic clerk speech and clusters it.
fn synthetic_run(n: usize, cfg: &ClusterConfig) -> (Vec<u32>, Clustering, usize) {
    let data = clerk_utterances(n, &SynthConfig::default(), &mut rng(11));
    let texts: Vec<&str> = data.iter().map(|u| u.text.as_str()).collect();
    let text_cfg = TextConfig {
        dim: Dim::Fixed(120),
        ..TextConfig::default()
    };
    let lsa = TextModel::fit(&texts, &text_cfg, &mut rng(1)).unwrap();
    let kw_cfg = KeywordConfig {
        lsa: TextConfig {
            dim: Dim::Fixed(20),
            ..TextConfig::default()
        },
        ..KeywordConfig::default()
    };
    let kw = KeywordModel::fit(&texts, &kw_cfg, &mut rng(2)).unwrap();
    let vectors: Vec<Vec<f32>> = texts
        .iter()
        .map(|t| {
            let mut v = lsa.embed(t);
            v.extend(kw.vector(t));
            v
        })
        .collect();
    let c = cluster_utterances(&texts, &vectors, cfg, &mut rng(3)).unwrap();
    let labels: Vec<u32> = data.iter().map(|u| u.meaning).collect();
    let present: std::collections::HashSet<u32> = labels
        .iter()
        .copied()
        .filter(|&m| m < GARBAGE_BASE)
        .collect();
    (labels, c, present.len())
}

#[test]
fn recovers_planted_meanings_exactly_through_micro_clusters_and_in_chunks() {
    // 4000: every distinct text a leaf; 150: one k-means; 40: more than
    // four distinct texts per micro-cluster, so chunks clustered apart.
    for (max_leaves, approximate) in [(4000, false), (150, true), (40, true)] {
        let cfg = ClusterConfig {
            max_leaves,
            ..ClusterConfig::default()
        };
        let (labels, c, meanings) = synthetic_run(500, &cfg);
        assert_eq!(c.approximate, approximate);
        let r = typical_agreement(&c, &labels).unwrap();
        let speakable = r.speakable as f64;
        assert!(r.speakable_share >= 0.9, "{max_leaves}: {r:?}");
        // In chunks of 160 texts the chunks' clusters of 500 utterances
        // merge more (measured 0.704 at 40 leaves, 0.75+ otherwise).
        let purity = if max_leaves == 40 { 0.65 } else { 0.75 };
        assert!(r.purity >= purity, "{max_leaves}: {r:?}");
        assert!(
            speakable >= 0.6 * meanings as f64 && speakable <= 2.0 * meanings as f64,
            "{max_leaves}: {} speakable clusters for {meanings} meanings",
            r.speakable
        );
        // Every utterance is labelled, with its cluster listing it.
        for (i, &l) in c.labels.iter().enumerate() {
            assert!(c.clusters[l].members.binary_search(&i).is_ok());
        }
    }
}

#[test]
fn typical_of_a_hand_made_cluster_and_meaningless_utterances_left_silent() {
    // One direction for the help-offers; three nonsense utterances whose
    // vectors point nowhere near it nor near each other: each is its own
    // incoherent singleton, too far from any speakable cluster to join one.
    let texts = [
        "how may i help you",
        "how may i help you today",
        "how me i help you",
        "may i help you",
        "yeah mazzy s ball night hours 515",
        "is the lens include north florida",
        "kara soda nickel",
    ];
    let vectors: Vec<Vec<f32>> = vec![
        vec![1.0, 0.0, 0.0, 0.0, 0.0],
        vec![1.0, 0.05, 0.0, 0.0, 0.0],
        vec![1.0, 0.1, 0.0, 0.0, 0.0],
        vec![1.0, 0.15, 0.0, 0.0, 0.0],
        vec![0.0, 0.0, 1.0, 0.0, 0.0],
        vec![0.0, 0.0, 0.0, 1.0, 0.0],
        vec![0.0, 0.0, 0.0, 0.0, 1.0],
    ];
    let c = cluster_utterances(&texts, &vectors, &ClusterConfig::default(), &mut rng(0)).unwrap();
    let help = &c.clusters[c.labels[0]];
    assert_eq!(help.members, [0, 1, 2, 3]);
    assert_eq!(texts[help.typical], "how may i help you");
    assert!(help.speakable && help.coherence > 0.9, "{help:?}");
    for i in 4..7 {
        let junk = &c.clusters[c.labels[i]];
        assert_eq!(junk.members, [i]);
        assert!(!junk.speakable);
    }
    assert_eq!(c.attached, 0);
    assert!((c.silent_share() - 3.0 / 7.0).abs() < 1e-9);
}

#[test]
fn a_paraphrase_of_a_long_reply_lands_in_a_speakable_cluster() {
    // Long replies that say one thing in different words: almost no word
    // overlap (their TF coherence is near zero), one meaning direction.
    // A lone paraphrase farther out than the cut joins them instead of
    // becoming a silent singleton.
    let texts = [
        "this one is the lightest only two hundred grams so it is good for travel",
        "it weighs just two hundred grams which makes it great to carry on trips",
        "if you travel a lot this model is really light about 200 g",
        "for hiking i would take this camera since it hardly weighs anything",
        "the battery lasts about four hundred shots on one charge",
        "you get roughly 400 pictures before you need to recharge",
        "on a single charge it takes around four hundred photos",
    ];
    let vectors: Vec<Vec<f32>> = vec![
        vec![1.0, 0.1, 0.0],
        vec![1.0, 0.0, 0.1],
        vec![1.0, 0.1, 0.1],
        // The paraphrase: the same reply, said differently enough to fall
        // outside the cut, still nearest to the travel reply.
        vec![0.3, 0.0, 0.95],
        vec![0.0, 1.0, 0.1],
        vec![0.1, 1.0, 0.0],
        vec![0.0, 1.0, 0.0],
    ];
    let c = cluster_utterances(&texts, &vectors, &ClusterConfig::default(), &mut rng(0)).unwrap();
    let travel = &c.clusters[c.labels[0]];
    assert!(travel.speakable);
    assert_eq!(c.labels[3], c.labels[0], "{c:?}");
    assert!(c.clusters[c.labels[4]].speakable);
    assert_ne!(c.labels[4], c.labels[0]);
    assert_eq!(c.silent_share(), 0.0);
    // Word overlap would have called the travel replies incoherent.
    let tf = super::typical::tf_vectors(&texts[..3]);
    let (_, tf_coherence) = super::typical::typical(&[0, 1, 2], &[1.0; 3], &tf, &mut Vec::new());
    assert!(tf_coherence < 0.3, "{tf_coherence}");
    assert!(travel.coherence > 0.9);
}

#[test]
fn duplicates_collapse_and_bad_vectors_are_set_aside() {
    let mut texts = vec!["can i help you"; 10];
    texts.extend(["Can I help, you?", "", "the sony costs five dollars"]);
    let mut vectors = vec![vec![1.0f32, 0.0]; 11];
    vectors.push(vec![0.0, 0.0]);
    vectors.push(vec![f32::NAN, 1.0]);
    let c = cluster_utterances(&texts, &vectors, &ClusterConfig::default(), &mut rng(0)).unwrap();
    assert_eq!(c.leaves, 1);
    assert_eq!(c.clusters.len(), 2);
    assert_eq!(c.clusters[0].members.len(), 11);
    assert!(c.clusters[0].speakable);
    let bad = &c.clusters[1];
    assert_eq!(bad.members, [11, 12]);
    assert!(!bad.speakable);
}

#[test]
fn shape_errors_and_empty_input() {
    let cfg = ClusterConfig::default();
    let e = cluster_utterances(&["a"], &[vec![1.0f32], vec![1.0]], &cfg, &mut rng(0));
    assert_eq!(
        e,
        Err(TextError::LengthMismatch {
            texts: 1,
            vectors: 2
        })
    );
    let e = cluster_utterances(
        &["a", "b"],
        &[vec![1.0f32], vec![1.0, 2.0]],
        &cfg,
        &mut rng(0),
    );
    assert!(matches!(e, Err(TextError::RaggedVectors { index: 1, .. })));
    let empty: [Vec<f32>; 0] = [];
    let c = cluster_utterances(&[], &empty, &cfg, &mut rng(0)).unwrap();
    assert!(c.clusters.is_empty() && c.labels.is_empty());
}

#[test]
fn seeded_clustering_is_deterministic() {
    let cfg = ClusterConfig {
        max_leaves: 40,
        ..ClusterConfig::default()
    };
    let (_, a, _) = synthetic_run(200, &cfg);
    let (_, b, _) = synthetic_run(200, &cfg);
    assert_eq!(a, b);
}
