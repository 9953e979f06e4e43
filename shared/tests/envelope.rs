//! The wire envelope: typed errors for every way a payload can be wrong,
//! and no panic on arbitrary bytes.

use hri_shared::envelope::{self, EnvelopeError, Wire};
use hri_shared::record::Session;
use proptest::prelude::*;
use serde::{Deserialize, Serialize};

#[derive(Debug, PartialEq, Serialize, Deserialize)]
struct Ping {
    n: u32,
    text: String,
}

impl Wire for Ping {
    const SCHEMA: &'static str = "test.ping";
    const VERSION: u16 = 3;
}

#[derive(Debug, PartialEq, Serialize, Deserialize)]
struct PingV4 {
    n: u32,
    text: String,
}

impl Wire for PingV4 {
    const SCHEMA: &'static str = "test.ping";
    const VERSION: u16 = 4;
}

#[test]
fn round_trip() {
    let p = Ping {
        n: 7,
        text: "hello".into(),
    };
    let bytes = envelope::encode(&p);
    assert_eq!(envelope::decode::<Ping>(&bytes).unwrap(), p);
    assert_eq!(
        envelope::peek_schema(&bytes).unwrap(),
        ("test.ping".to_owned(), 3)
    );
}

#[test]
fn each_failure_has_its_own_error() {
    let bytes = envelope::encode(&Ping {
        n: 1,
        text: "x".into(),
    });
    assert_eq!(
        envelope::decode::<PingV4>(&bytes),
        Err(EnvelopeError::UnknownVersion {
            schema: "test.ping",
            expected: 4,
            found: 3
        })
    );
    assert!(matches!(
        envelope::decode::<Session>(&bytes),
        Err(EnvelopeError::WrongSchema { .. })
    ));
    assert_eq!(
        envelope::decode::<Ping>(b"{\"json\": 1}"),
        Err(EnvelopeError::NotAnEnvelope { len: 11 })
    );
    assert!(matches!(
        envelope::decode::<Ping>(&bytes[..bytes.len() - 1]),
        Err(EnvelopeError::BadBody { .. })
    ));
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(matches!(
        envelope::decode::<Ping>(&longer),
        Err(EnvelopeError::BadBody { .. })
    ));
    assert!(matches!(
        envelope::decode::<Ping>(&bytes[..5]),
        Err(EnvelopeError::BadHeader(_))
    ));
}

#[test]
fn the_version_error_says_what_this_build_reads() {
    let bytes = envelope::encode(&Ping {
        n: 1,
        text: "x".into(),
    });
    let msg = envelope::decode::<PingV4>(&bytes).unwrap_err().to_string();
    assert_eq!(
        msg,
        "\"test.ping\" version 3 cannot be read by this build, which reads version 4"
    );
}

/// The example record, the seed of the structure-aware generators.
fn example() -> Session {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/good/example.jsonl"
    ))
    .expect("the good example fixture");
    hri_shared::record::parse_session(&text).expect("the good example parses")
}

/// What a decoder may answer for bytes that claim to be a session: a
/// session that survives its own round trip (so nothing was half-read), or
/// one of the typed errors, naming the session schema where it names one.
fn check_session_outcome(bytes: &[u8]) -> Result<(), TestCaseError> {
    match envelope::decode::<Session>(bytes) {
        Ok(s) => {
            let again = envelope::decode::<Session>(&envelope::encode(&s));
            prop_assert_eq!(again.as_ref(), Ok(&s));
        }
        Err(EnvelopeError::NotAnEnvelope { len }) => {
            prop_assert_eq!(len, bytes.len());
            prop_assert!(!bytes.starts_with(envelope::MAGIC));
        }
        Err(EnvelopeError::BadHeader(reason)) => prop_assert!(!reason.is_empty()),
        Err(EnvelopeError::WrongSchema { expected, found }) => {
            prop_assert_eq!(expected, "hri.session");
            prop_assert_ne!(found.as_str(), "hri.session");
        }
        Err(EnvelopeError::UnknownVersion {
            schema,
            expected,
            found,
        }) => {
            prop_assert_eq!(schema, "hri.session");
            prop_assert_ne!(found, expected);
        }
        Err(EnvelopeError::BadBody { schema, reason }) => {
            prop_assert_eq!(schema, "hri.session");
            prop_assert!(!reason.is_empty());
        }
    }
    Ok(())
}

/// A valid header for `hri.session/1` followed by `body`: random bytes
/// behind a header a real sender would write reach the body decoder,
/// which random bytes alone almost never do.
fn framed_session_body(body: &[u8]) -> Vec<u8> {
    let mut bytes = envelope::encode(&example());
    let header_len = bytes.len() - postcard::to_allocvec(&example()).expect("encodes").len();
    bytes.truncate(header_len);
    bytes.extend_from_slice(body);
    bytes
}

proptest! {
    #[test]
    fn arbitrary_bytes_get_a_typed_answer(tail in proptest::collection::vec(any::<u8>(), 0..512)) {
        check_session_outcome(&tail)?;
        let mut framed = envelope::MAGIC.to_vec();
        framed.extend_from_slice(&tail);
        check_session_outcome(&framed)?;
        if let Ok((schema, version)) = envelope::peek_schema(&framed) {
            // A header that peeks must be exactly what decode then judges.
            let wrong = schema != "hri.session" || version != 1;
            let judged_on_header = matches!(
                envelope::decode::<Session>(&framed),
                Err(EnvelopeError::WrongSchema { .. } | EnvelopeError::UnknownVersion { .. })
            );
            prop_assert_eq!(wrong, judged_on_header);
        }
    }

    #[test]
    fn random_bodies_behind_a_real_header_get_a_typed_answer(
        body in proptest::collection::vec(any::<u8>(), 0..1024),
    ) {
        let bytes = framed_session_body(&body);
        let header_refused = matches!(
            envelope::decode::<Session>(&bytes),
            Err(EnvelopeError::NotAnEnvelope { .. } | EnvelopeError::BadHeader(_))
        );
        prop_assert!(!header_refused, "a real header was refused");
        check_session_outcome(&bytes)?;
    }

    #[test]
    fn mutated_records_get_a_typed_answer(
        edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 1..4),
        cut in any::<Option<usize>>(),
    ) {
        let mut bytes = envelope::encode(&example());
        for (pos, byte) in edits {
            let i = pos % bytes.len();
            bytes[i] = byte;
        }
        if let Some(cut) = cut {
            bytes.truncate(cut % (bytes.len() + 1));
        }
        check_session_outcome(&bytes)?;
    }

    #[test]
    fn an_untouched_record_always_round_trips(drop_actions in 0usize..8) {
        let mut s = example();
        let keep = s.actions.len().saturating_sub(drop_actions);
        s.actions.truncate(keep);
        prop_assert_eq!(envelope::decode::<Session>(&envelope::encode(&s)), Ok(s));
    }
}
