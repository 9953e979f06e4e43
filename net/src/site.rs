//! The identities of a secured fleet as files: the site router's config
//! (user/password dictionary and access control), and one Zenoh config
//! per identity (learner, operator, each shop) holding its credentials.
//! `hri keys new-fleet`, the demo and the benchmarks write a whole set
//! (`docs/security.md`).

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::acl::FleetIdentities;
use crate::credentials::{Credentials, router_json5};
use hri_shared::config::ZenohMode;

/// The files [`write_fleet`] made, by identity.
#[derive(Debug, Clone)]
pub struct FleetFiles {
    /// The router's config (`router.json5`), next to `users.txt`.
    pub router: PathBuf,
    /// The learner's config (a client of the router).
    pub learner: PathBuf,
    /// The operator's config, for `hri fleet status|train-now|...`.
    pub operator: PathBuf,
    /// Each shop's config, by store id.
    pub stores: Vec<(String, PathBuf)>,
}

/// Writes a whole secured fleet into `dir`: fresh passwords for the
/// learner, one operator and each store, the router listening on
/// `router`, everyone else connecting there. Refuses to overwrite a file;
/// the error names the file.
pub fn write_fleet(
    dir: &Path,
    prefix: &str,
    stores: &[&str],
    router: &str,
) -> std::io::Result<FleetFiles> {
    let ids = FleetIdentities::demo(prefix, stores);
    std::fs::create_dir_all(dir).map_err(|e| named(dir, e))?;
    let connect = [router.to_owned()];
    let mut lines = String::new();
    let mut write_identity = |user: &str, mode: ZenohMode| -> std::io::Result<PathBuf> {
        let c = Credentials::generate(user).map_err(std::io::Error::other)?;
        lines.push_str(&c.dictionary_line());
        lines.push('\n');
        let path = dir.join(format!("{user}.json5"));
        write_private(&path, &c.client_json5(mode, &connect))?;
        Ok(path)
    };
    // The learner is the router's client: with scouting off, Zenoh 1.x
    // routes between a client and the shops' peers, not between peers.
    let learner = write_identity(&ids.learner, ZenohMode::Client)?;
    let operator = write_identity(&ids.operators[0], ZenohMode::Peer)?;
    let mut files = Vec::new();
    for s in stores {
        files.push(((*s).to_owned(), write_identity(s, ZenohMode::Peer)?));
    }
    write_private(&dir.join("users.txt"), &lines)?;
    let router_file = dir.join("router.json5");
    write_private(&router_file, &router_json5(&connect, "users.txt", &ids))?;
    Ok(FleetFiles {
        router: router_file,
        learner,
        operator,
        stores: files,
    })
}

fn named(path: &Path, e: std::io::Error) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("{}: {e}", path.display()))
}

/// A secret file: created new (never overwriting), readable by its owner
/// only.
pub fn write_private(path: &Path, text: &str) -> std::io::Result<()> {
    let mut opts = std::fs::OpenOptions::new();
    opts.write(true).create_new(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::mode(&mut opts, 0o600);
    let mut f = opts.open(path).map_err(|e| named(path, e))?;
    f.write_all(text.as_bytes())
        .and_then(|_| f.sync_all())
        .map_err(|e| named(path, e))
}
