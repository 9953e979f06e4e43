//! People and speech from REP-155 (ROS4HRI, `hri_msgs`) topics, turned
//! into hri's tracker frames and utterances. REP-155 spreads what hri's
//! tracker sends in one frame over several topics, so this keeps what
//! each has said: the tracked persons (`/humans/persons/tracked`), their
//! TF frames `person_<id>` (`/tf`), which voice is whose
//! (`/humans/persons/<id>/voice_id`) and each voice's recognition results
//! (`/humans/voices/<id>/speech`). Pure: the bridge feeds it decoded
//! messages in arrival order and publishes what comes out.

use std::collections::HashMap;

use hri_shared::sensor::{Role, SpeechEvent, TrackFrame, TrackedPerson};

use crate::msgs::{IdsList, LiveSpeechCore, TfMessage};
use crate::translate::MAP_FRAME;

/// REP-155's TF frame of person `<id>`: `person_<id>`.
pub const PERSON_FRAME_PREFIX: &str = "person_";

/// What the REP-155 topics have said so far.
#[derive(Debug, Default)]
pub struct Humans {
    /// Person id to (x, y, heading) in the map frame, from `/tf`.
    at: HashMap<String, (f64, f64, f64)>,
    /// Voice id to person id.
    voice_of: HashMap<String, String>,
    /// Voice id to the stamp of its first incremental result since its
    /// last final one: when the utterance started.
    started: HashMap<String, f64>,
}

impl Humans {
    /// Takes the person frames of a `/tf` broadcast; other frames are not
    /// people and are passed over. A person frame whose parent is not
    /// `map` is refused with the reason (the bridge composes no TF tree).
    pub fn tf(&mut self, m: &TfMessage) -> Vec<String> {
        let mut refused = Vec::new();
        for t in &m.transforms {
            let Some(id) = t.child_frame_id.strip_prefix(PERSON_FRAME_PREFIX) else {
                continue;
            };
            if id.is_empty() {
                continue;
            }
            if t.header.frame_id.trim_start_matches('/') != MAP_FRAME {
                refused.push(format!(
                    "{}: parent frame {:?}, expected {MAP_FRAME:?}",
                    t.child_frame_id, t.header.frame_id
                ));
                continue;
            }
            let v = t.transform.translation;
            let heading = t.transform.rotation.heading();
            self.at.insert(id.to_owned(), (v.x, v.y, heading));
        }
        refused
    }

    /// One tracker frame at the list's stamp: every tracked person whose
    /// frame `/tf` has given, as a customer (REP-155 has no roles; a
    /// shop's persons are its customers). Persons no longer tracked are
    /// forgotten.
    pub fn tracked(&mut self, l: &IdsList) -> TrackFrame {
        self.at.retain(|id, _| l.ids.contains(id));
        let mut people: Vec<TrackedPerson> = Vec::new();
        for id in &l.ids {
            if people.iter().any(|p| &p.id == id) {
                continue;
            }
            if let Some(&(x, y, theta)) = self.at.get(id) {
                people.push(TrackedPerson {
                    id: id.clone(),
                    role: Role::Customer,
                    x,
                    y,
                    theta,
                });
            }
        }
        TrackFrame {
            t: l.header.stamp.secs(),
            people,
        }
    }

    /// `/humans/persons/<person>/voice_id`: whose voice `voice` is.
    pub fn voice_id(&mut self, person: &str, voice: &str) {
        if voice.is_empty() {
            self.voice_of.retain(|_, p| p != person);
        } else {
            self.voice_of.insert(voice.to_owned(), person.to_owned());
        }
    }

