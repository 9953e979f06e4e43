//! Ed25519 signatures of what the learner sends the fleet (model bundles
//! and rollout announcements), and the key files that hold the keys.
//!
//! Why: anyone who can reach a Zenoh endpoint can answer a model fetch or
//! publish an announcement, so an edge installs only what a key it pins in
//! its own configuration signed. Every signed message starts with a
//! domain string naming what it is, so a signature over one kind of
//! message is never valid for another.
//!
//! Key files are one line of text (`docs/bundle.md`, "Keys"):
//! `hri-ed25519-secret/1 <64 hex digits>` (the 32-byte seed, mode 0600) and
//! `hri-ed25519-public/1 <64 hex digits>`.

use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};

use ed25519_dalek::{Signature, Signer as _, SigningKey, VerifyingKey};

/// First word of a secret key file: kind and version of the file.
pub const SECRET_TAG: &str = "hri-ed25519-secret/1";
/// First word of a public key file.
pub const PUBLIC_TAG: &str = "hri-ed25519-public/1";
/// Bytes of a public key.
pub const PUBLIC_LEN: usize = 32;
/// Bytes of a signature.
pub const SIGNATURE_LEN: usize = 64;

/// Why a key could not be used or a signature was not accepted.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum SignError {
    /// A key file is missing, unreadable or not in the one-line format.
    #[error("key file {path}: {message}")]
    KeyFile {
        /// The file, as given.
        path: String,
        /// What is wrong with it.
        message: String,
    },
    /// The operating system gave no randomness for a new key.
    #[error("no random bytes from the operating system: {0}")]
    Random(String),
    /// The message carries no signature where one is required.
    #[error("not signed: {0}")]
    Unsigned(String),
    /// A valid-looking signature by a key this edge does not pin.
    #[error("signed by key {found}, which is not pinned here (pinned: {pinned})")]
    UnknownSigner {
        /// The signer's public key, hex.
        found: String,
        /// The pinned keys, hex, comma-separated.
        pinned: String,
    },
    /// The signature does not match the message: forged or altered.
    #[error("the signature of {what} does not verify with the signer's key {key}")]
    BadSignature {
        /// What was signed, e.g. `bundle v7`.
        what: &'static str,
        /// The claimed signer's public key, hex.
        key: String,
    },
    /// The configuration pins no key, so nothing can be verified.
    #[error("no learner key is pinned, so nothing signed can be trusted")]
    NothingPinned,
}

/// The learner's secret key.
pub struct Signer(SigningKey);

impl fmt::Debug for Signer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Signer({})", self.public())
    }
}

impl Signer {
    /// A new key from the operating system's randomness.
    pub fn generate() -> Result<Self, SignError> {
        let mut seed = [0u8; 32];
        getrandom::fill(&mut seed).map_err(|e| SignError::Random(e.to_string()))?;
        Ok(Self(SigningKey::from_bytes(&seed)))
    }

    /// The key of a 32-byte seed (deterministic: for tests and key files).
    pub fn from_seed(seed: [u8; 32]) -> Self {
        Self(SigningKey::from_bytes(&seed))
    }

    /// Reads a secret key file.
    pub fn load(path: &Path) -> Result<Self, SignError> {
        let seed = read_key_file(path, SECRET_TAG)?;
        Ok(Self::from_seed(seed))
    }

    /// The public half, which edges pin.
    pub fn public(&self) -> PublicKey {
        PublicKey(self.0.verifying_key())
    }

    /// Signs `domain` followed by `message`.
    pub fn sign(&self, domain: &str, message: &[u8]) -> [u8; SIGNATURE_LEN] {
        self.0.sign(&framed(domain, message)).to_bytes()
    }

    /// Writes `<dir>/<name>.key` (secret, readable by its owner only) and
    /// `<dir>/<name>.pub`; refuses to overwrite an existing key, which
    /// would orphan every edge that pins it.
    pub fn write_pair(&self, dir: &Path, name: &str) -> Result<(PathBuf, PathBuf), SignError> {
        let secret = dir.join(format!("{name}.key"));
        let public = dir.join(format!("{name}.pub"));
        let err = |p: &Path, e: std::io::Error| SignError::KeyFile {
            path: p.display().to_string(),
            message: e.to_string(),
        };
        std::fs::create_dir_all(dir).map_err(|e| err(dir, e))?;
        for p in [&secret, &public] {
            if p.exists() {
                return Err(SignError::KeyFile {
                    path: p.display().to_string(),
                    message: "exists; remove it first to replace the key".into(),
                });
            }
        }
        let line = format!("{SECRET_TAG} {}\n", hex(&self.0.to_bytes()));
        let mut opts = std::fs::OpenOptions::new();
        opts.write(true).create_new(true);
        #[cfg(unix)]
        std::os::unix::fs::OpenOptionsExt::mode(&mut opts, 0o600);
        let mut f = opts.open(&secret).map_err(|e| err(&secret, e))?;
        f.write_all(line.as_bytes())
            .and_then(|_| f.sync_all())
            .map_err(|e| err(&secret, e))?;
        crate::durable::write_atomic(&public, self.public().to_line().as_bytes())
            .map_err(|e| err(&public, e))?;
        Ok((secret, public))
    }
}

/// A learner's public key.
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct PublicKey(VerifyingKey);

impl fmt::Display for PublicKey {
    /// The first 16 hex digits: enough to tell keys apart in a log line.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&hex(self.0.as_bytes())[..16])
    }
}

impl fmt::Debug for PublicKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "PublicKey({self})")
    }
}

impl PublicKey {
    /// Reads a public key file.
    pub fn load(path: &Path) -> Result<Self, SignError> {
        let bytes = read_key_file(path, PUBLIC_TAG)?;
        VerifyingKey::from_bytes(&bytes)
            .map(Self)
            .map_err(|_| SignError::KeyFile {
                path: path.display().to_string(),
                message: "not a valid ed25519 public key".into(),
            })
    }

