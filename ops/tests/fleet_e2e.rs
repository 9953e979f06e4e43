//! The fleet as separate processes on loopback: `hri router`, `hri fleet`
//! (a client of the router) and two `hri edge` shops (peers of the router)
//! collecting simulated visits. The records counted at both ends match;
//! the retrain the schedule triggers produces a version; both edges
//! install it; `hri fleet status` shows them running it.

mod common;

use std::path::Path;
use std::process::{Child, Command};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use hri_fleet::{SessionFilter, SessionStore};
use hri_tests::free_port;

const VISITS: u64 = 4;
const LIMIT: Duration = Duration::from_secs(120);

fn hri() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_hri"));
    c.env("RUST_LOG", "warn");
    c
}

/// Starts a long-running `hri` and waits for a first stdout line that
/// starts with `ready`; later lines go to the returned channel.
fn spawn(args: &[&str], log: &Path, ready: &str) -> (Child, mpsc::Receiver<String>) {
    let (child, rx) = common::spawn_lines(args, log);
    if !ready.is_empty() {
        let first = rx
            .recv_timeout(Duration::from_secs(30))
            .unwrap_or_else(|_| {
                panic!(
                    "{args:?} did not start: {}",
                    std::fs::read_to_string(log).unwrap_or_default()
                )
            });
        assert!(first.starts_with(ready), "{first}");
    }
    (child, rx)
}

