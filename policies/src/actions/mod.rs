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

use hri_shared::record::Session;

/// The number of history steps the ch. 3 predictors see.
pub const HISTORY: usize = 3;

/// The customer yields when nothing happens for this long after the
/// clerk's last action ends: the pause between two clerk actions in a row
/// in the training data (the thesis measured 3.52 s). An action's time is
/// when it ends, so the gap from one clerk action to the next holds the
/// pause and the time to say the second one; with real-length turns that
/// second part is most of the gap. The pause is the intercept of a least
/// squares line of gap against the second action's word count (the slope
/// is the seconds per word). Where that line cannot be drawn (too few
/// gaps, no spread of lengths, a slope or intercept that is not a pause
/// and a speaking rate), the mean gap. `None` when the data has no two
/// clerk actions in a row.
pub fn yield_threshold<'a>(sessions: impl IntoIterator<Item = &'a Session>) -> Option<f64> {
    let gaps: Vec<(f64, f64)> = sessions.into_iter().flat_map(clerk_gaps).collect();
    threshold_of_gaps(&gaps)
}

/// A session's clerk-clerk gaps as `(words of the second action, gap
/// seconds)`: what [`yield_threshold`] is measured from, so a fit that
/// reads its sessions one at a time can keep these and drop the session.
pub fn clerk_gaps(s: &Session) -> Vec<(f64, f64)> {
    s.actions
        .windows(2)
        .filter(|w| w[0].actor.is_clerk() && w[1].actor.is_clerk())
        .map(|w| {
            let words = w[1]
                .speech
                .as_ref()
                .map_or(0, |sp| sp.text.split_whitespace().count());
            (words as f64, w[1].t - w[0].t)
        })
        .filter(|(_, g)| g.is_finite() && *g >= 0.0)
        .collect()
}

/// [`yield_threshold`] from the gaps of [`clerk_gaps`], in session order.
pub fn threshold_of_gaps(gaps: &[(f64, f64)]) -> Option<f64> {
    if gaps.is_empty() {
        return None;
    }
    let mean = gaps.iter().map(|(_, g)| g).sum::<f64>() / gaps.len() as f64;
    Some(pause(gaps).unwrap_or(mean))
}

/// Fewest clerk-clerk gaps a pause is measured from.
const MIN_GAPS: usize = 10;

/// The intercept of the least squares line through `(words, gap)`, when
/// it is a pause (0 < intercept <= mean gap) and the slope a speaking rate
/// (> 0 seconds per word).
fn pause(gaps: &[(f64, f64)]) -> Option<f64> {
    if gaps.len() < MIN_GAPS {
        return None;
    }
    let n = gaps.len() as f64;
    let mx = gaps.iter().map(|(x, _)| x).sum::<f64>() / n;
    let my = gaps.iter().map(|(_, y)| y).sum::<f64>() / n;
    let sxx: f64 = gaps.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
    let sxy: f64 = gaps.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    let a = my - slope * mx;
    (slope > 0.0 && a > 0.0 && a <= my && a.is_finite()).then_some(a)
}

#[cfg(test)]
mod tests {
    use super::pause;

    #[test]
    fn the_pause_is_the_gap_less_the_time_to_say_the_next_action() {
        // 2 s of pause, then 4 words a second.
        let gaps: Vec<(f64, f64)> = (0..20).map(|w| (w as f64, 2.0 + 0.25 * w as f64)).collect();
        let p = pause(&gaps).unwrap();
        assert!((p - 2.0).abs() < 1e-9, "{p}");
        // Every second action the same length: no line, the caller's mean.
        let flat: Vec<(f64, f64)> = (0..20).map(|k| (5.0, 3.0 + k as f64 * 0.1)).collect();
        assert_eq!(pause(&flat), None);
        assert_eq!(pause(&gaps[..5]), None, "too few gaps");
    }
}
