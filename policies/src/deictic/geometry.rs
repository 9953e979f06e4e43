//! Pointing-cone geometry: which people fall inside a cone, and the angle a
//! referent occupies (thesis 4.4.2.2, spec "reading of the model").

pub use hri_shared::geometry::{Point, Pose};

/// Below this robot->referent distance (m) there is no direction to point.
pub const MIN_REFERENT_DISTANCE: f64 = 1e-6;

/// Unsigned angle (rad, in [0, pi]) between the apex->target axis and the
/// apex->p direction. atan2 of cross and dot avoids wrapping and stays exact
/// at 0 and pi. A point on the apex gives 0: someone standing at the robot
/// is counted as inside every cone, the conservative side for distraction.
pub fn angle_from_axis(apex: Point, target: Point, p: Point) -> f64 {
    let (ax, ay) = (target.x - apex.x, target.y - apex.y);
    let (px, py) = (p.x - apex.x, p.y - apex.y);
    let cross = ax * py - ay * px;
    let dot = ax * px + ay * py;
    cross.atan2(dot).abs()
}

/// Whether `p` is inside the cone with apex `apex`, axis towards `target`
/// and the given half-angle (inclusive, per the spec).
pub fn in_cone(apex: Point, target: Point, half_angle: f64, p: Point) -> bool {
    angle_from_axis(apex, target, p) <= half_angle
}

/// theta_referent = 2 atan(w_ref / (2 d)): the angle the referent occupies.
pub fn referent_angle(w_ref: f64, distance: f64) -> f64 {
    2.0 * (w_ref / (2.0 * distance)).atan()
}

/// D_e = tau (2 theta - theta_referent), clamped at 0: a referent close
/// enough to fill the whole cone leaves no residual angle to search, and a
/// negative distraction would make D_T able to reach zero.
pub fn environmental_distraction(tau: f64, half_angle: f64, theta_referent: f64) -> f64 {
    (tau * (2.0 * half_angle - theta_referent)).max(0.0)
}

/// The robot's heading relative to a point, in (-pi, pi]: 0 ahead, > 0 left.
pub fn bearing(robot: Pose, p: Point) -> f64 {
    let world = (p.y - robot.y).atan2(p.x - robot.x);
    let rel = world - robot.theta;
    rel.sin().atan2(rel.cos())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn cone_membership_is_inclusive_and_symmetric() {
        let o = Point::new(0.0, 0.0);
        let t = Point::new(5.0, 0.0);
        let left = Point::new(1.0, 1.0);
        let right = Point::new(1.0, -1.0);
        assert!((angle_from_axis(o, t, left) - PI / 4.0).abs() < 1e-12);
        assert!(in_cone(o, t, PI / 4.0 + 1e-12, left));
        assert!(in_cone(o, t, PI / 4.0 + 1e-12, right));
        assert!(!in_cone(o, t, PI / 8.0, right));
        assert!(in_cone(o, t, PI / 2.0, Point::new(0.0, 3.0)));
        assert!(!in_cone(o, t, PI / 2.0, Point::new(-0.1, 3.0)));
        assert!((angle_from_axis(o, t, Point::new(-2.0, 0.0)) - PI).abs() < 1e-12);
    }

    #[test]
    fn referent_angle_shrinks_with_distance_and_clamps_distraction() {
        let near = referent_angle(0.25, 0.5);
        let far = referent_angle(0.25, 5.0);
        assert!(near > far && far > 0.0);
        assert_eq!(environmental_distraction(8.5, PI / 12.0, 3.0), 0.0);
    }

    #[test]
    fn bearing_is_relative_to_heading() {
        let r = Pose::new(0.0, 0.0, PI / 2.0);
        assert!(bearing(r, Point::new(0.0, 3.0)).abs() < 1e-12);
        assert!((bearing(r, Point::new(0.0, -3.0)).abs() - PI).abs() < 1e-12);
        assert!(bearing(r, Point::new(-1.0, 1.0)) > 0.0);
    }
}
