//! The sensor decoder and sanitizer must reject any byte string on any
//! topic with a typed error, and an accepted message must decode again
//! from its own encoding to the same message.
#![no_main]

use hri_shared::sensor::{Sanitizer, Topic, decode};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&which, body)) = data.split_first() else {
        return;
    };
    let topic = Topic::ALL[usize::from(which) % Topic::ALL.len()];
    let mut s = Sanitizer::default();
    if let Ok(m) = s.decode(topic.name(), body) {
        let again = decode(topic.name(), &m.to_json()).expect("encoded messages decode");
        assert_eq!(again, m);
    }
    let _ = s.decode(topic.name(), body);
});
