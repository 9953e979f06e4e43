//! Steps 4 and 5 of [`super::cluster_utterances`], once the cut has
//! made the clusters: each one's typical utterance and coherence by
//! meaning, whether the robot may say it, every utterance of an
//! unspeakable cluster attached to the nearest speakable one, and the
//! final labels and centroids. Kept apart from the building of the tree
//! (steps 1 to 4 in `cluster.rs`), which is where the scaling lives.

use super::cluster::{Cluster, ClusterConfig, Distinct};
use super::typical::{tf_vectors, typical};

/// Step 4 and 5: each cluster's typical utterance, its coherence by
/// meaning and whether it is speakable, and its core (the unit mean
/// direction as the cut made it). The coherence is exact from the sum S
/// of the W unit vectors: the mean cosine over ordered pairs of distinct
/// members is (|S|² − W) / (W (W − 1)).
pub(super) fn judge(
    distinct: &Distinct,
    texts: &[&str],
    uniq_members: &[Vec<usize>],
    cfg: &ClusterConfig,
) -> (Vec<Cluster>, Vec<Vec<f64>>) {
    let first_texts: Vec<&str> = distinct.first.iter().map(|&i| texts[i]).collect();
    let tf = tf_vectors(&first_texts);
    let mut scratch = Vec::new();
    let mut clusters: Vec<Cluster> = Vec::with_capacity(uniq_members.len() + 1);
    let mut cores: Vec<Vec<f64>> = Vec::with_capacity(uniq_members.len());
    for um in uniq_members {
        let (k, _) = typical(um, &distinct.weight, &tf, &mut scratch);
        let (s, w) = distinct.group_sum(um);
        let s2: f64 = s.iter().map(|x| x * x).sum();
        let coherence = if w > 1.0 {
            ((s2 - w) / (w * (w - 1.0))).clamp(0.0, 1.0) as f32
        } else {
            0.0
        };
        clusters.push(Cluster {
            members: Vec::new(),
            typical: distinct.first[um[k]],
            coherence,
            speakable: w >= cfg.min_speakable_size as f64 && coherence >= cfg.min_coherence,
        });
        let n = s2.sqrt().max(f64::MIN_POSITIVE);
        cores.push(s.into_iter().map(|x| x / n).collect());
    }
    (clusters, cores)
}

/// Step 5: each distinct text of an unspeakable cluster moves to the
/// nearest speakable core, measured against the cores as the cut made
/// them (so the order of attachment changes nothing). Returns the
/// utterances moved.
pub(super) fn attach(
    distinct: &Distinct,
    clusters: &mut [Cluster],
    cores: &[Vec<f64>],
    cluster_of_uniq: &mut [usize],
    cfg: &ClusterConfig,
) -> usize {
    let speakable: Vec<usize> = (0..clusters.len())
        .filter(|&c| clusters[c].speakable)
        .collect();
    let mut attached = 0usize;
    for (u, c) in cluster_of_uniq.iter_mut().enumerate() {
        if clusters[*c].speakable {
            continue;
        }
        let v = distinct.unit(u);
        let best = speakable
            .iter()
            .map(|&k| (k, v.iter().zip(&cores[k]).map(|(a, b)| a * b).sum::<f64>()))
            .fold(None, |best: Option<(usize, f64)>, (k, cos)| match best {
                Some((_, b)) if b >= cos => best,
                _ => Some((k, cos)),
            });
        if let Some((k, cos)) = best
            && cos >= cfg.attach_min_cosine as f64
        {
            *c = k;
            attached += distinct.weight[u] as usize;
        }
    }
    attached
}

/// Clusters left empty by attachment go, the rest keep their order; each
/// input gets its label and the unusable inputs their own cluster last.
/// Returns the clusters, the labels and the centroids.
pub(super) fn relabel(
    distinct: Distinct,
    clusters: Vec<Cluster>,
    cluster_of_uniq: &[usize],
    n_texts: usize,
) -> (Vec<Cluster>, Vec<usize>, Vec<Vec<f32>>) {
    let mut uniq_in: Vec<Vec<usize>> = vec![Vec::new(); clusters.len()];
    for (u, &c) in cluster_of_uniq.iter().enumerate() {
        uniq_in[c].push(u);
    }
    let mut renumber = vec![usize::MAX; clusters.len()];
    let mut kept: Vec<Cluster> = Vec::with_capacity(clusters.len() + 1);
    let mut centroids: Vec<Vec<f32>> = Vec::with_capacity(clusters.len() + 1);
    for (c, cl) in clusters.into_iter().enumerate() {
        if uniq_in[c].is_empty() {
            continue;
        }
        renumber[c] = kept.len();
        let (s, _) = distinct.group_sum(&uniq_in[c]);
        let n = s
            .iter()
            .map(|x| x * x)
            .sum::<f64>()
            .sqrt()
            .max(f64::MIN_POSITIVE);
        centroids.push(s.iter().map(|x| (x / n) as f32).collect());
        kept.push(cl);
    }
    let mut clusters = kept;
    let mut labels = vec![usize::MAX; n_texts];
    for (i, &u) in distinct.uniq_of.iter().enumerate() {
        if u != usize::MAX {
            let c = renumber[cluster_of_uniq[u]];
            labels[i] = c;
            clusters[c].members.push(i);
        }
    }
    let unusable = distinct.unusable;
    if let Some(&t) = unusable.first() {
        for &i in &unusable {
            labels[i] = clusters.len();
        }
        clusters.push(Cluster {
            members: unusable,
            typical: t,
            coherence: 0.0,
            speakable: false,
        });
        centroids.push(vec![0.0; distinct.d]);
    }
    (clusters, labels, centroids)
}
