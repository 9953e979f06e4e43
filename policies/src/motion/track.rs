//! A recorded track abstracted offline into spans of spatial states, with look-ahead motion targets.
//!
//! Offline the destination of a walk is known: it is the stop the moving
//! segment ends at (ch. 2.4.3.1, "looking ahead in time"). For the clerk
//! this is the training target itself, consistent with the robot knowing
//! its own commands; for the customer it is ground truth for the online
//! estimate, and what the lead rule of target formations reads.

use serde::{Deserialize, Serialize};

use super::calibration::RoleCalibration;
use super::segment::{SegmentConfig, segment, valid_indices};
use super::types::{Point, SegmentKind, SpatialState, TrackSample};

/// One segment of a track with its spatial state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateSpan {
    /// Seconds, the segment's first sample.
    pub t0: f64,
    /// Seconds, its last sample.
    pub t1: f64,
    /// Stopped at a named stop, or moving between them (look-ahead target).
    pub state: SpatialState,
    /// Mean position over the span.
    pub mean: Point,
}

/// One person's track after offline abstraction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AbstractTrack {
    /// The valid samples, time-ordered.
    pub samples: Vec<TrackSample>,
    /// Time-ordered; stops no stopping location names are left out.
    pub spans: Vec<StateSpan>,
}

impl AbstractTrack {
    /// Segments `samples` and names each stop by the role's nearest stopping
    /// location; a walk goes `from` the previous stop `to` the next one.
    pub fn offline(samples: &[TrackSample], cfg: &SegmentConfig, role: &RoleCalibration) -> Self {
        let segs = segment(samples, cfg);
        let name = |p: Point| role.nearest_stop(p).map(|s| s.landmark.clone());
        let stop_names: Vec<Option<String>> = segs
            .iter()
            .map(|s| {
                (s.kind == SegmentKind::Stopped)
                    .then(|| name(s.mean))
                    .flatten()
            })
            .collect();
        let mut spans = Vec::with_capacity(segs.len());
        for (i, s) in segs.iter().enumerate() {
            let state = match s.kind {
                SegmentKind::Stopped => match &stop_names[i] {
                    Some(at) => SpatialState::Stopped { at: at.clone() },
                    None => continue,
                },
                SegmentKind::Moving => SpatialState::Moving {
                    from: stop_names[..i].iter().rev().flatten().next().cloned(),
                    to: stop_names[i + 1..].iter().flatten().next().cloned(),
                },
            };
            spans.push(StateSpan {
                t0: s.t0,
                t1: s.t1,
                state,
                mean: s.mean,
            });
        }
        let samples = valid_indices(samples)
            .into_iter()
            .map(|i| samples[i])
            .collect();
        Self { samples, spans }
    }

    /// Index of the span in force at `t`: the last one starting at or before
    /// `t` (the first one before the track starts).
    fn span_index(&self, t: f64) -> Option<usize> {
        if self.spans.is_empty() || !t.is_finite() {
            return None;
        }
        Some(self.spans.partition_point(|s| s.t0 <= t).saturating_sub(1))
    }

    /// The state of the span in force at `t` (the first span before the
    /// track starts); `None` without spans or for a non-finite `t`.
    pub fn state_at(&self, t: f64) -> Option<&SpatialState> {
        self.span_index(t).map(|i| &self.spans[i].state)
    }

    /// Linearly interpolated position, clamped to the track's ends.
    pub fn position_at(&self, t: f64) -> Option<Point> {
        if !t.is_finite() {
            return None;
        }
        let k = self.samples.partition_point(|s| s.t <= t);
        match (
            k.checked_sub(1).map(|i| self.samples[i]),
            self.samples.get(k),
        ) {
            (Some(a), Some(b)) => {
                let w = (t - a.t) / (b.t - a.t);
                Some(a.pos().scale(1.0 - w).plus(b.pos().scale(w)))
            }
            (Some(a), None) => Some(a.pos()),
            (None, Some(b)) => Some(b.pos()),
            (None, None) => None,
        }
    }

    /// If moving at `t`: the span of the stop this walk ends at.
    pub fn arrival_after(&self, t: f64) -> Option<&StateSpan> {
        let i = self.span_index(t)?;
        if !matches!(self.spans[i].state, SpatialState::Moving { .. }) {
            return None;
        }
        self.spans[i + 1..]
            .iter()
            .find(|s| matches!(s.state, SpatialState::Stopped { .. }))
    }

    /// The spans overlapping `[t0, t1]`.
    pub fn spans_between(&self, t0: f64, t1: f64) -> impl Iterator<Item = &StateSpan> {
        let first = self.span_index(t0).unwrap_or(self.spans.len());
        self.spans[first.min(self.spans.len())..]
            .iter()
            .take_while(move |s| s.t0 <= t1)
    }
}
