//! The overall evidence scale: how strongly the summed feature
//! log-likelihoods count against the class prior.
//!
//! Naive Bayes treats its features as independent; ours are not (the
//! utterance and its keywords, where a customer stands and where they are
//! going), so summed log-likelihoods overstate the evidence by an unknown
//! factor, and a broad class such as "no action" loses to every narrow one.
//! Averaging within a feature removes the worst of it; what remains is one
//! number, chosen here on held-out training rows from a fixed grid (NB-3
//! has three times the features of NB-1, so it wants less), by a
//! [`ScaleCriterion`].
//!
//! Exact-class accuracy, the first criterion, rewards doing nothing: an
//! action is one of hundreds of (cluster x formation) classes and is
//! seldom exactly the clerk's even when it is an acceptable one, while "no
//! action" is one class that is exactly right wherever the clerk waited.
//! Its robot idled (it acted about 30 times in 100 visits). The default
//! criterion asks instead that the model act as often as the clerks did on
//! the held-out visits, which no class inventory biases.

use serde::{Deserialize, Serialize};

use super::NaiveBayes;

/// How the evidence scale is chosen on the held-out rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScaleCriterion {
    /// The most held-out rows labelled with exactly their class.
    Exact,
    /// Acting as often as the clerk: the share of held-out rows the model
    /// gives an action closest to the share where the clerk acted; ties
    /// (within 2 % of the rows) go to the better exact accuracy on the
    /// rows where the clerk acted, i.e. to what it then does.
    #[default]
    ActRate,
    /// Telling acting from waiting best: the largest sum of the shares of
    /// acted rows predicted as acting and waited rows predicted as waiting
    /// (balanced accuracy, blind to how often the clerk acts); ties as
    /// above.
    Balanced,
}

/// Candidate scales, ascending; ties go to the smaller one. Exact accuracy
/// reads them from 1 up (each feature counting once, eq. 2.4.2 with
/// averaged terms): below, its bias towards "no action" would silence the
/// model; 0.5 lets the other criteria quiet a model whose summed evidence
/// still overstates.
const SCALES: [f64; 12] = [
    0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0, 32.0, 64.0,
];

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

/// What one scale does on the held-out rows.
#[derive(Debug, Clone, Copy, Default)]
struct Tally {
    exact: usize,
    /// Rows given an action; of those, rows where the clerk acted.
    acts: usize,
    acts_on_acted: usize,
    /// Exactly right where the clerk acted.
    exact_on_acted: usize,
    /// Rows given "no action" where the clerk did nothing.
    waits_on_waited: usize,
}

/// The scale from [`SCALES`] under which `probe` (fitted on the other
/// rows, at scale 1) labels the held-out rows `x`, `y` best by
/// `criterion`. Class 0 is "no action".
pub(super) fn choose(probe: &NaiveBayes, x: &[f32], y: &[u32], criterion: ScaleCriterion) -> f64 {
    let dim = probe.dim();
    let mut tally = [Tally::default(); SCALES.len()];
    for (i, &label) in y.iter().enumerate() {
        let (prior, evidence) = probe.prior_and_evidence(&x[i * dim..(i + 1) * dim]);
        for (t, &s) in tally.iter_mut().zip(&SCALES) {
            let best = prior
                .iter()
                .zip(&evidence)
                .map(|(p, e)| p + s * e)
                .enumerate()
                .fold(
                    (0, f64::NEG_INFINITY),
                    |b, (c, v)| if v > b.1 { (c, v) } else { b },
                )
                .0;
            let hit = best == label as usize;
            let (acted, acts) = (label != 0, best != 0);
            t.exact += usize::from(hit);
            t.acts += usize::from(acts);
            t.acts_on_acted += usize::from(acts && acted);
            t.exact_on_acted += usize::from(hit && acted);
            t.waits_on_waited += usize::from(!acts && !acted);
        }
    }
    let n = y.len().max(1) as f64;
    // Act rates within 2 % of the rows tie.
    let tolerance = ((n * 0.02).round() as usize).max(1);
    let acted = y.iter().filter(|&&l| l != 0).count();
    let waited = y.len() - acted;
    let share = |k: usize, of: usize| if of == 0 { 0.0 } else { k as f64 / of as f64 };
    // Higher is better; the second key breaks ties.
    let key = |t: &Tally| -> (f64, usize) {
        match criterion {
            ScaleCriterion::Exact => (t.exact as f64, 0),
            ScaleCriterion::ActRate => (
                -((t.acts.abs_diff(acted) / tolerance) as f64),
                t.exact_on_acted,
            ),
            ScaleCriterion::Balanced => (
                ((share(t.acts_on_acted, acted) + share(t.waits_on_waited, waited)) * n).round(),
                t.exact_on_acted,
            ),
        }
    };
    // Exact accuracy keeps its old grid (from 1 up): below it, its bias
    // would silence the model.
    let first = usize::from(criterion == ScaleCriterion::Exact);
    let mut best = first;
    for k in first + 1..SCALES.len() {
        if key(&tally[k]) > key(&tally[best]) {
            best = k;
        }
    }
    SCALES[best]
}
