//! Scoring the motion abstraction against ground truth: target estimates and formations.
//!
//! Pure functions over estimates and truth, so the simulator's evaluation
//! and these module's tests score the same way.

use super::target::Estimate;
use super::types::{Formation, FormationKind};

/// A true move of the customer (from the simulator, or a labelled log).
#[derive(Debug, Clone, PartialEq)]
pub struct MoveTruth {
    /// Seconds, when the walk starts.
    pub t_start: f64,
    /// Seconds, when it ends.
    pub t_end: f64,
    /// The true destination landmark.
    pub to: String,
}

/// Share of moves whose estimated target is right `deadline` seconds after
/// the move starts (the thesis: "usually attained within 2-3 seconds"):
/// the last estimate emitted in `[t_start, min(t_start + deadline, t_end)]`
/// must name the true destination; no estimate counts as wrong. `None`
/// without moves. `estimates` need not be sorted.
pub fn target_hit_rate(moves: &[MoveTruth], estimates: &[Estimate], deadline: f64) -> Option<f64> {
    if moves.is_empty() {
        return None;
    }
    let hits = moves
        .iter()
        .filter(|m| {
            let until = (m.t_start + deadline).min(m.t_end);
            estimates
                .iter()
                .filter(|e| e.t >= m.t_start && e.t <= until)
                .max_by(|a, b| a.t.total_cmp(&b.t))
                .is_some_and(|e| e.landmark == m.to)
        })
        .count();
    Some(hits as f64 / moves.len() as f64)
}

/// Agreement of estimated and true formations (kind and target).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FormationScore {
    /// Pairs added.
    pub total: usize,
    /// Pairs equal in kind and target.
    pub correct: usize,
    /// `confusion[truth][estimate]` by [`FormationKind::index`].
    pub confusion: [[usize; 4]; 4],
}

impl FormationScore {
    /// Scores one estimate against its truth.
    pub fn add(&mut self, estimate: &Formation, truth: &Formation) {
        self.total += 1;
        self.correct += usize::from(estimate == truth);
        self.confusion[truth.kind.index()][estimate.kind.index()] += 1;
    }

    /// Share of exact matches; `None` when empty.
    pub fn accuracy(&self) -> Option<f64> {
        (self.total > 0).then(|| self.correct as f64 / self.total as f64)
    }

    /// Recall of one true kind; `None` when it never occurred.
    pub fn recall(&self, kind: FormationKind) -> Option<f64> {
        let row = &self.confusion[kind.index()];
        let n: usize = row.iter().sum();
        (n > 0).then(|| row[kind.index()] as f64 / n as f64)
    }
}

impl<'a> FromIterator<(&'a Formation, &'a Formation)> for FormationScore {
    fn from_iter<I: IntoIterator<Item = (&'a Formation, &'a Formation)>>(it: I) -> Self {
        let mut s = FormationScore::default();
        for (e, t) in it {
            s.add(e, t);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn est(t: f64, l: &str) -> Estimate {
        Estimate {
            landmark: l.into(),
            share: 0.6,
            t,
        }
    }

    #[test]
    fn hit_rate_uses_the_last_estimate_before_the_deadline() {
        let moves = [
            MoveTruth {
                t_start: 0.0,
                t_end: 8.0,
                to: "sony".into(),
            },
            MoveTruth {
                t_start: 10.0,
                t_end: 18.0,
                to: "canon".into(),
            },
            MoveTruth {
                t_start: 20.0,
                t_end: 21.5,
                to: "nikon".into(),
            },
            MoveTruth {
                t_start: 30.0,
                t_end: 38.0,
                to: "door".into(),
            },
        ];
        let e = [
            est(1.0, "canon"),
            est(2.5, "sony"), // corrected in time: hit
            est(11.0, "canon"),
            est(12.9, "sony"),  // wrong at the deadline: miss
            est(21.0, "nikon"), // short move, estimated before arrival: hit
            est(34.0, "door"),  // too late: miss
        ];
        assert_eq!(target_hit_rate(&moves, &e, 3.0), Some(0.5));
        assert_eq!(target_hit_rate(&[], &e, 3.0), None);
    }

    #[test]
    fn formation_score_counts_kind_and_target() {
        let t = [
            Formation::present("sony"),
            Formation::waiting(),
            Formation::face_to_face(),
        ];
        let e = [
            Formation::present("canon"),
            Formation::waiting(),
            Formation::none(),
        ];
        let s: FormationScore = e.iter().zip(&t).collect();
        assert_eq!(s.accuracy(), Some(1.0 / 3.0));
        assert_eq!(s.recall(FormationKind::PresentObject), Some(1.0));
        assert_eq!(s.recall(FormationKind::FaceToFace), Some(0.0));
        assert_eq!(FormationScore::default().accuracy(), None);
    }
}
