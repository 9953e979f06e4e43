//! The bundle an edge has installed on disk is trusted no more than one
//! from the network: at start (`load_last_good`) it must be signed by a
//! pinned key, or it is refused and the previous one (or none) is used.
//! After a key rotation, `Registry::resign_all` (`hri fleet resign`)
//! moves every registered bundle to the new key, so an edge that pins
//! only the new key installs a rollback to any of them. An operator's own
//! file (`hri edge --model`) serves unsigned, but a signed one must verify.

use std::sync::Arc;

use hri_edge::{OperatorModel, install, load_last_good, load_operator_model};
use hri_fleet::Registry;
use hri_shared::bundle;
use hri_shared::signing::{Signer, Trust};
use hri_tests::tiny_bundle;

fn version(dir: &std::path::Path, trust: &Trust) -> Option<String> {
    load_last_good(dir, trust).map(|i| i.manifest.version)
}

#[test]
fn the_installed_bundle_is_verified_against_the_pinned_keys_at_start() {
    let dir = tempfile::tempdir().unwrap();
    let models = dir.path().join("models");
    std::fs::create_dir_all(&models).unwrap();
    let (learner, other) = (Signer::from_seed([7; 32]), Signer::from_seed([8; 32]));
    let pinned = Trust::new(vec![learner.public()]);
    let v1 = bundle::sign(&tiny_bundle("v1", 1), &learner).unwrap();
    let v2_plain = tiny_bundle("v2", 2);
    let v2 = bundle::sign(&v2_plain, &learner).unwrap();
    install(&models, "v1", &v1, &pinned).unwrap();
    install(&models, "v2", &v2, &pinned).unwrap();
    assert_eq!(version(&models, &pinned).as_deref(), Some("v2"));

    // An edge that does not pin the key that signed them starts with none.
    assert_eq!(version(&models, &Trust::new(vec![other.public()])), None);

    // Someone with write access to the data folder swaps in an unsigned
    // (or otherwise-signed) current bundle: refused, the previous one runs.
    for swapped in [v2_plain.clone(), bundle::sign(&v2_plain, &other).unwrap()] {
        std::fs::write(models.join("current.hri"), &swapped).unwrap();
        assert_eq!(version(&models, &pinned).as_deref(), Some("v1"));
    }
    std::fs::write(models.join("previous.hri"), &v2_plain).unwrap();
    assert_eq!(version(&models, &pinned), None, "neither verifies");
}

#[test]
fn after_a_key_rotation_resigned_bundles_install_with_only_the_new_key_pinned() {
    let dir = tempfile::tempdir().unwrap();
    let fleet = dir.path().join("fleet");
    let (old, new) = (Signer::from_seed([1; 32]), Signer::from_seed([2; 32]));
    let (old_pub, new_only) = (old.public(), Trust::new(vec![new.public()]));
    let before = Registry::open(&fleet)
        .unwrap()
        .with_signer(Some(Arc::new(old)));
    before.put("v1", &tiny_bundle("v1", 3)).unwrap();
    before.put("v2", &tiny_bundle("v2", 4)).unwrap();
    let edge = dir.path().join("edge");
    std::fs::create_dir_all(&edge).unwrap();
    let e = install(&edge, "v1", &before.get("v1").unwrap(), &new_only).unwrap_err();
    assert!(e.to_string().contains("not pinned"), "{e}");

    let after = Registry::open(&fleet)
        .unwrap()
        .with_signer(Some(Arc::new(new)));
    let done = after.resign_all(&Trust::new(vec![old_pub])).unwrap();
    assert_eq!(done, ["v1", "v2"]);
    for v in ["v2", "v1"] {
        install(&edge, v, &after.get(v).unwrap(), &new_only).unwrap();
        assert_eq!(version(&edge, &new_only).as_deref(), Some(v));
    }
}

#[test]
fn an_operators_model_file_serves_unsigned_but_never_with_a_failing_signature() {
    let dir = tempfile::tempdir().unwrap();
    let (learner, other) = (Signer::from_seed([3; 32]), Signer::from_seed([4; 32]));
    let pinned = Trust::new(vec![learner.public()]);
    let plain = tiny_bundle("v1", 5);
    let signed = bundle::sign(&plain, &learner).unwrap();
    let mut altered = signed.clone();
    // A byte of the body (just before the signature trailer) flipped.
    let n = altered.len() - 200;
    altered[n] ^= 0x40;
    let cases = [
        ("plain.hri", &plain, &pinned, Ok(OperatorModel::Unsigned)),
        ("signed.hri", &signed, &pinned, Ok(OperatorModel::Signed)),
        (
            "signed.hri",
            &signed,
            &Trust::default(),
            Ok(OperatorModel::NothingPinned),
        ),
        (
            "other.hri",
            &bundle::sign(&plain, &other).unwrap(),
            &pinned,
            Err("not pinned"),
        ),
        ("altered.hri", &altered, &pinned, Err("")),
    ];
    for (name, bytes, trust, want) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        match (load_operator_model(&path, trust), want) {
            (Ok((i, how)), Ok(w)) => {
                assert_eq!(how, w, "{name}");
                assert_eq!(i.manifest.version, "v1");
            }
            (Err(e), Err(w)) => assert!(e.to_string().contains(w), "{name}: {e}"),
            (got, w) => panic!("{name}: got {:?}, wanted {w:?}", got.map(|g| g.1)),
        }
    }
}
