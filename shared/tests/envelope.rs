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

proptest! {
    #[test]
    fn arbitrary_bytes_never_panic(tail in proptest::collection::vec(any::<u8>(), 0..512)) {
        let _ = envelope::decode::<Session>(&tail);
        let mut framed = envelope::MAGIC.to_vec();
        framed.extend_from_slice(&tail);
        let _ = envelope::decode::<Session>(&framed);
        let _ = envelope::peek_schema(&framed);
    }

    #[test]
    fn mutated_records_never_panic(pos in 0usize..4096, byte in any::<u8>()) {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/good/example.jsonl")).unwrap();
        let s = hri_shared::record::parse_session(&text).unwrap();
        let mut bytes = envelope::encode(&s);
        let i = pos % bytes.len();
        bytes[i] = byte;
        let _ = envelope::decode::<Session>(&bytes);
    }
}
