//! Ingest throughput, durable: several edges on loopback push records
//! through their outboxes to one learner; counts records/s and actions/s
//! from the first push to the last acknowledgement (every record fsynced
//! in the learner's store before it is acknowledged).
//!
//! `cargo run -p hri-tests --example ingest_bench -- [edges] [records per edge] [actions per record]`

use std::time::{Duration, Instant};

use hri_fleet::learner::Learner;
use hri_shared::keys::Keys;
use hri_shared::record::sample_session;
use hri_tests::{fast_uplink, free_port, learner_config, start_edge, wait_until};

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
    let mut running = Vec::new();
    for e in 0..edges {
        let (outbox, uplink, _) =
            start_edge(&dir.path().join(format!("edge-{e}")), port, fast_uplink()).await;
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
        "{edges} edges x {per_edge} records x {actions} actions: {total} records in {secs:.2} s \
         (pushes alone {:.2} s): {:.0} records/s, {:.0} actions/s, durable",
        pushed.as_secs_f64(),
        total as f64 / secs,
        (total * actions) as f64 / secs
    );
    for (_, u) in running {
        u.stop().await;
    }
    learner.stop().await.expect("stop");
}
