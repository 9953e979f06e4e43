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
//! `cargo run -p hri-tests --example ingest_bench -- [edges] [records per edge] [actions per record] [--link direct|router|secured|tls] [--compare]`
//!
//! `--link`: edges straight to the learner (default), or through a site
//! router, open, secured (user/password identities and access control
//! over TCP) or secured over mutual TLS (as `configs/secure/` ships it).
//! `--compare`: router, secured, then TLS, in the same run, and the
//! ratios: what access control costs, and what TLS costs on top.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use hri_edge::Outbox;
use hri_edge::{Uplink, UplinkEvent};
use hri_fleet::Learner;
use hri_shared::keys::Keys;
use hri_shared::record::{sample_session, write_session};
use hri_tests::{Link, Meeting, fast_uplink, wait_until};

#[tokio::main(flavor = "multi_thread", worker_threads = 2)]
async fn main() {
    let args: Vec<String> = std::env::args().collect();
    let numbers: Vec<usize> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let arg = |i: usize, d: usize| numbers.get(i).copied().unwrap_or(d);
    let (edges, per_edge, actions) = (arg(0, 4), arg(1, 250), arg(2, 20));
    let rate = if args.iter().any(|a| a == "--compare") {
        let open = run(Link::Router, edges, per_edge, actions).await;
        let secured = run(Link::Secured, edges, per_edge, actions).await;
        let tls = run(Link::Tls, edges, per_edge, actions).await;
        println!(
            "secured / open router: {:.2} x the actions/s; TLS / secured: {:.2} x; TLS / open: {:.2} x",
            secured / open,
            tls / secured,
            tls / open
        );
        tls
    } else {
        run(Link::from_args(&args), edges, per_edge, actions).await
    };
    peer(edges * per_edge, actions, rate);
}

/// One measured run; returns actions/s.
async fn run(link: Link, edges: usize, per_edge: usize, actions: usize) -> f64 {
    let dir = tempfile::tempdir().expect("temp dir");
    let stores: Vec<String> = (0..edges).map(|e| format!("store-{e}")).collect();
    let names: Vec<&str> = stores.iter().map(String::as_str).collect();
    let meeting = Meeting::start(link, dir.path(), &names).await;
    let (learner, _ev) = Learner::start(&meeting.learner_config(&dir.path().join("fleet")))
        .await
        .expect("learner");
    let keys = Keys::default();
    // Fill every outbox first (durable pushes), then start the uplinks, so
    // each edge sends its next record as soon as the last is acknowledged.
    let mut outboxes = Vec::new();
    for (e, store) in stores.iter().enumerate() {
        let outbox = Outbox::open(&dir.path().join(format!("edge-{e}"))).expect("outbox");
        for i in 0..per_edge {
            let s = sample_session(store, &format!("{store}/{i:05}"), 0.0, actions);
            outbox
                .push_session(&keys, &format!("robot-{e}"), &s)
                .expect("push");
        }
        outboxes.push(outbox);
    }
    let mut sessions = Vec::new();
    for store in &stores {
        sessions.push(meeting.edge_session(store).await);
    }
    // Let every session find the learner before the clock starts (pacing
    // of a benchmark, not synchronization a result depends on).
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
        "{link:?}, group commit: {edges} edges x {per_edge} records x {actions} actions: {total} \
         records in {secs:.2} s: {:.0} records/s, {rate:.0} actions/s; ack latency p50 {:.2} ms, \
         p99 {:.2} ms ({} acks); final checkpoint flushed {flushed} files in {:.0} ms",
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
    rate
}

/// The peer: one durable file per record, same texts, same disk.
fn peer(total: usize, actions: usize, rate: f64) {
    let dir = tempfile::tempdir().expect("temp dir");
    let n = total.min(1000);
    let texts: Vec<String> = (0..n)
        .map(|i| write_session(&sample_session("p", &format!("p/{i:05}"), 0.0, actions)))
        .collect();
    let p0 = Instant::now();
    for (i, t) in texts.iter().enumerate() {
        hri_shared::durable::write_atomic(&dir.path().join(format!("{i:05}.jsonl")), t.as_bytes())
            .expect("peer write");
    }
    let peer = (n * actions) as f64 / p0.elapsed().as_secs_f64();
    println!(
        "peer, one fsynced file per record (no network, {n} records): {peer:.0} actions/s; \
         learner / peer = {:.2}x",
        rate / peer
    );
}
