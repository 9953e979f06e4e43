//! The one pair of plane-geometry types of the project: a position and a
//! pose in a store's map frame (metres, radians). The motion abstraction,
//! the deictic model, the agent and the simulator all speak these, so no
//! conversion is ever written between two spellings of the same point.

use serde::{Deserialize, Serialize};

/// A position in the store's map frame, metres.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Point {
    /// Metres along the map's x axis.
    pub x: f64,
    /// Metres along the map's y axis.
    pub y: f64,
}

impl Point {
    /// The point at `(x, y)`.
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }

    /// Euclidean distance to `o`.
    pub fn dist(self, o: Point) -> f64 {
        (self.x - o.x).hypot(self.y - o.y)
    }

    /// Length of this point seen as a vector from the origin.
    pub fn norm(self) -> f64 {
        self.x.hypot(self.y)
    }

    /// `self - o`, the vector from `o` to `self`.
    pub fn minus(self, o: Point) -> Point {
        Point::new(self.x - o.x, self.y - o.y)
    }

    /// `self + o`.
    pub fn plus(self, o: Point) -> Point {
        Point::new(self.x + o.x, self.y + o.y)
    }

    /// Both coordinates times `k`.
    pub fn scale(self, k: f64) -> Point {
        Point::new(self.x * k, self.y * k)
    }

    /// Neither coordinate is NaN or infinite: input from a tracker must be
    /// checked before it reaches any geometry.
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }

    /// The unit vector in this direction, or `None` when shorter than `eps`
    /// (a direction that noise alone could flip).
    pub fn unit(self, eps: f64) -> Option<Point> {
        let n = self.norm();
        (n.is_finite() && n > eps).then(|| self.scale(1.0 / n))
    }

    /// Rotated counter-clockwise by `a` radians.
    pub fn rotate(self, a: f64) -> Point {
        let (s, c) = a.sin_cos();
        Point::new(c * self.x - s * self.y, s * self.x + c * self.y)
    }
}

/// A position with a heading (radians, counter-clockwise from the map's x
/// axis): a robot goal, a person's body orientation.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose {
    /// Metres along the map's x axis.
    pub x: f64,
    /// Metres along the map's y axis.
    pub y: f64,
    /// Heading, radians.
    pub theta: f64,
}

impl Pose {
    /// The pose at `(x, y)` facing `theta`.
    pub const fn new(x: f64, y: f64, theta: f64) -> Self {
        Self { x, y, theta }
    }

    /// The position, without the heading.
    pub fn pos(self) -> Point {
        Point::new(self.x, self.y)
    }

    /// Distance between the two positions (headings ignored).
    pub fn dist(self, o: Pose) -> f64 {
        self.pos().dist(o.pos())
    }

    /// No coordinate and no heading is NaN or infinite.
    pub fn is_finite(self) -> bool {
        self.pos().is_finite() && self.theta.is_finite()
    }
}
