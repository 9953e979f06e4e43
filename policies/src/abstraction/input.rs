//! One session's sensor messages gathered by role: the customer's track,
//! the clerk's track and every utterance, truth left out.
//!
//! The tracker's ids change on swaps, so tracks are joined by the role the
//! tracker reports, not by id; with two people of one role in a frame the
//! one nearest that role's last sample continues the track. A speaker of
//! unknown role is resolved through the ids seen in the tracks.

use std::collections::HashMap;

use hri_shared::record::Actor;
use hri_shared::sensor::{Role, SensorMessage, SessionEventKind, TrackedPerson};

use crate::motion::{Point, TrackSample};

/// A recognized utterance, which becomes an action at its end.
#[derive(Debug, Clone, PartialEq)]
pub struct Utterance {
    /// Seconds, sensor clock, of the utterance's end.
    pub t_end: f64,
    /// Who spoke, from the speech role or, for `unknown`, the tracked id.
    pub actor: Actor,
    /// The recognizer's text, trimmed, not empty.
    pub text: String,
}

/// What the abstraction needs of one visit.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionLog {
    /// Session id of the first `begin` event; `None` without one.
    pub session: Option<String>,
    /// Store id of the first `begin` event.
    pub store: Option<String>,
    /// Seconds, time of the first `begin` event.
    pub begin: Option<f64>,
    /// Seconds, time of the first `end` event.
    pub end: Option<f64>,
    /// The customer's track; a sample not later than the previous is dropped.
    pub customer: Vec<TrackSample>,
    /// The clerk's (shopkeeper's or robot's) track, likewise strictly in time.
    pub clerk: Vec<TrackSample>,
    /// Shopkeeper, or robot when the tracker saw a robot serve.
    pub clerk_actor: Actor,
    /// Every usable utterance, in arrival order.
    pub speech: Vec<Utterance>,
    /// Earliest and latest time of any message, for logs without session events.
    pub span: Option<(f64, f64)>,
    ids: HashMap<String, Actor>,
}

impl Default for SessionLog {
    fn default() -> Self {
        Self {
            session: None,
            store: None,
            begin: None,
            end: None,
            customer: Vec::new(),
            clerk: Vec::new(),
            clerk_actor: Actor::Shopkeeper,
            speech: Vec::new(),
            span: None,
            ids: HashMap::new(),
        }
    }
}

impl SessionLog {
    /// Gathers messages (in log-time order, as a replay delivers them).
    pub fn from_messages<'a>(msgs: impl IntoIterator<Item = &'a SensorMessage>) -> Self {
        let mut log = Self::default();
        for m in msgs {
            log.push(m);
        }
        log
    }

    /// Adds one message; messages that cannot be used (non-finite, empty
    /// text, a speaker nobody tracked) are dropped.
    pub fn push(&mut self, m: &SensorMessage) {
        let t = m.time();
        if !t.is_finite() {
            return;
        }
        self.span = Some(self.span.map_or((t, t), |(a, b)| (a.min(t), b.max(t))));
        match m {
            SensorMessage::Session(e) => match e.event {
                SessionEventKind::Begin if self.begin.is_none() => {
                    self.begin = Some(e.t);
                    self.session = Some(e.session.clone());
                    self.store = Some(e.store.clone());
                }
                SessionEventKind::End if self.end.is_none() => self.end = Some(e.t),
                _ => {}
            },
            SensorMessage::Tracks(f) => {
                let customer = pick(&f.people, &[Role::Customer], self.customer.last());
                let clerk = pick(
                    &f.people,
                    &[Role::Shopkeeper, Role::Robot],
                    self.clerk.last(),
                );
                if let Some(p) = customer {
                    self.ids.insert(p.id.clone(), Actor::Customer);
                    push_sample(&mut self.customer, f.t, p);
                }
                if let Some(p) = clerk {
                    let actor = if p.role == Role::Robot {
                        Actor::Robot
                    } else {
                        Actor::Shopkeeper
                    };
                    self.clerk_actor = actor;
                    self.ids.insert(p.id.clone(), actor);
                    push_sample(&mut self.clerk, f.t, p);
                }
            }
            SensorMessage::Speech(s) => {
                let actor = match s.role {
                    Role::Customer => Some(Actor::Customer),
                    Role::Shopkeeper => Some(Actor::Shopkeeper),
                    Role::Robot => Some(Actor::Robot),
                    Role::Unknown => self.ids.get(&s.speaker).copied(),
                };
                let text = s.text.trim();
                if let Some(actor) = actor.filter(|_| !text.is_empty()) {
                    self.speech.push(Utterance {
                        t_end: s.t_end,
                        actor,
                        text: text.to_owned(),
                    });
                }
            }
            SensorMessage::Truth(_) => {}
        }
    }

    /// Session bounds: the session events, else the messages' time span.
    pub fn bounds(&self) -> Option<(f64, f64)> {
        let (a, b) = self.span?;
        let begin = self.begin.unwrap_or(a);
        Some((begin, self.end.unwrap_or(b).max(begin)))
    }
}

