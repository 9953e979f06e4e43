//! `hri edge` as a user runs it, offline: a collecting shop fills its
//! outbox with one record per simulated visit (kept across runs), and a
//! serving robot replays a recorded visit into decisions with a visit log;
//! bad settings fail with the file and key.

mod common;
use common::hri;

use std::path::Path;

fn config() -> String {
    concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/stores/store-b.toml"
    )
    .to_owned()
}

fn count(dir: &Path, ext: &str) -> usize {
    std::fs::read_dir(dir)
        .map(|rd| {
            rd.flatten()
                .filter(|e| e.path().extension().is_some_and(|x| x == ext))
                .count()
        })
        .unwrap_or(0)
}

#[test]
fn a_collecting_shop_queues_a_record_per_visit_and_keeps_them_across_runs() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().to_str().unwrap();
    let cfg = config();
    let args = [
        "edge",
        "--config",
        &cfg,
        "--source",
        "sim",
        "--sessions",
        "2",
        "--speed",
        "0",
        "--offline",
        "--data-dir",
        data,
    ];
    let (code, out, err) = hri(&args);
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(out.contains("visits 2, records 2"), "{out}");
    let robot = dir.path().join("store-b/robot-1");
    assert_eq!(count(&robot.join("outbox"), "rec"), 2);
    assert_eq!(count(&robot.join("logs"), "mcap"), 2);
    let (code, out, err) = hri(&[&args[..], &["--seed", "9"]].concat());
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("outbox depth 4"),
        "nothing sent, nothing lost: {out}"
    );
}

#[test]
fn a_serving_robot_without_any_model_waits_and_says_why() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = config();
    let (code, out, err) = hri(&[
        "edge",
        "--config",
        &cfg,
        "--mode",
        "serve",
        "--source",
        "sim",
        "--sessions",
        "1",
        "--speed",
        "0",
        "--offline",
        "--data-dir",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("waiting for a rollout"), "{err}");
    assert!(
        out.contains("decisions 0") && out.contains("records 1"),
        "{out}"
    );
}

#[test]
fn bad_edge_settings_name_the_file_and_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(config())
        .unwrap()
        .replace("mode = \"collect\"", "mode = \"dance\"")
        .replace(
            "../catalog.toml",
            &format!("{}/../configs/catalog.toml", env!("CARGO_MANIFEST_DIR")),
        );
    let p = dir.path().join("bad.toml");
    std::fs::write(&p, text).unwrap();
    let (code, _, err) = hri(&["edge", "--config", p.to_str().unwrap(), "--offline"]);
    assert_ne!(code, 0);
    assert!(
        err.contains("bad.toml") && err.contains("edge.mode"),
        "{err}"
    );
}

/// Two processes on one data folder would number records from the same
/// files and delete each other's pushes in flight; the second is refused,
/// says who holds the folder, and leaves the queue as it was.
#[test]
fn a_second_process_on_a_held_folder_is_refused_and_touches_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().to_str().unwrap();
    let outbox_dir = dir.path().join("store-b/robot-1/outbox");
    std::fs::create_dir_all(&outbox_dir).unwrap();
    let held = hri_edge::Outbox::open(&outbox_dir).unwrap();
    let keys = hri_shared::keys::Keys::default();
    let s = hri_shared::record::sample_session("store-b", "store-b/held/0", 1.0, 2);
    held.push_session(&keys, "robot-1", &s).unwrap();
    // A push in flight in the holder: the second process must not delete it.
    let in_flight = outbox_dir.join("00000000000000000002.rec.tmp");
    std::fs::write(&in_flight, b"half").unwrap();
    let cfg = config();
    let args = [
        "edge",
        "--config",
        &cfg,
        "--source",
        "sim",
        "--sessions",
        "1",
        "--speed",
        "0",
        "--offline",
        "--data-dir",
        data,
    ];
    let (code, out, err) = hri(&args);
    assert_ne!(code, 0, "{out}\n{err}");
    assert!(
        err.contains("in use by another process")
            && err.contains(&format!("pid {}", std::process::id())),
        "{err}"
    );
    assert_eq!(count(&outbox_dir, "rec"), 1);
    assert!(
        in_flight.exists(),
        "the holder's push in flight was deleted"
    );
    std::fs::remove_file(&in_flight).unwrap();
    drop(held);
    let (code, out, err) = hri(&args);
    assert_eq!(code, 0, "free again once the holder is gone: {err}");
    assert!(out.contains("outbox depth 2"), "{out}");

    // The learner's store: `hri fleet sessions` beside a running learner
    // would replay and truncate its live journal.
    let fleet = dir.path().join("fleet");
    let store = hri_fleet::SessionStore::open(&fleet).unwrap();
    let toml = dir.path().join("fleet.toml");
    std::fs::write(
        &toml,
        "data_dir = \"fleet\"\n[train]\npredictor = \"nb-1\"\n",
    )
    .unwrap();
    let (code, out, err) = hri(&["fleet", "--config", toml.to_str().unwrap(), "sessions"]);
    assert_ne!(code, 0, "{out}\n{err}");
    assert!(
        err.contains("is `hri fleet` running?") && err.contains("in use by another process"),
        "{err}"
    );
    drop(store);
    let (code, _, err) = hri(&["fleet", "--config", toml.to_str().unwrap(), "sessions"]);
    assert_eq!(code, 0, "{err}");
}
