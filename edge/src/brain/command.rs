//! What the brain tells the robot's body, and what it writes down about
//! each decision for logging and monitoring.

use hri_policies::deictic::Behaviour;
use hri_shared::record::Formation;
use schemars::JsonSchema;
use serde::Serialize;

/// One command to the robot's body.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    Say {
        text: String,
    },
    /// Drive to a pose in the map frame (m, rad).
    GoTo {
        x: f64,
        y: f64,
        theta: f64,
    },
    /// Point at a product away from the robot while introducing it.
    Point {
        behaviour: Behaviour,
        x: f64,
        y: f64,
        /// The deictic model's sentence for the reference ("Over there we
        /// have the Nikon.").
        utterance: String,
    },
}

/// What made the brain decide.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Trigger {
    Customer,
    Yield,
}

/// One history step as logged.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct LoggedStep {
    /// "customer" or "clerk"; `None` for padding.
    pub side: Option<&'static str>,
    pub kind: &'static str,
    /// The action's position in the visit (a yield: the action it follows).
    pub index: Option<usize>,
    pub text: Option<String>,
}

/// One decision, for the log and the monitor.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct DecisionLog {
    pub t: f64,
    pub trigger: Trigger,
    /// Oldest first.
    pub history: Vec<LoggedStep>,
    /// The most probable classes, (class, probability), best first (empty
    /// for the nearest-neighbour baseline, which has no probabilities).
    pub top: Vec<(u32, f32)>,
    pub attention: Option<Vec<f32>>,
    pub class: u32,
    pub probability: f32,
    pub text: Option<String>,
    pub target: Option<Formation>,
    /// When the action starts: `t` plus the learned delay, less the time
    /// it takes to say the utterance.
    pub due: Option<f64>,
    /// Which model decided: 0 for the first, +1 per swap.
    pub model_generation: u32,
}
