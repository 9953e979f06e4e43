//! Ingest throughput, durable: several edges on loopback push records
//! through their outboxes to one learner; counts records/s and actions/s
//! from the first send to the last acknowledgement (every record durable
//! in the learner's store, through its group-commit journal, before it is
//! acknowledged), and the acknowledgement latency per record.
//!
//! The peer, in the same run and on the same disk: the same records
//! written one durable file each (`write_atomic`: file and folder fsynced),
//! with no network at all; that is the ceiling of a store that flushes
//! every record on its own, which the learner's did before group commit.
//!
//! `cargo run -p hri-tests --example ingest_bench -- [edges] [records per edge] [actions per record]`

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use hri_edge::outbox::Outbox;
use hri_edge::uplink::{Uplink, UplinkEvent};
use hri_fleet::learner::Learner;
use hri_shared::keys::Keys;
use hri_shared::record::{sample_session, write_session};
use hri_tests::{edge_session, fast_uplink, free_port, learner_config, wait_until};

#[tokio::main(flavor = "multi_thread", worker_threads = 2)]
async fn main() {
    let arg = |i: usize, d: usize| {
        std::env::args()
            .nth(i)
            .and_then(|a| a.parse().ok())
            .unwrap_or(d)
    };
    let (edges, per_edge, actions) = (arg(1, 4), arg(2, 250), arg(3, 20));
    let dir = tempfile::tempdir().expect("temp dir");
    let port = free_port();
    let (learner, _ev) = Learner::start(&learner_config(&dir.path().join("fleet"), port))
        .await
        .expect("learner");
    let keys = Keys::default();
    // Fill every outbox first (durable pushes), then start the uplinks, so
    // each edge sends its next record as soon as the last is acknowledged.
    let mut outboxes = Vec::new();
    for e in 0..edges {
        let outbox = Outbox::open(&dir.path().join(format!("edge-{e}"))).expect("outbox");
        for i in 0..per_edge {
            let store = format!("store-{e}");
            let s = sample_session(&store, &format!("{store}/{i:05}"), 0.0, actions);
            outbox
                .push_session(&keys, &format!("robot-{e}"), &s)
                .expect("push");
        }
        outboxes.push(outbox);
    }
    let mut sessions = Vec::new();
    for _ in 0..edges {
        sessions.push(edge_session(port).await);
    }
    // Let every session find the learner before the clock starts.
    tokio::time::sleep(Duration::from_millis(500)).await;
    let latencies = Arc::new(Mutex::new(Vec::with_capacity(edges * per_edge)));
    let t0 = Instant::now();
    let mut running = Vec::new();
    for (outbox, session) in outboxes.iter().zip(sessions) {
        let (uplink, mut events) = Uplink::spawn(session, outbox.clone(), fast_uplink());
        let lat = Arc::clone(&latencies);
        // One send at a time per edge: from one acknowledgement (the next
        // send starts) to the next is that record's round trip.
        tokio::spawn(async move {
            let mut last = t0;
            while let Ok(ev) = events.recv().await {
                if let UplinkEvent::Acked { .. } = ev {
                    let now = Instant::now();
                    lat.lock().expect("latencies").push(now - last);
                    last = now;
                }
            }
        });
        running.push(uplink);
    }
    let done = wait_until(Duration::from_secs(600), || {
        outboxes.iter().all(|o| o.depth() == 0)
    })
    .await;
    let took = t0.elapsed();
    assert!(done, "the outboxes did not drain");
    let total = edges * per_edge;
    let stored = learner.store().len().expect("store");
    assert_eq!(stored as usize, total);
    let c0 = Instant::now();
    let flushed = learner.store().checkpoint().expect("checkpoint");
    let checkpoint = c0.elapsed();
    let secs = took.as_secs_f64();
    let rate = (total * actions) as f64 / secs;
    let mut lat = latencies.lock().expect("latencies").clone();
    lat.sort();
    let pct = |p: f64| lat[((lat.len() - 1) as f64 * p).round() as usize].as_secs_f64() * 1e3;
    println!(
        "group commit: {edges} edges x {per_edge} records x {actions} actions: {total} records in \
         {secs:.2} s: {:.0} records/s, {rate:.0} actions/s; ack latency p50 {:.2} ms, p99 {:.2} ms \
         ({} acks); final checkpoint flushed {flushed} files in {:.0} ms",
        total as f64 / secs,
        pct(0.5),
        pct(0.99),
        lat.len(),
        checkpoint.as_secs_f64() * 1e3
    );
    for u in running {
        u.stop().await;
    }
    learner.stop().await.expect("stop");

    // The peer: one durable file per record, same texts, same disk.
    let peer_dir = dir.path().join("peer");
    let n = total.min(1000);
    let texts: Vec<String> = (0..n)
        .map(|i| write_session(&sample_session("p", &format!("p/{i:05}"), 0.0, actions)))
        .collect();
    let p0 = Instant::now();
    for (i, t) in texts.iter().enumerate() {
        hri_shared::durable::write_atomic(&peer_dir.join(format!("{i:05}.jsonl")), t.as_bytes())
            .expect("peer write");
    }
    let peer = (n * actions) as f64 / p0.elapsed().as_secs_f64();
    println!(
        "peer, one fsynced file per record (no network, {n} records): {peer:.0} actions/s; \
         group commit / peer = {:.2}x",
        rate / peer
    );
}
