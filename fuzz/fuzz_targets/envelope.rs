//! The envelope decoder must reject any byte string with a typed error or
//! return a record whose encoding decodes to the same encoding again
//! (compared as bytes, so NaN times found by the fuzzer compare equal).
#![no_main]

use hri_shared::envelope;
use hri_shared::record::Session;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(session) = envelope::decode::<Session>(data) {
        let _ = hri_shared::record::validate(&session);
        let bytes = envelope::encode(&session);
        let again: Session = envelope::decode(&bytes).expect("encoded records decode");
        assert_eq!(envelope::encode(&again), bytes);
    }
});
