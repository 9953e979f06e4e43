//! Bottom-up clustering of clerk utterances by cosine similarity into
//! speech actions, each with its typical utterance (thesis 2.4.2.1, 3.4.3).
//!
//! Scaling (the fleet holds hundreds of thousands of utterances; the
//! condensed pairwise matrix of plain average linkage is 20 GB in f32 at
//! 100k and 80 GB at 200k):
//! 1. identical texts (after tokenising) collapse into one weighted leaf;
//!    ASR text repeats a lot, and the weighted average linkage of step 3 is
//!    exactly the linkage of the expanded set above height 0;
//! 2. only if more than `max_leaves` distinct texts remain, seeded
//!    spherical k-means groups them into `max_leaves` micro-clusters
//!    (see `micro`): the one approximation, which keeps a micro-cluster's
//!    members together;
//!    above four times `max_leaves` distinct texts, chunks of the corpus
//!    are clustered each on its own and their clusters are the leaves;
//! 3. exact weighted average linkage over the leaves (`linkage`), with the
//!    mean cosine distance between leaves A and B computed exactly from the
//!    sums of their unit vectors: 1 − s_A·s_B / (w_A w_B);
//! 4. a dynamic cut (`cut`) and the typical utterance (`typical`);
//! 5. speakable clusters judged by meaning (the coherence of the members'
//!    vectors), and every utterance of an unspeakable cluster attached to
//!    the nearest speakable one where any is near enough (`speakable.rs`).
//!
//! Memory is O(n d) for the vectors plus `max_leaves`² f64 for the matrix
//! (128 MB at 4000), whatever n is.

use std::collections::HashMap;

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};
use rand::Rng;
use serde::{Deserialize, Serialize};

use super::TextError;
use super::cut::{CutConfig, dynamic_cut};
use super::linkage::average_linkage;
use super::micro::spherical_kmeans;
use super::speakable::{attach, judge, relabel};
use super::tokenize::tokens;

/// How [`cluster_utterances`] groups a fleet's clerk utterances into robot speech (ch. 2.4.2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ClusterConfig {
    /// Most leaves given to exact linkage; above it, micro-clusters.
    pub max_leaves: usize,
    /// Assignment rounds of the micro-clustering k-means; a few suffice, the linkage refines.
    pub kmeans_iters: usize,
    /// Width of the random projection used only for k-means assignment.
    pub kmeans_dims: usize,
    /// Where the linkage tree is cut into clusters.
    pub cut: CutConfig,
    /// A cluster is speakable only with at least this many utterances...
    pub min_speakable_size: usize,
    /// ...and at least this coherence: the mean pairwise cosine of its
    /// members' meaning vectors (LSA ⊕ keywords). Meaning, not word
    /// overlap: long paraphrases of one reply share few words but one
    /// direction in the LSA space.
    pub min_coherence: f32,
    /// An utterance of a cluster that is not speakable joins the speakable
    /// cluster whose mean direction is nearest, if its cosine to it is at
    /// least this; only utterances with no such cluster stay silent. A
    /// clerk who spoke is then learned as speaking (ch. 2's move-only
    /// labels are kept for what is truly unintelligible).
    pub attach_min_cosine: f32,
}

impl Default for ClusterConfig {
    fn default() -> Self {
        Self {
            max_leaves: 4000,
            kmeans_iters: 8,
            kmeans_dims: 128,
            cut: CutConfig::default(),
            min_speakable_size: 2,
            min_coherence: 0.3,
            attach_min_cosine: 0.2,
        }
    }
}

/// A group of utterances with one meaning, and the one the robot says for it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cluster {
    /// Indices into the input texts, ascending.
    pub members: Vec<usize>,
    /// Index into the input texts of the typical utterance.
    pub typical: usize,
    /// Mean pairwise cosine of the members' meaning vectors, measured on
    /// the cluster as the cut formed it (before attachment).
    pub coherence: f32,
    /// False for clusters too small or too incoherent to be robot speech
    /// (ch. 2's "yeah mazzy s ball night hours 515"), and for the cluster of
    /// utterances with no usable vector.
    pub speakable: bool,
}

