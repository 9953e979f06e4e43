//! Row-major f32 matrix helpers: the one matrix product everything uses, and
//! the row-wise softmax.
//!
//! Every matrix in `nn` is a plain row-major `&[f32]`; the product goes
//! through faer's sequential kernel (`Par::Seq`: the fleet trains several
//! models at once on few cores, so one model uses one thread).

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

/// Whether an operand is used as stored or transposed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum T {
    No,
    Yes,
}

/// `c[m, n] (+)= op(a) · op(b)`, where `op(a)` is `m x k` and `op(b)` is
/// `k x n`. Stored shapes: `a` is `m x k` (or `k x m` when transposed), `b` is
/// `k x n` (or `n x k`). `add` accumulates into `c` instead of overwriting.
#[allow(clippy::too_many_arguments)]
pub(crate) fn gemm(
    m: usize,
    k: usize,
    n: usize,
    a: &[f32],
    ta: T,
    b: &[f32],
    tb: T,
    c: &mut [f32],
    add: bool,
) {
    debug_assert_eq!(a.len(), m * k);
    debug_assert_eq!(b.len(), k * n);
    debug_assert_eq!(c.len(), m * n);
    if m == 0 || n == 0 {
        return;
    }
    let lhs = match ta {
        T::No => MatRef::from_row_major_slice(a, m, k),
        T::Yes => MatRef::from_row_major_slice(a, k, m).transpose(),
    };
    let rhs = match tb {
        T::No => MatRef::from_row_major_slice(b, k, n),
        T::Yes => MatRef::from_row_major_slice(b, n, k).transpose(),
    };
    let dst = MatMut::from_row_major_slice_mut(c, m, n);
    let accum = if add { Accum::Add } else { Accum::Replace };
    matmul(dst, accum, lhs, rhs, 1.0f32, Par::Seq);
    clear_upper_simd_state();
}

/// faer's AVX-512 kernels return with the upper vector state dirty; every
/// later SSE instruction in our (baseline x86-64) code then pays a
/// transition penalty. Measured on the DNN-3-AM step: 71 ms without this,
/// 29 ms with it.
#[cfg(target_arch = "x86_64")]
fn clear_upper_simd_state() {
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU supports AVX (checked just above).
        unsafe { std::arch::x86_64::_mm256_zeroupper() };
    }
}

#[cfg(not(target_arch = "x86_64"))]
fn clear_upper_simd_state() {}

/// Softmax of each `width`-long row, in place, shifted by the row maximum so
/// large logits cannot overflow. Must match ONNX `Softmax` to 1e-5.
pub(crate) fn softmax_rows(x: &mut [f32], width: usize) {
    if width == 0 {
        return;
    }
    for row in x.chunks_exact_mut(width) {
        let max = row.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let mut sum = 0.0f32;
        for v in row.iter_mut() {
            let z = *v - max;
            // exp(-80) ~ 1.8e-35 is below anything that matters; lower
            // values would be subnormal, and subnormal arithmetic in the
            // next products runs tens of times slower on x86.
            *v = if z < -80.0 { 0.0 } else { z.exp() };
            sum += *v;
        }
        let inv = 1.0 / sum;
        for v in row.iter_mut() {
            *v *= inv;
        }
    }
}

/// Index of the largest value (the first one on ties); 0 for an empty row.
pub fn argmax(row: &[f32]) -> usize {
    let mut best = 0;
    for (i, v) in row.iter().enumerate() {
        if *v > row[best] {
            best = i;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gemm_matches_naive_for_all_transposes() {
        let (m, k, n) = (3, 4, 2);
        let a: Vec<f32> = (0..m * k).map(|i| i as f32 * 0.5 - 2.0).collect();
        let b: Vec<f32> = (0..k * n).map(|i| 1.0 - i as f32 * 0.25).collect();
        let mut want = vec![0.0f32; m * n];
        for i in 0..m {
            for j in 0..n {
                want[i * n + j] = (0..k).map(|p| a[i * k + p] * b[p * n + j]).sum();
            }
        }
        let transpose = |x: &[f32], r: usize, c: usize| {
            let mut t = vec![0.0; r * c];
            for i in 0..r {
                for j in 0..c {
                    t[j * r + i] = x[i * c + j];
                }
            }
            t
        };
        let at = transpose(&a, m, k);
        let bt = transpose(&b, k, n);
        for (aa, ta) in [(&a, T::No), (&at, T::Yes)] {
            for (bb, tb) in [(&b, T::No), (&bt, T::Yes)] {
                let mut c = vec![1.0f32; m * n];
                gemm(m, k, n, aa, ta, bb, tb, &mut c, false);
                assert_eq!(c, want, "{ta:?} {tb:?}");
                gemm(m, k, n, aa, ta, bb, tb, &mut c, true);
                let twice: Vec<f32> = want.iter().map(|v| 2.0 * v).collect();
                assert_eq!(c, twice);
            }
        }
    }

    #[test]
    fn softmax_rows_sum_to_one_even_for_huge_logits() {
        let mut x = vec![1000.0, 1001.0, 999.0, -5.0, 0.0, 5.0];
        softmax_rows(&mut x, 3);
        for row in x.chunks(3) {
            let s: f32 = row.iter().sum();
            assert!((s - 1.0).abs() < 1e-6);
            assert!(row.iter().all(|v| v.is_finite() && *v > 0.0));
        }
        assert_eq!(argmax(&x[..3]), 1);
        assert_eq!(argmax(&x[3..]), 2);
    }
}