/// SIGINT, as Ctrl-C: the processes close cleanly and print their report.
fn interrupt(c: &Child) {
    let ok = Command::new("kill")
        .args(["-INT", &c.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok);
}

fn wait_exit(c: &mut Child) {
    let t0 = Instant::now();
    while c.try_wait().unwrap().is_none() {
        assert!(t0.elapsed() < LIMIT, "process {} did not stop", c.id());
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// A learner key pair in `dir/keys`, as an operator makes one; every store
/// file of these tests pins its public half.
fn new_learner_keys(dir: &Path) {
    let keys = hri()
        .args(["keys", "new-learner", "--out"])
        .arg(dir.join("keys"))
        .output()
        .unwrap();
    assert!(keys.status.success(), "{keys:?}");
}

fn store_file(dir: &Path, name: &str, router: &str) -> std::path::PathBuf {
    let configs = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs");
    let text = std::fs::read_to_string(format!("{configs}/stores/{name}.toml"))
        .unwrap()
        .replace("../catalog.toml", &format!("{configs}/catalog.toml"))
        .replace(
            &format!("../calibration/{name}.json"),
            &format!("{configs}/calibration/{name}.json"),
        )
        .replace("tcp/127.0.0.1:7447", router)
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

#[test]
fn records_flow_a_scheduled_retrain_rolls_out_and_status_shows_it() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let router_ep = format!("tcp/127.0.0.1:{}", free_port());
    let (mut router, _) = spawn(
        &["router", "--listen", &router_ep],
        &d.join("router.log"),
        "hri router",
    );
    new_learner_keys(d);
    let fleet_toml = d.join("fleet.toml");
    std::fs::write(
        &fleet_toml,
        format!(
            "data_dir = \"fleet\"\nsigning_key = \"keys/learner.key\"\n[zenoh]\nconnect = [\"{router_ep}\"]\nmode = \"client\"\n\
             [train]\npredictor = \"nb-1\"\nevery_sessions = {}\n",
            2 * VISITS
        ),
    )
    .unwrap();
    let fleet_cfg = fleet_toml.to_str().unwrap();
    let (mut learner, _) = spawn(
        &["fleet", "--config", fleet_cfg],
        &d.join("fleet.log"),
        "hri fleet",
    );

    let mut edges = Vec::new();
    for (k, name) in ["store-a", "store-b"].iter().enumerate() {
        let cfg = store_file(d, name, &router_ep);
        let seed = (k + 3).to_string();
        let visits = VISITS.to_string();
        let data = d.join("edge");
        let args = [
            "edge",
            "--config",
            cfg.to_str().unwrap(),
            "--source",
            "sim",
            "--sessions",
            &visits,
            "--seed",
            &seed,
            "--speed",
            "0",
            "--keep-running",
            "--data-dir",
            data.to_str().unwrap(),
        ];
        edges.push(spawn(&args, &d.join(format!("{name}.log")), ""));
    }

    // Both shops install the version the schedule produced.
    let current = |name: &str| d.join(format!("edge/{name}/robot-1/models/current.hri"));
    let t0 = Instant::now();
    while !(current("store-a").exists() && current("store-b").exists()) {
        assert!(
            t0.elapsed() < LIMIT,
            "no rollout reached the shops; learner log:\n{}",
            std::fs::read_to_string(d.join("fleet.log")).unwrap_or_default()
        );
        std::thread::sleep(Duration::from_millis(200));
    }
    // Their status reports it once the agent has swapped it in.
    let status = || {
        let out = hri()
            .args([
                "fleet",
                "--config",
                fleet_cfg,
                // No --connect: found through the router, as the edges find it.
                "status",
                "--timeout",
                "10",
            ])
            .output()
            .unwrap();
        String::from_utf8_lossy(&out.stdout).into_owned()
    };
    let t0 = Instant::now();
    let text = loop {
        let s = status();
        let rows: Vec<&str> = s.lines().filter(|l| l.starts_with("store-")).collect();
        if s.contains("production: v1")
            && rows.len() == 2
            && rows
                .iter()
                .all(|r| r.contains(" yes ") && r.contains(" v1 ") && r.trim_end().ends_with(" 0"))
        {
            break s;
        }
        assert!(
            t0.elapsed() < LIMIT,
            "status never showed both edges on v1:\n{s}"
        );
        std::thread::sleep(Duration::from_millis(500));
    };
    assert!(text.contains("collect"), "{text}");

    // Stop everything; the edges report what they sent.
    let mut reports = Vec::new();
    for (mut child, lines) in edges {
        interrupt(&child);
        wait_exit(&mut child);
        // Every line: the reader ends when the exited process's pipe closes.
        let out: Vec<String> = lines.iter().collect();
        reports.push(out.join("\n"));
    }
    for r in &reports {
        assert!(
            r.contains(&format!("visits {VISITS}, records {VISITS}")),
            "{r}"
        );
        assert!(r.contains("outbox depth 0"), "{r}");
        assert!(
            r.contains(&format!("uplink: stored {VISITS}, duplicates 0")),
            "{r}"
        );
    }
    interrupt(&learner);
    wait_exit(&mut learner);
    interrupt(&router);
    wait_exit(&mut router);

    let store = SessionStore::open(&d.join("fleet")).unwrap();
    let listed = store.list(&SessionFilter::default()).unwrap();
    assert_eq!(listed.len() as u64, 2 * VISITS);
    for name in ["store-a", "store-b"] {
        assert_eq!(
            listed.iter().filter(|e| e.store == name).count() as u64,
            VISITS
        );
    }
    let runs = hri_fleet::train::read_records(&d.join("fleet"));
    assert!(
        runs.iter()
            .any(|r| r.promoted && r.version.as_deref() == Some("v1")),
        "{runs:?}"
    );
}

#[test]
fn status_with_nobody_there_names_what_it_tried() {
    let dir = tempfile::tempdir().unwrap();
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    let cfg = dir.path().join("fleet.toml");
    std::fs::write(
        &cfg,
        format!(
            "data_dir = \"fleet\"\n[zenoh]\nconnect = [\"{ep}\"]\nmode = \"client\"\n[train]\npredictor = \"nb-1\"\n"
        ),
    )
    .unwrap();
    let out = hri()
        .args([
            "fleet",
            "--config",
            cfg.to_str().unwrap(),
            "status",
            "--timeout",
            "1",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains(&ep) && err.contains("[zenoh] connect"),
        "{err}"
    );
}

/// SIGTERM, as a service manager stops a process.
fn terminate(c: &Child) {
    let ok = Command::new("kill")
        .args(["-TERM", &c.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok);
}

#[test]
fn a_second_agent_with_the_same_identity_is_refused_progress_shows_and_sigterm_prints_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let router_ep = format!("tcp/127.0.0.1:{}", free_port());
    let (mut router, _) = spawn(
        &["router", "--listen", &router_ep],
        &d.join("router.log"),
        "hri router",
    );
    new_learner_keys(d);
    let cfg = store_file(d, "store-a", &router_ep);
    let edge = |data: &str, sessions: &str, keep: bool| {
        let data = d.join(data);
        let mut args = vec![
            "edge".to_owned(),
            "--config".into(),
            cfg.to_str().unwrap().into(),
            "--source".into(),
            "sim".into(),
            "--sessions".into(),
            sessions.into(),
            "--speed".into(),
            "0".into(),
            "--data-dir".into(),
            data.to_str().unwrap().into(),
        ];
        if keep {
            args.extend([
                "--keep-running".into(),
                "--progress-every".into(),
                "1".into(),
            ]);
        }
        args
    };
    let first_args = edge("one", "1", true);
    let first_args: Vec<&str> = first_args.iter().map(String::as_str).collect();
    let (mut first, lines) = spawn(&first_args, &d.join("one.log"), "");
    // Its first progress line comes from the running agent, whose token is
    // then up: a twin started earlier could itself hold the identity for a
    // moment and have the first agent refused instead.
    let t0 = Instant::now();
    loop {
        let remaining = LIMIT.saturating_sub(t0.elapsed());
        let line = lines
            .recv_timeout(remaining)
            .expect("the first agent reports progress");
        if line.starts_with("progress:") {
            break;
        }
    }

    // A twin (same store and robot, another data folder) is refused once
    // the first agent's liveliness token is visible.
    let twin_args = edge("two", "0", false);
    let twin = || {
        hri()
            .args(&twin_args)
            .output()
            .map(|o| {
                (
                    o.status.success(),
                    String::from_utf8_lossy(&o.stderr).into_owned(),
                )
            })
            .unwrap()
    };
    let t0 = Instant::now();
    let refusal = loop {
        let (ok, err) = twin();
        if !ok {
            break err;
        }
        assert!(t0.elapsed() < LIMIT, "the twin was never refused");
        std::thread::sleep(Duration::from_millis(200));
    };
    assert!(
        refusal.contains("already running as store-a/robot-1"),
        "{refusal}"
    );

    // While it keeps running it reports progress.
    let t0 = Instant::now();
    loop {
        let line = lines
            .recv_timeout(LIMIT)
            .expect("a progress line while running");
        assert!(line.starts_with("progress: visit logs "), "{line}");
        if line.starts_with("progress: visit logs 1, records waiting in the outbox") {
            break;
        }
        assert!(t0.elapsed() < LIMIT, "the visit never showed: {line}");
    }

    // SIGTERM: the first agent stops cleanly and prints its report.
    terminate(&first);
    wait_exit(&mut first);
    let report: Vec<String> = lines.iter().collect();
    let report = report.join("\n");
    assert!(report.contains("visits 1, records 1"), "{report}");
    interrupt(&router);
    wait_exit(&mut router);
}
