//! The model bundle file: one versioned, content-hashed container for
//! everything an edge needs to act (the body is the policies crate's model,
//! postcard-encoded), with a JSON manifest a person or tool can read
//! without decoding the model.
//!
//! ```text
//! magic "HRIBNDL\0" | u16 LE format | u32 LE manifest length | manifest JSON
//!                   | u64 LE body length | body
//!                   [format 2: | signer public key (32) | ed25519 signature (64)]
//! ```
//! The manifest carries the SHA-256 of the body; a loader checks the
//! format, the lengths and the hash before anyone decodes the body.
//! Format 2 is format 1 signed by the learner ([`sign`]): the signature
//! covers the SHA-256 of every byte before it (manifest and body), so an
//! edge that pins the learner's key ([`verify`]) installs only what the
//! learner itself wrote.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// First 8 bytes of every bundle file.
pub const MAGIC: &[u8; 8] = b"HRIBNDL\0";
/// Unsigned: what `hri train` writes; an edge refuses it from the fleet.
pub const FORMAT: u16 = 1;
/// Signed by the learner.
pub const FORMAT_SIGNED: u16 = 2;
/// The domain of a bundle signature (`signing`): what the key signs is
/// this, a zero byte, and the SHA-256 of the bundle up to the signature.
pub const SIGN_DOMAIN: &str = "hri.bundle/2";
const SIG_TRAILER: u64 = (crate::signing::PUBLIC_LEN + crate::signing::SIGNATURE_LEN) as u64;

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
    /// The learner's training run that made it (`run-00003`); none for
    /// `hri train`. Added after format 2 as an optional field: older
    /// readers ignore it (unknown manifest fields are accepted).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub run: Option<String>,
    /// [`session_set_sha256`] of the sessions it was trained on; none for
    /// `hri train`. Optional like `run`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub data_sha256: Option<String>,
}

/// A name for a set of sessions that two runs share exactly when they
/// trained on the same sessions: lowercase hex SHA-256 of the ids, sorted,
/// each followed by a newline.
pub fn session_set_sha256<S: AsRef<str>>(ids: &[S]) -> String {
    let mut sorted: Vec<&str> = ids.iter().map(AsRef::as_ref).collect();
    sorted.sort_unstable();
    let mut text = String::new();
    for id in sorted {
        text.push_str(id);
        text.push('\n');
    }
    sha256_hex(text.as_bytes())
}

/// Why bytes are not a bundle this build can use, in the order checked.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum BundleError {
    /// The bytes do not start with [`MAGIC`].
    #[error("not a model bundle (expected the magic {MAGIC:?} at the start)")]
    NotABundle,
    /// A container format other than [`FORMAT`] and [`FORMAT_SIGNED`].
    #[error(
        "bundle format {found} cannot be read by this build, which reads formats {FORMAT} and {FORMAT_SIGNED}"
    )]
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
    /// A signed bundle whose signature is missing, forged or by a key
    /// this edge does not pin.
    #[error("bundle {version}: {source}")]
    Signature {
        /// The version the manifest claims.
        version: String,
        /// Why the signature was refused.
        source: crate::signing::SignError,
    },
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
    let json = crate::encode::json(&m);
    let mut out = Vec::with_capacity(8 + 2 + 4 + json.len() + 8 + body.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT.to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&json);
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(body);
    out
}

/// Reads only the manifest (no hash or signature check): for listings.
pub fn manifest(bytes: &[u8]) -> Result<Manifest, BundleError> {
    split(bytes).map(|p| p.manifest)
}

/// Checks a bundle (format 1 or 2) and returns its manifest and verified
/// body. It does not check a signature: that is [`verify`]'s job, for
/// bundles that come from the network.
pub fn decode(bytes: &[u8]) -> Result<(Manifest, &[u8]), BundleError> {
    let p = split(bytes)?;
    check_hash(p.manifest, p.body)
}

fn check_hash(m: Manifest, body: &[u8]) -> Result<(Manifest, &[u8]), BundleError> {
    let found = sha256_hex(body);
    if found != m.body_sha256 {
        return Err(BundleError::HashMismatch {
            expected: m.body_sha256,
            found,
        });
    }
    Ok((m, body))
}

/// The bundle signed by `signer`, as format 2 (a format 2 bundle is
/// signed anew). The input is checked first, so nothing broken is signed.
pub fn sign(bytes: &[u8], signer: &crate::signing::Signer) -> Result<Vec<u8>, BundleError> {
    let p = split(bytes)?;
    check_hash(p.manifest, p.body)?;
    let mut out = bytes[..p.signed_len].to_vec();
    out[MAGIC.len()..MAGIC.len() + 2].copy_from_slice(&FORMAT_SIGNED.to_le_bytes());
    let sig = signer.sign(SIGN_DOMAIN, &Sha256::digest(&out));
    out.extend_from_slice(&signer.public().to_bytes());
    out.extend_from_slice(&sig);
    Ok(out)
}