    /// The raw 32 bytes, as carried in signed messages.
    pub fn to_bytes(&self) -> [u8; PUBLIC_LEN] {
        self.0.to_bytes()
    }

    /// The public key file's content.
    pub fn to_line(&self) -> String {
        format!("{PUBLIC_TAG} {}\n", hex(self.0.as_bytes()))
    }
}

/// The learner keys an edge pins: a signature by any of them is accepted
/// (two during a key rotation, `docs/bundle.md`).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Trust(Vec<PublicKey>);

impl Trust {
    /// Trust exactly these keys.
    pub fn new(keys: Vec<PublicKey>) -> Self {
        Self(keys)
    }

    /// The public key files named in a configuration.
    pub fn load(paths: &[PathBuf]) -> Result<Self, SignError> {
        paths
            .iter()
            .map(|p| PublicKey::load(p))
            .collect::<Result<_, _>>()
            .map(Self)
    }

    /// No key pinned: every signed message is refused.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Checks that `signature` by `signer` over `domain` + `message` is
    /// valid and that `signer` is pinned here. `what` names the message in
    /// errors.
    pub fn verify(
        &self,
        what: &'static str,
        domain: &str,
        message: &[u8],
        signer: &[u8],
        signature: &[u8],
    ) -> Result<(), SignError> {
        if self.0.is_empty() {
            return Err(SignError::NothingPinned);
        }
        let found = match <[u8; PUBLIC_LEN]>::try_from(signer) {
            Ok(b) => hex(&b)[..16].to_owned(),
            Err(_) => format!("of {} bytes (expected {PUBLIC_LEN})", signer.len()),
        };
        let key = self
            .0
            .iter()
            .find(|k| k.0.as_bytes().as_slice() == signer)
            .ok_or_else(|| SignError::UnknownSigner {
                found: found.clone(),
                pinned: self
                    .0
                    .iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join(", "),
            })?;
        let bad = || SignError::BadSignature {
            what,
            key: found.clone(),
        };
        let sig = <[u8; SIGNATURE_LEN]>::try_from(signature).map_err(|_| bad())?;
        key.0
            .verify_strict(&framed(domain, message), &Signature::from_bytes(&sig))
            .map_err(|_| bad())
    }
}

/// `domain`, a zero byte, then `message`: the bytes actually signed.
fn framed(domain: &str, message: &[u8]) -> Vec<u8> {
    let mut m = Vec::with_capacity(domain.len() + 1 + message.len());
    m.extend_from_slice(domain.as_bytes());
    m.push(0);
    m.extend_from_slice(message);
    m
}

/// Lowercase hex of `bytes`, the spelling of keys in files and errors.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn read_key_file(path: &Path, tag: &str) -> Result<[u8; 32], SignError> {
    let err = |message: String| SignError::KeyFile {
        path: path.display().to_string(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
    let line = text.trim_end();
    let digits = line
        .strip_prefix(tag)
        .and_then(|r| r.strip_prefix(' '))
        .ok_or_else(|| err(format!("expected one line \"{tag} <64 hex digits>\"")))?;
    let mut out = [0u8; 32];
    if digits.len() != 64 || !digits.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Err(err(format!(
            "expected 64 hex digits after \"{tag} \", found {} characters",
            digits.len()
        )));
    }
    for (i, o) in out.iter_mut().enumerate() {
        *o = u8::from_str_radix(&digits[2 * i..2 * i + 2], 16).map_err(|e| err(e.to_string()))?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_files_round_trip_and_a_signature_verifies_only_as_signed() {
        let dir = tempfile::tempdir().unwrap();
        let s = Signer::generate().unwrap();
        let (sec, publ) = s.write_pair(dir.path(), "learner").unwrap();
        assert!(s.write_pair(dir.path(), "learner").is_err(), "no overwrite");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(&sec).unwrap().permissions().mode();
            assert_eq!(mode & 0o077, 0, "secret readable by others: {mode:o}");
        }
        let s2 = Signer::load(&sec).unwrap();
        assert_eq!(s2.public(), s.public());
        let trust = Trust::load(std::slice::from_ref(&publ)).unwrap();
        let pk = s.public().to_bytes();
        let sig = s.sign("d", b"msg");
        assert_eq!(trust.verify("m", "d", b"msg", &pk, &sig), Ok(()));
        for (domain, msg) in [("d", b"msG".as_slice()), ("e", b"msg")] {
            assert!(matches!(
                trust.verify("m", domain, msg, &pk, &sig),
                Err(SignError::BadSignature { .. })
            ));
        }
        let other = Signer::generate().unwrap();
        let osig = other.sign("d", b"msg");
        assert!(matches!(
            trust.verify("m", "d", b"msg", &other.public().to_bytes(), &osig),
            Err(SignError::UnknownSigner { .. })
        ));
        // Claiming the pinned key with another key's signature.
        assert!(matches!(
            trust.verify("m", "d", b"msg", &pk, &osig),
            Err(SignError::BadSignature { .. })
        ));
        assert_eq!(
            Trust::default().verify("m", "d", b"msg", &pk, &sig),
            Err(SignError::NothingPinned)
        );
        // A secret file is not a public one, and garbage says what is expected.
        let e = PublicKey::load(&sec).unwrap_err().to_string();
        assert!(e.contains(PUBLIC_TAG), "{e}");
        std::fs::write(dir.path().join("bad.pub"), format!("{PUBLIC_TAG} abc\n")).unwrap();
        let e = PublicKey::load(&dir.path().join("bad.pub"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.pub") && e.contains("64 hex digits"), "{e}");
    }
}
