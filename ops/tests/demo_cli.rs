//! `hri demo` at a tiny size: the router, the learner and three shops
//! really run; the shops' records arrive, the scheduled retrains roll a
//! version out to every shop, the robots serve with it, and the table and
//! every file land under the one folder. Twice with the same seed, the
//! same tables.

use std::process::Command;

/// Runs `hri demo` at a tiny size into `<dir>/demo`; returns its summary.
fn demo(dir: &std::path::Path) -> String {
    let out = dir.join("demo");
    let configs = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs");
    let run = Command::new(env!("CARGO_BIN_EXE_hri"))
        .env("RUST_LOG", "warn")
        .current_dir(dir)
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
    assert!(
        stdout.contains(" MB under "),
        "the size is printed: {stdout}"
    );
    std::fs::read_to_string(out.join("summary.md")).unwrap()
}

#[test]
fn the_demo_runs_the_whole_fleet_into_one_folder_and_repeats_itself() {
    let dir = tempfile::tempdir().unwrap();
    let summary = demo(dir.path());
    let out = dir.path().join("demo");
    let rows: Vec<&str> = summary
        .lines()
        .filter(|l| l.starts_with("| store-"))
        .collect();
    assert_eq!(rows.len(), 3, "{summary}");
    for r in &rows {
        let cells: Vec<&str> = r.split('|').map(str::trim).collect();
        assert_eq!(cells[3], "6", "human sessions collected: {r}");
        assert!(
            cells[4] == "v1" || cells[4] == "v2",
            "the version the runs produced: {r}"
        );
        assert_eq!(cells[5], "2", "robot sessions uploaded: {r}");
    }
    let runs: Vec<&str> = summary
        .lines()
        .filter(|l| l.starts_with("| run-"))
        .collect();
    assert_eq!(runs.len(), 2, "one run after each half: {summary}");
    assert!(runs[1].contains("production") || runs[1].contains("promoted"));
    // Nothing outside the folder: the temp dir holds only `demo`.
    let entries: Vec<_> = std::fs::read_dir(dir.path()).unwrap().flatten().collect();
    assert_eq!(entries.len(), 1);
    // Two run records, each beside its training curve (a neural predictor).
    let mut in_runs: Vec<String> = std::fs::read_dir(out.join("fleet/runs"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    in_runs.sort();
    let records = in_runs.iter().filter(|n| n.ends_with(".json")).count();
    let curves = in_runs
        .iter()
        .filter(|n| n.ends_with("-training.svg"))
        .count();
    assert_eq!((records, curves), (2, 2), "{in_runs:?}");
    for sub in ["fleet/runs", "edge/store-a/robot-1/logs", "robot/store-c"] {
        assert!(out.join(sub).is_dir(), "{sub} missing");
    }
    // The gate's history is plotted beside the tables: both runs'
    // candidates, and the production model the second was compared with.
    assert!(summary.contains("](runs.svg)"), "{summary}");
    let svg = std::fs::read_to_string(out.join("runs.svg")).unwrap();
    assert!(svg.starts_with("<svg") || svg.starts_with("<?xml"), "{svg}");
    assert!(svg.contains("candidate") && svg.contains("production"));

    // The same seed again: the same shop table and the same run decisions
    // (all but the run's reason text, which is the same numbers, are
    // compared through the rows).
    let again = tempfile::tempdir().unwrap();
    let second = demo(again.path());
    let shop_rows = |s: &str| -> Vec<String> {
        s.lines()
            .filter(|l| l.starts_with("| store-") || l.starts_with("| run-"))
            .map(str::to_owned)
            .collect()
    };
    assert_eq!(shop_rows(&summary), shop_rows(&second));
}
