//! `hri keys new-fleet` and `new-site`: the identities of a secured fleet
//! as files (`hri_net::site`), checked store ids, and for a new shop the
//! lines an operator adds to the router's files (`docs/security.md`).

use std::path::Path;

use anyhow::{Context, Result, bail};
use hri_net::acl::{FleetIdentities, store_entries};
use hri_net::credentials::Credentials;
use hri_net::site::{FleetFiles, write_private};
use hri_shared::config::ZenohMode;

/// A whole secured fleet in `dir` (see `hri_net::site::write_fleet`),
/// with every store id checked first.
pub fn write_fleet(dir: &Path, prefix: &str, stores: &[&str], router: &str) -> Result<FleetFiles> {
    let ids = FleetIdentities::demo(prefix, stores);
    for s in stores {
        check_store(&ids, s)?;
    }
    hri_net::site::write_fleet(dir, prefix, stores, router)
        .with_context(|| format!("writing the fleet's identities in {}", dir.display()))
}

/// Writes `<dir>/<store>.json5` with fresh credentials for a new shop and
/// returns what the operator adds to the router's files.
pub fn new_site(dir: &Path, prefix: &str, store: &str, router: &str) -> Result<String> {
    let ids = FleetIdentities::demo(prefix, &[store]);
    check_store(&ids, store)?;
    let c = Credentials::generate(store).context("the OS random generator")?;
    let path = dir.join(format!("{store}.json5"));
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    write_private(
        &path,
        &c.client_json5(ZenohMode::Peer, &[router.to_owned()]),
    )
    .context("writing the shop's identity (it must not exist yet)")?;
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
        bail!(
            "store id {store:?}: expected a name other than the learner's or an operator's username"
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_new_site_gets_its_own_file_and_store_ids_are_checked() {
        let dir = tempfile::tempdir().unwrap();
        let text = new_site(dir.path(), "hri", "store-x", "tcp/127.0.0.1:7448").unwrap();
        let file = dir.path().join("store-x.json5");
        let body = std::fs::read_to_string(&file).unwrap();
        let cfg: serde_json::Value =
            serde_json::from_str(body.split_once('\n').unwrap().1).unwrap();
        assert_eq!(cfg["transport"]["auth"]["usrpwd"]["user"], "store-x");
        assert!(
            text.contains("store-x:") && text.contains("\"hri/store-x/**\""),
            "{text}"
        );
        // Never overwritten: the first password stays valid.
        assert!(new_site(dir.path(), "hri", "store-x", "tcp/127.0.0.1:7448").is_err());
        for bad in ["learner", "operator", "fleet", "a/b", "*"] {
            assert!(
                new_site(dir.path(), "hri", bad, "tcp/x:1").is_err(),
                "{bad}"
            );
        }
        let f = write_fleet(&dir.path().join("f"), "hri", &["s1"], "tcp/127.0.0.1:7448").unwrap();
        let users = std::fs::read_to_string(dir.path().join("f/users.txt")).unwrap();
        assert_eq!(users.lines().count(), 3, "learner, operator, s1");
        assert_eq!(f.stores[0].0, "s1");
    }
}
