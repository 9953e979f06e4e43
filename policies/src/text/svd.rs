//! Truncated SVD of the sparse TF-IDF matrix: randomized range finder with
//! power iterations (Halko, Martinsson & Tropp 2011, alg. 4.4 + 5.1), and
//! the exact full spectrum of a small matrix for the `Dim::Share` rule.
//!
//! Randomized rather than faer's Lanczos `partial_svd`: its cost is a fixed
//! number of sparse products and thin QRs (predictable at fleet scale), and
//! Lanczos was seen to hang on topic-structured (near-repeated) spectra.

use faer::linalg::matmul::matmul;
use faer::sparse::linalg::matmul::sparse_dense_matmul;
use faer::sparse::{SparseRowMatRef, SymbolicSparseRowMatRef};
use faer::{Accum, Mat, Par, Side};
use rand::Rng;

use super::TextError;
use super::tfidf::Csr;

/// Top right singular vectors (columns of `v`, ncols x k) and values.
pub struct Truncated {
    /// Largest first.
    pub singular_values: Vec<f64>,
    /// One column per kept singular value.
    pub v: Mat<f64>,
}

fn view(a: &Csr) -> SparseRowMatRef<'_, usize, f64> {
    let sym = SymbolicSparseRowMatRef::new_checked(a.nrows, a.ncols, &a.row_ptr, None, &a.col_idx);
    SparseRowMatRef::new(sym, &a.vals)
}

fn gaussian(rng: &mut impl Rng) -> f64 {
    // Box-Muller; 1 - u keeps the log finite.
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

fn orthonormal(y: &Mat<f64>) -> Mat<f64> {
    y.qr().compute_thin_Q()
}

/// Randomized truncated SVD of `a` keeping `k` components, with
/// `oversample` extra probe vectors and `power_iters` QR-stabilised power
/// iterations. `k` is clamped to min(rows, cols).
pub fn randomized_svd(
    a: &Csr,
    k: usize,
    oversample: usize,
    power_iters: usize,
    rng: &mut impl Rng,
) -> Result<Truncated, TextError> {
    let (n, m) = (a.nrows, a.ncols);
    let k = k.min(n).min(m);
    if k == 0 {
        return Err(TextError::InvalidConfig("SVD of an empty matrix".into()));
    }
    let l = (k + oversample).min(n).min(m);
    let a = view(a);
    let omega = Mat::from_fn(m, l, |_, _| gaussian(rng));
    let mut y = Mat::<f64>::zeros(n, l);
    sparse_dense_matmul(y.as_mut(), Accum::Replace, a, omega.as_ref(), 1.0, Par::Seq);
    let mut q = orthonormal(&y);
    let mut z = Mat::<f64>::zeros(m, l);
    for _ in 0..power_iters {
        sparse_dense_matmul(
            z.as_mut(),
            Accum::Replace,
            a.transpose(),
            q.as_ref(),
            1.0,
            Par::Seq,
        );
        let qz = orthonormal(&z);
        sparse_dense_matmul(y.as_mut(), Accum::Replace, a, qz.as_ref(), 1.0, Par::Seq);
        q = orthonormal(&y);
    }
    drop(y);
    // Bᵀ = Aᵀ Q (m x l); its left singular vectors are A's right ones.
    sparse_dense_matmul(
        z.as_mut(),
        Accum::Replace,
        a.transpose(),
        q.as_ref(),
        1.0,
        Par::Seq,
    );
    drop(q);
    let svd = z
        .thin_svd()
        .map_err(|e| TextError::Numerical(format!("{e:?}")))?;
    let u = svd.U();
    let s = svd.S().column_vector();
    let mut v = Mat::<f64>::zeros(m, k);
    for c in 0..k {
        // Sign convention: largest-magnitude entry positive, so the basis is
        // a function of the data and the seed only.
        let col = u.col(c);
        let mut best = 0.0f64;
        for i in 0..m {
            if col[i].abs() > best.abs() {
                best = col[i];
            }
        }
        let sign = if best < 0.0 { -1.0 } else { 1.0 };
        for i in 0..m {
            v[(i, c)] = sign * col[i];
        }
    }
    Ok(Truncated {
        singular_values: (0..k).map(|i| s[i]).collect(),
        v,
    })
}

/// All singular values of `a`, largest first, from the eigenvalues of the
/// Gram matrix of its smaller side. Errors when that side exceeds `limit`.
pub fn full_spectrum(a: &Csr, limit: usize) -> Result<Vec<f64>, TextError> {
    let small = a.nrows.min(a.ncols);
    if small > limit {
        return Err(TextError::ShareSpectrumTooLarge {
            rows: a.nrows,
            cols: a.ncols,
            limit,
        });
    }
    let g = if a.nrows <= a.ncols {
        row_gram(a)
    } else {
        col_gram(a)
    };
    let ev = g
        .self_adjoint_eigenvalues(Side::Lower)
        .map_err(|e| TextError::Numerical(format!("{e:?}")))?;
    let mut s: Vec<f64> = ev.into_iter().map(|x| x.max(0.0).sqrt()).collect();
    s.sort_unstable_by(|x, y| y.total_cmp(x));
    Ok(s)
}

fn row_gram(a: &Csr) -> Mat<f64> {
    let n = a.nrows;
    let mut g = Mat::<f64>::zeros(n, n);
    let mut dense = vec![0.0; a.ncols];
    for i in 0..n {
        let (ci, vi) = a.row(i);
        for (&c, &v) in ci.iter().zip(vi) {
            dense[c] = v;
        }
        for j in i..n {
            let (cj, vj) = a.row(j);
            let d: f64 = cj.iter().zip(vj).map(|(&c, &v)| dense[c] * v).sum();
            g[(j, i)] = d;
            g[(i, j)] = d;
        }
        for &c in ci {
            dense[c] = 0.0;
        }
    }
    g
}

fn col_gram(a: &Csr) -> Mat<f64> {
    let m = a.ncols;
    let mut g = Mat::<f64>::zeros(m, m);
    for i in 0..a.nrows {
        let (c, v) = a.row(i);
        for (&p, &x) in c.iter().zip(v) {
            for (&q, &y) in c.iter().zip(v) {
                g[(p, q)] += x * y;
            }
        }
    }
    g
}

/// Dense product helper for callers that project rows onto the basis.
pub fn dense_matmul(lhs: &Mat<f64>, rhs: &Mat<f64>) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(lhs.nrows(), rhs.ncols());
    matmul(
        out.as_mut(),
        Accum::Replace,
        lhs.as_ref(),
        rhs.as_ref(),
        1.0,
        Par::Seq,
    );
    out
}

