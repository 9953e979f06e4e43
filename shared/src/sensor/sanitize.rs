//! The sanitizer: the checks that need history (time order per topic,
//! plausible motion), duplicate ids, and the counters of every outcome.
//!
//! Every rejected message is skipped and counted; the caller logs it. A
//! rejected message never changes what later messages are compared with,
//! except a jumping person, whose new position is remembered so that one
//! tracker glitch costs one frame and not the rest of the session.

use std::collections::{HashMap, HashSet};

use super::decode::{check_message, decode_as};
use super::{SensorError, SensorMessage, SensorStats, Topic, TrackFrame};

/// How much motion is plausible. The defaults are generous: they catch a
/// broken tracker, not a fast walker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Faster than a sprinter (about 10 m/s) is a tracker error.
    pub max_speed_mps: f64,
    /// Allowed on top of `max_speed * dt`: position noise between frames.
    pub jump_slack_m: f64,
    /// No store is larger: a position farther from the map origin is broken.
    pub max_abs_coord_m: f64,
    /// A person unseen this long is forgotten; a reappearance is then a
    /// new track, not a jump.
    pub forget_after_s: f64,
    /// After this many messages of one topic in a row were "backwards",
    /// the earlier clock was the broken one (one far-future stamp): the
    /// next message restarts the topic's clock instead of being skipped.
    pub resync_after: u32,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_speed_mps: 10.0,
            jump_slack_m: 1.0,
            max_abs_coord_m: 1000.0,
            forget_after_s: 10.0,
            resync_after: 100,
        }
    }
}

/// Where a person was last seen.
#[derive(Debug, Clone, Copy)]
struct Seen {
    x: f64,
    y: f64,
    t: f64,
}

/// Stateful checker of one stream of sensor messages (one shop).
#[derive(Debug, Clone, Default)]
pub struct Sanitizer {
    limits: Limits,
    last_time: [Option<f64>; 4],
    backwards_run: [u32; 4],
    people: HashMap<String, Seen>,
    /// Time and head count of the last accepted frame.
    last_frame: Option<(f64, usize)>,
    last_forget: f64,
    stats: SensorStats,
}

impl Sanitizer {
    /// A sanitizer that has seen nothing yet.
    pub fn new(limits: Limits) -> Self {
        Self {
            limits,
            ..Self::default()
        }
    }

    /// The counters so far.
    pub fn stats(&self) -> &SensorStats {
        &self.stats
    }

    /// Decodes a JSON body of the named topic, checks it and counts it.
    pub fn decode(&mut self, topic: &str, bytes: &[u8]) -> Result<SensorMessage, SensorError> {
        match Topic::from_name(topic) {
            Some(t) => self.decode_as(t, bytes),
            None => self.counted(Err(SensorError::UnknownTopic {
                topic: topic.to_owned(),
            })),
        }
    }

    /// [`Self::decode`] for a topic already known (e.g. from a live key).
    pub fn decode_as(&mut self, topic: Topic, bytes: &[u8]) -> Result<SensorMessage, SensorError> {
        let r = decode_as(topic, bytes).and_then(|m| self.check_history(m));
        self.counted(r)
    }

    /// Checks a message built in process (it may hold NaN) and counts it.
    pub fn accept(&mut self, msg: SensorMessage) -> Result<SensorMessage, SensorError> {
        let r = check_message(&msg).and_then(|()| self.check_history(msg));
        self.counted(r)
    }

    /// Counts a message of a topic the consumer does not want.
    pub fn ignore(&mut self, topic: Topic) {
        self.stats.count_ignored(topic);
    }

    fn counted(
        &mut self,
        r: Result<SensorMessage, SensorError>,
    ) -> Result<SensorMessage, SensorError> {
        match &r {
            Ok(m) => self.stats.count_accepted(m.topic()),
            Err(e) => self.stats.count_skipped(e.reason()),
        }
        r
    }

    fn check_history(&mut self, msg: SensorMessage) -> Result<SensorMessage, SensorError> {
        let topic = msg.topic();
        let t = msg.time();
        let i = topic.index();
        if let Some(last) = self.last_time[i]
            && t < last
        {
            if self.backwards_run[i] < self.limits.resync_after {
                self.backwards_run[i] += 1;
                return Err(SensorError::TimeBackwards { topic, t, last });
            }
            self.stats.resyncs += 1;
        }
        if let SensorMessage::Tracks(frame) = &msg {
            self.check_frame(frame)?;
        }
        self.last_time[i] = Some(t);
        self.backwards_run[i] = 0;
        Ok(msg)
    }

    /// Rejects duplicate ids, far-away positions and impossible speeds;
    /// on success remembers the frame and counts who vanished since the
    /// previous one.
    fn check_frame(&mut self, frame: &TrackFrame) -> Result<(), SensorError> {
        let t = frame.t;
        if let Some(id) = duplicate_id(frame) {
            return Err(SensorError::DuplicateId { t, id });
        }
        let lim = self.limits;
        let mut continuing = 0;
        for p in &frame.people {
            if p.x.abs() > lim.max_abs_coord_m || p.y.abs() > lim.max_abs_coord_m {
                return Err(SensorError::Jump {
                    t,
                    id: p.id.clone(),
                    what: format!(
                        "is at ({}, {}), more than {} m from the map origin",
                        p.x, p.y, lim.max_abs_coord_m
                    ),
                });
            }
            let Some(seen) = self.people.get_mut(p.id.as_str()) else {
                continue;
            };
            if self.last_frame.is_some_and(|(lt, _)| lt == seen.t) {
                continuing += 1;
            }
            let dt = t - seen.t;
            let dist = (p.x - seen.x).hypot(p.y - seen.y);
            if dist > lim.max_speed_mps * dt + lim.jump_slack_m {
                let what = format!(
                    "moved {dist:.2} m in {dt:.3} s (limit {} m/s + {} m)",
                    lim.max_speed_mps, lim.jump_slack_m
                );
                // Restart the track here: one bad frame, not a bad session.
                *seen = Seen { x: p.x, y: p.y, t };
                return Err(SensorError::Jump {
                    t,
                    id: p.id.clone(),
                    what,
                });
            }
        }
        for p in &frame.people {
            let seen = Seen { x: p.x, y: p.y, t };
            match self.people.get_mut(p.id.as_str()) {
                Some(s) => *s = seen,
                None => {
                    self.people.insert(p.id.clone(), seen);
                }
            }
        }
        if let Some((_, before)) = self.last_frame {
            self.stats.vanished += before.saturating_sub(continuing) as u64;
        }
        self.last_frame = Some((t, frame.people.len()));
        if t - self.last_forget >= 1.0 {
            let horizon = t - lim.forget_after_s;
            self.people.retain(|_, s| s.t >= horizon);
            self.last_forget = t;
        }
        Ok(())
    }
}

/// The first id that appears twice. Quadratic for the usual handful of
/// people, which beats hashing; a set for crowds.
fn duplicate_id(frame: &TrackFrame) -> Option<String> {
    let people = &frame.people;
    if people.len() <= 48 {
        for (i, a) in people.iter().enumerate() {
            if people[i + 1..].iter().any(|b| b.id == a.id) {
                return Some(a.id.clone());
            }
        }
        return None;
    }
    let mut ids = HashSet::with_capacity(people.len());
    people
        .iter()
        .find(|p| !ids.insert(p.id.as_str()))
        .map(|p| p.id.clone())
}
