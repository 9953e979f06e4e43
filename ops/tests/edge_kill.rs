//! `hri edge` killed with SIGKILL at random (seeded) instants while it
//! serves simulated visits, restarted each time, against a real `hri
//! fleet`: afterwards every visit log opens in the official `mcap` Python
//! reader (indexed and streaming) and in ours with the same messages,
//! every visit begun has its record at the learner or a reported drop, and
//! every record whose log says it was queued reached the learner.
//!
//! `HRI_KILLS` sets the number of kills (default 20). Needs `python3` with
//! the `mcap` package (`pip install mcap`; `.ci/run` installs it).

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::time::{Duration, Instant};

use hri_edge::log::{self, recovery_note};
use hri_fleet::{SessionFilter, SessionStore};

const LIMIT: Duration = Duration::from_secs(60);

fn kills() -> usize {
    std::env::var("HRI_KILLS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20)
}

/// Seeded kill instants (xorshift64*): the same run every time.
struct Instants(u64);

impl Instants {
    fn next_ms(&mut self, below: u64) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) % below
    }
}

fn free_port() -> u16 {
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    l.local_addr().unwrap().port()
}

fn files_ending(dir: &Path, suffix: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.flatten()
                .map(|e| e.path())
                .filter(|p| p.to_string_lossy().ends_with(suffix))
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

fn start_learner(config: &Path, log: &Path) -> Child {
    let (child, rx) = common::spawn_lines(&["fleet", "--config", config.to_str().unwrap()], log);
    let first = rx.recv_timeout(LIMIT).unwrap_or_else(|_| {
        panic!(
            "hri fleet did not start: {}",
            std::fs::read_to_string(log).unwrap_or_default()
        )
    });
    assert!(first.starts_with("hri fleet: ingesting"), "{first}");
    child
}

/// The session a visit log is of: its `/hri/session` begin message.
fn session_of(bytes: &[u8]) -> Option<String> {
    let c = log::parse_log(bytes).ok()?;
    c.entries
        .iter()
        .filter(|e| e.topic == "/hri/session")
        .find_map(|e| {
            let v: serde_json::Value = serde_json::from_slice(&e.data).ok()?;
            Some(v["session"].as_str()?.to_owned())
        })
}

/// Messages per file in the official reader, indexed and streaming.
const PY_CHECK: &str = r#"
import sys
from mcap.reader import make_reader, NonSeekingReader
for p in sys.argv[1:]:
    with open(p, "rb") as f:
        indexed = sum(1 for _ in make_reader(f).iter_messages())
    with open(p, "rb") as f:
        streamed = sum(1 for _ in NonSeekingReader(f).iter_messages())
    print(p, indexed, streamed)
"#;

fn python_counts(files: &[PathBuf]) -> BTreeMap<PathBuf, (u64, u64)> {
    let out = Command::new("python3")
        .arg("-c")
        .arg(PY_CHECK)
        .args(files)
        .output()
        .expect("python3 is needed to check logs with the official reader");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "the official mcap reader failed (pip install mcap): {err}"
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| {
            let mut it = l.rsplitn(3, ' ');
            let streamed = it.next().unwrap().parse().unwrap();
            let indexed = it.next().unwrap().parse().unwrap();
            (PathBuf::from(it.next().unwrap()), (indexed, streamed))
        })
        .collect()
}

