//! How well typical utterances speak for their clusters, given a known
//! meaning per utterance (from the simulator, or a synthetic generator).

use std::collections::HashMap;
use std::hash::Hash;

use serde::{Deserialize, Serialize};

use super::TextError;
use super::cluster::Clustering;

/// Whether each cluster's typical utterance says what its members mean, on utterances labelled by
/// meaning (simulated or annotated): the check of ch. 2's typical utterances.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TypicalAgreement {
    /// Clusters judged.
    pub clusters: usize,
    /// Clusters whose typical utterance has a majority meaning of the
    /// cluster (a tie for the majority counts as agreeing).
    pub agreeing: usize,
    /// agreeing / clusters (0 when there are no clusters).
    pub share: f64,
    /// Clusters the robot may speak.
    pub speakable: usize,
    /// Speakable clusters whose typical utterance agrees.
    pub speakable_agreeing: usize,
    /// speakable_agreeing / speakable (0 when none is speakable).
    pub speakable_share: f64,
    /// Share of utterances whose meaning is their cluster's majority one:
    /// low purity means distinct meanings were merged.
    pub purity: f64,
}

/// Scores `clustering` against `labels` (one meaning per input utterance).
pub fn typical_agreement<L: Eq + Hash>(
    clustering: &Clustering,
    labels: &[L],
) -> Result<TypicalAgreement, TextError> {
    if labels.len() != clustering.labels.len() {
        return Err(TextError::LengthMismatch {
            texts: labels.len(),
            vectors: clustering.labels.len(),
        });
    }
    let (mut agreeing, mut speakable, mut speakable_agreeing, mut pure) = (0, 0, 0, 0);
    for c in &clustering.clusters {
        let mut counts: HashMap<&L, usize> = HashMap::new();
        for &m in &c.members {
            *counts.entry(&labels[m]).or_insert(0) += 1;
        }
        let top = counts.values().copied().max().unwrap_or(0);
        pure += top;
        let ok = counts.get(&labels[c.typical]).copied() == Some(top) && top > 0;
        agreeing += ok as usize;
        if c.speakable {
            speakable += 1;
            speakable_agreeing += ok as usize;
        }
    }
    let ratio = |a: usize, b: usize| if b == 0 { 0.0 } else { a as f64 / b as f64 };
    let clusters = clustering.clusters.len();
    Ok(TypicalAgreement {
        clusters,
        agreeing,
        share: ratio(agreeing, clusters),
        speakable,
        speakable_agreeing,
        speakable_share: ratio(speakable_agreeing, speakable),
        purity: ratio(pure, labels.len()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::text::cluster::Cluster;

    fn cl(members: Vec<usize>, typical: usize, speakable: bool) -> Cluster {
        Cluster {
            members,
            typical,
            coherence: 0.5,
            speakable,
        }
    }

    #[test]
    fn counts_typicals_that_carry_the_majority_meaning() {
        let c = Clustering {
            labels: vec![0, 0, 0, 1, 1, 2],
            clusters: vec![
                cl(vec![0, 1, 2], 0, true),
                cl(vec![3, 4], 4, true),
                cl(vec![5], 5, false),
            ],
            leaves: 6,
            approximate: false,
            attached: 0,
            centroids: vec![vec![1.0]; 3],
        };
        let meaning = ["a", "a", "b", "c", "d", "e"];
        let r = typical_agreement(&c, &meaning).unwrap();
        // cluster 0: majority a, typical a -> yes; cluster 1: tie c/d, typical d
        // -> yes; cluster 2: singleton -> yes.
        assert_eq!(
            (r.clusters, r.agreeing, r.speakable, r.speakable_agreeing),
            (3, 3, 2, 2)
        );
        let meaning = ["b", "a", "a", "c", "d", "e"];
        let r = typical_agreement(&c, &meaning).unwrap();
        assert_eq!(r.agreeing, 2);
        assert!((r.purity - 4.0 / 6.0).abs() < 1e-12);
        assert!((r.share - 2.0 / 3.0).abs() < 1e-12);
        assert!(typical_agreement(&c, &["x"]).is_err());
    }
}
