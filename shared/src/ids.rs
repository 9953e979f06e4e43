//! Identifier rules: which strings may name a store, a robot, a session or a
//! landmark.
//!
//! Store and robot ids become single chunks of Zenoh key expressions, so
//! they must never carry the characters Zenoh gives a meaning to (`*`, `$`,
//! `#`, `?`, `/`) and stay short enough to read in a log line.

use std::fmt;

/// Longest store or robot id accepted; long enough for "store-tokyo-shibuya-02".
pub const MAX_ID_LEN: usize = 64;

/// Why a string is not a valid id; the message says what was expected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum IdError {
    /// The empty string.
    #[error("{what} id is empty")]
    Empty {
        /// What the id names, e.g. `store`.
        what: &'static str,
    },
    /// Longer than allowed.
    #[error("{what} id {id:?} has {len} characters, at most {max} are allowed")]
    TooLong {
        /// What the id names.
        what: &'static str,
        /// The id as given.
        id: String,
        /// Its length, bytes.
        len: usize,
        /// The limit.
        max: usize,
    },
    /// A character the rule does not allow.
    #[error("{what} id {id:?} contains {ch:?}; expected {expected}")]
    BadChar {
        /// What the id names.
        what: &'static str,
        /// The id as given.
        id: String,
        /// The first offending character.
        ch: char,
        /// The characters the rule allows.
        expected: &'static str,
    },
}

const CHUNK_CHARS: &str = "ASCII letters, digits, '-', '_' or '.'";
const SNAKE_CHARS: &str = "lowercase snake_case (a-z, 0-9, '_', starting with a letter)";

/// Checks a store or robot id: one Zenoh key chunk.
pub fn check_chunk(what: &'static str, id: &str) -> Result<(), IdError> {
    check_len(what, id)?;
    match id
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.')))
    {
        Some(ch) => Err(bad(what, id, ch, CHUNK_CHARS)),
        None => Ok(()),
    }
}

/// Checks a session id: one or more chunks separated by `/`
/// (e.g. `store-a/20261213/0007`), each a valid chunk.
pub fn check_session(id: &str) -> Result<(), IdError> {
    const WHAT: &str = "session";
    if id.is_empty() {
        return Err(IdError::Empty { what: WHAT });
    }
    if id.len() > 4 * MAX_ID_LEN {
        return Err(IdError::TooLong {
            what: WHAT,
            id: id.to_owned(),
            len: id.len(),
            max: 4 * MAX_ID_LEN,
        });
    }
    for chunk in id.split('/') {
        if chunk.is_empty() {
            return Err(bad(WHAT, id, '/', "no empty part between '/'"));
        }
        check_chunk(WHAT, chunk).map_err(|e| match e {
            IdError::BadChar { ch, expected, .. } => bad(WHAT, id, ch, expected),
            other => other,
        })?;
    }
    Ok(())
}

/// Checks a landmark or product id: lowercase snake_case, as the record
/// spec requires, so ids from different stores compare as plain strings.
pub fn check_snake(what: &'static str, id: &str) -> Result<(), IdError> {
    check_len(what, id)?;
    let first_ok = id.chars().next().is_some_and(|c| c.is_ascii_lowercase());
    match id
        .chars()
        .enumerate()
        .find(|&(i, c)| {
            !(c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_') || (i == 0 && !first_ok)
        })
        .map(|(_, c)| c)
    {
        Some(ch) => Err(bad(what, id, ch, SNAKE_CHARS)),
        None => Ok(()),
    }
}

fn check_len(what: &'static str, id: &str) -> Result<(), IdError> {
    if id.is_empty() {
        return Err(IdError::Empty { what });
    }
    let len = id.chars().count();
    if len > MAX_ID_LEN {
        return Err(IdError::TooLong {
            what,
            id: id.to_owned(),
            len,
            max: MAX_ID_LEN,
        });
    }
    Ok(())
}

fn bad(what: &'static str, id: &str, ch: char, expected: &'static str) -> IdError {
    IdError::BadChar {
        what,
        id: id.to_owned(),
        ch,
        expected,
    }
}

/// A validated store or robot id, usable as one key-expression chunk.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Chunk(String);

impl Chunk {
    /// Checks `id` with [`check_chunk`]; `what` names it in the error.
    pub fn new(what: &'static str, id: &str) -> Result<Self, IdError> {
        check_chunk(what, id)?;
        Ok(Self(id.to_owned()))
    }

    /// The id.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl fmt::Display for Chunk {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_reject_zenoh_specials_empty_and_long() {
        assert!(check_chunk("store", "store-a").is_ok());
        assert!(check_chunk("robot", "robovie_2.1").is_ok());
        for bad in ["a*b", "$x", "a/b", "a#", "a?b", "a b", "é"] {
            assert!(
                matches!(check_chunk("store", bad), Err(IdError::BadChar { .. })),
                "{bad}"
            );
        }
        assert_eq!(
            check_chunk("store", ""),
            Err(IdError::Empty { what: "store" })
        );
        let long = "s".repeat(MAX_ID_LEN + 1);
        assert!(matches!(
            check_chunk("store", &long),
            Err(IdError::TooLong { .. })
        ));
    }

    #[test]
    fn sessions_are_slash_separated_chunks() {
        assert!(check_session("store-a/20261213/0007").is_ok());
        assert!(check_session("store-a//0007").is_err());
        assert!(check_session("store-a/*").is_err());
        assert!(check_session("/x").is_err());
        assert!(check_session("").is_err());
    }

    #[test]
    fn landmarks_are_snake_case() {
        assert!(check_snake("landmark", "service_counter").is_ok());
        assert!(check_snake("landmark", "canon2").is_ok());
        for bad in ["Canon", "service-counter", "2nd", "_x", ""] {
            assert!(check_snake("landmark", bad).is_err(), "{bad}");
        }
    }
}
