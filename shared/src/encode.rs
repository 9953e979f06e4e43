//! Serializing the project's own types, which cannot fail: they are plain
//! structs, enums, strings, numbers and maps with string keys, with no
//! custom serializers. Serde still returns a `Result`; these helpers turn
//! the impossible error into a panic naming the type, a programming error
//! the round-trip tests would show, instead of the empty output that
//! `unwrap_or_default()` would quietly write into a file or a signature.

use serde::Serialize;

fn impossible(format: &str, type_name: &str, e: impl std::fmt::Display) -> ! {
    panic!("{type_name} cannot be written as {format}: {e} (a type this crate should never build)")
}

/// Compact JSON.
pub fn json<T: Serialize + ?Sized>(value: &T) -> Vec<u8> {
    serde_json::to_vec(value).unwrap_or_else(|e| impossible("JSON", std::any::type_name::<T>(), e))
}

/// Indented JSON, for files people read.
pub fn json_pretty<T: Serialize + ?Sized>(value: &T) -> Vec<u8> {
    serde_json::to_vec_pretty(value)
        .unwrap_or_else(|e| impossible("JSON", std::any::type_name::<T>(), e))
}

/// Postcard, the wire form inside envelopes and bundles.
pub fn postcard<T: Serialize + ?Sized>(value: &T) -> Vec<u8> {
    postcard::to_allocvec(value)
        .unwrap_or_else(|e| impossible("postcard", std::any::type_name::<T>(), e))
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    #[test]
    fn plain_types_encode_as_serde_would() {
        let m: BTreeMap<&str, f64> = [("a", 1.5)].into();
        assert_eq!(super::json(&m), br#"{"a":1.5}"#);
        assert_eq!(super::postcard(&7u16), vec![7]);
        assert!(super::json_pretty(&m).contains(&b'\n'));
    }

    #[test]
    #[should_panic(expected = "cannot be written as JSON")]
    fn a_map_with_non_string_keys_is_a_loud_bug_not_an_empty_file() {
        let m: BTreeMap<(u8, u8), u8> = [((1, 2), 3)].into();
        let _ = super::json(&m);
    }
}
