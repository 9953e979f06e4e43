//! The sensor decoder and sanitizer never panic, whatever arrives.

use hri_shared::sensor::{
    Role, Sanitizer, SensorMessage, Topic, TrackFrame, TrackedPerson, decode,
};
use proptest::prelude::*;

fn topic_name() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("/hri/session".to_owned()),
        Just("/hri/tracks".to_owned()),
        Just("/hri/speech".to_owned()),
        Just("/hri/truth".to_owned()),
        "\\PC{0,12}",
    ]
}

/// Bytes that are often almost JSON: a valid frame with a splice of noise,
/// which reaches deeper into the decoder than uniform random bytes.
fn near_json() -> impl Strategy<Value = Vec<u8>> {
    let valid = br#"{"t":1.5,"people":[{"id":"7","role":"customer","x":1.0,"y":2.0,"theta":0.5}]}"#;
    (
        0..valid.len(),
        0..8usize,
        prop::collection::vec(any::<u8>(), 0..8),
    )
        .prop_map(move |(at, cut, noise)| {
            let mut v = valid[..at].to_vec();
            v.extend_from_slice(&noise);
            v.extend_from_slice(&valid[(at + cut).min(valid.len())..]);
            v
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn arbitrary_bytes_never_panic(topic in topic_name(), bytes in prop::collection::vec(any::<u8>(), 0..256)) {
        let mut s = Sanitizer::default();
        let r = s.decode(&topic, &bytes);
        prop_assert_eq!(r.is_ok(), decode(&topic, &bytes).is_ok());
        prop_assert_eq!(s.stats().total_accepted() + s.stats().total_skipped(), 1);
    }

    #[test]
    fn spliced_json_never_panics(bodies in prop::collection::vec(near_json(), 1..20)) {
        let mut s = Sanitizer::default();
        for b in &bodies {
            if let Err(e) = s.decode("/hri/tracks", b) {
                // Every error can be shown to a person.
                prop_assert!(!e.to_string().is_empty());
            }
        }
        prop_assert_eq!(
            s.stats().total_accepted() + s.stats().total_skipped(),
            bodies.len() as u64
        );
    }

    #[test]
    fn arbitrary_frames_never_panic(
        frames in prop::collection::vec(
            (any::<f64>(), prop::collection::vec((0u8..6, any::<f64>(), any::<f64>(), any::<f64>()), 0..8)),
            1..30,
        )
    ) {
        let mut s = Sanitizer::default();
        for (t, people) in frames {
            let frame = TrackFrame {
                t,
                people: people
                    .into_iter()
                    .map(|(id, x, y, theta)| TrackedPerson {
                        id: id.to_string(),
                        role: Role::Unknown,
                        x,
                        y,
                        theta,
                    })
                    .collect(),
            };
            let _ = s.accept(SensorMessage::Tracks(frame));
        }
        prop_assert!(s.stats().accepted(Topic::Tracks) <= 30);
    }
}
