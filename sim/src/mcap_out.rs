//! Sensor logs (`docs/sensor-log.md`): the tracker's 20 Hz frames with
//! position noise, dropouts and id swaps, recognized speech and the
//! simulator's truth, written through the one sensor-log writer.

use std::io::{Seek, Write};

use hri_shared::record::Meaning;
use hri_shared::sensor::{
    Role, SensorLogWriter, SensorMessage, SessionEvent, SessionEventKind, SpeechEvent, TrackFrame,
    TrackedPerson, TruthEvent,
};
use rand::Rng;

use crate::params::TrackerParams;
use crate::session::session_rng;
use crate::walk::{Pose, normal};

/// True positions at one tracker frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Simulated seconds on the record's clock.
    pub t: f64,
    /// The customer's true pose, `None` while outside the shop.
    pub customer: Option<Pose>,
    /// The clerk's (or robot's) true pose; it is always in the shop.
    pub clerk: Pose,
}

/// One recognized utterance as the speech channel carries it.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeechMsg {
    /// Start of speech, simulated seconds.
    pub t_start: f64,
    /// End of speech; the message is written at this time.
    pub t_end: f64,
    /// The speaker's role name (`customer`, `shopkeeper` or `robot`).
    pub role: &'static str,
    /// The recognizer's hypothesis (noisy).
    pub text: String,
}

/// The simulator's truth of one action, for evaluation only (`/hri/truth`, never
/// read by the agent).
#[derive(Debug, Clone, PartialEq)]
pub struct TruthMsg {
    /// When the action happened, simulated seconds.
    pub t: f64,
    /// The actor's role name, as in [`SpeechMsg::role`].
    pub role: &'static str,
    /// What the action meant.
    pub meaning: Meaning,
    /// The words actually said, before recognition noise.
    pub clean: String,
}

impl TruthMsg {
    /// A truth message that owns copies of the meaning and the clean text.
    pub fn new(t: f64, role: &'static str, m: &Meaning, clean: &str) -> Self {
        Self {
            t,
            role,
            meaning: m.clone(),
            clean: clean.to_owned(),
        }
    }
}

/// What the shop's sensors saw during one visit, before tracker noise.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SensorLog {
    /// The session id, as in the visit's record.
    pub session: String,
    /// The store id.
    pub store: String,
    /// The customer's entry, simulated seconds.
    pub begin: f64,
    /// The customer's exit.
    pub end: f64,
    /// The clerk's role name (`shopkeeper` for a human, `robot` in the closed loop).
    pub clerk_role: &'static str,
    /// With `index`, selects the random stream of the tracker noise, so a log is
    /// written identically twice.
    pub seed: u64,
    /// The visit's index in its run.
    pub index: u64,
    /// True poses at each tracker frame, in time order.
    pub frames: Vec<Frame>,
    /// Recognized utterances, in order of their end.
    pub speech: Vec<SpeechMsg>,
    /// Truth of each action, in time order.
    pub truth: Vec<TruthMsg>,
}

pub use hri_shared::sensor::McapLogError as LogError;

/// The sensor role of a simulated speaker or tracked person.
fn role_of(who: &str) -> Role {
    match who {
        "customer" => Role::Customer,
        "shopkeeper" => Role::Shopkeeper,
        "robot" => Role::Robot,
        _ => Role::Unknown,
    }
}

/// A tracked person: the id changes on a swap, frames go missing in a dropout.
struct Track {
    id: u32,
    dropout_until: f64,
}

impl Track {
    fn observe<R: Rng + ?Sized>(
        &mut self,
        t: f64,
        p: &TrackerParams,
        next_id: &mut u32,
        rng: &mut R,
    ) -> bool {
        if rng.random_bool(p.id_swap.clamp(0.0, 1.0)) {
            self.id = *next_id;
            *next_id += 1;
        }
        if rng.random_bool(p.dropout.clamp(0.0, 1.0)) {
            self.dropout_until = t + rng.random_range(0.1..0.8);
        }
        t >= self.dropout_until
    }
}

/// Writes the log as MCAP; the same log, params and seed give the same bytes.
pub fn write_mcap<W: Write + Seek>(
    log: &SensorLog,
    p: &TrackerParams,
    out: W,
) -> Result<(), LogError> {
    let mut rng = session_rng(log.seed, log.index, 1);
    let mut w = SensorLogWriter::new(out)?;
    let ev = |t: f64, event: SessionEventKind| {
        SensorMessage::Session(SessionEvent {
            t,
            event,
            session: log.session.clone(),
            store: log.store.clone(),
        })
    };
    w.write(&ev(log.begin, SessionEventKind::Begin))?;
    let mut next_id = 3;
    let mut cust = Track {
        id: 1,
        dropout_until: 0.0,
    };
    let mut clerk = Track {
        id: 2,
        dropout_until: 0.0,
    };
    let (mut si, mut ti) = (0, 0);
    let step = 1.0 / p.hz.max(1.0);
    let mut next_frame = log.begin;
    for f in &log.frames {
        // Speech and truth messages in time order between frames.
        while si < log.speech.len() && log.speech[si].t_end <= f.t {
            let s = &log.speech[si];
            let speaker = if s.role == "customer" {
                cust.id
            } else {
                clerk.id
            };
            w.write(&SensorMessage::Speech(SpeechEvent {
                t_start: s.t_start,
                t_end: s.t_end,
                speaker: speaker.to_string(),
                role: role_of(s.role),
                text: s.text.clone(),
            }))?;
            si += 1;
        }
        while ti < log.truth.len() && log.truth[ti].t <= f.t {
            let m = &log.truth[ti];
            w.write(&SensorMessage::Truth(TruthEvent {
                t: m.t,
                speaker: m.role.to_string(),
                intent: m.meaning.intent.to_string(),
                topic: m.meaning.topic.clone(),
                product: m.meaning.product.clone(),
                clean_text: m.clean.clone(),
            }))?;
            ti += 1;
        }
        if f.t + 1e-9 < next_frame {
            continue;
        }
        next_frame += step;
        let mut people = Vec::new();
        let mut add = |tr: &mut Track, pose: &Pose, who: &str, rng: &mut _| {
            if tr.observe(f.t, p, &mut next_id, rng) {
                people.push(TrackedPerson {
                    id: tr.id.to_string(),
                    role: role_of(who),
                    x: pose.x + p.noise * normal(rng),
                    y: pose.y + p.noise * normal(rng),
                    theta: pose.theta + p.theta_noise * normal(rng),
                });
            }
        };
        if let Some(c) = &f.customer {
            add(&mut cust, c, "customer", &mut rng);
        }
        add(&mut clerk, &f.clerk, log.clerk_role, &mut rng);
        w.write(&SensorMessage::Tracks(TrackFrame { t: f.t, people }))?;
    }
    w.write(&ev(log.end, SessionEventKind::End))?;
    w.finish()?;
    Ok(())
}
