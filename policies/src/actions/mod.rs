//! Turn-taking over a session's actions: the alternating customer/clerk
//! step sequence with derived yields (ch. 3.4.3), the decision points a
//! predictor learns from, the yield threshold and the delay table.
//!
//! Records never contain yields; they are derived here, so the rule can
//! change without new data.

mod delay;
mod steps;

pub use delay::DelayTable;
pub use steps::{DecisionPoint, Response, Side, Step, StepKind, TurnModel, decision_points, steps};

use hri_shared::record::{Session, clerk_gaps};

/// The number of history steps the ch. 3 predictors see.
pub const HISTORY: usize = 3;

/// The customer yields when nothing happens for this long after the
/// clerk's last action: the mean gap between consecutive clerk actions in
/// the training data (3.52 s in the thesis). `None` when the data has no
/// two clerk actions in a row.
pub fn yield_threshold<'a>(sessions: impl IntoIterator<Item = &'a Session>) -> Option<f64> {
    let (sum, n) = sessions
        .into_iter()
        .flat_map(clerk_gaps)
        .filter(|g| g.is_finite() && *g >= 0.0)
        .fold((0.0, 0usize), |(s, n), g| (s + g, n + 1));
    (n > 0).then(|| sum / n as f64)
}
