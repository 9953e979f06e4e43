//! The decision loop's tunables, apart from the loop: the agent's
//! configuration, the closed-loop simulator and the tests set them.

use hri_policies::deictic;
use hri_policies::motion::{FormationParams, ProxemicsParams};

use super::percept::TrackParams;

/// Tunables of the loop; the defaults are the thesis's where it gives one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrainConfig {
    /// Decide on customer yields (when the model was trained with them);
    /// `false` is the ch. 3.6 "without yields" baseline.
    pub yields: bool,
    /// How the customer's walking and stopping is read from the track.
    pub track: TrackParams,
    /// Distances of the formations the robot drives to.
    pub proxemics: ProxemicsParams,
    /// How the current formation is read from both positions.
    pub formation: FormationParams,
    /// The pointing model's parameters (ch. 4).
    pub deictic: deictic::Params,
    /// Seconds between goal re-plans while driving (fig. 2.12).
    pub replan_every: f64,
    /// A re-planned goal this close to the last one is not sent, m.
    pub replan_min_shift: f64,
    /// Point at a product farther than this from the robot, m.
    pub point_min_distance: f64,
    /// A walk that starts this soon after an utterance is part of it, s.
    pub merge_window: f64,
    /// Classes kept in the decision log.
    pub top_k: usize,
    /// The robot's speaking rate, words per second. A record dates an
    /// utterance at its end, so the learned delay runs to the end of the
    /// answer: the robot starts speaking that much earlier.
    pub speech_rate: f64,
    /// A decision to do nothing keeps the answer pending (off: any newer
    /// decision replaces it, the ablation).
    pub keep_pending: bool,
    /// Cap the delay at the yield threshold.
    pub cap_delay: bool,
}

impl Default for BrainConfig {
    fn default() -> Self {
        Self {
            yields: true,
            track: TrackParams::default(),
            proxemics: ProxemicsParams::default(),
            formation: FormationParams::default(),
            deictic: deictic::Params::default(),
            replan_every: 1.0,
            replan_min_shift: 0.3,
            point_min_distance: 1.5,
            merge_window: 1.0,
            top_k: 5,
            speech_rate: 3.4,
            keep_pending: true,
            cap_delay: true,
        }
    }
}
