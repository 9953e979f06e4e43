//! The envelope around every Zenoh payload: a magic tag, a schema name and
//! version, then the postcard body. A receiver can tell "not ours", "ours
//! but a version I do not read" and "broken" apart, and says which.

use serde::{Deserialize, Serialize, de::DeserializeOwned};

/// First bytes of every envelope; cheap to check and never valid postcard
/// of a schema-name length that anyone would use.
pub const MAGIC: &[u8; 4] = b"HRI\x00";

/// A message type that travels in an envelope. Bump `VERSION` whenever the
/// postcard layout changes (postcard is not self-describing: adding a field
/// changes the layout).
pub trait Wire: Serialize + DeserializeOwned {
    /// The schema name in the header, e.g. `hri.session`; unique per type.
    const SCHEMA: &'static str;
    /// The only version of `SCHEMA` this build writes and reads.
    const VERSION: u16;
}

#[derive(Serialize, Deserialize)]
struct Head<'a> {
    schema: &'a str,
    version: u16,
}

/// Why a payload could not be decoded.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum EnvelopeError {
    /// The payload does not start with [`MAGIC`]: it is not ours.
    #[error("not an hri envelope ({len} bytes, expected the magic {MAGIC:?} first)")]
    NotAnEnvelope {
        /// Length of the whole payload, bytes.
        len: usize,
    },
    /// The magic is there but the header does not decode (postcard's reason).
    #[error("broken envelope header: {0}")]
    BadHeader(String),
    /// Ours, but another message type.
    #[error("expected a {expected:?} message, found {found:?}")]
    WrongSchema {
        /// The schema of the type asked for.
        expected: &'static str,
        /// The schema in the header.
        found: String,
    },
    /// The right schema at a version this build does not read; there is no
    /// reading of older or newer versions.
    #[error(
        "{schema:?} version {found} cannot be read by this build, which reads version {expected}"
    )]
    UnknownVersion {
        /// The schema name.
        schema: &'static str,
        /// The version this build reads.
        expected: u16,
        /// The version in the header.
        found: u16,
    },
    /// The body does not decode as the type, or bytes follow it.
    #[error("broken {schema:?} body: {reason}")]
    BadBody {
        /// The schema name.
        schema: &'static str,
        /// Postcard's error, or the count of trailing bytes.
        reason: String,
    },
}

/// Encodes a message; serializing our own types to a `Vec` cannot fail
/// except on a type postcard does not support, a programming error caught
/// by the round-trip tests.
pub fn encode<T: Wire>(value: &T) -> Vec<u8> {
    let mut out = MAGIC.to_vec();
    let head = Head {
        schema: T::SCHEMA,
        version: T::VERSION,
    };
    out = postcard::to_extend(&head, out).expect("envelope header encodes");
    postcard::to_extend(value, out).expect("wire types are postcard-compatible")
}

/// Decodes a message of type `T`, checking magic, schema and version first.
pub fn decode<T: Wire>(bytes: &[u8]) -> Result<T, EnvelopeError> {
    let rest = bytes
        .strip_prefix(MAGIC.as_slice())
        .ok_or(EnvelopeError::NotAnEnvelope { len: bytes.len() })?;
    let (head, body): (Head, &[u8]) =
        postcard::take_from_bytes(rest).map_err(|e| EnvelopeError::BadHeader(e.to_string()))?;
    if head.schema != T::SCHEMA {
        return Err(EnvelopeError::WrongSchema {
            expected: T::SCHEMA,
            found: head.schema.to_owned(),
        });
    }
    if head.version != T::VERSION {
        return Err(EnvelopeError::UnknownVersion {
            schema: T::SCHEMA,
            expected: T::VERSION,
            found: head.version,
        });
    }
    let (value, tail) =
        postcard::take_from_bytes::<T>(body).map_err(|e| EnvelopeError::BadBody {
            schema: T::SCHEMA,
            reason: e.to_string(),
        })?;
    if !tail.is_empty() {
        return Err(EnvelopeError::BadBody {
            schema: T::SCHEMA,
            reason: format!("{} trailing bytes", tail.len()),
        });
    }
    Ok(value)
}

/// The schema name of a payload without decoding its body, for logs and
/// for routing on a key that carries several message types.
pub fn peek_schema(bytes: &[u8]) -> Result<(String, u16), EnvelopeError> {
    let rest = bytes
        .strip_prefix(MAGIC.as_slice())
        .ok_or(EnvelopeError::NotAnEnvelope { len: bytes.len() })?;
    let (head, _): (Head, &[u8]) =
        postcard::take_from_bytes(rest).map_err(|e| EnvelopeError::BadHeader(e.to_string()))?;
    Ok((head.schema.to_owned(), head.version))
}

impl Wire for crate::record::Session {
    const SCHEMA: &'static str = "hri.session";
    const VERSION: u16 = 1;
}