    /// A recognition result of `voice`: a final one is an utterance, from
    /// the voice's first incremental result (or the final's own stamp) to
    /// the final's stamp, said by the voice's person (the voice id itself
    /// when no person claims it yet).
    pub fn speech(&mut self, voice: &str, s: &LiveSpeechCore) -> Option<SpeechEvent> {
        let t = s.header.stamp.secs();
        let text = s.r#final.trim();
        if text.is_empty() {
            if !s.incremental.trim().is_empty() {
                self.started.entry(voice.to_owned()).or_insert(t);
            }
            return None;
        }
        let t_start = self
            .started
            .remove(voice)
            .filter(|&t0| t0 <= t)
            .unwrap_or(t);
        let speaker = self
            .voice_of
            .get(voice)
            .cloned()
            .unwrap_or_else(|| voice.to_owned());
        Some(SpeechEvent {
            t_start,
            t_end: t,
            speaker,
            role: Role::Customer,
            text: text.to_owned(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msgs::{Header, Quaternion, Time, Transform, TransformStamped, Vector3};

    fn header(t: f64, frame: &str) -> Header {
        Header {
            stamp: Time::from_secs(t),
            frame_id: frame.to_owned(),
        }
    }

    fn person(id: &str, parent: &str, x: f64, y: f64, theta: f64) -> TransformStamped {
        TransformStamped {
            header: header(1.0, parent),
            child_frame_id: format!("person_{id}"),
            transform: Transform {
                translation: Vector3 { x, y, z: 0.0 },
                rotation: Quaternion::yaw(theta),
            },
        }
    }

    #[test]
    fn tracked_persons_with_a_map_frame_become_one_tracker_frame() {
        let mut h = Humans::default();
        let refused = h.tf(&TfMessage {
            transforms: vec![
                person("a1", "map", 1.0, 2.0, 0.5),
                person("b2", "/map", 3.0, 4.0, -1.0),
                person("c3", "camera", 9.0, 9.0, 0.0),
                TransformStamped {
                    child_frame_id: "base_link".into(),
                    ..person("x", "odom", 0.0, 0.0, 0.0)
                },
            ],
        });
        assert_eq!(refused.len(), 1, "{refused:?}");
        assert!(refused[0].contains("person_c3") && refused[0].contains("camera"));
        let f = h.tracked(&IdsList {
            header: header(12.5, ""),
            ids: vec!["a1".into(), "c3".into(), "b2".into(), "a1".into()],
        });
        assert_eq!(f.t, 12.5);
        let got: Vec<(&str, f64, f64)> =
            f.people.iter().map(|p| (p.id.as_str(), p.x, p.y)).collect();
        assert_eq!(got, [("a1", 1.0, 2.0), ("b2", 3.0, 4.0)]);
        assert!((f.people[0].theta - 0.5).abs() < 1e-12);
        assert!(f.people.iter().all(|p| p.role == Role::Customer));
        // b2 left: its frame is forgotten, so it does not come back with
        // a stale position when its id is reused.
        h.tracked(&IdsList {
            header: header(13.0, ""),
            ids: vec!["a1".into()],
        });
        let f = h.tracked(&IdsList {
            header: header(13.5, ""),
            ids: vec!["a1".into(), "b2".into()],
        });
        assert_eq!(f.people.len(), 1);
    }

    #[test]
    fn a_final_result_is_an_utterance_of_the_voices_person_from_its_first_partial() {
        let mut h = Humans::default();
        let r = |t: f64, inc: &str, fin: &str| LiveSpeechCore {
            header: header(t, ""),
            incremental: inc.into(),
            r#final: fin.into(),
            confidence: 0.9,
        };
        assert_eq!(h.speech("v1", &r(10.0, "how", "")), None);
        assert_eq!(h.speech("v1", &r(10.4, "how much", "")), None);
        h.voice_id("p7", "v1");
        let s = h.speech("v1", &r(11.0, "", " how much is it ")).unwrap();
        assert_eq!(
            (s.t_start, s.t_end, s.speaker.as_str(), s.text.as_str()),
            (10.0, 11.0, "p7", "how much is it")
        );
        // No partial before it: the utterance is an instant; an unclaimed
        // voice speaks as itself.
        let s = h.speech("v2", &r(20.0, "", "hello")).unwrap();
        assert_eq!((s.t_start, s.speaker.as_str()), (20.0, "v2"));
        h.voice_id("p7", "");
        let s = h.speech("v1", &r(30.0, "", "thanks")).unwrap();
        assert_eq!(s.speaker, "v1");
    }
}
