//! The model bundle file: one versioned, content-hashed container for
//! everything an edge needs to act (the body is the policies crate's model,
//! postcard-encoded), with a JSON manifest a person or tool can read
//! without decoding the model.
//!
//! ```text
//! magic "HRIBNDL\0" | u16 LE format | u32 LE manifest length | manifest JSON
//!                   | u64 LE body length | body
//! ```
//! The manifest carries the SHA-256 of the body; a loader checks the
//! format, the lengths and the hash before anyone decodes the body.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// First 8 bytes of every bundle file.
pub const MAGIC: &[u8; 8] = b"HRIBNDL\0";
/// The only container format this build writes and reads (`docs/bundle.md`).
pub const FORMAT: u16 = 1;

/// What a bundle says about itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The fleet's name for this model, e.g. `v7`; a key chunk.
    pub version: String,
    /// nb-1, nb-3, dnn-1, dnn-3, dnn-3-am or nn.
    pub predictor: String,
    /// Schema version of the body the policies crate reads.
    pub body_schema: u16,
    /// Lowercase hex SHA-256 of the body; filled in by [`encode`].
    pub body_sha256: String,
    /// Byte length of the body; filled in by [`encode`].
    pub body_len: u64,
    /// Training sessions.
    pub sessions: usize,
    /// The training sessions' stores, sorted and unique.
    pub stores: Vec<String>,
    /// Training examples.
    pub decision_points: usize,
    /// Classes of the action space, "no action" included.
    pub classes: usize,
    /// Seed of the fit: same records and seed, same bytes.
    pub seed: u64,
    /// Training and validation figures, by name.
    #[serde(default)]
    pub metrics: BTreeMap<String, f64>,
}

/// Why bytes are not a bundle this build can use, in the order checked.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum BundleError {
    /// The bytes do not start with [`MAGIC`].
    #[error("not a model bundle (expected the magic {MAGIC:?} at the start)")]
    NotABundle,
    /// A container format other than [`FORMAT`].
    #[error("bundle format {found} cannot be read by this build, which reads format {FORMAT}")]
    UnknownFormat {
        /// The format number in the file.
        found: u16,
    },
    /// A length field points past the end of the bytes.
    #[error("truncated bundle: {what} needs {needed} bytes, {available} are left")]
    Truncated {
        /// The part being read, e.g. `manifest`.
        what: &'static str,
        /// Bytes it needs.
        needed: u64,
        /// Bytes left.
        available: u64,
    },
    /// The manifest is not valid JSON of a [`Manifest`] (serde's reason).
    #[error("bundle manifest is not valid: {0}")]
    Manifest(String),
    /// The body's SHA-256 is not the manifest's `body_sha256`.
    #[error("bundle body hash mismatch: manifest says {expected}, body hashes to {found}")]
    HashMismatch {
        /// The manifest's hash.
        expected: String,
        /// The body's hash.
        found: String,
    },
    /// This many bytes follow the body.
    #[error("{0} trailing bytes after the bundle body")]
    Trailing(u64),
}

/// Hex SHA-256, the content hash used in manifests.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Writes a bundle; the manifest's hash and length fields are filled in
/// from the body.
pub fn encode(manifest: &Manifest, body: &[u8]) -> Vec<u8> {
    let mut m = manifest.clone();
    m.body_sha256 = sha256_hex(body);
    m.body_len = body.len() as u64;
    // Our own struct of strings and numbers always serializes.
    let json = serde_json::to_vec(&m).unwrap_or_default();
    let mut out = Vec::with_capacity(8 + 2 + 4 + json.len() + 8 + body.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT.to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&json);
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(body);
    out
}

/// Reads only the manifest (no hash check): for listings.
pub fn manifest(bytes: &[u8]) -> Result<Manifest, BundleError> {
    split(bytes).map(|(m, _)| m)
}

/// Checks a bundle and returns its manifest and verified body.
pub fn decode(bytes: &[u8]) -> Result<(Manifest, &[u8]), BundleError> {
    let (m, body) = split(bytes)?;
    let found = sha256_hex(body);
    if found != m.body_sha256 {
        return Err(BundleError::HashMismatch {
            expected: m.body_sha256,
            found,
        });
    }
    Ok((m, body))
}

fn split(bytes: &[u8]) -> Result<(Manifest, &[u8]), BundleError> {
    let rest = bytes
        .strip_prefix(MAGIC.as_slice())
        .ok_or(BundleError::NotABundle)?;
    let (format, rest) = take(rest, 2, "format")?;
    let format = u16::from_le_bytes([format[0], format[1]]);
    if format != FORMAT {
        return Err(BundleError::UnknownFormat { found: format });
    }
    let (len, rest) = take(rest, 4, "manifest length")?;
    let len = u32::from_le_bytes([len[0], len[1], len[2], len[3]]) as u64;
    let (json, rest) = take(rest, len, "manifest")?;
    let m: Manifest =
        serde_json::from_slice(json).map_err(|e| BundleError::Manifest(e.to_string()))?;
    let (blen, rest) = take(rest, 8, "body length")?;
    let mut b = [0u8; 8];
    b.copy_from_slice(blen);
    let (body, rest) = take(rest, u64::from_le_bytes(b), "body")?;
    if !rest.is_empty() {
        return Err(BundleError::Trailing(rest.len() as u64));
    }
    Ok((m, body))
}

fn take<'a>(
    bytes: &'a [u8],
    n: u64,
    what: &'static str,
) -> Result<(&'a [u8], &'a [u8]), BundleError> {
    if (bytes.len() as u64) < n {
        return Err(BundleError::Truncated {
            what,
            needed: n,
            available: bytes.len() as u64,
        });
    }
    Ok(bytes.split_at(n as usize))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn manifest() -> Manifest {
        Manifest {
            version: "v1".into(),
            predictor: "nb-1".into(),
            body_schema: 1,
            body_sha256: String::new(),
            body_len: 0,
            sessions: 3,
            stores: vec!["store-a".into()],
            decision_points: 30,
            classes: 5,
            seed: 7,
            metrics: BTreeMap::from([("val_accuracy".into(), 0.5)]),
        }
    }

    #[test]
    fn round_trip_and_every_failure() {
        let bytes = encode(&manifest(), b"model body");
        let (m, body) = decode(&bytes).unwrap();
        assert_eq!(body, b"model body");
        assert_eq!(m.body_len, 10);
        assert_eq!(m.body_sha256, sha256_hex(b"model body"));
        for cut in [3, 9, 12, 20, bytes.len() - 1] {
            assert!(
                matches!(
                    decode(&bytes[..cut]),
                    Err(BundleError::Truncated { .. }) | Err(BundleError::NotABundle)
                ),
                "cut {cut}"
            );
        }
        let mut flipped = bytes.clone();
        *flipped.last_mut().unwrap() ^= 1;
        assert!(matches!(
            decode(&flipped),
            Err(BundleError::HashMismatch { .. })
        ));
        let mut other = bytes.clone();
        other[8] = 9;
        assert_eq!(decode(&other), Err(BundleError::UnknownFormat { found: 9 }));
        assert_eq!(decode(b"{}"), Err(BundleError::NotABundle));
        let mut longer = bytes.clone();
        longer.push(0);
        assert_eq!(decode(&longer), Err(BundleError::Trailing(1)));
    }
}
