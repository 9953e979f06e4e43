//! `hri fleet` killed with SIGKILL in the middle of a stream of records:
//! every record the edge saw acknowledged is on disk, none is there twice,
//! and the rest arrive once the learner is started again.

mod common;

use std::collections::BTreeSet;
use std::path::Path;
use std::process::{Child, Command};
use std::time::Duration;

use hri_edge::{UplinkConfig, UplinkEvent};
use hri_fleet::{SessionFilter, SessionStore};
use hri_shared::keys::Keys;
use hri_shared::record::{self, sample_session};
use hri_tests::{free_port, jsonl_files, start_edge, wait_until};

const N: usize = 300;
const KILL_AFTER: usize = 25;

/// Starts `hri fleet` and waits for its first line (Zenoh is listening).
fn start_learner(config: &Path, log: &Path) -> Child {
    let (child, rx) = common::spawn_lines(&["fleet", "--config", config.to_str().unwrap()], log);
    let first = rx
        .recv_timeout(Duration::from_secs(30))
        .unwrap_or_else(|_| {
            panic!(
                "hri fleet did not start: {}",
                std::fs::read_to_string(log).unwrap_or_default()
            )
        });
    assert!(first.starts_with("hri fleet: ingesting"), "{first}");
    child
}

fn sessions_on_disk(data_dir: &Path) -> Vec<String> {
    jsonl_files(&data_dir.join("sessions"))
        .iter()
        .map(|p| record::read_session(p).unwrap().header.session)
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn acknowledged_records_survive_kill_9_and_the_rest_arrive_after_restart() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let config = dir.path().join("fleet.toml");
    std::fs::write(
        &config,
        format!(
            "data_dir = \"fleet\"\n[zenoh]\nlisten = [\"tcp/127.0.0.1:{port}\"]\n\
             [train]\npredictor = \"nb-1\"\n"
        ),
    )
    .unwrap();
    let log = dir.path().join("fleet.log");
    let data_dir = dir.path().join("fleet");
    let keys = Keys::default();

    let mut learner = start_learner(&config, &log);
    let cfg = UplinkConfig {
        query_timeout: Duration::from_secs(2),
        backoff_min: Duration::from_millis(50),
        backoff_max: Duration::from_millis(300),
        // Several in flight when the learner dies, each resent and stored
        // once (the window the default holds at 1 for TLS, docs/security.md).
        in_flight: 8,
    };
    let (outbox, uplink, mut events) = start_edge(&dir.path().join("edge"), port, cfg).await;
    for i in 0..N {
        let s = sample_session("store-a", &format!("store-a/2026/{i:04}"), 10.0, 4 + i % 7);
        outbox.push_session(&keys, "robot-1", &s).unwrap();
    }

    let mut acked = BTreeSet::new();
    let mut acks = 0;
    let id_of = |key: &str| keys.parse_record(key).unwrap().session;
    while acked.len() < KILL_AFTER {
        match tokio::time::timeout(Duration::from_secs(20), events.recv()).await {
            Ok(Ok(UplinkEvent::Acked { key, .. })) => {
                acks += 1;
                acked.insert(id_of(&key));
            }
            Ok(Ok(_)) => {}
            other => panic!("no acknowledgement: {other:?}"),
        }
    }
    learner.kill().unwrap();
    learner.wait().unwrap();
    // Replies already on their way when the learner died still count.
    while let Ok(Ok(ev)) = tokio::time::timeout(Duration::from_millis(300), events.recv()).await {
        if let UplinkEvent::Acked { key, .. } = ev {
            acks += 1;
            acked.insert(id_of(&key));
        }
    }
    assert!(acked.len() < N, "the kill came after the stream ended");
    let on_disk: BTreeSet<String> = sessions_on_disk(&data_dir).into_iter().collect();
    eprintln!(
        "killed after {} acknowledgement(s); {} record(s) on disk; {} in the outbox",
        acked.len(),
        on_disk.len(),
        outbox.depth()
    );
    let lost: Vec<&String> = acked.difference(&on_disk).collect();
    assert!(lost.is_empty(), "acknowledged but not on disk: {lost:?}");
    assert!(outbox.depth() > 0 && outbox.depth() <= N - acked.len());

    let mut learner = start_learner(&config, &log);
    assert!(
        wait_until(Duration::from_secs(60), || outbox.depth() == 0).await,
        "{:?}",
        uplink.status()
    );
    while let Ok(ev) = events.try_recv() {
        if let UplinkEvent::Acked { key, .. } = ev {
            acks += 1;
            acked.insert(id_of(&key));
        }
    }
    uplink.stop().await;
    learner.kill().unwrap();
    learner.wait().unwrap();

    assert_eq!(acks, N, "each record acknowledged exactly once");
    assert_eq!(acked.len(), N);
    let files = sessions_on_disk(&data_dir);
    let unique: BTreeSet<&String> = files.iter().collect();
    assert_eq!((files.len(), unique.len()), (N, N), "every record once");
    let store = SessionStore::open(&data_dir).unwrap();
    assert_eq!(store.list(&SessionFilter::default()).unwrap().len(), N);
    assert!(outbox.rejected().unwrap().is_empty());
    drop(store);

    let out = Command::new(env!("CARGO_BIN_EXE_hri"))
        .args(["fleet", "sessions", "--config", config.to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(text.contains(&format!("{N} session(s)")), "{text}");
    assert!(text.contains("store-a/2026/0299"), "{text}");
}
