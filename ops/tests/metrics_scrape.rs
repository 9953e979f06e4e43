//! The Prometheus endpoints of a real learner and a real edge, scraped
//! over HTTP and parsed by the official Python client's parser
//! (`prometheus_client`): the counters say what the test made happen
//! (four visits collected, uploaded, stored; one scheduled run, promoted,
//! rolled out and installed).

mod common;

use std::io::{Read, Write};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use hri_tests::free_port;
use serde_json::Value;

const VISITS: u64 = 4;
const LIMIT: Duration = Duration::from_secs(120);

/// GET /metrics, the body as text (HTTP/1.0: no chunked encoding).
fn scrape(addr: &str) -> std::io::Result<String> {
    let mut s = std::net::TcpStream::connect(addr)?;
    s.set_read_timeout(Some(Duration::from_secs(10)))?;
    write!(s, "GET /metrics HTTP/1.0\r\nHost: {addr}\r\n\r\n")?;
    let mut text = String::new();
    s.read_to_string(&mut text)?;
    let (head, body) = text.split_once("\r\n\r\n").unwrap_or((&text, ""));
    assert!(head.starts_with("HTTP/1."), "{head}");
    assert!(head.contains(" 200 "), "{head}");
    Ok(body.to_owned())
}

/// The samples of an exposition as the official parser reads them.
fn parse(text: &str) -> Vec<(String, serde_json::Map<String, Value>, f64)> {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/py/prom_samples.py");
    let mut child = Command::new("python3")
        .arg(script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(text.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "prometheus_client refused the exposition: {}\n{text}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Vec<(String, serde_json::Map<String, Value>, f64)> =
        serde_json::from_slice(&out.stdout).unwrap();
    v
}

/// The value of the sample `name` whose labels include `labels`; 0 when
/// absent (a counter not yet incremented is not exported).
fn value(
    samples: &[(String, serde_json::Map<String, Value>, f64)],
    name: &str,
    labels: &[(&str, &str)],
) -> f64 {
    samples
        .iter()
        .filter(|(n, l, _)| {
            n == name
                && labels
                    .iter()
                    .all(|(k, v)| l.get(*k).and_then(Value::as_str) == Some(*v))
        })
        .map(|s| s.2)
        .sum()
}

fn store_file(dir: &Path, name: &str) -> std::path::PathBuf {
    let configs = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs");
    let text = std::fs::read_to_string(format!("{configs}/stores/{name}.toml"))
        .unwrap()
        .replace("../catalog.toml", &format!("{configs}/catalog.toml"))
        .replace(
            &format!("../calibration/{name}.json"),
            &format!("{configs}/calibration/{name}.json"),
        )
        .replace(
            "# learner_keys = [\"../../var/keys/learner.pub\"]",
            &format!("learner_keys = [{:?}]", dir.join("keys/learner.pub")),
        );
    assert!(
        text.contains("learner_keys = ["),
        "the store file pins the key"
    );
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, text).unwrap();
    p
}

fn stop(mut c: Child) {
    let _ = Command::new("kill")
        .args(["-INT", &c.id().to_string()])
        .status();
    let t0 = Instant::now();
    while c.try_wait().unwrap().is_none() {
        if t0.elapsed() > LIMIT {
            let _ = c.kill();
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn learner_and_edge_metrics_count_what_happened() {
    if !common::python_module("prometheus_client", "prometheus-client") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let keys = common::hri(&[
        "keys",
        "new-learner",
        "--out",
        d.join("keys").to_str().unwrap(),
    ]);
    assert_eq!(keys.0, 0, "{keys:?}");
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    let fleet_metrics = format!("127.0.0.1:{}", free_port());
    let edge_metrics = format!("127.0.0.1:{}", free_port());
    let fleet_toml = d.join("fleet.toml");
    // The learner's address comes from the config, the edge's from --metrics.
    std::fs::write(
        &fleet_toml,
        format!(
            "data_dir = \"fleet\"\nsigning_key = \"keys/learner.key\"\nmetrics = \"{fleet_metrics}\"\n\
             [zenoh]\nlisten = [\"{ep}\"]\n[train]\npredictor = \"nb-1\"\nevery_sessions = {VISITS}\n"
        ),
    )
    .unwrap();
    let (learner, _l) = common::spawn_lines(
        &["fleet", "--config", fleet_toml.to_str().unwrap()],
        &d.join("fleet.log"),
    );
    let cfg = store_file(d, "store-a");
    let visits = VISITS.to_string();
    let data = d.join("edge");
    let (edge, _e) = common::spawn_lines(
        &[
            "edge",
            "--config",
            cfg.to_str().unwrap(),
            "--source",
            "sim",
            "--sessions",
            &visits,
            "--seed",
            "2",
            "--speed",
            "0",
            "--keep-running",
            "--connect",
            &ep,
            "--data-dir",
            data.to_str().unwrap(),
            "--metrics",
            &edge_metrics,
        ],
        &d.join("edge.log"),
    );
    let logs = || {
        format!(
            "fleet:\n{}\nedge:\n{}",
            std::fs::read_to_string(d.join("fleet.log")).unwrap_or_default(),
            std::fs::read_to_string(d.join("edge.log")).unwrap_or_default()
        )
    };
    // Scrape until the edge has installed the model the run produced, the
    // edge first: each scrape is parsed by a Python process, and a run can
    // finish and be installed between the two (the learner's scrape then
    // shows no run), so the learner's count is waited for too.
    let t0 = Instant::now();
    let (fleet, edge_s) = loop {
        let e = scrape(&edge_metrics).map(|t| parse(&t));
        let f = scrape(&fleet_metrics).map(|t| parse(&t));
        if let (Ok(f), Ok(e)) = (f, e)
            && value(&e, "hri_edge_models_installed_total", &[]) >= 1.0
            && value(&e, "hri_edge_outbox_depth", &[]) == 0.0
            && value(
                &f,
                "hri_fleet_training_runs_total",
                &[("outcome", "finished")],
            ) >= 1.0
        {
            break (f, e);
        }
        assert!(t0.elapsed() < LIMIT, "no model installed:\n{}", logs());
        std::thread::sleep(Duration::from_millis(300));
    };
    stop(edge);

    // A serving robot with that model: its decisions and their latency.
    // Its own installed bundle was tampered with on disk: refused at
    // start (counted), and the given model serves.
    let model = data.join("store-a/robot-1/models/current.hri");
    let own = data.join("store-a/robot-2/models");
    std::fs::create_dir_all(&own).unwrap();
    std::fs::write(own.join("current.hri"), b"forged on disk").unwrap();
    let serve_metrics = format!("127.0.0.1:{}", free_port());
    let (server, _s) = common::spawn_lines(
        &[
            "edge",
            "--config",
            cfg.to_str().unwrap(),
            "--mode",
            "serve",
            "--robot",
            "robot-2",
            "--model",
            model.to_str().unwrap(),
            "--source",
            "sim",
            "--sessions",
            "2",
            "--seed",
            "9",
            "--speed",
            "0",
            "--keep-running",
            "--connect",
            &ep,
            "--data-dir",
            data.to_str().unwrap(),
            "--metrics",
            &serve_metrics,
        ],
        &d.join("serve.log"),
    );
    let t0 = Instant::now();
    let served = loop {
        if let Ok(s) = scrape(&serve_metrics).map(|t| parse(&t))
            && value(&s, "hri_edge_uplink_replies_total", &[("reply", "stored")]) == 2.0
        {
            break s;
        }
        assert!(
            t0.elapsed() < LIMIT,
            "the serving edge uploaded nothing:\n{}",
            logs()
        );
        std::thread::sleep(Duration::from_millis(300));
    };
    stop(server);
    stop(learner);
    assert_eq!(
        value(
            &served,
            "hri_edge_security_refusals_total",
            &[("reason", "malformed")]
        ),
        1.0
    );
    let decisions = value(&served, "hri_edge_decisions_total", &[("robot", "robot-2")]);
    let timed = value(&served, "hri_edge_decision_seconds_count", &[]);
    assert!(decisions > 0.0, "no decision in two served visits");
    assert!(
        timed >= 1.0 && timed <= decisions,
        "{timed} timings for {decisions} decisions"
    );
    let le_inf = value(
        &served,
        "hri_edge_decision_seconds_bucket",
        &[("le", "+Inf")],
    );
    assert_eq!(le_inf, timed);
    assert!(value(&served, "hri_edge_commands_total", &[]) > 0.0);

    let n = VISITS as f64;
    assert_eq!(
        value(&fleet, "hri_fleet_ingest_total", &[("outcome", "stored")]),
        n
    );
    assert_eq!(
        value(&fleet, "hri_fleet_ingest_total", &[("outcome", "refused")]),
        0.0
    );
    assert_eq!(
        value(
            &fleet,
            "hri_fleet_training_runs_total",
            &[("outcome", "finished")]
        ),
        1.0
    );
    assert_eq!(
        value(
            &fleet,
            "hri_fleet_gate_decisions_total",
            &[("decision", "promoted")]
        ),
        1.0
    );
    assert_eq!(
        value(&fleet, "hri_fleet_rollout_production_version", &[]),
        1.0
    );
    assert_eq!(
        value(&fleet, "hri_fleet_training_run_seconds_count", &[]),
        1.0
    );
    let agreement = value(&fleet, "hri_fleet_run_agreement", &[("model", "candidate")]);
    assert!((0.0..=1.0).contains(&agreement), "{agreement}");
    // Every series carries the process's labels.
    assert!(
        fleet
            .iter()
            .all(|s| s.1.get("service").and_then(Value::as_str) == Some("fleet"))
    );

    let who = [("store", "store-a"), ("robot", "robot-1")];
    assert_eq!(
        value(
            &edge_s,
            "hri_edge_uplink_replies_total",
            &[("reply", "stored")]
        ),
        n
    );
    assert!(value(&edge_s, "hri_edge_inputs_accepted_total", &who) > 100.0);
    assert_eq!(value(&edge_s, "hri_edge_models_installed_total", &who), 1.0);
    // Collect mode: the human clerk works, the robot decides nothing.
    assert_eq!(value(&edge_s, "hri_edge_decisions_total", &[]), 0.0);
}
