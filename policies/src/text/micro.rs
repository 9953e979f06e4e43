//! Micro-clusters for corpora too large for one distance matrix: seeded
//! spherical k-means over unit vectors, in a random projection when the
//! vectors are wide.
//!
//! Only the grouping is approximate. The linkage that follows uses each
//! micro-cluster's sum of full-dimensional unit vectors, from which the
//! mean cosine distance between two groups of utterances is exact. The
//! projection (Johnson-Lindenstrauss) only decides who shares a group, and
//! groups are many times more numerous than final clusters.

use faer::linalg::matmul::matmul;
use faer::prelude::{Reborrow, ReborrowMut};
use faer::{Accum, Mat, Par};
use rand::Rng;
use rand::seq::SliceRandom;

/// Rows per block of the assignment product: bounds its scratch memory.
const BLOCK: usize = 4096;

/// Assigns each of the `n` unit rows of `x` (row-major, `d` wide) to one of
/// at most `k` groups; returns a dense group id per row (ids `0..groups`).
pub fn spherical_kmeans(
    x: &[f32],
    d: usize,
    weights: &[f64],
    k: usize,
    iters: usize,
    proj_dims: usize,
    rng: &mut impl Rng,
) -> Vec<usize> {
    let n = weights.len();
    if n == 0 || d == 0 {
        return vec![0; n];
    }
    let k = k.clamp(1, n);
    let p = project(x, d, proj_dims, rng);
    let pd = p.ncols();
    let mut order: Vec<usize> = (0..n).collect();
    order.shuffle(rng);
    let mut c = Mat::<f32>::from_fn(k, pd, |i, j| p[(order[i], j)]);
    let mut assign = vec![0usize; n];
    for it in 0..=iters {
        assign_blocks(&p, &c, &mut assign);
        if it == iters {
            break;
        }
        let mut sums = Mat::<f32>::zeros(k, pd);
        for (i, &g) in assign.iter().enumerate() {
            for j in 0..pd {
                sums[(g, j)] += weights[i] as f32 * p[(i, j)];
            }
        }
        for g in 0..k {
            let norm = sums.row(g).norm_l2();
            if norm > 0.0 {
                for j in 0..pd {
                    c[(g, j)] = sums[(g, j)] / norm;
                }
            }
        }
    }
    // Renumber densely: empty groups vanish.
    let mut id = vec![usize::MAX; k];
    let mut next = 0;
    for a in &mut assign {
        if id[*a] == usize::MAX {
            id[*a] = next;
            next += 1;
        }
        *a = id[*a];
    }
    assign
}

/// Rows of `x` as an `n x p` matrix: a scaled Gaussian projection when
/// `d > proj_dims`, renormalised so the dot product stays a cosine.
fn project(x: &[f32], d: usize, proj_dims: usize, rng: &mut impl Rng) -> Mat<f32> {
    let n = x.len() / d;
    if d <= proj_dims || proj_dims == 0 {
        return Mat::from_fn(n, d, |i, j| x[i * d + j]);
    }
    let r = Mat::<f32>::from_fn(
        d,
        proj_dims,
        |_, _| {
            if rng.random::<bool>() { 1.0 } else { -1.0 }
        },
    );
    let mut out = Mat::<f32>::zeros(n, proj_dims);
    for start in (0..n).step_by(BLOCK) {
        let end = (start + BLOCK).min(n);
        let xb = Mat::<f32>::from_fn(end - start, d, |i, j| x[(start + i) * d + j]);
        let mut ob = out.as_mut().subrows_mut(start, end - start);
        matmul(
            ob.rb_mut(),
            Accum::Replace,
            xb.as_ref(),
            r.as_ref(),
            1.0,
            Par::Seq,
        );
        for i in 0..end - start {
            let norm = ob.rb().row(i).norm_l2();
            if norm > 0.0 {
                for j in 0..proj_dims {
                    ob[(i, j)] /= norm;
                }
            }
        }
    }
    out
}

fn assign_blocks(p: &Mat<f32>, c: &Mat<f32>, assign: &mut [usize]) {
    let n = p.nrows();
    let k = c.nrows();
    let mut scores = Mat::<f32>::zeros(BLOCK.min(n), k);
    for start in (0..n).step_by(BLOCK) {
        let len = (start + BLOCK).min(n) - start;
        let mut s = scores.as_mut().subrows_mut(0, len);
        let pb = p.as_ref().subrows(start, len);
        matmul(
            s.rb_mut(),
            Accum::Replace,
            pb,
            c.as_ref().transpose(),
            1.0,
            Par::Seq,
        );
        for i in 0..len {
            let mut best = (0, f32::NEG_INFINITY);
            for g in 0..k {
                let v = s[(i, g)];
                if v > best.1 {
                    best = (g, v);
                }
            }
            assign[start + i] = best.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Three well separated directions in 50 dims, with noise: k = 3 finds
    /// them (in a 16-dim projection), and the same seed gives the same ids.
    #[test]
    fn separates_directions_through_a_projection() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let d = 50;
        let mut x = Vec::new();
        let mut truth = Vec::new();
        for i in 0..90 {
            let g = i % 3;
            let mut v: Vec<f32> = (0..d).map(|_| rng.random::<f32>() * 0.2).collect();
            for j in 0..10 {
                v[g * 10 + j] += 1.0;
            }
            let nrm = v.iter().map(|a| a * a).sum::<f32>().sqrt();
            x.extend(v.iter().map(|a| a / nrm));
            truth.push(g);
        }
        let w = vec![1.0; 90];
        let run =
            |seed| spherical_kmeans(&x, d, &w, 3, 10, 16, &mut ChaCha8Rng::seed_from_u64(seed));
        let a = run(1);
        assert_eq!(a, run(1));
        for i in 0..90 {
            for j in 0..90 {
                assert_eq!(a[i] == a[j], truth[i] == truth[j]);
            }
        }
    }
}
