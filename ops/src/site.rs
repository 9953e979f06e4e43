//! `hri keys new-fleet` and `new-site`: the identities of a secured fleet
//! as files (`hri_net::write_fleet`), checked store ids, and for a new shop the
//! lines an operator adds to the router's files (`docs/security.md`).

use std::path::Path;

use anyhow::{Context, Result};
use hri_net::{
    CA_CERT, Credentials, FleetCa, FleetFiles, FleetIdentities, TlsFiles, store_entries,
    write_certificate, write_private,
};
use hri_shared::config::ZenohMode;

use crate::output::InputError;

/// A whole secured fleet in `dir` (see `hri_net::write_fleet`),
/// with every store id checked first.
pub fn write_fleet(dir: &Path, prefix: &str, stores: &[&str], router: &str) -> Result<FleetFiles> {
    let ids = FleetIdentities::demo(prefix, stores);
    for s in stores {
        check_store(&ids, s)?;
    }
    if hri_net::is_tls(router) {
        let host = hri_net::endpoint_host(router)
            .ok_or_else(|| InputError(format!("--router {router:?}: expected tls/HOST:PORT")))?;
        hri_net::check_server_name(&host)
            .map_err(|e| InputError(format!("--router {router:?}: {e}")))?;
    }
    hri_net::write_fleet(dir, prefix, stores, router)
        .with_context(|| format!("writing the fleet's identities in {}", dir.display()))
}

/// Writes `<dir>/<store>.json5` with fresh credentials for a new shop and
/// returns what the operator adds to the router's files. With a `tls/`
/// router, also the shop's certificate, signed by the fleet CA found in
/// `ca_dir` (`ca.cert.pem`, `ca.key.pem`, as `new-fleet` wrote them).
pub fn new_site(
    dir: &Path,
    prefix: &str,
    store: &str,
    router: &str,
    ca_dir: &Path,
) -> Result<String> {
    let tls = hri_net::is_tls(router);
    let ids = FleetIdentities::demo(prefix, &[store]).with_tls(tls);
    check_store(&ids, store)?;
    let c = Credentials::generate(store).context("the OS random generator")?;
    let path = dir.join(format!("{store}.json5"));
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let files = match tls {
        true => Some(site_certificate(dir, store, ca_dir)?),
        false => None,
    };
    write_private(
        &path,
        &c.client_json5(ZenohMode::Peer, &[router.to_owned()], files.as_ref()),
    )
    .context("writing the shop's identity (it must not exist yet)")?;
    let (rules, subject, policy) = store_entries(prefix, store, tls);
    let pretty = |v: &serde_json::Value| format!("{v:#}").replace('\n', "\n    ");
    Ok(format!(
        "wrote {path}{certs} (the shop's identity; copy it to the shop, keep it private)\n\n\
         1. add this line to the router's users.txt:\n    {line}\n\n\
         2. in the router's router.json5, access_control:\n\
         \x20  - add {store:?} to the {lists} of the subject \"shops\";\n\
         \x20  - add to \"rules\":\n    {rules}\n\
         \x20  - add to \"subjects\":\n    {subject}\n\
         \x20  - add to \"policies\":\n    {policy}\n\n\
         3. restart the router; start the shop's agent with\n    \
         hri edge --config configs/stores/{store}.toml --zenoh-config {path}\n",
        path = path.display(),
        certs = files
            .as_ref()
            .map(|f| format!(", {}, {} and {}", f.cert, f.key, f.root_ca))
            .unwrap_or_default(),
        lists = match tls {
            true => "usernames and the cert_common_names",
            false => "usernames",
        },
        line = c.dictionary_line(),
        rules = pretty(&rules[0]),
        subject = pretty(&subject),
        policy = pretty(&policy),
    ))
}

/// The shop's certificate and key in `dir`, and the CA's certificate
/// beside them (copied from `ca_dir` when that is elsewhere).
fn site_certificate(dir: &Path, store: &str, ca_dir: &Path) -> Result<TlsFiles> {
    let ca = FleetCa::load(ca_dir).with_context(|| {
        format!(
            "the fleet CA in {} (a tls/ router needs the CA that `hri keys new-fleet` made; --ca DIR)",
            ca_dir.display()
        )
    })?;
    let files = write_certificate(dir, &ca, store, &[])
        .context("writing the shop's certificate (it must not exist yet)")?;
    let here = dir.join(CA_CERT);
    if !here.exists() {
        std::fs::write(&here, ca.cert_pem())
            .with_context(|| format!("writing {}", here.display()))?;
    }
    Ok(files)
}

