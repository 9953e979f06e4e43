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
}
