//! The overall evidence scale: how strongly the summed feature
//! log-likelihoods count against the class prior.
//!
//! Naive Bayes treats its features as independent; ours are not (the
//! utterance and its keywords, where a customer stands and where they are
//! going), so summed log-likelihoods overstate the evidence by an unknown
//! factor, and a broad class such as "no action" loses to every narrow one.
//! Averaging within a feature removes the worst of it; what remains is one
//! number, chosen here by accuracy on held-out training rows from a fixed
//! grid (NB-3 has three times the features of NB-1, so it wants less).

use super::NaiveBayes;

/// Candidate scales, ascending; ties go to the smaller one. None is below
/// 1 (each feature counting once, eq. 2.4.2 with averaged terms): on few
/// sessions most held-out actions are unseen, exact-class accuracy then
/// rewards always predicting the frequent "no action", and a scale below 1
/// would let that small-sample bias silence the model.
const SCALES: [f64; 11] = [1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0, 32.0, 64.0];

/// Fewest rows on either side of the split for a choice to mean anything.
const MIN_ROWS: usize = 20;

/// Rows to hold out of `n` for a `share`; 0 when too few for a choice.
pub(super) fn held_out(n: usize, share: f64) -> usize {
    if !(share > 0.0 && share < 1.0) {
        return 0;
    }
    let k = (n as f64 * share).round() as usize;
    if k < MIN_ROWS || n - k < MIN_ROWS {
        0
    } else {
        k
    }
}

/// The scale from [`SCALES`] under which `probe` (fitted on the other
/// rows, at scale 1) labels the held-out rows `x`, `y` best.
pub(super) fn choose(probe: &NaiveBayes, x: &[f32], y: &[u32]) -> f64 {
    let dim = probe.dim();
    let mut hits = [0usize; SCALES.len()];
    for (i, &label) in y.iter().enumerate() {
        let (prior, evidence) = probe.prior_and_evidence(&x[i * dim..(i + 1) * dim]);
        for (h, &s) in hits.iter_mut().zip(&SCALES) {
            let best = prior
                .iter()
                .zip(&evidence)
                .map(|(p, e)| p + s * e)
                .enumerate()
                .fold(
                    (0, f64::NEG_INFINITY),
                    |b, (c, v)| if v > b.1 { (c, v) } else { b },
                );
            *h += usize::from(best.0 == label as usize);
        }
    }
    let mut best = 0;
    for k in 1..SCALES.len() {
        if hits[k] > hits[best] {
            best = k;
        }
    }
    SCALES[best]
}
