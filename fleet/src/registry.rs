//! The model registry: promoted bundles on disk as
//! `<data_dir>/models/v<N>.hri`, numbered from 1, each written atomically
//! so a crash never leaves a half bundle under a version name. With the
//! learner's key every bundle is signed as it is stored (format 2), so
//! what the registry serves is what edges that pin the key install.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use hri_shared::signing::Signer;

use hri_shared::bundle::{self, Manifest};
use hri_shared::durable;

/// Why the registry could not read or store a bundle.
#[derive(Debug, thiserror::Error)]
pub enum RegistryError {
    /// The models folder or a bundle file could not be read or written.
    #[error("model registry {path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// No such version (or not a version name like `v7`).
    #[error("no model version {0:?} in the registry")]
    Unknown(String),
    /// The bundle could not be signed.
    #[error("model {version}: {source}")]
    Bundle {
        /// The version being stored.
        version: String,
        /// Why signing failed.
        source: bundle::BundleError,
    },
    /// `resign` was asked of a learner that cannot sign.
    #[error("re-signing needs the learner's signing key (signing_key in the fleet config)")]
    NoSigner,
}

/// The promoted bundles, one file `<data_dir>/models/v<N>.hri` per version.
#[derive(Debug, Clone)]
pub struct Registry {
    data_dir: PathBuf,
    dir: PathBuf,
    signer: Option<Arc<Signer>>,
}

/// `v7` -> 7.
pub fn version_number(v: &str) -> Option<u64> {
    v.strip_prefix('v')?
        .parse()
        .ok()
        .filter(|n| *n > 0 && !v.starts_with("v0"))
}

impl Registry {
    /// Opens (creating if needed) the registry below `data_dir`.
    pub fn open(data_dir: &Path) -> Result<Self, RegistryError> {
        let dir = data_dir.join("models");
        durable::create_dir_all_durable(&dir).map_err(|source| RegistryError::Io {
            path: dir.clone(),
            source,
        })?;
        Ok(Self {
            data_dir: data_dir.to_owned(),
            dir,
            signer: None,
        })
    }

    /// Signs every bundle it stores from now on with `signer`.
    pub fn with_signer(mut self, signer: Option<Arc<Signer>>) -> Self {
        self.signer = signer;
        self
    }

    /// The learner's data folder this registry lives in.
    pub fn data_dir(&self) -> &Path {
        &self.data_dir
    }

    /// Where version `version`'s bundle is (whether or not it exists).
    pub fn path(&self, version: &str) -> PathBuf {
        self.dir.join(format!("{version}.hri"))
    }

    /// Stored version numbers, ascending.
    pub fn versions(&self) -> Result<Vec<u64>, RegistryError> {
        let rd = std::fs::read_dir(&self.dir).map_err(|source| RegistryError::Io {
            path: self.dir.clone(),
            source,
        })?;
        let mut out: Vec<u64> = rd
            .flatten()
            .filter_map(|e| {
                let name = e.file_name().into_string().ok()?;
                version_number(name.strip_suffix(".hri")?)
            })
            .collect();
        out.sort_unstable();
        Ok(out)
    }

    /// The name the next promoted bundle gets.
    pub fn next_version(&self) -> Result<String, RegistryError> {
        let last = self.versions()?.last().copied().unwrap_or(0);
        Ok(format!("v{}", last + 1))
    }

    /// A bundle is stored under `version`.
    pub fn contains(&self, version: &str) -> bool {
        version_number(version).is_some() && self.path(version).is_file()
    }

    /// Stores a bundle under the version its manifest names, signed with
    /// the learner's key when the registry has one.
    pub fn put(&self, version: &str, bytes: &[u8]) -> Result<(), RegistryError> {
        let path = self.path(version);
        let signed;
        let bytes = match &self.signer {
            Some(s) => {
                signed = bundle::sign(bytes, s).map_err(|source| RegistryError::Bundle {
                    version: version.to_owned(),
                    source,
                })?;
                &signed
            }
            None => bytes,
        };
        durable::write_atomic(&path, bytes).map_err(|source| RegistryError::Io { path, source })
    }

    /// The stored bytes of `version` (signed, as edges fetch them).
    pub fn get(&self, version: &str) -> Result<Vec<u8>, RegistryError> {
        if version_number(version).is_none() {
            return Err(RegistryError::Unknown(version.to_owned()));
        }
        let path = self.path(version);
        std::fs::read(&path).map_err(|source| match source.kind() {
            std::io::ErrorKind::NotFound => RegistryError::Unknown(version.to_owned()),
            _ => RegistryError::Io { path, source },
        })
    }