/// Checks a bundle from the network: signed (format 2) by a key in
/// `trust`, and then as [`decode`] does. A re-hashed or edited bundle
/// fails the signature; an unsigned one is refused.
pub fn verify<'a>(
    bytes: &'a [u8],
    trust: &crate::signing::Trust,
) -> Result<(Manifest, &'a [u8]), BundleError> {
    let p = split(bytes)?;
    let sig_err = |source| BundleError::Signature {
        version: p.manifest.version.clone(),
        source,
    };
    let Some((signer, signature)) = p.signature else {
        return Err(sig_err(crate::signing::SignError::Unsigned(format!(
            "format {FORMAT} carries no signature; the learner signs what it rolls out (format {FORMAT_SIGNED})"
        ))));
    };
    let digest = Sha256::digest(&bytes[..p.signed_len]);
    trust
        .verify("the bundle", SIGN_DOMAIN, &digest, signer, signature)
        .map_err(sig_err)?;
    check_hash(p.manifest, p.body)
}

struct Parts<'a> {
    manifest: Manifest,
    body: &'a [u8],
    /// Bytes from the magic through the body: what the signature covers.
    signed_len: usize,
    /// Format 2: the signer's public key and the signature.
    signature: Option<(&'a [u8], &'a [u8])>,
}

fn split(bytes: &[u8]) -> Result<Parts<'_>, BundleError> {
    let rest = bytes
        .strip_prefix(MAGIC.as_slice())
        .ok_or(BundleError::NotABundle)?;
    let (format, rest) = take(rest, 2, "format")?;
    let format = u16::from_le_bytes([format[0], format[1]]);
    if format != FORMAT && format != FORMAT_SIGNED {
        return Err(BundleError::UnknownFormat { found: format });
    }
    let (len, rest) = take(rest, 4, "manifest length")?;
    let len = u32::from_le_bytes([len[0], len[1], len[2], len[3]]) as u64;
    let (json, rest) = take(rest, len, "manifest")?;
    let manifest: Manifest =
        serde_json::from_slice(json).map_err(|e| BundleError::Manifest(e.to_string()))?;
    let (blen, rest) = take(rest, 8, "body length")?;
    let mut b = [0u8; 8];
    b.copy_from_slice(blen);
    let (body, rest) = take(rest, u64::from_le_bytes(b), "body")?;
    let signed_len = bytes.len() - rest.len();
    let (signature, rest) = if format == FORMAT_SIGNED {
        let (trailer, rest) = take(rest, SIG_TRAILER, "signature")?;
        let (signer, sig) = trailer.split_at(crate::signing::PUBLIC_LEN);
        (Some((signer, sig)), rest)
    } else {
        (None, rest)
    };
    if !rest.is_empty() {
        return Err(BundleError::Trailing(rest.len() as u64));
    }
    Ok(Parts {
        manifest,
        body,
        signed_len,
        signature,
    })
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
            run: None,
            data_sha256: None,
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

    #[test]
    fn only_a_pinned_signature_over_these_exact_bytes_verifies() {
        use crate::signing::{SignError, Signer, Trust};
        let learner = Signer::from_seed([7; 32]);
        let trust = Trust::new(vec![learner.public()]);
        let plain = encode(&manifest(), b"model body");
        let signed = sign(&plain, &learner).unwrap();
        let (m, body) = verify(&signed, &trust).unwrap();
        assert_eq!((m.version.as_str(), body), ("v1", b"model body".as_slice()));
        assert_eq!(
            decode(&signed).unwrap().1,
            b"model body",
            "loaders read format 2"
        );
        assert_eq!(
            sign(&signed, &learner).unwrap(),
            signed,
            "re-signing is stable"
        );
        let why = |b: &[u8]| match verify(b, &trust) {
            Err(BundleError::Signature { source, .. }) => source,
            other => panic!("expected a signature error, got {other:?}"),
        };
        assert!(matches!(why(&plain), SignError::Unsigned(_)));
        // Another body with its hash recomputed, under the old signature.
        let forged = encode(&manifest(), b"attacker body");
        let mut rehashed = forged[..forged.len()].to_vec();
        rehashed[8..10].copy_from_slice(&FORMAT_SIGNED.to_le_bytes());
        rehashed.extend_from_slice(&signed[signed.len() - SIG_TRAILER as usize..]);
        assert!(matches!(why(&rehashed), SignError::BadSignature { .. }));
        // The same, signed by a key nobody pinned.
        let attacker = Signer::from_seed([9; 32]);
        let theirs = sign(&forged, &attacker).unwrap();
        assert!(matches!(why(&theirs), SignError::UnknownSigner { .. }));
        // Any flipped bit of a signed bundle is caught.
        for i in [0, 9, 20, signed.len() - 97, signed.len() - 1] {
            let mut b = signed.clone();
            b[i] ^= 1;
            assert!(verify(&b, &trust).is_err(), "byte {i}");
        }
        assert!(matches!(
            verify(&signed[..signed.len() - 1], &trust),
            Err(BundleError::Truncated { .. })
        ));
    }
}