/// The clusters of one call, and how they were found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Clustering {
    /// Cluster index per input utterance.
    pub labels: Vec<usize>,
    /// The clusters; a label indexes this.
    pub clusters: Vec<Cluster>,
    /// Leaves of the linkage (distinct texts or micro-clusters).
    pub leaves: usize,
    /// True when micro-clusters were used (step 2 above).
    pub approximate: bool,
    /// Utterances moved from an unspeakable cluster into a speakable one.
    pub attached: usize,
    /// Each cluster's mean meaning direction (unit length; zeros for the
    /// cluster of unusable vectors): what a new utterance is assigned by.
    pub centroids: Vec<Vec<f32>>,
}

impl Clustering {
    /// Share of the utterances left in clusters that are not speakable:
    /// the clerk's speech a learner would turn into silence.
    pub fn silent_share(&self) -> f64 {
        let silent: usize = self
            .clusters
            .iter()
            .filter(|c| !c.speakable)
            .map(|c| c.members.len())
            .sum();
        if self.labels.is_empty() {
            0.0
        } else {
            silent as f64 / self.labels.len() as f64
        }
    }
}

/// Clusters `texts`, using `vectors[i]` (e.g. LSA ⊕ keyword vector) as the
/// meaning of `texts[i]`. Zero or non-finite vectors (no known word) are
/// gathered in one unspeakable cluster rather than rejected.
pub fn cluster_utterances<V: AsRef<[f32]>>(
    texts: &[&str],
    vectors: &[V],
    cfg: &ClusterConfig,
    rng: &mut impl Rng,
) -> Result<Clustering, TextError> {
    let d = common_dim(texts, vectors)?;
    let distinct = Distinct::of(texts, vectors, d);
    let (approximate, leaf_of_uniq) = leaves(&distinct, cfg, rng);
    let tree = Tree::link(&distinct, &leaf_of_uniq);
    let (cluster_of_leaf, uniq_members) = cut(&tree, &leaf_of_uniq, cfg);
    let (mut clusters, cores) = judge(&distinct, texts, &uniq_members, cfg);
    let mut cluster_of_uniq: Vec<usize> =
        leaf_of_uniq.iter().map(|&l| cluster_of_leaf[l]).collect();
    let attached = attach(&distinct, &mut clusters, &cores, &mut cluster_of_uniq, cfg);
    let (clusters, labels, centroids) = relabel(distinct, clusters, &cluster_of_uniq, texts.len());
    Ok(Clustering {
        labels,
        clusters,
        leaves: tree.n_leaves,
        approximate,
        attached,
        centroids,
    })
}

/// The vectors' common width; texts and vectors must pair up.
fn common_dim<V: AsRef<[f32]>>(texts: &[&str], vectors: &[V]) -> Result<usize, TextError> {
    if texts.len() != vectors.len() {
        return Err(TextError::LengthMismatch {
            texts: texts.len(),
            vectors: vectors.len(),
        });
    }
    let d = vectors.first().map_or(0, |v| v.as_ref().len());
    if let Some((index, v)) = vectors
        .iter()
        .enumerate()
        .find(|(_, v)| v.as_ref().len() != d)
    {
        return Err(TextError::RaggedVectors {
            index,
            got: v.as_ref().len(),
            expected: d,
        });
    }
    Ok(d)
}

/// Step 1: distinct texts, each with a weight and the sum of the unit
/// vectors of its occurrences.
pub(super) struct Distinct {
    pub(super) d: usize,
    /// The first input index of each distinct text.
    pub(super) first: Vec<usize>,
    /// Occurrences of each distinct text.
    pub(super) weight: Vec<f64>,
    /// Row-major, `d` per distinct text.
    sums: Vec<f32>,
    /// The distinct text of each input, `usize::MAX` for unusable ones.
    pub(super) uniq_of: Vec<usize>,
    /// Inputs whose vector is zero or not finite.
    pub(super) unusable: Vec<usize>,
}

