//! NB-1 and NB-3 (ch. 2.4.4.3, eq. 2.4.2): naive Bayes over the joint state
//! vector, each feature weighted by its gain ratio so that the features
//! that tell robot actions apart count for more.
//!
//! Dense inputs are discretized per dimension: dimensions that only ever
//! hold 0 or 1 (one-hots) stay binary, others are cut at training
//! quantiles. NB-3 is the same model over the concatenated three steps.
//!
//! Three choices keep hundreds of correlated dimensions from drowning the
//! class prior (which made "no action", a broad class, never win):
//! only the terms that appear are scored (eq. 2.4.2 multiplies over the
//! terms of `v_i`; an all-zero utterance has none), a feature's weight is
//! shared out over its dimensions so that a 300-dimensional utterance
//! counts as one feature rather than 300, and one overall evidence scale
//! is chosen on held-out training rows (see [`ScaleCriterion`]: by default so that
//! the model acts as often as the clerks did there).

mod discretize;
mod gain;
mod scale;

use std::ops::Range;

use serde::{Deserialize, Serialize};

pub use discretize::Coder;
pub use gain::gain_ratio;
pub use scale::ScaleCriterion;

/// Fitting parameters of the naive Bayes predictors (NB-1, NB-3 of table 3.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NbConfig {
    /// Bins for a continuous dimension.
    pub bins: usize,
    /// Laplace smoothing count, so an unseen value never zeroes a class.
    pub alpha: f64,
    /// Dimension ranges that form one feature of eq. 2.4.2 and share one
    /// weight (e.g. the utterance vector). Dimensions outside every group
    /// are features of their own.
    pub groups: Vec<Range<usize>>,
    /// Share of the training rows (the last ones; callers pass rows in
    /// session order, so these are whole sessions) held out to choose the
    /// evidence scale. 0 keeps the scale at 1.
    pub holdout: f64,
    /// What the scale is chosen by (class 0 must be "no action").
    #[serde(default)]
    pub criterion: ScaleCriterion,
}

impl Default for NbConfig {
    fn default() -> Self {
        Self {
            bins: 4,
            alpha: 1.0,
            groups: Vec::new(),
            holdout: 0.2,
            criterion: ScaleCriterion::default(),
        }
    }
}

/// Why a naive Bayes model could not be fitted.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum NbError {
    /// No examples to count.
    #[error("no training examples")]
    Empty,
    /// The flat input is not examples x dimension.
    #[error("{x} input values for {n} examples of dimension {dim}")]
    Shape {
        /// Input values given.
        x: usize,
        /// Examples.
        n: usize,
        /// Dimension of each.
        dim: usize,
    },
    /// A label outside the class count.
    #[error("label {label} of example {index} is not below the class count {classes}")]
    Label {
        /// The example.
        index: usize,
        /// Its label.
        label: u32,
        /// The class count.
        classes: usize,
    },
    /// A feature group reaching past the input.
    #[error("group {start}..{end} lies outside the input dimension {dim}")]
    Group {
        /// First dimension of the group.
        start: usize,
        /// One past its last dimension.
        end: usize,
        /// The input's dimension.
        dim: usize,
    },
}

/// A trained classifier.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NaiveBayes {
    dim: usize,
    classes: usize,
    coders: Vec<Coder>,
    /// Offsets of each dimension's bins in a class row of `log_lik`.
    offsets: Vec<usize>,
    row: usize,
    log_prior: Vec<f64>,
    /// `[class][offset(dim) + bin]`: log P(term appears in bin | class),
    /// smoothed.
    log_lik: Vec<f32>,
    /// Weight of each dimension: its feature's gain-ratio weight shared
    /// out over the feature's dimensions, times the evidence scale.
    weights: Vec<f32>,
}

