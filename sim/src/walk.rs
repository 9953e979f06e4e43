//! Walking bodies: curved paths at a person's own speed, hesitations on the
//! way, arrival at a standing point facing the display.

use hri_shared::record::SpatialState;
use rand::Rng;

/// Standard normal sample (Box-Muller), so no distribution crate is needed.
pub fn normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    let u1: f64 = rng.random_range(f64::EPSILON..1.0);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// A position with body orientation: the project's one pose type.
pub use hri_shared::geometry::Pose;

#[derive(Debug, Clone, PartialEq)]
struct Leg {
    to: String,
    x: f64,
    y: f64,
    facing: Option<f64>,
}

/// One person or robot moving between landmarks.
#[derive(Debug, Clone, PartialEq)]
pub struct Walker {
    /// Where the body is now, store frame, metres and radians.
    pub pose: Pose,
    /// The landmark last stood at.
    pub last: String,
    leg: Option<Leg>,
    speed: f64,
    pause_until: f64,
}

/// How fast a walker turns towards its goal (rad/s); the initial heading
/// offset and this limit make paths curve.
const TURN_RATE: f64 = 1.6;

impl Walker {
    /// A walker standing at landmark `at`, at `pose`.
    pub fn new(at: &str, pose: Pose) -> Self {
        Self {
            pose,
            last: at.to_owned(),
            leg: None,
            speed: 1.0,
            pause_until: 0.0,
        }
    }

    /// On the way to a landmark (not standing or pausing at one).
    pub fn is_moving(&self) -> bool {
        self.leg.is_some()
    }

    /// The landmark walked to, `None` while standing.
    pub fn goal(&self) -> Option<&str> {
        self.leg.as_ref().map(|l| l.to.as_str())
    }

    /// The landmark stood at, or reached when the current walk ends.
    pub fn destination(&self) -> &str {
        self.goal().unwrap_or(&self.last)
    }

    /// Starts walking to `to`, standing at (`x`, `y`); returns false when
    /// already standing there.
    pub fn go<R: Rng + ?Sized>(
        &mut self,
        to: &str,
        (x, y): (f64, f64),
        facing: Option<f64>,
        speed: f64,
        rng: &mut R,
    ) -> bool {
        if !self.is_moving() && self.last == to {
            return false;
        }
        let direct = (y - self.pose.y).atan2(x - self.pose.x);
        self.pose.theta = direct + rng.random_range(-0.6..0.6);
        self.speed = speed;
        self.leg = Some(Leg {
            to: to.to_owned(),
            x,
            y,
            facing,
        });
        true
    }

    /// Advances `dt` seconds at time `t`; true when it arrived in this step.
    pub fn step<R: Rng + ?Sized>(&mut self, t: f64, dt: f64, rng: &mut R) -> bool {
        let Some(leg) = &self.leg else {
            return false;
        };
        if t < self.pause_until {
            return false;
        }
        let (dx, dy) = (leg.x - self.pose.x, leg.y - self.pose.y);
        let d = dx.hypot(dy);
        let step = self.speed * (1.0 + 0.05 * normal(rng)).max(0.5) * dt;
        if d <= step.max(0.05) {
            self.pose.x = leg.x;
            self.pose.y = leg.y;
            if let Some(f) = leg.facing {
                self.pose.theta = f;
            }
            self.last = leg.to.clone();
            self.leg = None;
            return true;
        }
        let want = dy.atan2(dx);
        let mut err = want - self.pose.theta;
        while err > std::f64::consts::PI {
            err -= std::f64::consts::TAU;
        }
        while err < -std::f64::consts::PI {
            err += std::f64::consts::TAU;
        }
        // Close to the goal a walker turns straight to it, so it never orbits.
        let rate = if d < 1.0 { 10.0 } else { TURN_RATE };
        self.pose.theta += err.clamp(-rate * dt, rate * dt);
        self.pose.x += step * self.pose.theta.cos();
        self.pose.y += step * self.pose.theta.sin();
        // A short hesitation now and then (looking around, avoiding someone).
        if rng.random_bool(0.002) {
            self.pause_until = t + rng.random_range(0.4..1.2);
        }
        false
    }

    /// The record's spatial state.
    pub fn state(&self) -> SpatialState {
        match &self.leg {
            Some(l) => SpatialState::moving(&self.last, Some(&l.to)),
            None => SpatialState::stopped(&self.last),
        }
    }
}
