//! The shipped configs load, and broken ones are rejected with the file,
//! the key and what was expected.

use std::path::{Path, PathBuf};

use hri_shared::config::{Catalog, ConfigError, FleetConfig, StoreLayout};

fn configs() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs")
}

#[test]
fn shipped_configs_load() {
    let cat = Catalog::load(&configs().join("catalog.toml")).unwrap();
    assert_eq!(cat.products.len(), 3);
    assert!(cat.features.len() >= 10);
    let mut plans = Vec::new();
    for s in ["store-a", "store-b", "store-c"] {
        let l = StoreLayout::load(&configs().join(format!("stores/{s}.toml"))).unwrap();
        assert_eq!(l.store, s);
        assert_eq!(l.catalog, cat, "every store sells the same catalog");
        plans.push((
            l.size.width,
            l.size.depth,
            l.landmark("canon").map(|c| (c.x, c.y)),
        ));
    }
    plans.dedup();
    assert_eq!(plans.len(), 3, "the floor plans differ");
    let f = FleetConfig::load(&configs().join("fleet.toml")).unwrap();
    assert_eq!(f.prefix, "hri");
    assert!(!f.train.include_robot_sessions);
}

/// Writes `text` as a temporary store layout next to a copy of the catalog.
fn layout_error(text: &str) -> ConfigError {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        configs().join("catalog.toml"),
        dir.path().join("catalog.toml"),
    )
    .unwrap();
    let path = dir.path().join("store.toml");
    std::fs::write(&path, text).unwrap();
    StoreLayout::load(&path).unwrap_err()
}

fn store_a() -> String {
    std::fs::read_to_string(configs().join("stores/store-a.toml"))
        .unwrap()
        .replace("../catalog.toml", "catalog.toml")
}

#[test]
fn layout_errors_name_key_and_expectation() {
    let cases: &[(String, &str, &str)] = &[
        (
            store_a().replace("x = 7.1", "x = \"far\""),
            "landmark[5].x",
            "expected f64",
        ),
        (
            store_a().replace("x = 7.1", "x = 70.1"),
            "landmark[5]",
            "outside the store",
        ),
        (
            store_a().replace("id = \"canon\"", "id = \"leica\""),
            "landmark[5].id",
            "not a product",
        ),
        (
            store_a().replace("kind = \"door\"", "kind = \"gate\""),
            "landmark[0].kind",
            "unknown variant `gate`",
        ),
        (
            store_a().replace("id = \"middle\"", "id = \"door\""),
            "landmark[2].id",
            "defined twice",
        ),
        (
            store_a().replace("name = \"Station front\"", "name = \"x\"\ncolour = \"red\""),
            "colour",
            "unknown field `colour`",
        ),
        (
            store_a().replace("store = \"store-a\"", "store = \"store*a\""),
            "store",
            "contains '*'",
        ),
    ];
    for (text, key, msg) in cases {
        let e = layout_error(text);
        assert_eq!(e.key(), *key, "{e}");
        assert!(e.to_string().contains(msg), "{e}");
        assert!(e.to_string().contains("store.toml"), "names the file: {e}");
    }
}

#[test]
fn syntax_errors_give_the_line() {
    let e = layout_error(&store_a().replace("y = 3.0\nfacing = 0.0", "y = = 3.0"));
    match e {
        ConfigError::Parse { line: Some(l), .. } => assert!(l > 40, "line {l}"),
        other => panic!("{other}"),
    }
}

#[test]
fn catalog_requires_every_feature_on_every_product() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("catalog.toml");
    let text = std::fs::read_to_string(configs().join("catalog.toml")).unwrap();
    std::fs::write(
        &path,
        text.replacen("weight = { text = \"304 grams\", value = 304 }\n", "", 1),
    )
    .unwrap();
    let e = Catalog::load(&path).unwrap_err();
    assert!(e.to_string().contains("lacks feature \"weight\""), "{e}");
    std::fs::write(&path, text.replacen("value = 304", "", 1)).unwrap();
    let e = Catalog::load(&path).unwrap_err();
    assert_eq!(e.key(), "product[0].features.weight", "{e}");
}

#[test]
fn fleet_errors_name_key() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fleet.toml");
    let text = std::fs::read_to_string(configs().join("fleet.toml")).unwrap();
    for (from, to, key) in [
        (
            "predictor = \"dnn-3-am\"",
            "predictor = \"svm\"",
            "train.predictor",
        ),
        ("at = [\"03:00\"]", "at = [\"3am\"]", "train.at[0]"),
        (
            "canary = [\"store-a/robot-1\"]",
            "canary = [\"robot-1\"]",
            "rollout.canary[0]",
        ),
        ("holdout = 0.2", "holdout = 2.0", "train.holdout"),
    ] {
        std::fs::write(&path, text.replace(from, to)).unwrap();
        let e = FleetConfig::load(&path).unwrap_err();
        assert_eq!(e.key(), key, "{e}");
    }
}
