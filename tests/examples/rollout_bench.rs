//! Rollout reach: a learner with a registered DNN-3-AM bundle announces
//! it to everyone at once; N edges (each its own Zenoh session and model
//! receiver, as in a shop) fetch it, verify it (hash, golden inputs) and
//! install it on disk. Prints the time from the announcement until the
//! first, median and last edge has it installed.
//!
//! `cargo run -p hri-tests --example rollout_bench -- [edges] [sessions to fit on] [--link direct|router|secured|tls] [--compare]`
//!
//! `--link` and `--compare` as in `ingest_bench`: `--compare` measures
//! through an open router, a secured one, then a secured one over mutual
//! TLS, in the same run, with the same bundle.

use std::time::{Duration, Instant};

use hri_edge::{ModelReceiver, ReceiverConfig};
use hri_fleet::Learner;
use hri_policies::predict::{FitConfig, PredictorKind, fit};
use hri_shared::config::StoreLayout;
use hri_shared::keys::Keys;
use hri_sim::{SimParams, human_sessions};
use hri_tests::{Link, Meeting};
use tokio::sync::mpsc;

#[tokio::main(flavor = "multi_thread", worker_threads = 2)]
async fn main() {
    let args: Vec<String> = std::env::args().collect();
    let numbers: Vec<usize> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let arg = |i: usize, d: usize| numbers.get(i).copied().unwrap_or(d);
    let (edges, sessions) = (arg(0, 50), arg(1, 100));
    let store = StoreLayout::load(
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../configs/stores/store-a.toml"
        )
        .as_ref(),
    )
    .expect("store-a");
    eprintln!("fitting DNN-3-AM on {sessions} simulated visits ...");
    let train = human_sessions(&store, &SimParams::default(), sessions as u64, 3);
    let mut cfg = FitConfig::new(PredictorKind::Dnn3Am);
    cfg.train.max_epochs = 5;
    cfg.version = "v1".into();
    let (_, bytes) = fit(&train, &cfg, &mut |_| {}).expect("fit");
    println!("| link | edges | bundle | installed | first | median | last |");
    println!("|---|---|---|---|---|---|---|");
    if args.iter().any(|a| a == "--compare") {
        let open = run(Link::Router, edges, &bytes).await;
        let secured = run(Link::Secured, edges, &bytes).await;
        let tls = run(Link::Tls, edges, &bytes).await;
        println!(
            "time to the last edge: secured / open router {:.2} x; TLS / secured {:.2} x; TLS / open {:.2} x",
            secured / open,
            tls / secured,
            tls / open
        );
    } else {
        run(Link::from_args(&args), edges, &bytes).await;
    }
}

/// One measured rollout; returns the seconds until the last edge has it.
async fn run(link: Link, edges: usize, bytes: &[u8]) -> f64 {
    let dir = tempfile::tempdir().expect("temp dir");
    let stores: Vec<String> = (0..edges.min(5)).map(|e| format!("store-{e}")).collect();
    let names: Vec<&str> = stores.iter().map(String::as_str).collect();
    let meeting = Meeting::start(link, dir.path(), &names).await;
    let lc = meeting.learner_config(&dir.path().join("fleet"));
    hri_tests::registry_of(&lc)
        .put("v1", bytes)
        .expect("register v1");
    let (learner, _ev) = Learner::start(&lc).await.expect("learner");
    let keys = Keys::default();
    let (tx, mut rx) = mpsc::channel(edges);
    let mut receivers = Vec::new();
    for e in 0..edges {
        let session = meeting.edge_session(&stores[e % stores.len()]).await;
        let mut rc = ReceiverConfig::new(
            &stores[e % stores.len()],
            &format!("robot-{e}"),
            &dir.path().join(format!("edge-{e}")),
            hri_tests::trust_of(&lc),
        );
        rc.poll = Duration::from_secs(60);
        receivers.push(ModelReceiver::spawn(
            session,
            keys.clone(),
            rc,
            None,
            tx.clone(),
        ));
    }
    // Every edge has had an answer to its first rollout query. It declared
    // its subscription before asking, on the same link, so the learner
    // knows of the subscription too: the rollout below reaches all.
    let t_sub = Instant::now();
    while receivers.iter().any(|r| r.status().seq.is_none()) {
        assert!(
            t_sub.elapsed() < Duration::from_secs(120),
            "not every edge heard the learner"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let t0 = Instant::now();
    learner
        .start_rollout("v1", Some(Vec::new()))
        .await
        .expect("rollout");
    let mut times = Vec::with_capacity(edges);
    while times.len() < edges {
        match tokio::time::timeout(Duration::from_secs(120), rx.recv()).await {
            Ok(Some(_)) => times.push(t0.elapsed().as_secs_f64()),
            _ => break,
        }
    }
    let n = times.len();
    println!(
        "| {link:?} | {edges} | {:.1} MB | {n} | {:.3} s | {:.3} s | {:.3} s |",
        bytes.len() as f64 / 1e6,
        times.first().copied().unwrap_or(f64::NAN),
        times.get(n / 2).copied().unwrap_or(f64::NAN),
        times.last().copied().unwrap_or(f64::NAN),
    );
    for r in receivers {
        r.stop().await;
    }
    learner.stop().await.expect("stop");
    times.last().copied().unwrap_or(f64::NAN)
}
