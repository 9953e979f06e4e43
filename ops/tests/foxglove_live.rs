//! The live Foxglove view and the schemas of every channel, checked by
//! clients nobody here wrote: a serving `hri edge --source live
//! --foxglove-ws` takes a simulated visit published on its sensor keys
//! (`hri log publish`), while a Python Foxglove WebSocket viewer
//! (`websockets` and `jsonschema` from PyPI, `py/foxglove_client.py`)
//! subscribes to every advertised channel and validates each message
//! against its advertised schema; afterwards the visit's MCAP, and the
//! simulator's sensor log of the visit, are read with the official `mcap`
//! reader and validated the same way (`py/validate_mcap.py`). Skipped,
//! with the reason printed, when the Python packages are missing and pip
//! cannot fetch them.

mod common;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use hri_tests::free_port;
use serde_json::Value;

const LIMIT: Duration = Duration::from_secs(90);

/// Every channel of a visit log (`edge/src/log/channels.rs`) and the
/// fields its schema must list.
const CHANNELS: [(&str, &str, &[&str]); 9] = [
    (
        "/hri/session",
        "hri.Session",
        &["event", "session", "store", "t"],
    ),
    ("/hri/tracks", "hri.Tracks", &["people", "t"]),
    (
        "/hri/speech",
        "hri.Speech",
        &["role", "speaker", "t_end", "t_start", "text"],
    ),
    ("/hri/truth", "hri.Truth", &["clean_text", "intent", "t"]),
    (
        "/hri/decision",
        "hri.Decision",
        &[
            "attention",
            "class",
            "history",
            "probability",
            "t",
            "trigger",
        ],
    ),
    (
        "/hri/command",
        "hri.Command",
        &["format", "seq", "session", "t"],
    ),
    (
        "/hri/action",
        "hri.Action",
        &["actor", "customer", "formation", "moved", "shopkeeper", "t"],
    ),
    ("/foxglove/scene", "foxglove.SceneUpdate", &["entities"]),
    (
        "/foxglove/log",
        "foxglove.Log",
        &["level", "message", "timestamp"],
    ),
];

fn configs(rel: &str) -> String {
    format!("{}/../configs/{rel}", env!("CARGO_MANIFEST_DIR"))
}

