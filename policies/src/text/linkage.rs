//! Exact weighted average linkage (UPGMA) by the nearest-neighbour chain:
//! O(n²) time, one n x n distance matrix.
//!
//! Written here rather than calling `kodama` because the leaves carry
//! weights (collapsed duplicate texts, micro-clusters), which kodama's
//! `linkage` cannot take: with weights the Lance-Williams update
//! d(A∪B, C) = (w_A d(A,C) + w_B d(B,C)) / (w_A + w_B) gives exactly the
//! mean distance over all underlying utterance pairs. kodama (a fastcluster
//! port) is the oracle in the tests for unit weights.

/// One merge; node ids are leaves `0..n`, then `n + i` for merge `i`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Merge {
    /// The first node joined.
    pub a: usize,
    /// The second node joined.
    pub b: usize,
    /// The join's average cosine distance.
    pub height: f64,
    /// Utterances under the new node (leaves carry their counts).
    pub weight: f64,
}

/// Average linkage of `n` leaves with weights, from a full row-major
/// `n x n` distance matrix that is overwritten. Returns `n - 1` merges, the
/// last one being the root. Reducibility of average linkage makes every
/// path from a leaf to the root non-decreasing in height.
pub fn average_linkage(dist: &mut [f64], weights: &[f64]) -> Vec<Merge> {
    let n = weights.len();
    debug_assert_eq!(dist.len(), n * n);
    let mut w = weights.to_vec();
    let mut active = vec![true; n];
    let mut node: Vec<usize> = (0..n).collect();
    let mut merges: Vec<Merge> = Vec::with_capacity(n.saturating_sub(1));
    let mut chain: Vec<usize> = Vec::new();
    let mut cursor = 0;
    while merges.len() + 1 < n {
        if chain.is_empty() {
            while !active[cursor] {
                cursor += 1;
            }
            chain.push(cursor);
        }
        let (a, b, h) = loop {
            let a = chain[chain.len() - 1];
            let prev = (chain.len() >= 2).then(|| chain[chain.len() - 2]);
            // Prefer the previous chain element on ties, so the chain ends.
            let (mut best, mut bd) = match prev {
                Some(p) => (p, dist[a * n + p]),
                None => (usize::MAX, f64::INFINITY),
            };
            for c in 0..n {
                if active[c] && c != a && dist[a * n + c] < bd {
                    best = c;
                    bd = dist[a * n + c];
                }
            }
            if Some(best) == prev {
                break (a, best, bd);
            }
            chain.push(best);
        };
        chain.truncate(chain.len() - 2);
        let (wa, wb) = (w[a], w[b]);
        for c in 0..n {
            if active[c] && c != a && c != b {
                let d = (wa * dist[a * n + c] + wb * dist[b * n + c]) / (wa + wb);
                dist[b * n + c] = d;
                dist[c * n + b] = d;
            }
        }
        active[a] = false;
        merges.push(Merge {
            a: node[a],
            b: node[b],
            height: h,
            weight: wa + wb,
        });
        node[b] = n + merges.len() - 1;
        w[b] = wa + wb;
    }
    merges
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn points(n: usize, seed: u64) -> Vec<[f64; 3]> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| [rng.random(), rng.random(), rng.random()])
            .collect()
    }

    fn full(p: &[[f64; 3]]) -> Vec<f64> {
        let n = p.len();
        let mut d = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                d[i * n + j] = (0..3)
                    .map(|k| (p[i][k] - p[j][k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
            }
        }
        d
    }

    #[test]
    fn unit_weights_match_kodama_average() {
        let p = points(60, 4);
        let n = p.len();
        let mut d = full(&p);
        let mut condensed = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                condensed.push(d[i * n + j]);
            }
        }
        let mut ours: Vec<f64> = average_linkage(&mut d, &vec![1.0; n])
            .iter()
            .map(|m| m.height)
            .collect();
        let dend = kodama::linkage(&mut condensed, n, kodama::Method::Average);
        let mut theirs: Vec<f64> = dend.steps().iter().map(|s| s.dissimilarity).collect();
        ours.sort_by(f64::total_cmp);
        theirs.sort_by(f64::total_cmp);
        assert_eq!(ours.len(), theirs.len());
        for (a, b) in ours.iter().zip(&theirs) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
    }

    #[test]
    fn weights_equal_expanded_duplicates() {
        // Leaf 0 stands for three identical points: same heights above 0 as
        // linking the expanded set.
        let p = points(8, 5);
        let mut expanded = vec![p[0], p[0], p[0]];
        expanded.extend_from_slice(&p[1..]);
        let mut w = vec![1.0; p.len()];
        w[0] = 3.0;
        let mut hw: Vec<f64> = average_linkage(&mut full(&p), &w)
            .iter()
            .map(|m| m.height)
            .collect();
        let mut he: Vec<f64> = average_linkage(&mut full(&expanded), &[1.0; 10])
            .iter()
            .map(|m| m.height)
            .filter(|&h| h > 0.0)
            .collect();
        hw.sort_by(f64::total_cmp);
        he.sort_by(f64::total_cmp);
        assert_eq!(hw.len(), he.len());
        for (a, b) in hw.iter().zip(&he) {
            assert!((a - b).abs() < 1e-9);
        }
    }

    #[test]
    fn tiny_inputs() {
        assert!(average_linkage(&mut [], &[]).is_empty());
        assert!(average_linkage(&mut [0.0], &[1.0]).is_empty());
        let m = average_linkage(&mut [0.0, 2.0, 2.0, 0.0], &[1.0, 1.0]);
        assert_eq!(
            m,
            [Merge {
                a: 1,
                b: 0,
                height: 2.0,
                weight: 2.0
            }]
        );
    }
}
