//! Where the robot should stand for a target formation (ch. 2.4.4.4, fig. 2.12).
//!
//! The customer's position is projected `projection_horizon` seconds ahead
//! along their smoothed velocity ("X" in fig. 2.12); the caller recomputes
//! the goal every second while the robot drives, so a customer who turns
//! away moves the goal ("O1" -> "O3").
//!
//! - present_object (after Yamaoka et al. 2008): robot, customer and
//!   product form a triangle: the robot stands `present_distance` from the
//!   product, `present_angle` off the product-customer line, on the side
//!   nearer the robot, facing the product.
//! - face_to_face: `face_distance` (1.2 m, Hall's social-consultative
//!   near range) in front of the customer, facing them; "in front" is the
//!   walking direction when they walk, otherwise the side the robot comes from.
//! - waiting: at the counter, facing the customer.
//! - none: stay where you are (`None`).

use serde::{Deserialize, Serialize};

use super::types::{Formation, FormationKind, Landmark, LandmarkKind, Point, Pose};

/// Distances and angles of [`robot_goal`] (module docs say how each is used).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ProxemicsParams {
    /// Robot to product for present_object, metres (1.0).
    pub present_distance: f64,
    /// Off the product-customer line for present_object, radians (50 degrees).
    pub present_angle: f64,
    /// In front of the customer for face_to_face, metres (1.2).
    pub face_distance: f64,
    /// How far ahead the customer's position is projected, seconds (1.5).
    pub projection_horizon: f64,
    /// Below this speed the customer is treated as standing, m/s.
    pub standing_speed: f64,
}

impl Default for ProxemicsParams {
    fn default() -> Self {
        Self {
            present_distance: 1.0,
            present_angle: 50f64.to_radians(),
            face_distance: 1.2,
            projection_horizon: 1.5,
            standing_speed: 0.3,
        }
    }
}

fn heading(from: Point, to: Point) -> f64 {
    let d = to.minus(from);
    d.y.atan2(d.x)
}

