//! The identities of a secured fleet as files: the site router's config
//! (user/password dictionary and access control), and one Zenoh config
//! per identity (learner, operator, each shop) holding its credentials.
//! With a `tls/` router endpoint, also the fleet's CA and a certificate
//! per identity (mutual TLS, [`crate::tls`]). `hri keys new-fleet`, the
//! demo and the benchmarks write a whole set (`docs/security.md`).

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::acl::FleetIdentities;
use crate::credentials::{Credentials, TlsFiles, router_json5};
use crate::tls::{CA_CERT, CA_KEY, FleetCa, cert_file, endpoint_host, key_file};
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
    /// The fleet CA's certificate, with a `tls/` router (its key,
    /// `ca.key.pem`, is beside it: it issues more identities).
    pub ca: Option<PathBuf>,
}

/// Whether a router endpoint is a TLS one (`tls/HOST:PORT`).
pub fn is_tls(endpoint: &str) -> bool {
    endpoint.starts_with("tls/")
}

/// Writes a whole secured fleet into `dir`: fresh passwords for the
/// learner, one operator and each store, the router listening on
/// `router`, everyone else connecting there. A `tls/` router also gets a
/// fresh CA, and every identity a certificate it signed whose common name
/// is its username; the router's names the router endpoint's host. Refuses
/// to overwrite a file; the error names the file.
pub fn write_fleet(
    dir: &Path,
    prefix: &str,
    stores: &[&str],
    router: &str,
) -> std::io::Result<FleetFiles> {
    let tls = is_tls(router);
    let ids = FleetIdentities::demo(prefix, stores).with_tls(tls);
    std::fs::create_dir_all(dir).map_err(|e| named(dir, e))?;
    let ca = match tls {
        true => {
            let ca = FleetCa::generate().map_err(std::io::Error::other)?;
            write_private(&dir.join(CA_KEY), &ca.key_pem())?;
            write_public(&dir.join(CA_CERT), ca.cert_pem())?;
            Some(ca)
        }
        false => None,
    };
    let connect = [router.to_owned()];
    let mut lines = String::new();
    let mut write_identity = |user: &str, mode: ZenohMode| -> std::io::Result<PathBuf> {
        let c = Credentials::generate(user).map_err(std::io::Error::other)?;
        lines.push_str(&c.dictionary_line());
        lines.push('\n');
        let files = match &ca {
            Some(ca) => Some(write_certificate(dir, ca, user, &[])?),
            None => None,
        };
        let path = dir.join(format!("{user}.json5"));
        write_private(&path, &c.client_json5(mode, &connect, files.as_ref()))?;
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
    let router_tls = match &ca {
        Some(ca) => Some(write_certificate(dir, ca, "router", &router_hosts(router))?),
        None => None,
    };
    write_private(
        &router_file,
        &router_json5(&connect, "users.txt", &ids, router_tls.as_ref()),
    )?;
    Ok(FleetFiles {
        router: router_file,
        learner,
        operator,
        stores: files,
        ca: ca.map(|_| dir.join(CA_CERT)),
    })
}

/// The names a router's certificate carries: its endpoint's host, and
/// the loopback names, so a process on the router's machine can connect
/// to it as `localhost` or `127.0.0.1` too.
pub fn router_hosts(router: &str) -> Vec<String> {
    let mut hosts: Vec<String> = endpoint_host(router).into_iter().collect();
    for h in ["127.0.0.1", "localhost"] {
        if !hosts.iter().any(|x| x == h) {
            hosts.push(h.to_owned());
        }
    }
    hosts
}

/// Issues identity `name`'s certificate and writes it and its key into
/// `dir`; returns the files as the identity's JSON5 names them.
pub fn write_certificate(
    dir: &Path,
    ca: &FleetCa,
    name: &str,
    hosts: &[String],
) -> std::io::Result<TlsFiles> {
    let issued = ca.issue(name, hosts).map_err(std::io::Error::other)?;
    write_private(&dir.join(key_file(name)), &issued.key_pem)?;
    write_public(&dir.join(cert_file(name)), &issued.cert_pem)?;
    Ok(TlsFiles::of(name))
}

/// A certificate: created new, readable by anyone (it is public).
fn write_public(path: &Path, text: &str) -> std::io::Result<()> {
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)
        .map_err(|e| named(path, e))?;
    f.write_all(text.as_bytes())
        .and_then(|_| f.sync_all())
        .map_err(|e| named(path, e))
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