fn check_store(ids: &FleetIdentities, store: &str) -> Result<()> {
    hri_shared::keys::Keys::new(&ids.prefix)
        .and_then(|k| k.status(store, "r"))
        .map_err(|e| InputError(format!("store id {store:?}: {e}")))?;
    if store == ids.learner || ids.operators.iter().any(|o| o == store) {
        return Err(InputError(format!(
            "store id {store:?}: expected a name other than the learner's or an operator's username"
        ))
        .into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_new_site_gets_its_own_file_and_store_ids_are_checked() {
        let dir = tempfile::tempdir().unwrap();
        let text = new_site(
            dir.path(),
            "hri",
            "store-x",
            "tcp/127.0.0.1:7448",
            dir.path(),
        )
        .unwrap();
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
        assert!(
            new_site(
                dir.path(),
                "hri",
                "store-x",
                "tcp/127.0.0.1:7448",
                dir.path()
            )
            .is_err()
        );
        for bad in ["learner", "operator", "fleet", "a/b", "*"] {
            assert!(
                new_site(dir.path(), "hri", bad, "tcp/x:1", dir.path()).is_err(),
                "{bad}"
            );
        }
        let f = write_fleet(&dir.path().join("f"), "hri", &["s1"], "tcp/127.0.0.1:7448").unwrap();
        let users = std::fs::read_to_string(dir.path().join("f/users.txt")).unwrap();
        assert_eq!(users.lines().count(), 3, "learner, operator, s1");
        assert_eq!(f.stores[0].0, "s1");
        assert!(f.ca.is_none(), "a tcp/ router has no CA");
    }

    #[test]
    fn a_router_name_no_certificate_can_carry_is_refused_before_any_file() {
        let dir = tempfile::tempdir().unwrap();
        for bad in [
            "tls/bad_name:7448",
            "tls/*.shop.lan:7448",
            "tls/-x.lan:7448",
        ] {
            let out = dir.path().join("f");
            let e = write_fleet(&out, "hri", &["s1"], bad).unwrap_err();
            assert!(crate::output::is_input_error(&e), "{bad}: {e:#}");
            assert!(format!("{e:#}").contains(bad), "{e:#}");
            assert!(!out.exists(), "{bad}: nothing written");
        }
        let e = write_fleet(&dir.path().join("g"), "hri", &["learner"], "tcp/x:1").unwrap_err();
        assert!(crate::output::is_input_error(&e), "{e:#}");
    }

    #[test]
    fn a_tls_site_gets_a_certificate_from_the_fleets_ca() {
        let dir = tempfile::tempdir().unwrap();
        let fleet = dir.path().join("fleet");
        let f = write_fleet(&fleet, "hri", &["s1"], "tls/127.0.0.1:7448").unwrap();
        assert_eq!(f.ca.as_deref(), Some(fleet.join("ca.cert.pem").as_path()));
        for name in ["router", "learner", "operator", "s1"] {
            assert!(fleet.join(format!("{name}.cert.pem")).is_file(), "{name}");
        }
        let shop = dir.path().join("shop");
        let text = new_site(&shop, "hri", "store-x", "tls/127.0.0.1:7448", &fleet).unwrap();
        assert!(text.contains("cert_common_names"), "{text}");
        let body = std::fs::read_to_string(shop.join("store-x.json5")).unwrap();
        let cfg: serde_json::Value =
            serde_json::from_str(body.split_once('\n').unwrap().1).unwrap();
        assert_eq!(
            cfg["transport"]["link"]["tls"]["connect_certificate"],
            "store-x.cert.pem"
        );
        assert_eq!(
            std::fs::read_to_string(shop.join("ca.cert.pem")).unwrap(),
            std::fs::read_to_string(fleet.join("ca.cert.pem")).unwrap()
        );
        // Without the CA's key nothing is issued, and the error says where it looked.
        let e = new_site(&shop, "hri", "store-y", "tls/127.0.0.1:7448", &shop)
            .unwrap_err()
            .to_string();
        assert!(e.contains("fleet CA"), "{e}");
    }
}