fn script(name: &str) -> String {
    format!("{}/tests/py/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn wait_port(port: u16, what: &str, log: &Path) {
    let t0 = Instant::now();
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(
            t0.elapsed() < LIMIT,
            "{what} never listened:\n{}",
            std::fs::read_to_string(log).unwrap_or_default()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// A small model of store-a's clerks and one more simulated visit's
/// sensor log, made the way an operator makes them.
fn model_and_visit(d: &Path) -> (PathBuf, PathBuf) {
    let store = configs("stores/store-a.toml");
    let sim = d.join("sim");
    let (code, _, err) = common::hri(&[
        "sim",
        "--store",
        &store,
        "--sessions",
        "20",
        "--seed",
        "4",
        "--out",
        s(&sim),
    ]);
    assert_eq!(code, 0, "{err}");
    let model = d.join("model.hri");
    let (code, _, err) = common::hri(&[
        "train",
        "--sessions",
        s(&sim),
        "--predictor",
        "nb-1",
        "--lsa-dim",
        "50",
        "--catalog",
        &configs("catalog.toml"),
        "--out",
        s(&model),
    ]);
    assert_eq!(code, 0, "{err}");
    let visit = d.join("visit");
    let (code, _, err) = common::hri(&[
        "sim",
        "--store",
        &store,
        "--sessions",
        "1",
        "--seed",
        "77",
        "--out",
        s(&visit),
        "--logs",
    ]);
    assert_eq!(code, 0, "{err}");
    let log = std::fs::read_dir(&visit)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|x| x == "mcap"))
        .expect("hri sim --logs wrote no MCAP");
    (model, log)
}

fn interrupt(child: &mut std::process::Child) {
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        assert!(t0.elapsed() < LIMIT, "the edge did not stop");
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn a_foxglove_viewer_sees_every_channel_live_with_schemas_that_validate_its_messages() {
    if !common::python_module("websockets", "websockets")
        || !common::python_module("jsonschema", "jsonschema")
        || !common::python_module("mcap", "mcap")
    {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (model, visit) = model_and_visit(d);
    let (zport, wport) = (free_port(), free_port());
    let ep = format!("tcp/127.0.0.1:{zport}");
    let edge_log = d.join("edge.log");
    let (mut edge, report) = common::spawn_lines(
        &[
            "edge",
            "--config",
            &configs("stores/store-a.toml"),
            "--mode",
            "serve",
            "--model",
            s(&model),
            "--source",
            "live",
            "--listen",
            &ep,
            "--data-dir",
            s(&d.join("edge")),
            "--foxglove-ws",
            &format!("127.0.0.1:{wport}"),
        ],
        &edge_log,
    );
    wait_port(zport, "the edge's Zenoh", &edge_log);
    wait_port(wport, "the Foxglove view", &edge_log);

    let mut viewer = Command::new("python3")
        .args([
            &script("foxglove_client.py"),
            &format!("ws://127.0.0.1:{wport}"),
            "--silent",
            "/hri/truth",
            "--timeout",
            "60",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(viewer.stdout.take().unwrap()).lines();
    let first = lines.next().and_then(Result::ok).unwrap_or_default();
    assert_eq!(first, "subscribed 9", "{first}");

    let (code, _, err) = common::hri(&[
        "log",
        "publish",
        s(&visit),
        "--connect",
        &ep,
        "--store",
        "store-a",
        "--realtime",
        "--speed",
        "20",
    ]);
    assert_eq!(code, 0, "{err}");
    let summary = lines.next().and_then(Result::ok).unwrap_or_default();
    let out = viewer.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    interrupt(&mut edge);
    let report: Vec<String> = report.iter().collect();
    let report = report.join("\n");
    let edge_err = std::fs::read_to_string(&edge_log).unwrap_or_default();
    assert!(
        report.contains("visits 1, records 1"),
        "{report}\n{edge_err}"
    );
    assert!(
        edge_err.contains(&format!("Foxglove live view on ws://127.0.0.1:{wport}")),
        "{edge_err}"
    );

    let summary: Value =
        serde_json::from_str(&summary).unwrap_or_else(|e| panic!("{e}: {summary}"));
    assert_eq!(summary["server"], "hri edge store-a/robot-1", "{summary}");
    assert_eq!(summary["waiting"], serde_json::json!([]), "{summary}");
    let live = &summary["channels"];
    for (topic, schema_name, fields) in CHANNELS {
        let c = &live[topic];
        assert_eq!(c["schemaName"], schema_name, "{topic}: {c}");
        assert_eq!(c["encoding"], "json", "{topic}");
        assert_eq!(c["schemaEncoding"], "jsonschema", "{topic}");
        let listed: Vec<&str> = c["fields"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f.as_str().unwrap())
            .collect();
        for f in fields {
            assert!(listed.contains(f), "{topic}: no {f} in {listed:?}");
        }
        if topic != "/hri/truth" {
            assert!(c["messages"].as_u64().unwrap() > 0, "{topic}: {c}");
        }
        assert_eq!(c["invalid"], serde_json::json!([]), "{topic}: {c}");
    }

    // The agent's MCAP of the visit and the simulator's sensor log (which
    // has truth): the same channels, every message valid under its
    // schema, and the format's version record in both.
    let logs: Vec<PathBuf> = std::fs::read_dir(d.join("edge/store-a/robot-1/logs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
        .collect();
    assert_eq!(logs.len(), 1, "{logs:?}");
    let out = Command::new("python3")
        .arg(script("validate_mcap.py"))
        .arg(&logs[0])
        .arg(&visit)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let file: Value = serde_json::from_slice(&out.stdout).unwrap();
    for (topic, schema_name, _) in CHANNELS {
        let t = &file["topics"][topic];
        assert_eq!(t["schemaName"], schema_name, "{topic}: {t}");
        assert!(t["messages"].as_u64().unwrap() > 0, "{topic}: {t}");
        assert_eq!(t["invalid"], 0, "{topic}: {t}");
        assert!(t["fields"].as_u64().unwrap() >= 2, "{topic}: {t}");
    }
    for f in [&logs[0], &visit] {
        let meta = &file["metadata"][s(f)];
        assert_eq!(meta["hri.sensor-log"]["version"], "2", "{meta}");
    }
}