/// The person of one of `roles` closest to the role's last sample (the
/// first one when the track has not started).
fn pick<'a>(
    people: &'a [TrackedPerson],
    roles: &[Role],
    last: Option<&TrackSample>,
) -> Option<&'a TrackedPerson> {
    let ok = people
        .iter()
        .filter(|p| roles.contains(&p.role) && p.x.is_finite() && p.y.is_finite());
    match last {
        None => ok.into_iter().next(),
        Some(l) => ok.min_by(|a, b| {
            let d = |p: &TrackedPerson| Point::new(p.x, p.y).dist(l.pos());
            d(a).total_cmp(&d(b))
        }),
    }
}

fn push_sample(track: &mut Vec<TrackSample>, t: f64, p: &TrackedPerson) {
    if track.last().is_none_or(|l| t > l.t) {
        track.push(TrackSample::new(t, p.x, p.y));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hri_shared::sensor::{SpeechEvent, TrackFrame};

    fn person(id: &str, role: Role, x: f64) -> TrackedPerson {
        TrackedPerson {
            id: id.into(),
            role,
            x,
            y: 0.0,
            theta: 0.0,
        }
    }

    #[test]
    fn tracks_follow_roles_across_id_swaps_and_speakers_resolve() {
        let msgs = [
            SensorMessage::Tracks(TrackFrame {
                t: 1.0,
                people: vec![
                    person("1", Role::Customer, 0.0),
                    person("2", Role::Robot, 5.0),
                ],
            }),
            // The customer's id swapped; a stray second customer far away.
            SensorMessage::Tracks(TrackFrame {
                t: 1.05,
                people: vec![
                    person("9", Role::Customer, 7.0),
                    person("3", Role::Customer, 0.05),
                    person("2", Role::Robot, f64::NAN),
                ],
            }),
            SensorMessage::Speech(SpeechEvent {
                t_start: 0.5,
                t_end: 1.1,
                speaker: "3".into(),
                role: Role::Unknown,
                text: " hello ".into(),
            }),
            SensorMessage::Speech(SpeechEvent {
                t_start: 0.5,
                t_end: 1.2,
                speaker: "nobody".into(),
                role: Role::Unknown,
                text: "lost".into(),
            }),
        ];
        let log = SessionLog::from_messages(&msgs);
        assert_eq!(log.customer.len(), 2);
        assert_eq!(log.customer[1].x, 0.05);
        assert_eq!(log.clerk.len(), 1);
        assert_eq!(log.clerk_actor, Actor::Robot);
        assert_eq!(
            log.speech,
            [Utterance {
                t_end: 1.1,
                actor: Actor::Customer,
                text: "hello".into()
            }]
        );
        assert_eq!(log.bounds(), Some((1.0, 1.2)));
        assert_eq!(log.session, None);
    }
}