impl Distinct {
    fn of<V: AsRef<[f32]>>(texts: &[&str], vectors: &[V], d: usize) -> Self {
        let mut key_of: HashMap<String, usize> = HashMap::new();
        let mut first: Vec<usize> = Vec::new();
        let mut weight: Vec<f64> = Vec::new();
        let mut sums: Vec<f32> = Vec::new();
        let mut uniq_of = vec![usize::MAX; texts.len()];
        let mut unusable: Vec<usize> = Vec::new();
        for (i, v) in vectors.iter().enumerate() {
            let v = v.as_ref();
            let norm = v.iter().map(|x| x * x).sum::<f32>().sqrt();
            if !(norm.is_finite() && norm > 0.0) {
                unusable.push(i);
                continue;
            }
            let key = tokens(texts[i]).join(" ");
            let u = *key_of.entry(key).or_insert_with(|| {
                first.push(i);
                weight.push(0.0);
                sums.extend(std::iter::repeat_n(0.0, d));
                first.len() - 1
            });
            weight[u] += 1.0;
            for (s, x) in sums[u * d..(u + 1) * d].iter_mut().zip(v) {
                *s += x / norm;
            }
            uniq_of[i] = u;
        }
        Self {
            d,
            first,
            weight,
            sums,
            uniq_of,
            unusable,
        }
    }

    fn len(&self) -> usize {
        self.first.len()
    }

    /// The distinct texts `range` as a corpus of their own (for chunked
    /// clustering: only weights and sums are kept).
    fn part(&self, range: std::ops::Range<usize>) -> Distinct {
        Distinct {
            d: self.d,
            first: self.first[range.clone()].to_vec(),
            weight: self.weight[range.clone()].to_vec(),
            sums: self.sums[range.start * self.d..range.end * self.d].to_vec(),
            uniq_of: Vec::new(),
            unusable: Vec::new(),
        }
    }

    fn sum(&self, u: usize) -> &[f32] {
        &self.sums[u * self.d..(u + 1) * self.d]
    }

    /// The mean of a distinct text's unit vectors.
    pub(super) fn unit(&self, u: usize) -> Vec<f64> {
        self.sum(u)
            .iter()
            .map(|&x| x as f64 / self.weight[u])
            .collect()
    }

    /// The sum S of the W unit vectors of a group of distinct texts, and W.
    pub(super) fn group_sum(&self, um: &[usize]) -> (Vec<f64>, f64) {
        let mut s = vec![0.0f64; self.d];
        let mut w = 0.0;
        for &u in um {
            for (a, &x) in s.iter_mut().zip(self.sum(u)) {
                *a += x as f64;
            }
            w += self.weight[u];
        }
        (s, w)
    }
}

/// Above this many distinct texts per micro-cluster (on average), one
/// k-means over the whole corpus mixes meanings in its groups and the
/// exact linkage cannot undo it: at 200,000 synthetic utterances (about
/// 40 texts a group) typical = majority fell from 0.94 to 0.74. Larger
/// corpora are then clustered in chunks of at most this many texts per
/// micro-cluster, and the chunks' clusters linked again (see [`leaves`]).
const TEXTS_PER_MICRO: usize = 4;

/// Step 2: the leaf of each distinct text, and whether micro-clusters
/// (the one approximation) were needed. Up to `max_leaves` distinct texts
/// each is a leaf; up to [`TEXTS_PER_MICRO`] times that, seeded k-means
/// groups them into `max_leaves` micro-clusters; beyond, the distinct
/// texts are split in order into equal chunks of at most that size, each
/// chunk is clustered as a corpus of its own (micro-clusters, linkage,
/// cut), and its clusters are the leaves of the final linkage: a meaning
/// split over chunks joins again there, far below the cut's least height,
/// while no leaf mixes more than a chunk's clustering would.
fn leaves(distinct: &Distinct, cfg: &ClusterConfig, rng: &mut impl Rng) -> (bool, Vec<usize>) {
    let n_uniq = distinct.len();
    let max = cfg.max_leaves.max(1);
    let approximate = n_uniq > max;
    let leaf_of_uniq: Vec<usize> = if n_uniq > TEXTS_PER_MICRO * max {
        chunk_leaves(distinct, cfg, rng)
    } else if approximate {
        micro_leaves(distinct, cfg, rng)
    } else {
        (0..n_uniq).collect()
    };
    (approximate, leaf_of_uniq)
}

/// Seeded spherical k-means of the distinct texts' mean directions into
/// `max_leaves` micro-clusters.
fn micro_leaves(distinct: &Distinct, cfg: &ClusterConfig, rng: &mut impl Rng) -> Vec<usize> {
    let (n_uniq, d) = (distinct.len(), distinct.d);
    let unit: Vec<f32> = (0..n_uniq)
        .flat_map(|u| {
            let s = distinct.sum(u);
            let nrm = s
                .iter()
                .map(|x| x * x)
                .sum::<f32>()
                .sqrt()
                .max(f32::MIN_POSITIVE);
            s.iter().map(move |x| x / nrm)
        })
        .collect();
    let k = cfg.max_leaves.max(1);
    spherical_kmeans(
        &unit,
        d,
        &distinct.weight,
        k,
        cfg.kmeans_iters,
        cfg.kmeans_dims,
        rng,
    )
}

