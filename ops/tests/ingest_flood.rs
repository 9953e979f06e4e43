//! A flood of large records keeps the learner's memory bounded by its
//! in-flight byte budget (`[limits] in_flight_bytes`), not by the bytes
//! senders have in flight: `hri fleet` as its own process, two senders
//! with hundreds of 1 MiB record queries outstanding at once (many times
//! the budget), and the learner's peak resident memory read from
//! `/proc/<pid>/status` (`VmHWM`). Memory, not time, is asserted.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use hri_shared::envelope;
use hri_shared::keys::Keys;
use hri_shared::record::sample_session;
use hri_tests::{edge_session, free_port};
use zenoh::qos::CongestionControl;

/// The learner's budget of query bytes held at once.
const BUDGET: u64 = 16 << 20;
/// What the learner holds beyond the budget at worst: each query's bytes
/// are copied once to be decoded off the executor and decoded once (about
/// the budget each), a batch's JSONL text is built before it is written,
/// and Zenoh assembles one whole message per link before the budget sees
/// it (two links here), plus the allocator's slack. Measured here: 109
/// MiB under 800 MiB in flight with one arena; with glibc's default
/// arenas 190 MiB under 400 MiB and 236 MiB under 800 MiB.
const MARGIN: u64 = 128 << 20;
const RECORD: usize = 1 << 20;
const SENDERS: usize = 2;
const PER_SENDER: usize = 400;

/// `VmRSS` and `VmHWM` (peak) of a process, bytes.
fn memory(pid: u32) -> (u64, u64) {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap();
    let field = |name: &str| {
        status
            .lines()
            .find_map(|l| l.strip_prefix(name))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            .map(|kb| kb * 1024)
            .unwrap_or_else(|| panic!("{name} in /proc/{pid}/status"))
    };
    (field("VmRSS:"), field("VmHWM:"))
}

/// A valid record of about `bytes` bytes: a few actions with long texts.
fn big_record(store: &str, id: &str, bytes: usize) -> Vec<u8> {
    let mut s = sample_session(store, id, 0.0, 8);
    let word = "camera ";
    for a in &mut s.actions {
        if let Some(sp) = &mut a.speech {
            sp.text = word.repeat(bytes / 8 / word.len());
        }
    }
    envelope::encode(&s)
}

fn config(dir: &Path, port: u16) -> std::path::PathBuf {
    let p = dir.join("fleet.toml");
    std::fs::write(
        &p,
        format!(
            "data_dir = \"fleet\"\n[zenoh]\nlisten = [\"tcp/127.0.0.1:{port}\"]\n\
             [train]\npredictor = \"nb-1\"\nevery_sessions = 0\nat = []\n\
             [limits]\nin_flight_bytes = {BUDGET}\nrecord_bytes = {}\n",
            2 * RECORD
        ),
    )
    .unwrap();
    p
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_flood_of_large_records_keeps_the_learner_within_its_budget() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let cfg = config(dir.path(), port);
    let log = dir.path().join("fleet.log");
    // One malloc arena: glibc's default (8 per core) lets every thread
    // that touched a large buffer keep its own freed high-water mark, which
    // multiplies the same bound by the threads (2 arenas: 162 MiB here);
    // the learner's own holding is what this measures.
    let stderr = std::fs::File::create(&log).unwrap();
    let mut learner = Command::new(env!("CARGO_BIN_EXE_hri"))
        .env("RUST_LOG", "warn")
        .env("MALLOC_ARENA_MAX", "1")
        .args(["fleet", "--config", cfg.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(stderr)
        .spawn()
        .unwrap();
    let mut out = BufReader::new(learner.stdout.take().unwrap());
    let mut first = String::new();
    out.read_line(&mut first).unwrap();
    // Keep reading: a closed pipe would end the learner at its next line.
    std::thread::spawn(move || for _ in out.lines() {});
    assert!(
        first.starts_with("hri fleet: ingesting"),
        "{first}: {}",
        std::fs::read_to_string(&log).unwrap_or_default()
    );
    let pid = learner.id();
    let keys = Keys::default();

    // Warm up: every sender's link and one record each, so the baseline
    // holds the learner's runtime, not the flood.
    let mut senders = Vec::new();
    for i in 0..SENDERS {
        let s = edge_session(port).await;
        let store = format!("store-{i}");
        let id = format!("{store}/20261218/warm");
        let key = keys.record(&store, "robot-1", &id).unwrap();
        let body = big_record(&store, &id, RECORD);
        let mut answered = false;
        for _ in 0..30 {
            let replies = s
                .get(&key)
                .payload(body.clone())
                .timeout(Duration::from_secs(2))
                .await
                .unwrap();
            if let Ok(r) = replies.recv_async().await
                && r.result().is_ok()
            {
                answered = true;
                break;
            }
        }
        assert!(
            answered,
            "the learner never answered {store}'s first record"
        );
        senders.push((s, store));
    }
    let (base, _) = memory(pid);

    // The flood: every query of both senders sent at once.
    let mut tasks = Vec::new();
    for (s, store) in &senders {
        for n in 0..PER_SENDER {
            let id = format!("{store}/20261218/{n:04}");
            let key = keys.record(store, "robot-1", &id).unwrap();
            let body = big_record(store, &id, RECORD);
            let s = s.clone();
            tasks.push(tokio::spawn(async move {
                let replies = s
                    .get(&key)
                    .payload(body)
                    .congestion_control(CongestionControl::Block)
                    .timeout(Duration::from_secs(300))
                    .await
                    .unwrap();
                matches!(replies.recv_async().await, Ok(r) if r.result().is_ok())
            }));
        }
    }
    let in_flight = (SENDERS * PER_SENDER * RECORD) as u64;
    let mut answered = 0;
    for t in tasks {
        answered += usize::from(t.await.unwrap());
    }
    let (_, peak) = memory(pid);
    let grew = peak.saturating_sub(base);
    eprintln!(
        "{answered} of {} answered; {} MiB sent at once; learner RSS {} MiB before, peak {} MiB: \
         grew {} MiB (budget {} MiB + margin {} MiB)",
        SENDERS * PER_SENDER,
        in_flight >> 20,
        base >> 20,
        peak >> 20,
        grew >> 20,
        BUDGET >> 20,
        MARGIN >> 20
    );
    assert_eq!(answered, SENDERS * PER_SENDER, "every record answered");
    assert!(
        grew <= BUDGET + MARGIN,
        "the learner grew {} MiB under {} MiB in flight, more than its budget of {} MiB plus {} MiB",
        grew >> 20,
        in_flight >> 20,
        BUDGET >> 20,
        MARGIN >> 20
    );
    learner.kill().unwrap();
    learner.wait().unwrap();
}
