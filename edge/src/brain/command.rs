//! What the brain tells the robot's body, and what it writes down about
//! each decision for logging and monitoring.

use hri_policies::deictic::Behaviour;
use hri_shared::record::Formation;
use schemars::JsonSchema;
use serde::Serialize;

/// One command to the robot's body.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// Speak `text` (a typical utterance of the model).
    Say {
        /// The words.
        text: String,
    },
    /// Drive to a pose in the map frame (m, rad).
    GoTo {
        /// Metres, map frame.
        x: f64,
        /// Metres, map frame.
        y: f64,
        /// Heading to end in, radians, map frame.
        theta: f64,
    },
    /// Point at a product away from the robot while introducing it.
    Point {
        /// Which pointing behaviour the deictic model chose.
        behaviour: Behaviour,
        /// The product's position, metres, map frame.
        x: f64,
        /// Metres, map frame.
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
    /// A customer action ended.
    Customer,
    /// The customer left the turn to the clerk (silence past the yield threshold).
    Yield,
}

/// One history step as logged.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct LoggedStep {
    /// "customer" or "clerk"; `None` for padding.
    pub side: Option<&'static str>,
    /// `action`, `yield` or `pad`.
    pub kind: &'static str,
    /// The action's position in the visit (a yield: the action it follows).
    pub index: Option<usize>,
    /// The step's utterance, `None` for a silent one.
    pub text: Option<String>,
}

/// One decision, for the log and the monitor.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct DecisionLog {
    /// When the decision was made, seconds on the sensor clock.
    pub t: f64,
    /// What prompted it.
    pub trigger: Trigger,
    /// Oldest first.
    pub history: Vec<LoggedStep>,
    /// The most probable classes, (class, probability), best first (empty
    /// for the nearest-neighbour baseline, which has no probabilities).
    pub top: Vec<(u32, f32)>,
    /// DNN-3-AM's attention weights over the history steps, oldest first; `None`
    /// for other predictors.
    pub attention: Option<Vec<f32>>,
    /// The chosen robot action class (the model's action space).
    pub class: u32,
    /// Its probability.
    pub probability: f32,
    /// The utterance chosen, `None` for a silent action or no action.
    pub text: Option<String>,
    /// The target formation, `None` for no action.
    pub target: Option<Formation>,
    /// When the action starts: `t` plus the learned delay, less the time
    /// it takes to say the utterance.
    pub due: Option<f64>,
    /// Which model decided: 0 for the first, +1 per swap.
    pub model_generation: u32,
}