/// The clusters of equal chunks of the distinct texts as leaves: each
/// chunk goes through micro-clusters, linkage and the cut on its own.
fn chunk_leaves(distinct: &Distinct, cfg: &ClusterConfig, rng: &mut impl Rng) -> Vec<usize> {
    let n_uniq = distinct.len();
    let chunks = n_uniq.div_ceil(TEXTS_PER_MICRO * cfg.max_leaves.max(1));
    let per = n_uniq.div_ceil(chunks);
    let mut leaf_of_uniq = vec![0usize; n_uniq];
    let mut next = 0usize;
    for start in (0..n_uniq).step_by(per) {
        let part = distinct.part(start..(start + per).min(n_uniq));
        let micro = micro_leaves(&part, cfg, rng);
        let tree = Tree::link(&part, &micro);
        let (_, members) = cut(&tree, &micro, cfg);
        for group in members.iter().filter(|g| !g.is_empty()) {
            for &u in group {
                leaf_of_uniq[start + u] = next;
            }
            next += 1;
        }
    }
    leaf_of_uniq
}

/// Step 3: the average-linkage tree over the leaves.
struct Tree {
    n_leaves: usize,
    /// Utterances per leaf.
    leaf_w: Vec<f64>,
    /// Each leaf's own mean cosine distance (0 for a single text).
    spread: Vec<f64>,
    merges: Vec<super::linkage::Merge>,
}

impl Tree {
    /// Exact mean cosine distances between leaves, then linkage.
    fn link(distinct: &Distinct, leaf_of_uniq: &[usize]) -> Self {
        let d = distinct.d;
        let n_leaves = leaf_of_uniq.iter().map(|&l| l + 1).max().unwrap_or(0);
        let mut leaf_sum = Mat::<f64>::zeros(n_leaves, d);
        let mut leaf_w = vec![0.0f64; n_leaves];
        for (u, &l) in leaf_of_uniq.iter().enumerate() {
            leaf_w[l] += distinct.weight[u];
            for j in 0..d {
                leaf_sum[(l, j)] += distinct.sums[u * d + j] as f64;
            }
        }
        let mut gram = Mat::<f64>::zeros(n_leaves, n_leaves);
        matmul(
            gram.as_mut(),
            Accum::Replace,
            leaf_sum.as_ref(),
            leaf_sum.transpose(),
            1.0,
            Par::Seq,
        );
        drop(leaf_sum);
        let mut dist = vec![0.0f64; n_leaves * n_leaves];
        let mut spread = vec![0.0f64; n_leaves];
        for a in 0..n_leaves {
            for b in 0..n_leaves {
                dist[a * n_leaves + b] = (1.0 - gram[(a, b)] / (leaf_w[a] * leaf_w[b])).max(0.0);
            }
            spread[a] = dist[a * n_leaves + a];
        }
        drop(gram);
        let merges = average_linkage(&mut dist, &leaf_w);
        Self {
            n_leaves,
            leaf_w,
            spread,
            merges,
        }
    }
}

/// Step 4: the dynamic cut; the cluster of each leaf and the distinct
/// texts of each cluster.
fn cut(tree: &Tree, leaf_of_uniq: &[usize], cfg: &ClusterConfig) -> (Vec<usize>, Vec<Vec<usize>>) {
    let groups = dynamic_cut(&tree.merges, &tree.leaf_w, &tree.spread, &cfg.cut);
    let mut cluster_of_leaf = vec![0usize; tree.n_leaves];
    for (c, g) in groups.iter().enumerate() {
        for &l in g {
            cluster_of_leaf[l] = c;
        }
    }
    let mut uniq_members: Vec<Vec<usize>> = vec![Vec::new(); groups.len()];
    for (u, &l) in leaf_of_uniq.iter().enumerate() {
        uniq_members[cluster_of_leaf[l]].push(u);
    }
    (cluster_of_leaf, uniq_members)
}
