//! The "without abstraction" baseline of ch. 2.5.1: the nearest training
//! example over raw feature vectors, found with a k-d tree, whose clerk
//! response is replayed as is.

use serde::{Deserialize, Serialize};

/// Leaves hold at most this many points; below it a scan beats splitting.
const LEAF: usize = 16;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
enum Node {
    Leaf {
        start: usize,
        end: usize,
    },
    Split {
        dim: usize,
        value: f32,
        left: usize,
        right: usize,
    },
}

/// An exact nearest-neighbour index (squared Euclidean distance).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KdTree {
    dim: usize,
    /// Points reordered so that every leaf is a contiguous range.
    points: Vec<f32>,
    /// Original index of each reordered point.
    ids: Vec<usize>,
    nodes: Vec<Node>,
}

impl KdTree {
    /// Builds the tree over `points.len() / dim` points. Non-finite
    /// coordinates are treated as 0 so that one broken example cannot
    /// poison every distance.
    pub fn build(points: &[f32], dim: usize) -> Self {
        let dim = dim.max(1);
        let n = points.len() / dim;
        let clean: Vec<f32> = points[..n * dim]
            .iter()
            .map(|&v| if v.is_finite() { v } else { 0.0 })
            .collect();
        let mut order: Vec<usize> = (0..n).collect();
        let mut nodes = Vec::new();
        if n > 0 {
            split(&clean, dim, &mut order, 0, n, &mut nodes);
        }
        let mut pts = Vec::with_capacity(n * dim);
        for &i in &order {
            pts.extend_from_slice(&clean[i * dim..(i + 1) * dim]);
        }
        Self {
            dim,
            points: pts,
            ids: order,
            nodes,
        }
    }

    /// Points in the tree.
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// The tree holds no point.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// The original index of the nearest point and its squared distance;
    /// `None` for an empty tree. Ties go to the lower original index.
    pub fn nearest(&self, q: &[f32]) -> Option<(usize, f32)> {
        if self.nodes.is_empty() {
            return None;
        }
        let q: Vec<f32> = (0..self.dim)
            .map(|d| q.get(d).copied().filter(|v| v.is_finite()).unwrap_or(0.0))
            .collect();
        let mut best = (usize::MAX, f32::INFINITY);
        self.search(0, &q, &mut best);
        Some(best)
    }

    fn search(&self, node: usize, q: &[f32], best: &mut (usize, f32)) {
        match self.nodes[node] {
            Node::Leaf { start, end } => {
                for k in start..end {
                    let p = &self.points[k * self.dim..(k + 1) * self.dim];
                    let d: f32 = p.iter().zip(q).map(|(a, b)| (a - b) * (a - b)).sum();
                    let id = self.ids[k];
                    if d < best.1 || (d == best.1 && id < best.0) {
                        *best = (id, d);
                    }
                }
            }
            Node::Split {
                dim,
                value,
                left,
                right,
            } => {
                let diff = q[dim] - value;
                let (near, far) = if diff < 0.0 {
                    (left, right)
                } else {
                    (right, left)
                };
                self.search(near, q, best);
                if diff * diff <= best.1 {
                    self.search(far, q, best);
                }
            }
        }
    }
}

/// Splits `order[start..end]` at the median of its widest dimension.
fn split(
    points: &[f32],
    dim: usize,
    order: &mut [usize],
    start: usize,
    end: usize,
    nodes: &mut Vec<Node>,
) -> usize {
    let id = nodes.len();
    nodes.push(Node::Leaf { start, end });
    if end - start <= LEAF {
        return id;
    }
    let coord = |i: usize, d: usize| points[i * dim + d];
    let spread = |d: usize| {
        let (lo, hi) = order[start..end]
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &i| {
                (lo.min(coord(i, d)), hi.max(coord(i, d)))
            });
        hi - lo
    };
    let axis = (0..dim)
        .max_by(|&a, &b| spread(a).total_cmp(&spread(b)))
        .unwrap_or(0);
    if spread(axis) <= 0.0 {
        return id; // all points equal: nothing to split
    }
    let mid = start + (end - start) / 2;
    order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
        coord(a, axis).total_cmp(&coord(b, axis))
    });
    let value = coord(order[mid], axis);
    let left = split(points, dim, order, start, mid, nodes);
    let right = split(points, dim, order, mid, end, nodes);
    nodes[id] = Node::Split {
        dim: axis,
        value,
        left,
        right,
    };
    id
}
