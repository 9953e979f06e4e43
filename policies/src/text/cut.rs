//! Dynamic cut of an average-linkage tree into flat clusters, with no
//! fixed cluster count (after Langfelder et al.'s dynamic tree cut, thesis
//! ref. 71, in a simpler top-down form).
//!
//! Walking down from the root, a node is split into its two branches when
//! it joins them above `max_height`, or, between `min_height` and
//! `max_height`, when both branches are substantial (weight at least
//! `min_size`) and each is much tighter than their join (the join height
//! exceeds both branch heights by `min_gap`). So a branch that is a clear
//! compact group becomes a cluster at whatever height it forms, instead of
//! all clusters sharing one static height.

use serde::{Deserialize, Serialize};

use super::linkage::Merge;

/// Cut parameters, all in cosine distance (0 = same direction).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CutConfig {
    /// Below this join height a node is never split: its texts mean the same.
    pub min_height: f64,
    /// Above this join height a node is always split: its texts cannot mean the same.
    pub max_height: f64,
    /// How much tighter than their join both branches must be to split in between.
    pub min_gap: f64,
    /// The weight (utterances) each branch needs to be split off in between.
    pub min_size: f64,
}

impl Default for CutConfig {
    fn default() -> Self {
        Self {
            min_height: 0.25,
            max_height: 0.6,
            min_gap: 0.2,
            min_size: 2.0,
        }
    }
}

/// Flat clusters as lists of leaves, in order of their smallest leaf.
/// `leaf_height` is each leaf's own spread (0 for a single text).
pub fn dynamic_cut(
    merges: &[Merge],
    leaf_weight: &[f64],
    leaf_height: &[f64],
    cfg: &CutConfig,
) -> Vec<Vec<usize>> {
    let n = leaf_weight.len();
    if n == 0 {
        return Vec::new();
    }
    let height = |x: usize| {
        if x < n {
            leaf_height[x]
        } else {
            merges[x - n].height
        }
    };
    let weight = |x: usize| {
        if x < n {
            leaf_weight[x]
        } else {
            merges[x - n].weight
        }
    };
    let root = n + merges.len() - 1;
    let mut out: Vec<Vec<usize>> = Vec::new();
    let mut stack = vec![root];
    while let Some(x) = stack.pop() {
        if x < n {
            out.push(vec![x]);
            continue;
        }
        let m = merges[x - n];
        let split = if m.height > cfg.max_height {
            true
        } else if m.height <= cfg.min_height {
            false
        } else {
            let big = weight(m.a) >= cfg.min_size && weight(m.b) >= cfg.min_size;
            big && m.height - height(m.a).max(height(m.b)) >= cfg.min_gap
        };
        if split {
            stack.push(m.a);
            stack.push(m.b);
        } else {
            out.push(leaves_of(x, n, merges));
        }
    }
    for c in &mut out {
        c.sort_unstable();
    }
    out.sort_unstable_by_key(|c| c[0]);
    out
}

fn leaves_of(x: usize, n: usize, merges: &[Merge]) -> Vec<usize> {
    let mut out = Vec::new();
    let mut stack = vec![x];
    while let Some(y) = stack.pop() {
        if y < n {
            out.push(y);
        } else {
            stack.push(merges[y - n].a);
            stack.push(merges[y - n].b);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m(a: usize, b: usize, height: f64, weight: f64) -> Merge {
        Merge {
            a,
            b,
            height,
            weight,
        }
    }

    /// Leaves 0-2 tight at 0.1-0.15, leaves 3-4 tight at 0.1, joined at
    /// 0.6 (below max_height but far above both): two clusters. Leaf 5 joins
    /// everything at 0.95: its own cluster.
    #[test]
    fn splits_compact_branches_and_isolates_outliers() {
        let merges = [
            m(0, 1, 0.1, 2.0),
            m(6, 2, 0.15, 3.0),
            m(3, 4, 0.1, 2.0),
            m(7, 8, 0.6, 5.0),
            m(9, 5, 0.95, 6.0),
        ];
        let cfg = CutConfig {
            max_height: 0.8,
            min_gap: 0.3,
            ..CutConfig::default()
        };
        let c = dynamic_cut(&merges, &[1.0; 6], &[0.0; 6], &cfg);
        assert_eq!(c, vec![vec![0, 1, 2], vec![3, 4], vec![5]]);
        // The static part alone (no gap rule) would keep 0-4 together.
        let no_gap = CutConfig {
            min_gap: f64::INFINITY,
            ..cfg
        };
        let c = dynamic_cut(&merges, &[1.0; 6], &[0.0; 6], &no_gap);
        assert_eq!(c, vec![vec![0, 1, 2, 3, 4], vec![5]]);
    }

    /// A gradual chain (each join a little above the last) stays one
    /// cluster under max_height (0.6): no jump, no split.
    #[test]
    fn gradual_chain_is_not_split() {
        let merges = [m(0, 1, 0.3, 2.0), m(2, 3, 0.35, 2.0), m(4, 5, 0.45, 4.0)];
        let c = dynamic_cut(&merges, &[1.0; 4], &[0.0; 4], &CutConfig::default());
        assert_eq!(c, vec![vec![0, 1, 2, 3]]);
        assert_eq!(
            dynamic_cut(&[], &[1.0], &[0.0], &CutConfig::default()),
            vec![vec![0]]
        );
        assert!(dynamic_cut(&[], &[], &[], &CutConfig::default()).is_empty());
    }
}
