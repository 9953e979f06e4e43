//! `hri demo` at a tiny size: the router, the learner and three shops
//! really run; the shops' records arrive, the scheduled retrains roll a
//! version out to every shop, the robots serve with it, and the table and
//! every file land under the one folder.

use std::process::Command;

#[test]
fn the_demo_runs_the_whole_fleet_into_one_folder() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("demo");
    let configs = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs");
    let run = Command::new(env!("CARGO_BIN_EXE_hri"))
        .env("RUST_LOG", "warn")
        .current_dir(dir.path())
        .args([
            "demo",
            "--out",
            out.to_str().unwrap(),
            "--configs",
            configs,
            "--sessions",
            "6",
            "--robot-sessions",
            "2",
            "--max-epochs",
            "3",
            "--canary-window",
            "1",
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let table = std::fs::read_to_string(out.join("summary.md")).unwrap();
    let rows: Vec<&str> = table
        .lines()
        .filter(|l| l.starts_with("| store-"))
        .collect();
    assert_eq!(rows.len(), 3, "{table}");
    for r in &rows {
        let cells: Vec<&str> = r.split('|').map(str::trim).collect();
        assert_eq!(cells[3], "6", "human sessions collected: {r}");
        assert!(
            cells[4] == "v1" || cells[4] == "v2",
            "the version the scheduled runs produced: {r}"
        );
        assert_eq!(cells[5], "2", "robot sessions uploaded: {r}");
    }
    // Nothing outside the folder: the temp dir holds only `demo`.
    let entries: Vec<_> = std::fs::read_dir(dir.path()).unwrap().flatten().collect();
    assert_eq!(entries.len(), 1);
    let runs = std::fs::read_dir(out.join("fleet/runs")).unwrap().count();
    assert_eq!(runs, 2, "one run after each half of the sessions");
    for sub in ["fleet/runs", "edge/store-a/robot-1/logs", "robot/store-c"] {
        assert!(out.join(sub).is_dir(), "{sub} missing");
    }
}