    /// After a key rotation: every stored bundle signed anew with the
    /// registry's (new) key, so a rollback to it installs on edges that
    /// pin only the new key. Each must first verify with a key of
    /// `previous` (the keys pinned before the rotation): a file altered on
    /// the learner's disk is refused, not laundered by a fresh signature.
    /// Returns the versions re-signed; the first refusal stops it, naming
    /// the version, with the ones before it already re-signed (running it
    /// again is harmless: a bundle already signed by the new key passes
    /// when `previous` pins it too).
    pub fn resign_all(
        &self,
        previous: &hri_shared::signing::Trust,
    ) -> Result<Vec<String>, RegistryError> {
        let signer = self.signer.as_ref().ok_or(RegistryError::NoSigner)?;
        let mut done = Vec::new();
        for n in self.versions()? {
            let version = format!("v{n}");
            let bytes = self.get(&version)?;
            let err = |source| RegistryError::Bundle {
                version: version.clone(),
                source,
            };
            bundle::verify(&bytes, previous).map_err(err)?;
            let signed = bundle::sign(&bytes, signer).map_err(err)?;
            let path = self.path(&version);
            durable::write_atomic(&path, &signed)
                .map_err(|source| RegistryError::Io { path, source })?;
            done.push(version);
        }
        Ok(done)
    }

    /// The manifest of a stored version, for listings.
    pub fn manifest(&self, version: &str) -> Option<Manifest> {
        bundle::manifest(&self.get(version).ok()?).ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn versions_count_up_and_read_back() {
        let dir = tempfile::tempdir().unwrap();
        let r = Registry::open(dir.path()).unwrap();
        assert_eq!(r.next_version().unwrap(), "v1");
        r.put("v1", b"one").unwrap();
        r.put("v2", b"two").unwrap();
        std::fs::write(dir.path().join("models/v3.hri.tmp"), b"half").unwrap();
        std::fs::write(dir.path().join("models/notes.txt"), b"x").unwrap();
        assert_eq!(r.versions().unwrap(), vec![1, 2]);
        assert_eq!(r.next_version().unwrap(), "v3");
        assert_eq!(r.get("v2").unwrap(), b"two");
        assert!(matches!(r.get("v9"), Err(RegistryError::Unknown(_))));
        assert!(matches!(r.get("../x"), Err(RegistryError::Unknown(_))));
        assert!(r.contains("v1") && !r.contains("v3"));
        assert_eq!(version_number("v01"), None);
        assert_eq!(version_number("v0"), None);
    }

    #[test]
    fn resigning_moves_every_bundle_to_the_new_key_and_refuses_altered_ones() {
        use hri_shared::signing::Trust;
        let dir = tempfile::tempdir().unwrap();
        let (old, new) = (Signer::from_seed([1; 32]), Signer::from_seed([2; 32]));
        let manifest = Manifest {
            version: "v1".into(),
            predictor: "nb-1".into(),
            body_schema: 1,
            body_sha256: String::new(),
            body_len: 0,
            sessions: 1,
            stores: vec!["store-a".into()],
            decision_points: 1,
            classes: 2,
            seed: 1,
            metrics: Default::default(),
            run: None,
            data_sha256: None,
        };
        let plain = bundle::encode(&manifest, b"body");
        let old_key = old.public();
        let r = Registry::open(dir.path())
            .unwrap()
            .with_signer(Some(Arc::new(old)));
        r.put("v1", &plain).unwrap();
        r.put("v2", &plain).unwrap();
        let (old_only, new_only) = (Trust::new(vec![old_key]), Trust::new(vec![new.public()]));
        assert!(bundle::verify(&r.get("v1").unwrap(), &new_only).is_err());
        let rotated = r.clone().with_signer(Some(Arc::new(new)));
        assert_eq!(rotated.resign_all(&old_only).unwrap(), ["v1", "v2"]);
        for v in ["v1", "v2"] {
            let b = rotated.get(v).unwrap();
            assert!(bundle::verify(&b, &new_only).is_ok(), "{v}");
            assert!(bundle::verify(&b, &old_only).is_err(), "{v}");
        }
        // A bundle changed on disk (here: not signed by a previous key) is
        // refused, by version.
        std::fs::write(r.path("v3"), &plain).unwrap();
        let e = rotated.resign_all(&new_only).unwrap_err().to_string();
        assert!(e.contains("v3") && e.contains("not signed"), "{e}");
        assert!(matches!(
            Registry::open(dir.path()).unwrap().resign_all(&old_only),
            Err(RegistryError::NoSigner)
        ));
    }
}
