//! The speech abstraction judged against the simulator's truth: do the
//! clerk-utterance clusters fitted on one set of sessions have typical
//! utterances that mean what most of their members mean?

use hri_policies::text::{
    ClusterConfig, Dim, KeywordConfig, KeywordModel, TextConfig, TextModel, cluster_utterances,
    typical_agreement,
};
use hri_shared::config::StoreLayout;
use hri_sim::SimParams;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[test]
fn typical_utterances_carry_their_clusters_meaning() {
    let store = StoreLayout::load(
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../configs/stores/store-b.toml"
        )
        .as_ref(),
    )
    .unwrap();
    let sessions = hri_sim::human_sessions(&store, &SimParams::default(), 40, 31);
    let (mut texts, mut labels) = (Vec::new(), Vec::new());
    for a in sessions
        .iter()
        .flat_map(|s| &s.actions)
        .filter(|a| a.actor.is_clerk())
    {
        let (Some(sp), Some(t)) = (&a.speech, &a.truth) else {
            continue;
        };
        texts.push(sp.text.clone());
        labels.push((t.intent.clone(), t.topic.clone(), t.product.clone()));
    }
    let refs: Vec<&str> = texts.iter().map(String::as_str).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let lsa = TextModel::fit(
        &refs,
        &TextConfig {
            dim: Dim::Fixed(100),
            ..TextConfig::default()
        },
        &mut rng,
    )
    .unwrap();
    let kw = KeywordModel::fit(&refs, &KeywordConfig::default(), &mut rng).unwrap();
    let vectors: Vec<Vec<f32>> = refs
        .iter()
        .map(|t| {
            let mut v = lsa.embed(t);
            v.extend(kw.vector(t));
            v
        })
        .collect();
    let clustering =
        cluster_utterances(&refs, &vectors, &ClusterConfig::default(), &mut rng).unwrap();
    let agreement = typical_agreement(&clustering, &labels).unwrap();
    let meanings: std::collections::BTreeSet<_> = labels.iter().collect();
    eprintln!(
        "{} clerk utterances, {} meanings, {} clusters ({} speakable): typical = majority {:.3} (speakable {:.3}), purity {:.3}",
        texts.len(),
        meanings.len(),
        agreement.clusters,
        agreement.speakable,
        agreement.share,
        agreement.speakable_share,
        agreement.purity
    );
    // Regression floors just under what this seed gives (neither the
    // thesis nor an issue sets a figure): speakable typical = majority
    // 0.902, purity 0.664 when they were set.
    assert!(
        agreement.speakable_share >= 0.88,
        "speakable typical = majority {:.3}, was 0.902: {agreement:?}",
        agreement.speakable_share
    );
    assert!(
        agreement.purity >= 0.64,
        "purity {:.3}, was 0.664: {agreement:?}",
        agreement.purity
    );
}
