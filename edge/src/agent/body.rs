//! What the agent knows of its robot's body: where it is and whether it
//! is driving or speaking. The tracker's view of the robot wins when there
//! is one; otherwise (a bridge without odometry on the bus, a replayed
//! human-human log) the body is dead-reckoned from the agent's own
//! commands, so the brain still sees a robot that moves and talks. Once
//! the robot itself reports (`hri.feedback/1`: its pose, its speech done),
//! its reports replace dead-reckoning.

use hri_policies::motion::Pose;

/// Driving speed assumed while dead-reckoning, m/s (the thesis's robot
/// walked at about a person's slow pace).
pub const DEFAULT_SPEED: f64 = 0.7;

/// Within this distance of its goal the robot counts as arrived, m.
const ARRIVED: f64 = 0.05;

/// The robot's body as the agent tracks it: pose (store frame, m, rad), goal, and
/// until when it speaks.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    pose: Pose,
    goal: Option<Pose>,
    speed: f64,
    speech_rate: f64,
    speaking_until: f64,
    last_t: Option<f64>,
    /// The tracker saw the robot at the last update.
    tracked: bool,
    /// The robot reports its own pose: no more dead-reckoning.
    reported: bool,
    home: Pose,
}

impl Body {
    /// A robot standing at `home` (the counter), speaking `speech_rate`
    /// words per second.
    pub fn new(home: Pose, speed: f64, speech_rate: f64) -> Self {
        Self {
            pose: home,
            goal: None,
            speed,
            speech_rate,
            speaking_until: f64::NEG_INFINITY,
            last_t: None,
            tracked: false,
            reported: false,
            home,
        }
    }

    /// Where the robot is now (tracked, reported or dead-reckoned).
    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// Back at the counter, silent: a new visit in a replayed log. A
    /// robot that reports its pose stays where it said it is.
    pub fn reset(&mut self) {
        let (reported, pose) = (self.reported, self.pose);
        *self = Self::new(self.home, self.speed, self.speech_rate);
        if reported {
            self.reported = true;
            self.pose = pose;
        }
    }

    /// The robot's own report of its pose: it wins over dead-reckoning
    /// from now on (the tracker's view still updates it too).
    pub fn reported(&mut self, pose: Pose) {
        if let Some(g) = self.goal
            && g.pos().dist(pose.pos()) <= 3.0 * ARRIVED
        {
            self.goal = None;
        }
        self.pose = pose;
        self.reported = true;
    }

    /// The robot reports it finished speaking.
    pub fn speech_done(&mut self) {
        self.speaking_until = f64::NEG_INFINITY;
    }

    /// The tracker's pose of the robot at `t`.
    pub fn seen(&mut self, t: f64, pose: Pose) {
        if let Some(g) = self.goal
            && g.pos().dist(pose.pos()) <= 3.0 * ARRIVED
        {
            self.goal = None;
        }
        self.pose = pose;
        self.tracked = true;
        self.last_t = Some(t);
    }

    /// Moves towards the goal for the time since the last update.
    pub fn advance(&mut self, t: f64) {
        let dt = self.last_t.map_or(0.0, |l| (t - l).max(0.0));
        self.last_t = Some(t);
        self.tracked = false;
        if self.reported {
            return;
        }
        let Some(g) = self.goal else { return };
        let d = g.pos().dist(self.pose.pos());
        let step = self.speed * dt;
        if d <= step.max(ARRIVED) {
            self.pose = g;
            self.goal = None;
            return;
        }
        let k = step / d;
        let p = self.pose.pos();
        self.pose = Pose {
            x: p.x + k * (g.x - p.x),
            y: p.y + k * (g.y - p.y),
            theta: (g.y - p.y).atan2(g.x - p.x),
        };
    }

    /// Driving to a goal not yet reached.
    pub fn moving(&self) -> bool {
        self.goal.is_some()
    }

    /// Still saying the last utterance at `t` (seconds, the sensor clock).
    pub fn speaking(&self, t: f64) -> bool {
        t < self.speaking_until
    }

    /// Says `text` from `t`; returns when the utterance ends.
    pub fn say(&mut self, t: f64, text: &str) -> f64 {
        let words = text.split_whitespace().count() as f64;
        let end = t + if self.speech_rate > 0.0 {
            words / self.speech_rate
        } else {
            0.0
        };
        self.speaking_until = end;
        end
    }

    /// Drives to `goal`; a goal within the arrival distance is already reached and ignored.
    pub fn go_to(&mut self, goal: Pose) {
        if goal.pos().dist(self.pose.pos()) > ARRIVED {
            self.goal = Some(goal);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f64, y: f64) -> Pose {
        Pose { x, y, theta: 0.0 }
    }

    #[test]
    fn a_dead_reckoned_body_drives_to_its_goal_and_stops() {
        let mut b = Body::new(at(0.0, 0.0), 1.0, 2.0);
        b.advance(0.0);
        b.go_to(at(2.0, 0.0));
        assert!(b.moving());
        b.advance(1.0);
        assert!((b.pose().x - 1.0).abs() < 1e-9 && b.moving());
        b.advance(3.0);
        assert_eq!(b.pose().pos(), at(2.0, 0.0).pos());
        assert!(!b.moving());
    }

    #[test]
    fn speaking_lasts_as_long_as_the_words_take() {
        let mut b = Body::new(at(0.0, 0.0), 1.0, 2.0);
        let end = b.say(10.0, "one two three four");
        assert_eq!(end, 12.0);
        assert!(b.speaking(11.9) && !b.speaking(12.0));
    }

    #[test]
    fn a_robot_that_reports_is_not_dead_reckoned() {
        let mut b = Body::new(at(0.0, 0.0), 1.0, 2.0);
        b.advance(0.0);
        b.go_to(at(2.0, 0.0));
        b.reported(at(0.3, 0.1));
        b.advance(1.0);
        assert_eq!(b.pose().pos(), at(0.3, 0.1).pos(), "no step of its own");
        assert!(b.moving(), "still driving by its own account");
        b.reported(at(2.0, 0.01));
        assert!(!b.moving());
        b.say(5.0, "one two three four");
        assert!(b.speaking(5.5));
        b.speech_done();
        assert!(!b.speaking(5.5));
        b.reset();
        assert_eq!(
            b.pose().pos(),
            at(2.0, 0.01).pos(),
            "a reset keeps the reported pose"
        );
    }

    #[test]
    fn the_tracker_overrides_dead_reckoning() {
        let mut b = Body::new(at(0.0, 0.0), 1.0, 2.0);
        b.go_to(at(2.0, 0.0));
        b.seen(0.5, at(2.0, 0.02));
        assert!(!b.moving(), "arrived by the tracker's account");
        assert_eq!(b.pose().y, 0.02);
    }
}
