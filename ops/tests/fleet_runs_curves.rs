//! A training run of a neural predictor leaves its training curve beside
//! its run record (in the record, and drawn as `runs/<id>-training.svg`),
//! and `hri fleet runs` lists the plot with the run, in its table and its
//! `--json`; a naive Bayes run has no curve and lists none.

mod common;

use hri_fleet::Registry;
use hri_fleet::SessionStore;
use hri_fleet::Trigger;
use hri_fleet::train::{self, LearnConfig};
use hri_policies::predict::{FitConfig, PredictorKind};
use hri_policies::text::Dim;
use hri_shared::config::StoreLayout;
use hri_sim::SimParams;

fn fit(kind: PredictorKind) -> FitConfig {
    let mut c = FitConfig::new(kind);
    c.customer_text.dim = Dim::Fixed(24);
    c.clerk_text.dim = Dim::Fixed(24);
    c.keywords.lsa.dim = Dim::Fixed(16);
    c.train.max_epochs = 6;
    c
}

#[test]
fn a_neural_run_draws_its_training_curve_and_fleet_runs_lists_it() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("fleet");
    let store_file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/stores/store-a.toml"
    );
    let layout = StoreLayout::load(store_file.as_ref()).unwrap();
    let store = SessionStore::open(&data).unwrap();
    for s in hri_sim::human_sessions(&layout, &SimParams::default(), 16, 5) {
        store.put("robot-1", &s).unwrap();
    }
    let reg = Registry::open(&data).unwrap();
    let run = |id: &str, kind| {
        let cfg = LearnConfig {
            fit: fit(kind),
            seed: 1,
            ..LearnConfig::default()
        };
        train::run(&store, &reg, &cfg, None, id, Trigger::Command, 0.0).unwrap()
    };
    let dnn = run("run-00001", PredictorKind::Dnn1);
    let nb = run("run-00002", PredictorKind::Nb1);

    assert!(
        (1..=6).contains(&dnn.training_curve.len()),
        "{}: {:?}",
        dnn.reason,
        dnn.training_curve
    );
    assert!(dnn.training_curve.iter().all(|e| e.train_loss.is_finite()));
    assert!(nb.training_curve.is_empty());
    let svg_path = train::curve_path(&data, "run-00001");
    let svg = std::fs::read_to_string(&svg_path).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("training loss"),
        "{svg}"
    );
    assert!(svg.contains("<polyline"), "{svg}");
    assert!(!train::curve_path(&data, "run-00002").exists());
    // The record keeps the curve, so it survives a re-read.
    let recs = train::read_records(&data);
    assert_eq!(recs[0].training_curve, dnn.training_curve);

    let config = dir.path().join("fleet.toml");
    std::fs::write(
        &config,
        format!("data_dir = {data:?}\n[train]\npredictor = \"dnn-3-am\"\n"),
    )
    .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_hri"))
        .args([
            "fleet",
            "--config",
            config.to_str().unwrap(),
            "runs",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let runs = doc["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2, "{doc}");
    assert_eq!(
        runs[0]["curves"],
        serde_json::json!([svg_path.to_str().unwrap()]),
        "{doc}"
    );
    assert_eq!(runs[1]["curves"], serde_json::json!([]), "{doc}");
    let (code, table, err) = common::hri(&["fleet", "--config", config.to_str().unwrap(), "runs"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        table.contains(&format!("curve {}", svg_path.display())),
        "{table}"
    );
}
