//! Every rate and timing of the simulation, with defaults near the thesis's
//! data (ch. 2.3, 2.4.4.2, 3.3.5, table 2.6), so a study can vary one at a time.

use serde::{Deserialize, Serialize};

/// Speech-recognition noise. Defaults give about 75-80 % word accuracy,
/// 30-40 % utterance accuracy and 72-82 % of utterances whose meaning
/// survives (table 2.6, ch. 2.6), on the simulator's own speech.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AsrParams {
    /// Whole utterance replaced by unrelated words ("it's expensive" ->
    /// "sixpence"), at a four-word utterance; see [`crate::asr::nonsense_chance`].
    pub nonsense: f64,
    /// Utterance recognized without an error, at ten words; see
    /// `asr::exact_chance`.
    #[serde(default)]
    pub exact: f64,
    /// A word with a known recurring confusion is confused this often.
    pub confusion: f64,
    /// Per content word: replaced by a random short word.
    pub substitution: f64,
    /// Per content word: dropped.
    pub deletion: f64,
    /// Per word: a spurious word inserted after it.
    pub insertion: f64,
    /// Per function word: dropped.
    #[serde(default)]
    pub function_deletion: f64,
    /// Per function word: heard as another one.
    #[serde(default)]
    pub function_substitution: f64,
    /// Per rare word (digits, or nine letters and more): half of it heard.
    #[serde(default)]
    pub rare: f64,
    /// Per utterance of twelve words or more: a stretch of its second half lost.
    #[serde(default)]
    pub span_loss: f64,
}

impl Default for AsrParams {
    fn default() -> Self {
        Self {
            nonsense: 0.15,
            exact: 0.4,
            confusion: 0.5,
            substitution: 0.05,
            deletion: 0.03,
            insertion: 0.02,
            function_deletion: 0.15,
            function_substitution: 0.1,
            rare: 0.3,
            span_loss: 0.3,
        }
    }
}

impl AsrParams {
    /// A recognizer that never errs (for tests and clean baselines).
    pub fn perfect() -> Self {
        Self {
            nonsense: 0.0,
            exact: 1.0,
            confusion: 0.0,
            substitution: 0.0,
            deletion: 0.0,
            insertion: 0.0,
            function_deletion: 0.0,
            function_substitution: 0.0,
            rare: 0.0,
            span_loss: 0.0,
        }
    }
}

/// The people tracker: 20 Hz frames with position noise, dropouts and id swaps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackerParams {
    /// Frames per second.
    pub hz: f64,
    /// Standard deviation of the position noise, metres.
    pub noise: f64,
    /// Standard deviation of the orientation noise, radians.
    pub theta_noise: f64,
    /// Per person and frame: a dropout of a few frames starts.
    pub dropout: f64,
    /// Per person and frame: the person gets a new track id.
    pub id_swap: f64,
}

impl Default for TrackerParams {
    fn default() -> Self {
        Self {
            hz: 20.0,
            noise: 0.06,
            theta_noise: 0.15,
            dropout: 0.004,
            id_swap: 0.0005,
        }
    }
}

/// Everything else: people, timing, and the mix of customers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimParams {
    /// Recognizer noise.
    pub asr: AsrParams,
    /// Tracker noise.
    pub tracker: TrackerParams,
    /// Simulation step, seconds of simulated time.
    pub dt: f64,
    /// Walking speed: mean and spread (m/s), clamped to `walk_speed_range`.
    pub walk_speed: f64,
    /// Spread of walking speed, m/s.
    pub walk_speed_sd: f64,
    /// Slowest and fastest walking speed, m/s.
    pub walk_speed_range: (f64, f64),
    /// The robot's walking speed, m/s (fixed: a robot does not vary).
    pub robot_speed: f64,
    /// Words per second when speaking.
    pub speech_rate: f64,
    /// Share of customer utterances that are backchannels ("I see").
    pub backchannel: f64,
    /// Customer greets ("excuse me") before asking, when the clerk is away.
    pub greet: f64,
    /// Customer asks from across the room instead of calling the clerk over.
    pub ask_from_afar: f64,
    /// Customer starts the next utterance before the clerk has finished
    /// (decided once per action that falls due while the clerk speaks).
    pub interrupt: f64,
    /// Mix of customer kinds: need-based, curious, window-shopping, quiet.
    pub kind_weights: [f64; 4],
    /// Share of advanced (vs novice) customers.
    pub advanced: f64,
    /// Clerk answer delay after a question ends, seconds (max of 0..max).
    pub answer_delay_max: f64,
    /// Silence before a clerk's proactive action (from the end of the last
    /// utterance of either side), seconds; a passive clerk waits 1.3 times longer.
    pub proactive_silence: (f64, f64),
    /// Share of customers heading straight for a camera whom the clerk
    /// greets on entering (the rest browse first; ch. 2.5.5.1).
    pub greet_browsing: f64,
    /// Share of backchannels a proactive clerk takes up with a proactive
    /// action (a passive one three quarters as often).
    pub backchannel_reply: f64,
    /// Share of walks to a camera not yet presented that the clerk
    /// accompanies with its introduction (else it follows in silence).
    pub introduce_on_walk: f64,
    /// Added to the proactive silence when the customer has just stopped at
    /// a place, seconds: a customer who came to look usually speaks first.
    pub arrival_pause: (f64, f64),
    /// Wait before approaching a customer who browses silently, seconds.
    pub approach_wait: (f64, f64),
    /// The customer's silence counts as a yield after this long (ch. 3.4.3).
    pub yield_after: f64,
    /// A customer whose request was not answered rephrases after this long.
    pub patience: f64,
    /// Longest session in simulated seconds (safety stop).
    pub max_session: f64,
}

impl Default for SimParams {
    fn default() -> Self {
        Self {
            asr: AsrParams::default(),
            tracker: TrackerParams::default(),
            dt: 0.05,
            walk_speed: 1.1,
            walk_speed_sd: 0.15,
            walk_speed_range: (0.8, 1.4),
            robot_speed: 0.7,
            speech_rate: 3.4,
            backchannel: 0.26,
            greet: 0.6,
            ask_from_afar: 0.1,
            interrupt: 0.05,
            kind_weights: [0.4, 0.3, 0.15, 0.15],
            advanced: 0.5,
            answer_delay_max: 2.5,
            proactive_silence: (0.8, 1.8),
            greet_browsing: 0.3,
            backchannel_reply: 0.5,
            introduce_on_walk: 0.5,
            arrival_pause: (1.0, 2.5),
            approach_wait: (12.0, 20.0),
            yield_after: 3.52,
            patience: 6.0,
            max_session: 600.0,
        }
    }
}
