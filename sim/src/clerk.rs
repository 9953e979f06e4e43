//! The clerk interface of the closed loop: a clerk perceives only what
//! sensors give (recognized speech, tracked positions, the time) and
//! decides what to say and where to go. The simulated human clerk and the
//! robot policy both implement it, so the same customer can meet either.

use hri_shared::record::{Actor, Meaning, SpatialState};

pub use crate::walk::Pose;

/// A customer utterance as the recognizer delivered it.
#[derive(Debug, Clone, PartialEq)]
pub struct Heard {
    /// The recognizer's hypothesis.
    pub text: String,
    /// When the customer started speaking, simulated seconds (the record's clock).
    pub t_start: f64,
    /// When the utterance ended; a clerk hears it only from then.
    pub t_end: f64,
    /// The true meaning; only given to a clerk that [`Clerk::hears_truth`].
    pub meaning: Option<Meaning>,
}

/// The true spatial states, given only to a clerk that [`Clerk::sees_truth`] (a
/// human clerk sees where people go).
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// Where the customer stands or walks to.
    pub customer: SpatialState,
    /// Where the clerk itself stands or walks to.
    pub clerk: SpatialState,
    /// The meaning of a customer walk (enter, walk, leave) begun this tick.
    pub customer_moved: Option<Meaning>,
}

/// What a clerk perceives at one tick.
#[derive(Debug, Clone, PartialEq)]
pub struct Perception<'a> {
    /// Now, simulated seconds on the record's clock.
    pub t: f64,
    /// Customer utterances that ended since the previous tick.
    pub heard: &'a [Heard],
    /// The tracked customer, `None` while nobody is in the shop.
    pub customer: Option<Pose>,
    /// The clerk's own pose (odometry, so exact), store frame, metres and radians.
    pub me: Pose,
    /// Still saying the previous utterance (a new one is then ignored).
    pub speaking: bool,
    /// The customer is speaking now (voice activity, no words yet).
    pub customer_speaking: bool,
    /// Still walking to the previous goal.
    pub moving: bool,
    /// The true scene, `None` unless the clerk [`Clerk::sees_truth`].
    pub scene: Option<&'a Scene>,
}

/// Where to go.
#[derive(Debug, Clone, PartialEq)]
pub enum Goal {
    /// A landmark of the store layout, by id; the walker stands where the layout
    /// says the role stands.
    Landmark(String),
    /// A point on the floor, store frame, metres (a robot's proxemics goal).
    Point {
        /// Metres along the store's width.
        x: f64,
        /// Metres along its depth.
        y: f64,
    },
}

/// An utterance to speak.
#[derive(Debug, Clone, PartialEq)]
pub struct Say {
    /// The words, as the customer will hear them.
    pub text: String,
    /// What it means, when the speaker knows (a simulated human); a robot
    /// leaves it `None` and the simulator interprets the text.
    pub meaning: Option<Meaning>,
    /// Further features stated in the same utterance.
    pub extra: Vec<String>,
}

/// What a clerk does at one tick: say, go, both (speaks, then walks) or nothing.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Decision {
    /// An utterance to begin now, `None` to stay silent.
    pub say: Option<Say>,
    /// A walk to begin (after the utterance, if both), `None` to stay.
    pub go: Option<Goal>,
}

impl Decision {
    /// Neither speak nor move: the answer of a clerk that waits.
    pub fn nothing() -> Self {
        Self::default()
    }
}

/// A clerk in the closed loop.
pub trait Clerk {
    /// `Shopkeeper` for a human clerk, `Robot` for a robot.
    fn actor(&self) -> Actor;
    /// The demonstrator or robot id written to the record header.
    fn id(&self) -> String;
    /// Whether the simulator may hand it the true meaning of what it
    /// hears (a human understands what was meant, a robot only what the
    /// recognizer wrote).
    fn hears_truth(&self) -> bool {
        false
    }
    /// Whether the simulator may hand it the true [`Scene`]. Apart from
    /// hearing, so a robot that understands speech from text alone can
    /// still be given where people are (the tracker's job, not the test's).
    fn sees_truth(&self) -> bool {
        self.hears_truth()
    }
    /// A new visit begins (the clerk is at the service counter).
    fn reset(&mut self) {}
    /// The clerk's decision at one tick, from what it perceives.
    fn tick(&mut self, p: &Perception<'_>) -> Decision;
}

/// A clerk that never does anything: the floor of every measure.
#[derive(Debug, Clone, Default)]
pub struct IdleClerk;

impl Clerk for IdleClerk {
    fn actor(&self) -> Actor {
        Actor::Robot
    }
    fn id(&self) -> String {
        "idle".to_owned()
    }
    fn tick(&mut self, _: &Perception<'_>) -> Decision {
        Decision::nothing()
    }
}
