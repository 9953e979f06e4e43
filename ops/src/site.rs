//! The identities of a secured fleet as files: the site router's config
//! (user/password dictionary and access control), and one Zenoh config
//! per identity (learner, operator, each shop) holding its credentials.
//! `hri keys new-fleet` and the demo write a whole set; `hri keys
//! new-site` adds one shop to an existing set (`docs/security.md`).

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use hri_net::acl::{FleetIdentities, store_entries};
use hri_net::credentials::{Credentials, router_json5};
use hri_shared::config::ZenohMode;

/// The files `write_fleet` made, by identity.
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
/// `router`, everyone else connecting there. Refuses to overwrite a file.
pub fn write_fleet(dir: &Path, prefix: &str, stores: &[&str], router: &str) -> Result<FleetFiles> {
    let ids = FleetIdentities::demo(prefix, stores);
    for s in stores {
        check_store(&ids, s)?;
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let connect = [router.to_owned()];
    let mut lines = String::new();
    let mut write_identity = |user: &str, mode: ZenohMode| -> Result<PathBuf> {
        let c = Credentials::generate(user).context("the OS random generator")?;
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

/// Writes `<dir>/<store>.json5` with fresh credentials for a new shop and
/// returns what the operator adds to the router's files.
pub fn new_site(dir: &Path, prefix: &str, store: &str, router: &str) -> Result<String> {
    let ids = FleetIdentities::demo(prefix, &[store]);
    check_store(&ids, store)?;
    let c = Credentials::generate(store).context("the OS random generator")?;
    let path = dir.join(format!("{store}.json5"));
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    write_private(&path, &c.client_json5(ZenohMode::Peer, &[router.to_owned()]))?;
    let (rules, subject, policy) = store_entries(prefix, store);
    let pretty = |v: &serde_json::Value| format!("{v:#}").replace('\n', "\n    ");
    Ok(format!(
        "wrote {path} (the shop's identity; copy it to the shop, keep it private)\n\n\
         1. add this line to the router's users.txt:\n    {line}\n\n\
         2. in the router's router.json5, access_control:\n\
         \x20  - add {store:?} to the usernames of the subject \"shops\";\n\
         \x20  - add to \"rules\":\n    {rules}\n\
         \x20  - add to \"subjects\":\n    {subject}\n\
         \x20  - add to \"policies\":\n    {policy}\n\n\
         3. restart the router; start the shop's agent with\n    \
         hri edge --config configs/stores/{store}.toml --zenoh-config {path}\n",
        path = path.display(),
        line = c.dictionary_line(),
        rules = pretty(&rules[0]),
        subject = pretty(&subject),
        policy = pretty(&policy),
    ))
}

fn check_store(ids: &FleetIdentities, store: &str) -> Result<()> {
    hri_shared::keys::Keys::new(&ids.prefix)
        .and_then(|k| k.status(store, "r"))
        .map_err(|e| anyhow::anyhow!("store id {store:?}: {e}"))?;
    if store == ids.learner || ids.operators.iter().any(|o| o == store) {
        bail!("store id {store:?}: expected a name other than the learner's or an operator's username");
    }
    Ok(())
}

/// A secret file: created new (never overwriting), readable by its owner
/// only.
fn write_private(path: &Path, text: &str) -> Result<()> {
    let mut opts = std::fs::OpenOptions::new();
    opts.write(true).create_new(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::mode(&mut opts, 0o600);
    let mut f = opts
        .open(path)
        .with_context(|| format!("creating {} (it must not exist yet)", path.display()))?;
    f.write_all(text.as_bytes())
        .and_then(|_| f.sync_all())
        .with_context(|| format!("writing {}", path.display()))
}
