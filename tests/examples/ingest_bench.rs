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
//! `cargo build --workspace --example ingest_bench`, then
//! `$CARGO_TARGET_DIR/debug/examples/ingest_bench [edges] [records per edge] [actions per record] [--link direct|router|secured|tls] [--compare] [--checkpoint-every MS] [--in-flight N]`
//!
//! `--link`: edges straight to the learner (default), or through a site
//! router, open, secured (user/password identities and access control
//! over TCP) or secured over mutual TLS (as `configs/secure/` ships it).
//! `--compare`: router, secured, then TLS, in the same run, and the
//! ratios: what access control costs, and what TLS costs on top.
//! `--checkpoint-every MS`: a thread of the bench checkpoints the store
//! every MS milliseconds during the run, as the learner does every 30 s or
//! 256 MiB of journal (neither comes in a run this short), so that the
//! acknowledgement latency shows what a checkpoint costs the batches that
//! arrive while it flushes. It calls only `SessionStore::checkpoint`, so
//! the same bench measures an older store too.
//! `--in-flight N`: records each edge sends before hearing back (the
//! uplink's `in_flight`, default `hri_edge::uplink`'s); 1 is one at a time.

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
    let every = args
        .iter()
        .position(|a| a == "--checkpoint-every")
        .map(|i| {
            let ms = args.get(i + 1).and_then(|a| a.parse().ok());
            Duration::from_millis(ms.expect("--checkpoint-every takes milliseconds"))
        });
    // Positional numbers: those not the value of an option.
    let numbers: Vec<usize> = args
        .iter()
        .enumerate()
        .filter(|(i, _)| *i == 0 || !args[i - 1].starts_with("--"))
        .filter_map(|(_, a)| a.parse().ok())
        .collect();
    let arg = |i: usize, d: usize| numbers.get(i).copied().unwrap_or(d);
    let in_flight = args.iter().position(|a| a == "--in-flight").map_or(
        hri_edge::UplinkConfig::default().in_flight,
        |i| {
            let n = args.get(i + 1).and_then(|a| a.parse().ok());
            n.expect("--in-flight takes a number")
        },
    );
    let (edges, per_edge, actions) = (arg(0, 4), arg(1, 250), arg(2, 20));
    let shape = Shape {
        edges,
        per_edge,
        actions,
        every,
        in_flight,
    };
    let rate = if args.iter().any(|a| a == "--compare") {
        let open = run(Link::Router, &shape).await;
        let secured = run(Link::Secured, &shape).await;
        let tls = run(Link::Tls, &shape).await;
        println!(
            "secured / open router: {:.2} x the actions/s; TLS / secured: {:.2} x; TLS / open: {:.2} x",
            secured / open,
            tls / secured,
            tls / open
        );
        tls
    } else {
        run(Link::from_args(&args), &shape).await
    };
    peer(edges * per_edge, actions, rate);
}

/// What one run sends, and how often the bench checkpoints meanwhile.
struct Shape {
    edges: usize,
    per_edge: usize,
    actions: usize,
    every: Option<Duration>,
    in_flight: usize,
}

/// Checkpoints `store` every `every` until `stop`; returns how many
/// checkpoints flushed something, and the files they flushed.
fn checkpoints(
    store: Arc<hri_fleet::SessionStore>,
    every: Duration,
    stop: Arc<std::sync::atomic::AtomicBool>,
) -> std::thread::JoinHandle<(usize, usize)> {
    std::thread::spawn(move || {
        let (mut runs, mut files) = (0, 0);
        while !stop.load(std::sync::atomic::Ordering::Relaxed) {
            std::thread::sleep(every);
            let n = store.checkpoint().expect("checkpoint");
            runs += usize::from(n > 0);
            files += n;
        }
        (runs, files)
    })
}

/// One measured run; returns actions/s.
async fn run(link: Link, shape: &Shape) -> f64 {
    let (edges, per_edge, actions) = (shape.edges, shape.per_edge, shape.actions);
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
    let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let checkpointer = shape
        .every
        .map(|every| checkpoints(Arc::clone(learner.store()), every, Arc::clone(&stop)));
    let cfg = hri_edge::UplinkConfig {
        in_flight: shape.in_flight,
        ..fast_uplink()
    };
    let t0 = Instant::now();
    let mut running = Vec::new();
    for (outbox, session) in outboxes.iter().zip(sessions) {
        let (uplink, mut events) = Uplink::spawn(session, outbox.clone(), cfg.clone());
        let lat = Arc::clone(&latencies);
        // Each acknowledgement carries its record's round trip, from its
        // send to the learner's verdict (several are in flight per edge).
        tokio::spawn(async move {
            while let Ok(ev) = events.recv().await {
                if let UplinkEvent::Acked { took, .. } = ev {
                    lat.lock().expect("latencies").push(took);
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
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let during = checkpointer.map(|t| t.join().expect("the checkpoint thread"));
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
        "{link:?}, group commit, {} in flight per edge: {edges} edges x {per_edge} records x {actions} actions: {total} \
         records in {secs:.2} s: {:.0} records/s, {rate:.0} actions/s; ack latency p50 {:.2} ms, \
         p99 {:.2} ms ({} acks); final checkpoint flushed {flushed} files in {:.0} ms",
        shape.in_flight,
        total as f64 / secs,
        pct(0.5),
        pct(0.99),
        lat.len(),
        checkpoint.as_secs_f64() * 1e3
    );
    if let (Some((runs, files)), Some(every)) = (during, shape.every) {
        println!(
            "  during the run: {runs} checkpoints (one every {} ms asked) flushed {files} files",
            every.as_millis()
        );
    }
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
