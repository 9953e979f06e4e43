//! Helpers of the end-to-end tests (in `tests/tests/`) and of the ingest
//! benchmark (`examples/ingest_bench.rs`): loopback endpoints on a free
//! port, a learner and edges wired to it, polling with a deadline.

use std::path::Path;
use std::time::{Duration, Instant};

use hri_edge::outbox::Outbox;
use hri_edge::uplink::{Uplink, UplinkConfig, UplinkEvent};
use hri_fleet::learner::LearnerConfig;
use hri_shared::config::{ZenohEndpoints, ZenohMode};
use tokio::sync::broadcast;

/// A TCP port free right now on 127.0.0.1 (bound, read, released), so
/// tests running in parallel each get their own.
pub fn free_port() -> u16 {
    let l = std::net::TcpListener::bind("127.0.0.1:0").expect("bind a loopback port");
    l.local_addr().expect("local address").port()
}

pub fn endpoint(port: u16) -> String {
    format!("tcp/127.0.0.1:{port}")
}

/// A learner listening on `port`, keeping its data in `data_dir`, with a
/// fresh signing key ([`trust_of`] is what its edges pin).
pub fn learner_config(data_dir: &Path, port: u16) -> LearnerConfig {
    LearnerConfig {
        prefix: "hri".to_owned(),
        data_dir: data_dir.to_owned(),
        zenoh: ZenohEndpoints::listening(&[endpoint(port)]),
        mode: ZenohMode::Peer,
        learn: hri_fleet::train::LearnConfig::default(),
        clock: std::sync::Arc::new(hri_fleet::schedule::SystemClock),
        signer: Some(std::sync::Arc::new(
            hri_shared::signing::Signer::generate().expect("a signing key"),
        )),
        limits: Default::default(),
    }
}

/// The trust an edge of this learner pins: its public key.
pub fn trust_of(cfg: &LearnerConfig) -> hri_shared::signing::Trust {
    hri_shared::signing::Trust::new(cfg.signer.iter().map(|s| s.public()).collect())
}

/// The learner's registry, signing as the learner does, for tests that
/// register a bundle before it starts.
pub fn registry_of(cfg: &LearnerConfig) -> hri_fleet::registry::Registry {
    hri_fleet::registry::Registry::open(&cfg.data_dir)
        .expect("open the registry")
        .with_signer(cfg.signer.clone())
}

/// Short timeouts so a test that waits for a learner finishes in seconds.
pub fn fast_uplink() -> UplinkConfig {
    UplinkConfig {
        query_timeout: Duration::from_secs(3),
        backoff_min: Duration::from_millis(50),
        backoff_max: Duration::from_millis(300),
    }
}

/// An edge's Zenoh session, connecting to the learner on `port` (which
/// need not be up yet).
pub async fn edge_session(port: u16) -> zenoh::Session {
    let cfg = hri_net::peer_config(&[endpoint(port)], &[]).expect("edge zenoh config");
    zenoh::open(cfg)
        .await
        .expect("open the edge's zenoh session")
}

/// A peer listening on `port` (a learner's or a robot bridge's side).
pub async fn listening_session(port: u16) -> zenoh::Session {
    let cfg = hri_net::peer_config(&[], &[endpoint(port)]).expect("listener zenoh config");
    zenoh::open(cfg)
        .await
        .expect("open the listening zenoh session")
}

/// An edge: its outbox in `dir` and an uplink draining it to `port`.
pub async fn start_edge(
    dir: &Path,
    port: u16,
    cfg: UplinkConfig,
) -> (Outbox, Uplink, broadcast::Receiver<UplinkEvent>) {
    let outbox = Outbox::open(dir).expect("open the outbox");
    let session = edge_session(port).await;
    let (uplink, events) = Uplink::spawn(session, outbox.clone(), cfg);
    (outbox, uplink, events)
}

/// Polls `cond` every 20 ms until it holds or `limit` passes; returns
/// whether it held.
pub async fn wait_until(limit: Duration, mut cond: impl FnMut() -> bool) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < limit {
        if cond() {
            return true;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    cond()
}

/// [`wait_until`] for a condition that has to ask over the network (a
/// learner's status): polled every 20 ms, each answer awaited in turn.
pub async fn wait_until_async<F, Fut>(limit: Duration, mut cond: F) -> bool
where
    F: FnMut() -> Fut,
    Fut: std::future::Future<Output = bool>,
{
    let t0 = Instant::now();
    while t0.elapsed() < limit {
        if cond().await {
            return true;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    cond().await
}

/// Every `*.jsonl` file below `dir`, recursively.
pub fn jsonl_files(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "jsonl") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}
