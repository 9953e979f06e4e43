//! Per-dimension coding of dense inputs into the discrete values naive
//! Bayes counts.
//!
//! A value "appears" (the term `t_ik` of eq. 2.4.2 is present) when it is a
//! 1 of a one-hot or a non-zero finite value of a continuous dimension; an
//! absent term (no speech, landmark not this one) is no evidence at all, so
//! only appearing terms are binned and scored.

use serde::{Deserialize, Serialize};

/// How one dimension maps a value to a bin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Coder {
    /// Only 0 and 1 were seen: one-hot features keep their meaning.
    Binary,
    /// Cut points (ascending) over the values that appear; bin `k` holds
    /// values in `[cut[k-1], cut[k])`.
    Cuts(Vec<f32>),
}

impl Coder {
    /// Quantile cuts from the training values that appear (non-zero,
    /// finite), so that a dimension that is mostly zero (silent steps)
    /// still splits its real values into `bins` parts.
    pub fn fit(values: impl Iterator<Item = f32>, bins: usize) -> Coder {
        let mut v: Vec<f32> = values.filter(|x| x.is_finite()).collect();
        if v.iter().all(|&x| x == 0.0 || x == 1.0) {
            return Coder::Binary;
        }
        v.retain(|&x| x != 0.0);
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

    /// Bins a term that appears can fall in.
    pub fn bins(&self) -> usize {
        match self {
            Coder::Binary => 1,
            Coder::Cuts(c) => c.len() + 1,
        }
    }

    /// The bin of `x`, or `None` when the term does not appear (0, NaN, or
    /// below one half for a one-hot).
    pub fn code(&self, x: f32) -> Option<usize> {
        match self {
            Coder::Binary => (x >= 0.5).then_some(0),
            Coder::Cuts(_) if x == 0.0 || !x.is_finite() => None,
            Coder::Cuts(c) => Some(c.partition_point(|&cut| cut <= x)),
        }
    }
}