impl NaiveBayes {
    /// Fits on `n` rows of `dim` values in `x` with labels `y < classes`.
    pub fn fit(
        x: &[f32],
        dim: usize,
        y: &[u32],
        classes: usize,
        cfg: &NbConfig,
    ) -> Result<Self, NbError> {
        let n = y.len();
        if n == 0 {
            return Err(NbError::Empty);
        }
        if x.len() != n * dim {
            return Err(NbError::Shape { x: x.len(), n, dim });
        }
        if let Some((index, &label)) = y.iter().enumerate().find(|(_, l)| **l as usize >= classes) {
            return Err(NbError::Label {
                index,
                label,
                classes,
            });
        }
        if let Some(g) = cfg.groups.iter().find(|g| g.end > dim || g.start > g.end) {
            return Err(NbError::Group {
                start: g.start,
                end: g.end,
                dim,
            });
        }
        let held = scale::held_out(n, cfg.holdout);
        let s = if held > 0 {
            let probe = Self::build(&x[..(n - held) * dim], dim, &y[..n - held], classes, cfg);
            scale::choose(
                &probe,
                &x[(n - held) * dim..],
                &y[n - held..],
                cfg.criterion,
            )
        } else {
            1.0
        };
        let mut nb = Self::build(x, dim, y, classes, cfg);
        nb.weights.iter_mut().for_each(|w| *w *= s as f32);
        Ok(nb)
    }

    /// Counts and weights on checked input, at evidence scale 1.
    fn build(x: &[f32], dim: usize, y: &[u32], classes: usize, cfg: &NbConfig) -> Self {
        let n = y.len();
        let coders: Vec<Coder> = (0..dim)
            .map(|d| Coder::fit((0..n).map(|i| x[i * dim + d]), cfg.bins))
            .collect();
        let mut offsets = Vec::with_capacity(dim);
        let mut row = 0;
        for c in &coders {
            offsets.push(row);
            row += c.bins();
        }
        let mut counts = vec![0u32; classes * row];
        let mut class_n = vec![0usize; classes];
        for i in 0..n {
            let c = y[i] as usize;
            class_n[c] += 1;
            let base = c * row;
            for d in 0..dim {
                if let Some(b) = coders[d].code(x[i * dim + d]) {
                    counts[base + offsets[d] + b] += 1;
                }
            }
        }
        // The last value of a dimension is "absent": the rows of the class
        // where the term did not appear.
        let ratios: Vec<f64> = (0..dim)
            .map(|d| {
                let b = coders[d].bins();
                gain_ratio(classes, b + 1, |c, v| {
                    let seen = &counts[c * row + offsets[d]..c * row + offsets[d] + b];
                    if v < b {
                        seen[v] as f64
                    } else {
                        class_n[c] as f64 - seen.iter().map(|&k| k as f64).sum::<f64>()
                    }
                })
            })
            .collect();
        let weights = group_weights(&ratios, &cfg.groups);
        let total = n as f64 + cfg.alpha * classes as f64;
        let log_prior = class_n
            .iter()
            .map(|&k| ((k as f64 + cfg.alpha) / total).ln())
            .collect();
        let mut log_lik = vec![0f32; classes * row];
        for c in 0..classes {
            for d in 0..dim {
                let b = coders[d].bins();
                let denom = class_n[c] as f64 + cfg.alpha * (b + 1) as f64;
                for v in 0..b {
                    let k = c * row + offsets[d] + v;
                    log_lik[k] = ((counts[k] as f64 + cfg.alpha) / denom).ln() as f32;
                }
            }
        }
        Self {
            dim,
            classes,
            coders,
            offsets,
            row,
            log_prior,
            log_lik,
            weights,
        }
    }

    /// Input dimension the model was fitted on.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Classes it predicts.
    pub fn classes(&self) -> usize {
        self.classes
    }

    /// The weight of each input dimension (see the field).
    pub fn weights(&self) -> &[f32] {
        &self.weights
    }

