//! The edge's model receiver: follows the fleet's rollout announcement,
//! fetches the bundle meant for this robot, verifies it (the learner's
//! signature with a key pinned in this edge's config, then hash and golden
//! inputs, `Runtime::load`), keeps it on disk as the last good bundle (and
//! the one before, for a rollback without the network), and hands it to
//! the decision loop, which swaps it in between two decisions.
//!
//! Why signatures: anyone who reaches a Zenoh endpoint can publish an
//! announcement or answer a model fetch. Announcements and bundles are
//! followed only when signed by a pinned key; an announcement is followed
//! only if its `seq` is at least the highest seen (kept on disk, so a
//! restart does not reopen a replay), and a version older than the one
//! running is installed only when the announcement says it is a rollback.
//!
//! On disk: `<dir>/current.hri` and `<dir>/previous.hri`, written
//! atomically after verification, so a crash leaves a verified bundle or
//! none; `<dir>/rollout.seq`, the highest announcement seq followed.

use std::path::{Path, PathBuf};

use crate::metrics::{self, Refusal, refused};
use hri_policies::predict::Runtime;
use hri_shared::bundle::{self, Manifest};
use hri_shared::durable;
use hri_shared::signing::Trust;

const CURRENT: &str = "current.hri";
const PREVIOUS: &str = "previous.hri";
/// Largest bundle an edge accepts unless configured otherwise.
pub const DEFAULT_MAX_BUNDLE_BYTES: u64 = 256 << 20;

/// A verified bundle ready to decide with.
pub struct Installed {
    /// Its manifest (version, predictor, hashes).
    pub manifest: Manifest,
    /// The loaded predictor.
    pub runtime: Runtime,
}

impl std::fmt::Debug for Installed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Installed")
            .field("version", &self.manifest.version)
            .finish()
    }
}

/// Why a bundle was not installed; the robot keeps the model it has.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The local bundle folder could not be read or written.
    #[error("bundle store {path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The bundle does not load as a predictor.
    #[error("bundle does not verify: {0}")]
    Verify(#[from] hri_policies::predict::PredictError),
    /// The learner sent another version than the one asked for.
    #[error("asked for {wanted}, the bundle says {found}")]
    WrongVersion {
        /// The version asked for.
        wanted: String,
        /// The version the bundle's manifest names.
        found: String,
    },
    /// The fetch query failed or got no answer.
    #[error("fetching {key}: {message}")]
    Fetch {
        /// The model key queried.
        key: String,
        /// Zenoh's reason, or that nothing answered.
        message: String,
    },
    /// The container is damaged or its signature is not trusted.
    #[error(transparent)]
    Bundle(#[from] bundle::BundleError),
    #[error(
        "the bundle is {found} bytes, more than the {max} this edge accepts (edge.limits.bundle_bytes)"
    )]
    /// Larger than the configured limit (refused unread).
    TooLarge {
        /// The reply's size, bytes.
        found: u64,
        /// The configured limit, bytes.
        max: u64,
    },
    /// An older version without a rollback announcement (a replayed announcement).
    #[error("refusing to go from {running} back to {wanted}: the announcement is not a rollback")]
    Downgrade {
        /// The version installed.
        running: String,
        /// The older version announced.
        wanted: String,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ModelError + '_ {
    move |source| ModelError::Io {
        path: path.to_owned(),
        source,
    }
}

/// The last good bundle in `dir`, verified as a fetched one is (signed by
/// a key in `trust`, then hash and golden inputs); the previous one if the
/// current does not verify; `None` with neither. A bundle on disk is no
/// more trusted than one on the network: whoever can write the edge's
/// data folder (a restored backup, a copied folder, an old install signed
/// by a key since unpinned) must not choose the model it starts with.
pub fn load_last_good(dir: &Path, trust: &Trust) -> Option<Installed> {
    for name in [CURRENT, PREVIOUS] {
        let path = dir.join(name);
        let Ok(bytes) = std::fs::read(&path) else {
            continue;
        };
        if let Err(e) = bundle::verify(&bytes, trust) {
            tracing::warn!("refused the installed bundle {}: {e}", path.display());
            metrics::refused(Refusal::from_bundle(&e));
            continue;
        }
        match Runtime::load(&bytes) {
            Ok((manifest, runtime)) => return Some(Installed { manifest, runtime }),
            Err(e) => tracing::warn!("{} does not verify: {e}", path.display()),
        }
    }
    None
}

/// How an operator's own bundle file (`hri edge --model`, `[edge] model`)
/// stood its check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OperatorModel {
    /// Signed by a pinned key.
    Signed,
    /// Unsigned, as `hri train` writes them: the operator chose it on this
    /// machine, so it serves (the caller warns); only its hashes are checked.
    Unsigned,
    /// No learner key is pinned, so a signature cannot be checked.
    NothingPinned,
}

/// Loads an operator's bundle file. A signed one must verify against
/// `trust`: a signature that fails means the file was altered or comes
/// from a learner this edge does not trust, and it is refused (and
/// counted) like a fetched one.
pub fn load_operator_model(
    path: &Path,
    trust: &Trust,
) -> Result<(Installed, OperatorModel), ModelError> {
    use hri_shared::signing::SignError;
    let bytes = std::fs::read(path).map_err(|source| ModelError::Io {
        path: path.to_owned(),
        source,
    })?;
    let how = match bundle::verify(&bytes, trust) {
        Ok(_) => OperatorModel::Signed,
        Err(bundle::BundleError::Signature {
            source: SignError::Unsigned(_),
            ..
        }) => OperatorModel::Unsigned,
        Err(bundle::BundleError::Signature {
            source: SignError::NothingPinned,
            ..
        }) => OperatorModel::NothingPinned,
        Err(e) => {
            refused(Refusal::from_bundle(&e));
            return Err(e.into());
        }
    };
    let (manifest, runtime) = Runtime::load(&bytes)?;
    Ok((Installed { manifest, runtime }, how))
}

/// The version of a kept bundle, without verifying it.
fn kept_version(path: &Path) -> Option<String> {
    bundle::manifest(&std::fs::read(path).ok()?)
        .ok()
        .map(|m| m.version)
}

/// Verifies `bytes` as `version` (signed by a key in `trust`, then loaded
/// and checked on its golden inputs) and makes it the current bundle; the
/// current one becomes the previous.
pub fn install(
    dir: &Path,
    version: &str,
    bytes: &[u8],
    trust: &Trust,
) -> Result<Installed, ModelError> {
    bundle::verify(bytes, trust)?;
    let (manifest, runtime) = Runtime::load(bytes)?;
    if manifest.version != version {
        return Err(ModelError::WrongVersion {
            wanted: version.to_owned(),
            found: manifest.version,
        });
    }
    let cur = dir.join(CURRENT);
    if kept_version(&cur).is_some_and(|v| v != version) {
        let prev = dir.join(PREVIOUS);
        durable::rename_durable(&cur, &prev).map_err(io(&prev))?;
    }
    durable::write_atomic(&cur, bytes).map_err(io(&cur))?;
    Ok(Installed { manifest, runtime })
}

mod receiver;
pub use receiver::{ModelReceiver, ReceiverConfig, ReceiverStatus, fetch};