/// Smallest k whose leading singular values reach `share` of their sum
/// (the "share" rule of Wild et al., thesis ref. 142); at least 1.
pub fn share_dim(singular_values: &[f64], share: f64) -> usize {
    let total: f64 = singular_values.iter().sum();
    if total <= 0.0 {
        return 1;
    }
    let mut acc = 0.0;
    for (i, s) in singular_values.iter().enumerate() {
        acc += s;
        if acc >= share * total - 1e-12 * total {
            return i + 1;
        }
    }
    singular_values.len().max(1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// A sparse-ish 40 x 30 matrix with a decaying spectrum.
    fn sample() -> Csr {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut a = Csr {
            nrows: 40,
            ncols: 30,
            row_ptr: vec![0],
            ..Csr::default()
        };
        for i in 0..40 {
            for j in 0..30 {
                let topic = (i % 4) == (j % 4);
                let keep = rng.random::<f64>() < if topic { 0.6 } else { 0.08 };
                if keep {
                    a.col_idx.push(j);
                    a.vals
                        .push(rng.random::<f64>() + if topic { 1.0 } else { 0.0 });
                }
            }
            a.row_ptr.push(a.col_idx.len());
        }
        a
    }

    fn dense(a: &Csr) -> Mat<f64> {
        let mut d = Mat::<f64>::zeros(a.nrows, a.ncols);
        for i in 0..a.nrows {
            let (c, v) = a.row(i);
            for (&j, &x) in c.iter().zip(v) {
                d[(i, j)] = x;
            }
        }
        d
    }

    #[test]
    fn matches_dense_svd_singular_values() {
        let a = sample();
        let exact = dense(&a).singular_values().unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let t = randomized_svd(&a, 6, 10, 4, &mut rng).unwrap();
        for (i, s) in t.singular_values.iter().enumerate() {
            assert!(
                (s - exact[i]).abs() < 1e-4,
                "sigma {i}: {s} vs {}",
                exact[i]
            );
        }
        // A V = U S: columns of A v_i have norm sigma_i.
        let av = dense_matmul(&dense(&a), &t.v);
        for i in 0..6 {
            let nrm = av.col(i).norm_l2();
            assert!((nrm - t.singular_values[i]).abs() < 1e-4);
        }
        let spec = full_spectrum(&a, 100).unwrap();
        for i in 0..exact.len() {
            assert!((spec[i] - exact[i]).abs() < 1e-6);
        }
    }

    #[test]
    fn seeded_runs_are_identical_and_k_is_clamped() {
        let a = sample();
        let r1 = randomized_svd(&a, 5, 5, 2, &mut ChaCha8Rng::seed_from_u64(3)).unwrap();
        let r2 = randomized_svd(&a, 5, 5, 2, &mut ChaCha8Rng::seed_from_u64(3)).unwrap();
        assert_eq!(r1.singular_values, r2.singular_values);
        assert_eq!(r1.v, r2.v);
        let big = randomized_svd(&a, 500, 5, 1, &mut ChaCha8Rng::seed_from_u64(3)).unwrap();
        assert_eq!(big.v.ncols(), 30);
    }

    #[test]
    fn share_rule_and_spectrum_limit() {
        assert_eq!(share_dim(&[4.0, 3.0, 2.0, 1.0], 0.5), 2);
        assert_eq!(share_dim(&[4.0, 3.0, 2.0, 1.0], 0.4), 1);
        assert_eq!(share_dim(&[4.0, 3.0, 2.0, 1.0], 1.0), 4);
        assert_eq!(share_dim(&[], 0.5), 1);
        let a = sample();
        assert!(matches!(
            full_spectrum(&a, 10),
            Err(TextError::ShareSpectrumTooLarge { .. })
        ));
    }
}
