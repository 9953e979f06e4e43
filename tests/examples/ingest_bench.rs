//! Ingest throughput, durable: several edges on loopback push records
//! through their outboxes to one learner; counts records/s and actions/s
//! from the first push to the last acknowledgement (every record fsynced
//! in the learner's store before it is acknowledged).
//!
//! `cargo run -p hri-tests --example ingest_bench -- [edges] [records per edge] [actions per record] [--link direct|router|secured] [--compare]`
//!
//! `--link`: edges straight to the learner (default), or through a site
//! router, open or secured (identities and access control as
//! `configs/secure/` ships them). `--compare`: router, then secured, in
//! the same run, and the ratio.

use std::time::{Duration, Instant};

use hri_edge::outbox::Outbox;
use hri_edge::uplink::Uplink;
use hri_fleet::learner::Learner;
use hri_shared::keys::Keys;
use hri_shared::record::sample_session;
use hri_tests::{Link, Meeting, fast_uplink, wait_until};

#[tokio::main(flavor = "multi_thread", worker_threads = 2)]
async fn main() {
    let args: Vec<String> = std::env::args().collect();
    let numbers: Vec<usize> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let arg = |i: usize, d: usize| numbers.get(i).copied().unwrap_or(d);
    let (edges, per_edge, actions) = (arg(0, 4), arg(1, 250), arg(2, 20));
    if args.iter().any(|a| a == "--compare") {
        let open = run(Link::Router, edges, per_edge, actions).await;
        let secured = run(Link::Secured, edges, per_edge, actions).await;
        println!(
            "secured / open router: {:.2} x the records/s",
            secured / open
        );
    } else {
        run(Link::from_args(&args), edges, per_edge, actions).await;
    }
}

/// One measured run; returns records/s.
async fn run(link: Link, edges: usize, per_edge: usize, actions: usize) -> f64 {
    let dir = tempfile::tempdir().expect("temp dir");
    let stores: Vec<String> = (0..edges).map(|e| format!("store-{e}")).collect();
    let names: Vec<&str> = stores.iter().map(String::as_str).collect();
    let meeting = Meeting::start(link, dir.path(), &names).await;
    let (learner, _ev) = Learner::start(&meeting.learner_config(&dir.path().join("fleet")))
        .await
        .expect("learner");
    let keys = Keys::default();
    let mut running: Vec<(Outbox, Uplink)> = Vec::new();
    for (e, store) in stores.iter().enumerate() {
        let outbox = Outbox::open(&dir.path().join(format!("edge-{e}"))).expect("outbox");
        let session = meeting.edge_session(store).await;
        let (uplink, _) = Uplink::spawn(session, outbox.clone(), fast_uplink());
        running.push((outbox, uplink));
    }
    // Fill every outbox first (durable pushes), then release the uplinks by
    // measuring from the moment the first record can go out.
    let t0 = Instant::now();
    for (e, (outbox, _)) in running.iter().enumerate() {
        for i in 0..per_edge {
            let store = format!("store-{e}");
            let s = sample_session(&store, &format!("{store}/{i:05}"), 0.0, actions);
            outbox
                .push_session(&keys, &format!("robot-{e}"), &s)
                .expect("push");
        }
    }
    let pushed = t0.elapsed();
    let total = edges * per_edge;
    let done = wait_until(Duration::from_secs(600), || {
        running.iter().all(|(o, _)| o.depth() == 0)
    })
    .await;
    let took = t0.elapsed();
    assert!(done, "the outboxes did not drain");
    let stored = learner.store().len().expect("store");
    assert_eq!(stored as usize, total);
    let secs = took.as_secs_f64();
    println!(
        "{link:?}: {edges} edges x {per_edge} records x {actions} actions: {total} records in {secs:.2} s \
         (pushes alone {:.2} s): {:.0} records/s, {:.0} actions/s, durable",
        pushed.as_secs_f64(),
        total as f64 / secs,
        (total * actions) as f64 / secs
    );
    for (_, u) in running {
        u.stop().await;
    }
    learner.stop().await.expect("stop");
    total as f64 / secs
}
