//! The key rotation of docs/bundle.md, "Keys", through the real binary:
//! a registry signed by the old key; `hri fleet resign --previous-key
//! old.pub` with `signing_key` pointing at the new key signs every bundle
//! anew, so an edge that pins only the new key installs any of them; a
//! registry file that no previous key signed is refused, by version.

mod common;

use std::sync::Arc;

use hri_edge::install;
use hri_fleet::Registry;
use hri_policies::predict::{FitConfig, PredictorKind, fit};
use hri_policies::text::Dim;
use hri_shared::config::StoreLayout;
use hri_shared::signing::{Signer, Trust};
use hri_sim::SimParams;

fn bundle_bytes(version: &str) -> Vec<u8> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/stores/store-a.toml"
    );
    let store = StoreLayout::load(path.as_ref()).unwrap();
    let sessions = hri_sim::human_sessions(&store, &SimParams::default(), 12, 5);
    let mut c = FitConfig::new(PredictorKind::Nb1);
    c.customer_text.dim = Dim::Fixed(16);
    c.clerk_text.dim = Dim::Fixed(16);
    c.keywords.lsa.dim = Dim::Fixed(8);
    c.version = version.into();
    fit(&sessions, &c, &mut |_| {}).unwrap().1
}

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
    reg.put("v1", &bundle_bytes("v1")).unwrap();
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
    std::fs::write(reg.path("v2"), bundle_bytes("v2")).unwrap();
    let (code, _, err) = run(args("new.pub"));
    assert_ne!(code, 0);
    assert!(err.contains("v2") && err.contains("not signed"), "{err}");
}
