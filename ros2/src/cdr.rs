//! CDR payloads as rmw_zenoh carries them: a 4-byte encapsulation header
//! (`00 01 00 00`: plain CDR, little endian) then the body, whose
//! alignment counts from the end of the header.

use byteorder::{BigEndian, LittleEndian};
use serde::{Serialize, de::DeserializeOwned};

/// The header rmw_zenoh writes: CDR, little endian, no options.
pub const CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];
const CDR_BE: [u8; 4] = [0x00, 0x00, 0x00, 0x00];

/// Why bytes are not a CDR message of the expected type.
#[derive(Debug, thiserror::Error)]
pub enum CdrError {
    /// Fewer than 4 bytes, or a representation other than plain CDR.
    #[error("not a CDR payload: encapsulation header {0:02x?}")]
    Header(Vec<u8>),
    /// The body does not decode as the type.
    #[error("CDR body: {0}")]
    Body(#[from] cdr_encoding::Error),
}

/// Header and little-endian body of `msg`.
pub fn encode<T: Serialize>(msg: &T) -> Vec<u8> {
    let body = cdr_encoding::to_vec::<T, LittleEndian>(msg)
        // Our message types have no maps or unsized parts that CDR cannot
        // write: a failure is a bug in this crate.
        .unwrap_or_else(|e| panic!("CDR encoding of {}: {e}", std::any::type_name::<T>()));
    let mut out = Vec::with_capacity(4 + body.len());
    out.extend_from_slice(&CDR_LE);
    out.extend_from_slice(&body);
    out
}

/// A message from a payload in either byte order (ROS 2 writes little
/// endian; big endian is legal CDR).
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, CdrError> {
    let (head, body) = bytes
        .split_at_checked(4)
        .ok_or_else(|| CdrError::Header(bytes.to_vec()))?;
    // The last two bytes are options (padding count); the representation
    // is the first two.
    let (msg, _) = if head[..2] == CDR_LE[..2] {
        cdr_encoding::from_bytes::<T, LittleEndian>(body)?
    } else if head[..2] == CDR_BE[..2] {
        cdr_encoding::from_bytes::<T, BigEndian>(body)?
    } else {
        return Err(CdrError::Header(head.to_vec()));
    };
    Ok(msg)
}
