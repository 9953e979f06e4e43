//! The JSONL record parser must turn any text into a record or a list of
//! problems, never a panic; a record it accepts must write back to text it
//! accepts again, unchanged.
#![no_main]

use hri_shared::record;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(session) = record::parse_session(text) {
        let written = record::write_session(&session);
        let again = record::parse_session(&written).expect("written records parse");
        assert_eq!(record::write_session(&again), written);
    }
});