/// The robot's goal pose for `target`, or `None` to stay put (formation
/// none, an unknown or missing landmark, or non-finite input).
pub fn robot_goal(
    target: &Formation,
    customer: Point,
    customer_velocity: Point,
    robot: Point,
    landmarks: &[Landmark],
    p: &ProxemicsParams,
) -> Option<Pose> {
    if !customer.is_finite() || !robot.is_finite() {
        return None;
    }
    let v = if customer_velocity.is_finite() {
        customer_velocity
    } else {
        Point::default()
    };
    let walking = v.norm() > p.standing_speed;
    let projected = if walking {
        customer.plus(v.scale(p.projection_horizon))
    } else {
        customer
    };
    let pose = |at: Point, face: Point| Pose {
        x: at.x,
        y: at.y,
        theta: heading(at, face),
    };
    match target.kind {
        FormationKind::None => None,
        FormationKind::Waiting => {
            let counter = landmarks.iter().find(|l| l.kind == LandmarkKind::Counter)?;
            Some(pose(counter.pos, customer))
        }
        FormationKind::FaceToFace => {
            let front = if walking { v.unit(1e-9) } else { None }
                .or_else(|| robot.minus(customer).unit(1e-3))
                .unwrap_or(Point::new(1.0, 0.0));
            let at = projected.plus(front.scale(p.face_distance));
            Some(pose(at, projected))
        }
        FormationKind::PresentObject => {
            let id = target.target.as_deref()?;
            let product = landmarks.iter().find(|l| l.id == id)?.pos;
            // The side of the product the customer will be on; if the
            // projection overshoots the product, use where they are now.
            let side = projected
                .minus(product)
                .unit(0.3)
                .or_else(|| customer.minus(product).unit(0.3))
                .or_else(|| robot.minus(product).unit(1e-3))
                .unwrap_or(Point::new(1.0, 0.0));
            let arm = |a: f64| product.plus(side.rotate(a).scale(p.present_distance));
            let (l, r) = (arm(p.present_angle), arm(-p.present_angle));
            let at = if l.dist(robot) <= r.dist(robot) { l } else { r };
            Some(pose(at, product))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::synth::shop_layout;

    #[test]
    fn present_object_stands_beside_the_customer_facing_the_product() {
        let lm = shop_layout();
        let sony = Point::new(0.5, 9.0);
        let cust = Point::new(1.3, 8.5);
        let robot = Point::new(4.0, 5.0);
        let g = robot_goal(
            &Formation::present("sony"),
            cust,
            Point::default(),
            robot,
            &lm,
            &ProxemicsParams::default(),
        )
        .unwrap();
        assert!((g.pos().dist(sony) - 1.0).abs() < 1e-9);
        // Beside the customer: near them but not on them.
        let gap = g.pos().dist(cust);
        assert!((0.5..1.3).contains(&gap), "{gap}");
        // Facing the product.
        let to = sony.minus(g.pos());
        assert!((to.y.atan2(to.x) - g.theta).abs() < 1e-9);
        // On the robot's side of the customer.
        let arm = |a: f64| sony.plus(cust.minus(sony).unit(0.0).unwrap().rotate(a));
        let (l, r) = (arm(50f64.to_radians()), arm(-50f64.to_radians()));
        let near = if l.dist(robot) < r.dist(robot) { l } else { r };
        assert!(g.pos().dist(near) < 1e-9);
    }

    #[test]
    fn present_object_follows_the_projected_customer() {
        let lm = shop_layout();
        let p = ProxemicsParams::default();
        let canon = Point::new(7.5, 8.0);
        let f = Formation::present("canon");
        let robot = Point::new(7.5, 4.0);
        // Walking towards canon from the south-west vs from the north.
        let (ca, va) = (Point::new(5.0, 6.0), Point::new(0.7, 0.5));
        let (cb, vb) = (Point::new(6.5, 10.5), Point::new(0.3, -0.8));
        let a = robot_goal(&f, ca, va, robot, &lm, &p).unwrap();
        let b = robot_goal(&f, cb, vb, robot, &lm, &p).unwrap();
        assert!(a.pos().dist(b.pos()) > 1.0, "{a:?} {b:?}");
        for (g, c, v) in [(a, ca, va), (b, cb, vb)] {
            let x = c.plus(v.scale(p.projection_horizon));
            let (u, w) = (g.pos().minus(canon), x.minus(canon));
            let angle = (u.x * w.y - u.y * w.x).atan2(u.x * w.x + u.y * w.y).abs();
            assert!((angle - p.present_angle).abs() < 1e-9, "{angle}");
            assert!((g.pos().dist(canon) - p.present_distance).abs() < 1e-9);
        }
    }

    #[test]
    fn face_to_face_waiting_and_none() {
        let lm = shop_layout();
        let p = ProxemicsParams::default();
        let cust = Point::new(4.0, 5.0);
        let g = robot_goal(
            &Formation::face_to_face(),
            cust,
            Point::default(),
            Point::new(4.0, 2.0),
            &lm,
            &p,
        )
        .unwrap();
        assert!((g.pos().dist(cust) - 1.2).abs() < 1e-9);
        assert!(g.y < cust.y, "between customer and robot");
        let to = cust.minus(g.pos());
        assert!((to.y.atan2(to.x) - g.theta).abs() < 1e-9);
        // Walking north at 1 m/s: in front of where they will be.
        let w = robot_goal(
            &Formation::face_to_face(),
            cust,
            Point::new(0.0, 1.0),
            Point::new(4.0, 2.0),
            &lm,
            &p,
        )
        .unwrap();
        assert!((w.pos().dist(Point::new(4.0, 6.5 + 1.2))) < 1e-9);
        let wait = robot_goal(
            &Formation::waiting(),
            cust,
            Point::default(),
            Point::new(0.0, 0.0),
            &lm,
            &p,
        )
        .unwrap();
        assert_eq!(wait.pos(), Point::new(7.5, 1.0));
        assert!(robot_goal(&Formation::none(), cust, Point::default(), cust, &lm, &p).is_none());
        assert!(
            robot_goal(
                &Formation::present("leica"),
                cust,
                Point::default(),
                cust,
                &lm,
                &p
            )
            .is_none()
        );
        assert!(
            robot_goal(
                &Formation::waiting(),
                Point::new(f64::NAN, 0.0),
                Point::default(),
                cust,
                &lm,
                &p
            )
            .is_none()
        );
    }
}