    /// `(dimension, index into a class row of log_lik)` of the terms of
    /// `x` that appear. A wrong length reads missing values as absent.
    fn present(&self, x: &[f32]) -> Vec<(usize, usize)> {
        (0..self.dim)
            .filter_map(|d| {
                let b = self.coders[d].code(x.get(d).copied().unwrap_or(0.0))?;
                Some((d, self.offsets[d] + b))
            })
            .collect()
    }

    /// The log prior of `class` and each dimension's weighted
    /// log-likelihood for `x` (0 for an absent term): the terms whose sum
    /// is the class score, to see which features decide a prediction.
    /// `None` for a class out of range.
    pub fn contributions(&self, x: &[f32], class: usize) -> Option<(f64, Vec<f64>)> {
        if class >= self.classes {
            return None;
        }
        let base = class * self.row;
        let mut terms = vec![0.0; self.dim];
        for (d, k) in self.present(x) {
            terms[d] = self.weights[d] as f64 * self.log_lik[base + k] as f64;
        }
        Some((self.log_prior[class], terms))
    }

    /// Log prior and weighted log-likelihood sum of every class for `x`.
    fn prior_and_evidence(&self, x: &[f32]) -> (&[f64], Vec<f64>) {
        let present = self.present(x);
        let evidence = (0..self.classes)
            .map(|c| {
                let base = c * self.row;
                present
                    .iter()
                    .map(|&(d, k)| self.weights[d] as f64 * self.log_lik[base + k] as f64)
                    .sum::<f64>()
            })
            .collect();
        (&self.log_prior, evidence)
    }

    /// Class probabilities for one input of `dim` values (softmax of the
    /// weighted log joint). A wrong length or NaN values read as absent
    /// terms, never a panic.
    pub fn predict_proba(&self, x: &[f32]) -> Vec<f32> {
        let (prior, evidence) = self.prior_and_evidence(x);
        let scores: Vec<f64> = prior.iter().zip(&evidence).map(|(p, e)| p + e).collect();
        let max = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let exp: Vec<f64> = scores.iter().map(|s| (s - max).exp()).collect();
        let z: f64 = exp.iter().sum();
        exp.iter().map(|e| (e / z) as f32).collect()
    }
}

/// Weights of eq. 2.4.2: a feature's weight is the mean gain ratio of its
/// dimensions, scaled so that the weights average 1 over features (with no
/// information anywhere every weight is 1, plain naive Bayes), then shared
/// out equally over its dimensions: the dimensions of one feature describe
/// one observation (one utterance, one position) and are far from
/// independent, so their log-likelihoods are averaged, not summed.
fn group_weights(ratios: &[f64], groups: &[Range<usize>]) -> Vec<f32> {
    let dim = ratios.len();
    let mut feature_of: Vec<Option<usize>> = vec![None; dim];
    for (g, r) in groups.iter().enumerate() {
        for f in &mut feature_of[r.clone()] {
            *f = Some(g);
        }
    }
    let mut feature_ratio: Vec<f64> = groups
        .iter()
        .map(|r| {
            if r.is_empty() {
                0.0
            } else {
                ratios[r.clone()].iter().sum::<f64>() / r.len() as f64
            }
        })
        .collect();
    let singles: Vec<usize> = (0..dim).filter(|&d| feature_of[d].is_none()).collect();
    for &d in &singles {
        feature_of[d] = Some(feature_ratio.len());
        feature_ratio.push(ratios[d]);
    }
    let mut size = vec![0usize; feature_ratio.len()];
    for f in feature_of.iter().flatten() {
        size[*f] += 1;
    }
    let mean = feature_ratio.iter().sum::<f64>() / feature_ratio.len().max(1) as f64;
    feature_of
        .iter()
        .map(|f| {
            let f = f.unwrap_or(0);
            let w = if mean > 0.0 {
                feature_ratio[f] / mean
            } else {
                1.0
            };
            (w / size[f].max(1) as f64) as f32
        })
        .collect()
}