#[test]
fn an_edge_killed_mid_visit_loses_no_visit_and_leaves_only_valid_logs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let port = free_port();
    let fleet_toml = d.join("fleet.toml");
    std::fs::write(
        &fleet_toml,
        format!(
            "data_dir = \"fleet\"\n[zenoh]\nlisten = [\"tcp/127.0.0.1:{port}\"]\n\
             [train]\npredictor = \"nb-1\"\n"
        ),
    )
    .unwrap();
    let mut learner = start_learner(&fleet_toml, &d.join("fleet.log"));
    let store_toml = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/stores/store-a.toml"
    );
    let data = d.join("edge");
    let logs = data.join("store-a/robot-1/logs");
    let outbox = data.join("store-a/robot-1/outbox");
    let connect = format!("tcp/127.0.0.1:{port}");
    let edge = |seed: usize, sessions: &str, out: &Path| {
        let stdout = std::fs::File::create(out).unwrap();
        let stderr = stdout.try_clone().unwrap();
        Command::new(env!("CARGO_BIN_EXE_hri"))
            .env("RUST_LOG", "warn")
            .args(["edge", "--config", store_toml, "--mode", "serve"])
            .args(["--source", "sim", "--sessions", sessions])
            .args([
                "--seed",
                &seed.to_string(),
                "--speed",
                "25",
                "--drain",
                "20",
            ])
            .args(["--connect", &connect, "--data-dir", data.to_str().unwrap()])
            .stdout(stdout)
            .stderr(stderr)
            .spawn()
            .unwrap()
    };

    let mut instants = Instants(19);
    let mut mid_visit = 0;
    let n = kills();
    for k in 0..n {
        let mut child = edge(k, "3", &d.join(format!("edge-{k}.log")));
        // A visit of this run under way: its log is being written (the
        // last run's `.part` is still there until this one recovers it).
        let ours = format!("_sim-{k}_");
        let writing = || {
            files_ending(&logs, ".part")
                .iter()
                .any(|p| p.to_string_lossy().contains(&ours))
        };
        let t0 = Instant::now();
        while !writing() && child.try_wait().unwrap().is_none() {
            assert!(t0.elapsed() < LIMIT, "run {k}: no visit began");
            std::thread::sleep(Duration::from_millis(10));
        }
        // Then a random instant within the next few visits' seconds. Not
        // synchronization: the wait is the kill's random timing, cut short
        // if the edge exits on its own.
        let delay = instants.next_ms(2500);
        let until = Instant::now() + Duration::from_millis(delay);
        while Instant::now() < until && child.try_wait().unwrap().is_none() {
            std::thread::sleep(Duration::from_millis(5));
        }
        if child.try_wait().unwrap().is_none() {
            if writing() {
                mid_visit += 1;
            }
            child.kill().unwrap(); // SIGKILL
        }
        child.wait().unwrap();
    }
    // A last run, not killed: recovers the last kill's log and drains.
    let last = d.join("edge-last.log");
    let status = edge(n, "1", &last).wait().unwrap();
    let last_out = std::fs::read_to_string(&last).unwrap();
    assert!(status.success(), "{last_out}");
    assert!(
        mid_visit >= n / 2,
        "only {mid_visit} of {n} kills fell during a visit"
    );
    let t0 = Instant::now();
    while !files_ending(&outbox, ".rec").is_empty() {
        assert!(t0.elapsed() < LIMIT, "the outbox did not drain: {last_out}");
        std::thread::sleep(Duration::from_millis(50));
    }
    learner.kill().unwrap();
    learner.wait().unwrap();
    assert!(files_ending(&outbox.join("rejected"), ".rec").is_empty());

    let store = SessionStore::open(&d.join("fleet")).unwrap();
    let stored: std::collections::BTreeSet<String> = store
        .list(&SessionFilter::default())
        .unwrap()
        .into_iter()
        .map(|e| e.session)
        .collect();
    assert!(
        files_ending(&logs, ".part").is_empty(),
        "unfinished logs left"
    );
    let files = files_ending(&logs, ".mcap");
    let python = python_counts(&files);
    let (mut recorded, mut dropped, mut both) = (0, 0, 0);
    eprintln!("dropped visit            bytes in  bytes kept  messages kept");
    for f in &files {
        let bytes = std::fs::read(f).unwrap();
        assert!(log::is_complete(&bytes), "{}", f.display());
        let ours = log::parse_log(&bytes).unwrap();
        assert!(ours.damage.is_none(), "{}: {:?}", f.display(), ours.damage);
        let n = ours.entries.len() as u64;
        assert_eq!(python.get(f), Some(&(n, n)), "{}", f.display());
        let note = recovery_note(&bytes);
        let is_dropped = note.as_ref().is_some_and(|m| m["visit"] == "dropped");
        // A log cut before its begin message names its session by file.
        let id = session_of(&bytes);
        // A record's id is the visit's id and an unguessable suffix.
        let has_record = id.as_ref().is_some_and(|s| {
            stored.iter().any(|r| {
                r.strip_prefix(s.as_str())
                    .is_some_and(|t| t.starts_with('/'))
            })
        });
        match (has_record, is_dropped) {
            (true, false) => recorded += 1,
            (false, true) => dropped += 1,
            // Killed after the record was queued, before the log closed.
            (true, true) => both += 1,
            (false, false) => panic!(
                "{}: visit {id:?} has neither a record nor a reported drop",
                f.display()
            ),
        }
        if let Some(m) = note {
            assert_eq!(m["messages_kept"], n.to_string());
            eprintln!(
                "{:<24} {:>8} {:>11} {:>14}",
                f.file_name().unwrap().to_string_lossy(),
                m["bytes_in"],
                m["bytes_kept"],
                m["messages_kept"]
            );
        }
    }
    eprintln!(
        "{n} kills ({mid_visit} mid-visit): {} logs, {recorded} with a record, {dropped} dropped, {both} both",
        files.len()
    );
    assert!(dropped + both >= 1, "no kill cut a visit short");
    assert!(recorded >= 1, "no visit finished");
    assert_eq!(
        stored.len(),
        recorded + both,
        "a record at the learner without its visit log"
    );
}
