//! The key rotation of docs/bundle.md, "Keys", through the real binary:
//! a registry signed by the old key; `hri fleet resign --previous-key
//! old.pub` with `signing_key` pointing at the new key signs every bundle
//! anew, so an edge that pins only the new key installs any of them; a
//! registry file that no previous key signed is refused, by version.

mod common;

use std::sync::Arc;

use hri_edge::install;
use hri_fleet::Registry;
use hri_shared::signing::{Signer, Trust};
use hri_tests::tiny_bundle;

#[test]
fn resign_moves_the_registry_to_the_new_key() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let keys = d.join("keys");
    for name in ["old", "new"] {
        let (code, _, err) = common::hri(&[
            "keys",
            "new-learner",
            "--out",
            keys.to_str().unwrap(),
            "--name",
            name,
        ]);
        assert_eq!(code, 0, "{err}");
    }
    let old = Signer::load(&keys.join("old.key")).unwrap();
    let reg = Registry::open(&d.join("fleet"))
        .unwrap()
        .with_signer(Some(Arc::new(old)));
    reg.put("v1", &tiny_bundle("v1", 5)).unwrap();
    let config = d.join("fleet.toml");
    std::fs::write(
        &config,
        "data_dir = \"fleet\"\nsigning_key = \"keys/new.key\"\n[train]\npredictor = \"nb-1\"\n",
    )
    .unwrap();
    let new_only = Trust::load(&[keys.join("new.pub")]).unwrap();
    let edge = d.join("edge");
    std::fs::create_dir_all(&edge).unwrap();
    assert!(install(&edge, "v1", &reg.get("v1").unwrap(), &new_only).is_err());

    let args = |prev: &str| {
        vec![
            "fleet".to_owned(),
            "--config".to_owned(),
            config.to_string_lossy().into_owned(),
            "resign".to_owned(),
            "--previous-key".to_owned(),
            keys.join(prev).to_string_lossy().into_owned(),
        ]
    };
    let run = |a: Vec<String>| {
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        common::hri(&a)
    };
    let (code, out, err) = run(args("old.pub"));
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("re-signed 1 bundle(s)") && out.contains("v1"),
        "{out}"
    );
    install(&edge, "v1", &reg.get("v1").unwrap(), &new_only).unwrap();

    // A bundle put in the registry folder by hand, unsigned: refused.
    std::fs::write(reg.path("v2"), tiny_bundle("v2", 5)).unwrap();
    let (code, _, err) = run(args("new.pub"));
    assert_ne!(code, 0);
    assert!(err.contains("v2") && err.contains("not signed"), "{err}");
}
