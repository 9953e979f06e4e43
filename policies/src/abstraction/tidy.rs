//! Cleaning an offline-abstracted track so its spans read like a record:
//! hesitations are not stops, a walk back to where it began is no move,
//! every walk has an origin and a destination.
//!
//! Why: the simulator's walkers (like people) pause for up to 1.2 s on the
//! way; the segmentation, rightly, sees a stop, but the walk's target did
//! not change, so the record must not show a new move.

use crate::motion::RoleCalibration;
use crate::motion::{AbstractTrack, StateSpan};
use crate::motion::{Landmark, Point, SpatialState, nearest_landmark};

/// Rewrites `track.spans` in place; `min_stop` seconds is the shortest stop
/// between two walks that counts.
/// A walk at either end of the track without a stop there (a customer
/// enters walking and leaves through the door) is named by the nearest
/// landmark, since no stopping location was fitted where nobody stops.
pub fn tidy(
    track: &mut AbstractTrack,
    role: &RoleCalibration,
    landmarks: &[Landmark],
    min_stop: f64,
) {
    let mut spans = std::mem::take(&mut track.spans);
    let n = spans.len();
    for i in 1..n.saturating_sub(1) {
        let between_walks = is_moving(&spans[i - 1]) && is_moving(&spans[i + 1]);
        if between_walks && !is_moving(&spans[i]) && spans[i].t1 - spans[i].t0 < min_stop {
            spans[i].state = SpatialState::Moving {
                from: None,
                to: None,
            };
        }
    }
    let mut spans = merge_same(spans);
    let name = |p: Option<Point>| {
        p.and_then(|p| nearest_landmark(landmarks, p))
            .map(|l| l.id.clone())
            .or_else(|| {
                p.and_then(|p| role.nearest_stop(p))
                    .map(|s| s.landmark.clone())
            })
    };
    let first = name(track.samples.first().map(|s| s.pos()));
    let last = name(track.samples.last().map(|s| s.pos()));
    let stops: Vec<Option<String>> = spans
        .iter()
        .map(|s| s.state.at().map(str::to_owned))
        .collect();
    for (i, s) in spans.iter_mut().enumerate() {
        if is_moving(s) {
            let from = stops[..i].iter().rev().flatten().next().cloned();
            let to = stops[i + 1..].iter().flatten().next().cloned();
            let from = from.or_else(|| first.clone());
            let to = to.or_else(|| last.clone());
            s.state = match (from, to) {
                (Some(f), Some(t)) if f == t => SpatialState::Stopped { at: f },
                (from, to) => SpatialState::Moving { from, to },
            };
        }
    }
    spans = merge_same(spans);
    // A track that ends walking (a customer leaving through the door) ends
    // stopped where the walk was going.
    if let (Some(end), Some(s)) = (spans.last().cloned(), track.samples.last())
        && let SpatialState::Moving { to: Some(to), .. } = &end.state
    {
        spans.push(StateSpan {
            t0: s.t,
            t1: s.t,
            state: SpatialState::Stopped { at: to.clone() },
            mean: s.pos(),
        });
    }
    track.spans = spans;
}

fn is_moving(s: &StateSpan) -> bool {
    matches!(s.state, SpatialState::Moving { .. })
}

/// Joins neighbours of the same state (two walks, two stops at one place).
fn merge_same(spans: Vec<StateSpan>) -> Vec<StateSpan> {
    let mut out: Vec<StateSpan> = Vec::with_capacity(spans.len());
    for s in spans {
        match out.last_mut() {
            Some(p) if same(p, &s) => {
                let (wa, wb) = (p.t1 - p.t0 + 0.05, s.t1 - s.t0 + 0.05);
                p.mean = p
                    .mean
                    .scale(wa / (wa + wb))
                    .plus(s.mean.scale(wb / (wa + wb)));
                p.t1 = s.t1;
            }
            _ => out.push(s),
        }
    }
    out
}

fn same(a: &StateSpan, b: &StateSpan) -> bool {
    match (&a.state, &b.state) {
        (SpatialState::Moving { .. }, SpatialState::Moving { .. }) => true,
        (SpatialState::Stopped { at: x }, SpatialState::Stopped { at: y }) => x == y,
        _ => false,
    }
}
