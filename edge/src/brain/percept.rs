//! The live spatial abstraction (ch. 2.4.3) of what the robot perceives:
//! a tracked person's stopped/moving state with its landmarks, and the
//! robot's own state from where it stands and where it was sent.

use std::collections::VecDeque;

use hri_policies::motion::{self, Landmark, Point, TargetEstimator, TrackSample};
use hri_shared::record::SpatialState;

/// How the stopped/moving state is read from positions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackParams {
    /// Trailing window for the velocity, seconds.
    pub window: f64,
    /// Faster than this the person walks, m/s.
    pub moving_speed: f64,
    /// Slower than this for `settle` seconds and the person has stopped.
    pub stopped_speed: f64,
    /// Long enough that a short hesitation on the way is not a stop.
    pub settle: f64,
    /// Half-angle of the heading cone in which the motion target is
    /// looked for when no calibration is given, radians.
    pub heading_cone: f64,
}

impl Default for TrackParams {
    fn default() -> Self {
        Self {
            window: 0.5,
            moving_speed: 0.45,
            stopped_speed: 0.2,
            settle: 0.6,
            heading_cone: 40f64.to_radians(),
        }
    }
}

/// What changed in a person's state at one update.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Change {
    /// Still walking, or still standing.
    None,
    /// Walking began (the moment a customer "moved" action happens).
    StartedMoving,
    /// Walking ended: slow for the settle time.
    Stopped,
}

/// One tracked person (the customer).
#[derive(Debug, Clone)]
pub struct PersonTrack {
    params: TrackParams,
    recent: VecDeque<TrackSample>,
    moving: bool,
    slow_since: Option<f64>,
    last_stop: Option<String>,
    estimator: Option<TargetEstimator>,
}

impl PersonTrack {
    /// A track with no samples; with `estimator`, moving targets come from learned
    /// trajectories, else from the walking direction.
    pub fn new(params: TrackParams, estimator: Option<TargetEstimator>) -> Self {
        Self {
            params,
            recent: VecDeque::new(),
            moving: false,
            slow_since: None,
            last_stop: None,
            estimator,
        }
    }

    /// Walking, by the hysteresis of the moving and stopped speeds.
    pub fn is_moving(&self) -> bool {
        self.moving
    }

    /// Feeds one position; non-finite or out-of-order samples are ignored.
    pub fn push(&mut self, s: TrackSample, landmarks: &[Landmark]) -> Change {
        if !s.is_finite() || self.recent.back().is_some_and(|b| b.t >= s.t) {
            return Change::None;
        }
        if let Some(e) = &mut self.estimator {
            e.push(s);
        }
        let first = self.recent.is_empty();
        self.recent.push_back(s);
        while self
            .recent
            .front()
            .is_some_and(|f| f.t < s.t - self.params.window)
        {
            self.recent.pop_front();
        }
        if first {
            self.last_stop = nearest(landmarks, s.pos());
            return Change::None;
        }
        let speed = self.velocity().norm();
        if !self.moving {
            if speed > self.params.moving_speed {
                self.moving = true;
                self.slow_since = None;
                return Change::StartedMoving;
            }
            self.last_stop = nearest(landmarks, s.pos());
            return Change::None;
        }
        if speed >= self.params.stopped_speed {
            self.slow_since = None;
            return Change::None;
        }
        let since = *self.slow_since.get_or_insert(s.t);
        if s.t - since >= self.params.settle {
            self.moving = false;
            self.slow_since = None;
            self.last_stop = nearest(landmarks, s.pos());
            return Change::Stopped;
        }
        Change::None
    }

    /// Velocity over the trailing window, zero with fewer than two samples.
    pub fn velocity(&self) -> Point {
        match (self.recent.front(), self.recent.back()) {
            (Some(a), Some(b)) if b.t - a.t > 1e-6 => {
                b.pos().minus(a.pos()).scale(1.0 / (b.t - a.t))
            }
            _ => Point::default(),
        }
    }

    /// The last position, `None` before any sample.
    pub fn position(&self) -> Option<Point> {
        self.recent.back().map(TrackSample::pos)
    }

    /// The record's spatial state: stopped at the nearest landmark, or
    /// moving from the last stop to the estimated target.
    pub fn state(&self, landmarks: &[Landmark]) -> SpatialState {
        if !self.moving {
            return SpatialState {
                at: self.last_stop.clone(),
                from: None,
                to: None,
            };
        }
        let to = self
            .estimator
            .as_ref()
            .and_then(|e| e.current().map(|c| c.landmark.clone()))
            .or_else(|| {
                let p = self.position()?;
                heading_target(landmarks, p, self.velocity(), self.params.heading_cone)
            })
            // Walking "to" where one stands is not a target.
            .filter(|to| Some(to) != self.last_stop.as_ref());
        SpatialState {
            at: None,
            from: self.last_stop.clone(),
            to,
        }
    }
}

/// The id of the landmark nearest `p`, `None` with no landmarks.
pub fn nearest(landmarks: &[Landmark], p: Point) -> Option<String> {
    motion::nearest_landmark(landmarks, p).map(|l| l.id.clone())
}

/// The nearest landmark inside the cone of `cone` radians around the
/// walking direction; `None` when standing or nothing lies ahead.
pub fn heading_target(landmarks: &[Landmark], p: Point, v: Point, cone: f64) -> Option<String> {
    let dir = v.unit(1e-3)?;
    let cos = cone.cos();
    landmarks
        .iter()
        .filter_map(|l| {
            let d = l.pos.minus(p);
            let n = d.norm();
            let ahead = n > 0.3 && (d.x * dir.x + d.y * dir.y) / n >= cos;
            ahead.then_some((n, l))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, l)| l.id.clone())
}

/// The robot's own state: it knows whether it drives and where it was sent.
pub fn own_state(
    landmarks: &[Landmark],
    me: Point,
    moving: bool,
    last_stop: Option<&str>,
    goal: Option<Point>,
) -> SpatialState {
    if moving {
        SpatialState {
            at: None,
            from: last_stop.map(str::to_owned),
            to: goal.and_then(|g| nearest(landmarks, g)),
        }
    } else {
        SpatialState {
            at: nearest(landmarks, me),
            from: None,
            to: None,
        }
    }
}
