//! The Python examples (`examples/python/`) against a real serving agent,
//! with the official Zenoh client (`eclipse-zenoh`, the version matching
//! our zenoh): the tracker publisher's visit is taken by `hri edge
//! --source live`, which decides and commands its robot; the command
//! consumer receives those commands as `hri.cmd/1` JSON. Skipped, with the
//! reason printed, when the package is missing and pip cannot fetch it.

mod common;

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use hri_tests::free_port;

const LIMIT: Duration = Duration::from_secs(60);

fn example(name: &str) -> String {
    format!("{}/../examples/python/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn configs(rel: &str) -> String {
    format!("{}/../configs/{rel}", env!("CARGO_MANIFEST_DIR"))
}

fn interrupt(id: u32) {
    let _ = Command::new("kill")
        .args(["-INT", &id.to_string()])
        .status();
}

/// A small model of store-a's clerks, made the way an operator makes one.
fn train_model(d: &Path) -> std::path::PathBuf {
    let sim = d.join("sim");
    let store = configs("stores/store-a.toml");
    let catalog = configs("catalog.toml");
    let (code, _, err) = common::hri(&[
        "sim",
        "--store",
        &store,
        "--sessions",
        "20",
        "--seed",
        "4",
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let model = d.join("model.hri");
    let (code, _, err) = common::hri(&[
        "train",
        "--sessions",
        sim.to_str().unwrap(),
        "--predictor",
        "nb-1",
        "--lsa-dim",
        "50",
        "--catalog",
        &catalog,
        "--out",
        model.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    model
}

#[test]
fn python_tracker_drives_a_real_agent_and_python_receives_its_commands() {
    if !common::python_module("zenoh", "eclipse-zenoh==1.10.2") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let model = train_model(d);
    let port = free_port();
    let ep = format!("tcp/127.0.0.1:{port}");
    let (mut edge, report) = common::spawn_lines(
        &[
            "edge",
            "--config",
            &configs("stores/store-a.toml"),
            "--mode",
            "serve",
            "--model",
            model.to_str().unwrap(),
            "--source",
            "live",
            "--listen",
            &ep,
            "--data-dir",
            d.join("edge").to_str().unwrap(),
        ],
        &d.join("edge.log"),
    );
    let edge_log = || std::fs::read_to_string(d.join("edge.log")).unwrap_or_default();
    let t0 = Instant::now();
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(
            t0.elapsed() < LIMIT,
            "the edge never listened:\n{}",
            edge_log()
        );
        std::thread::sleep(Duration::from_millis(100));
    }

    let mut consumer = Command::new("python3")
        .args([
            &example("command_consumer.py"),
            "--connect",
            &ep,
            "--store",
            "store-a",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut errs = BufReader::new(consumer.stderr.take().unwrap()).lines();
    let first = errs.next().and_then(Result::ok).unwrap_or_default();
    assert!(
        first.starts_with("listening on hri/store-a/robot-1/cmd/*"),
        "{first}"
    );

    let publisher = Command::new("python3")
        .args([
            &example("tracker_publisher.py"),
            "--connect",
            &ep,
            "--store",
            "store-a",
            "--session",
            "py-visit-1",
            "--speed",
            "8",
            "--start",
            "1000",
        ])
        .output()
        .unwrap();
    assert!(
        publisher.status.success(),
        "{}",
        String::from_utf8_lossy(&publisher.stderr)
    );
    // Delayed decisions are made on later sensor ticks: give the agent a
    // moment after the visit ended, then stop both.
    std::thread::sleep(Duration::from_secs(2));
    interrupt(consumer.id());
    let out = consumer.wait_with_output().unwrap();
    let rest: Vec<String> = errs.map_while(Result::ok).collect();
    assert!(out.status.success(), "malformed commands: {rest:?}");
    interrupt(edge.id());
    let t0 = Instant::now();
    while edge.try_wait().unwrap().is_none() {
        assert!(t0.elapsed() < LIMIT, "the edge did not stop");
        std::thread::sleep(Duration::from_millis(50));
    }
    // The reader thread ends at the closed pipe: every line is in.
    let report: Vec<String> = report.iter().collect();
    let report = report.join("\n");

    let commands: Vec<serde_json::Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    // The agent took the Python tracker's visit whole and built its record.
    assert!(
        report.contains("visits 1, records 1"),
        "{report}\n{}",
        edge_log()
    );
    let sent: usize = report
        .split("commands ")
        .nth(1)
        .and_then(|s| s.split(',').next())
        .and_then(|n| n.trim().parse().ok())
        .unwrap_or_else(|| panic!("no command count in {report}"));
    assert!(
        sent > 0,
        "the agent commanded nothing for the visit:\n{report}"
    );
    // Every command the agent published reached the Python consumer, in order.
    assert_eq!(commands.len(), sent, "{commands:?}\n{report}");
    let seqs: Vec<u64> = commands
        .iter()
        .map(|c| c["seq"].as_u64().unwrap())
        .collect();
    assert!(seqs.windows(2).all(|w| w[0] < w[1]), "{seqs:?}");
    for c in &commands {
        assert_eq!(c["format"], "hri.cmd/1");
        let t = c["t"].as_f64().unwrap();
        assert!((1000.0..=1041.0).contains(&t), "{c}");
    }
}
