//! Per-dimension coding of dense inputs into the discrete values naive
//! Bayes counts.

use serde::{Deserialize, Serialize};

/// How one dimension maps a value to a bin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Coder {
    /// Only 0 and 1 were seen: one-hot features keep their meaning.
    Binary,
    /// Cut points (ascending); bin `k` holds values in `[cut[k-1], cut[k])`.
    Cuts(Vec<f32>),
}

impl Coder {
    /// Quantile cuts from training values; NaN values are ignored.
    pub fn fit(values: impl Iterator<Item = f32>, bins: usize) -> Coder {
        let mut v: Vec<f32> = values.filter(|x| x.is_finite()).collect();
        if v.iter().all(|&x| x == 0.0 || x == 1.0) {
            return Coder::Binary;
        }
        v.sort_by(f32::total_cmp);
        let bins = bins.max(2);
        let mut cuts: Vec<f32> = (1..bins)
            .map(|k| v[(k * v.len() / bins).min(v.len() - 1)])
            .collect();
        cuts.dedup();
        // A cut at the minimum would leave bin 0 empty forever.
        cuts.retain(|&c| c > v[0]);
        Coder::Cuts(cuts)
    }

    pub fn bins(&self) -> usize {
        match self {
            Coder::Binary => 2,
            Coder::Cuts(c) => c.len() + 1,
        }
    }

    pub fn code(&self, x: f32) -> usize {
        match self {
            Coder::Binary => usize::from(x >= 0.5),
            Coder::Cuts(_) if x.is_nan() => 0,
            Coder::Cuts(c) => c.partition_point(|&cut| cut <= x),
        }
    }
}
