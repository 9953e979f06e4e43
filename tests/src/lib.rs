//! Helpers of the end-to-end tests (in `tests/tests/`) and of the ingest
//! benchmark (`examples/ingest_bench.rs`): loopback endpoints on a free
//! port, a learner and edges wired to it, polling with a deadline.

use std::path::Path;
use std::time::{Duration, Instant};

use hri_edge::Outbox;
use hri_edge::{Uplink, UplinkConfig, UplinkEvent};
use hri_fleet::LearnerConfig;
use hri_shared::config::{ZenohEndpoints, ZenohMode};
use tokio::sync::broadcast;

/// A TCP port free right now on 127.0.0.1 (bound, read, released), so
/// tests running in parallel each get their own.
pub fn free_port() -> u16 {
    let l = std::net::TcpListener::bind("127.0.0.1:0").expect("bind a loopback port");
    l.local_addr().expect("local address").port()
}

/// A plain TCP endpoint on loopback, the shape every test listens on.
pub fn endpoint(port: u16) -> String {
    format!("tcp/127.0.0.1:{port}")
}

/// A TLS endpoint on loopback (the certificates' name is `127.0.0.1`).
pub fn tls_endpoint(port: u16) -> String {
    format!("tls/127.0.0.1:{port}")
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
        clock: std::sync::Arc::new(hri_fleet::SystemClock),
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
pub fn registry_of(cfg: &LearnerConfig) -> hri_fleet::Registry {
    hri_fleet::Registry::open(&cfg.data_dir)
        .expect("open the registry")
        .with_signer(cfg.signer.clone())
}

/// Short timeouts so a test that waits for a learner finishes in seconds.
pub fn fast_uplink() -> UplinkConfig {
    UplinkConfig {
        query_timeout: Duration::from_secs(3),
        backoff_min: Duration::from_millis(50),
        backoff_max: Duration::from_millis(300),
        ..UplinkConfig::default()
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

/// How a benchmark's processes meet, so the cost of security is measured
/// against the same topology without it, in the same run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Link {
    /// The learner listens; edges connect to it (no router).
    Direct,
    /// Through a site router, anyone admitted.
    Router,
    /// Through a site router with user/password identities and the
    /// fleet's access control, over plain TCP.
    Secured,
    /// [`Link::Secured`] over mutual TLS with the fleet's certificates, as
    /// `configs/secure/` ships it.
    Tls,
}

impl Link {
    /// `--link direct|router|secured|tls` among `args` (default `direct`).
    pub fn from_args(args: &[String]) -> Link {
        match args
            .iter()
            .position(|a| a == "--link")
            .and_then(|i| args.get(i + 1))
            .map(String::as_str)
        {
            None | Some("direct") => Link::Direct,
            Some("router") => Link::Router,
            Some("secured") => Link::Secured,
            Some("tls") => Link::Tls,
            Some(other) => {
                panic!("--link: expected direct, router, secured or tls, found {other:?}")
            }
        }
    }
}

/// The meeting point of one benchmark run: a router when the link has one,
/// and the identity files when it is secured.
pub struct Meeting {
    link: Link,
    port: u16,
    endpoint: String,
    files: Option<hri_net::FleetFiles>,
    /// The router's session, kept open for the run.
    pub router: Option<zenoh::Session>,
}

impl Meeting {
    /// Starts the router (if any) on a free port; `stores` get identities
    /// when secured (files under `dir`).
    pub async fn start(link: Link, dir: &Path, stores: &[&str]) -> Meeting {
        let port = free_port();
        let ep = match link {
            Link::Tls => tls_endpoint(port),
            _ => endpoint(port),
        };
        let files = matches!(link, Link::Secured | Link::Tls).then(|| {
            hri_net::write_fleet(&dir.join("secure"), "hri", stores, &ep)
                .expect("the fleet's identities")
        });
        let router = match link {
            Link::Direct => None,
            _ => Some(
                hri_net::open_router_with(&ZenohEndpoints {
                    config: files.as_ref().map(|f| f.router.clone()),
                    ..ZenohEndpoints::listening(std::slice::from_ref(&ep))
                })
                .await
                .expect("the router"),
            ),
        };
        Meeting {
            link,
            port,
            endpoint: ep,
            files,
            router,
        }
    }

    /// The learner's configuration for this meeting point.
    pub fn learner_config(&self, data_dir: &Path) -> LearnerConfig {
        let mut c = learner_config(data_dir, self.port);
        if self.link != Link::Direct {
            c.zenoh = ZenohEndpoints {
                config: self.files.as_ref().map(|f| f.learner.clone()),
                ..ZenohEndpoints::connecting(std::slice::from_ref(&self.endpoint))
            };
            c.mode = ZenohMode::Client;
        }
        c
    }

    /// An edge session of `store` (its identity when secured).
    pub async fn edge_session(&self, store: &str) -> zenoh::Session {
        let config = self.files.as_ref().and_then(|f| {
            f.stores
                .iter()
                .find(|(s, _)| s == store)
                .map(|(_, p)| p.clone())
        });
        let e = ZenohEndpoints {
            config,
            ..ZenohEndpoints::connecting(std::slice::from_ref(&self.endpoint))
        };
        hri_net::open(&e).await.expect("an edge session")
    }
}

/// A small real bundle (NB-1 on 12 simulated store-a visits from `seed`,
/// tiny text models) named `version`, unsigned: what the signing and
/// install tests sign, forge and rotate.
pub fn tiny_bundle(version: &str, seed: u64) -> Vec<u8> {
    use hri_policies::predict::{FitConfig, PredictorKind, fit};
    use hri_policies::text::Dim;
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/stores/store-a.toml"
    );
    let store = hri_shared::config::StoreLayout::load(path.as_ref()).expect("store-a.toml");
    let sessions = hri_sim::human_sessions(&store, &hri_sim::SimParams::default(), 12, seed);
    let mut c = FitConfig::new(PredictorKind::Nb1);
    c.customer_text.dim = Dim::Fixed(16);
    c.clerk_text.dim = Dim::Fixed(16);
    c.keywords.lsa.dim = Dim::Fixed(8);
    c.version = version.into();
    fit(&sessions, &c, &mut |_| {}).expect("fit").1
}
