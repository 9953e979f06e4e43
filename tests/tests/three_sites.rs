//! Beyond one machine, on loopback: two sites, each with its own Zenoh
//! router and two edges (clients of their site's router), meshed to a
//! central router that the learner is a client of. Every record from every
//! site must reach the learner's store exactly once (no second copy over
//! another path, no loss), and a rollout announced at the centre must
//! reach every edge at every site and be installed there.

use std::collections::BTreeMap;
use std::time::Duration;

use hri_edge::Outbox;
use hri_edge::{ModelReceiver, ReceiverConfig};
use hri_edge::{Uplink, UplinkConfig};
use hri_fleet::ingest::IngestEvent;
use hri_fleet::{Learner, LearnerConfig};
use hri_policies::predict::{FitConfig, PredictorKind, fit};
use hri_shared::config::{StoreLayout, ZenohEndpoints, ZenohMode};
use hri_shared::keys::Keys;
use hri_shared::record::sample_session;
use hri_sim::{SimParams, human_sessions};
use hri_tests::{endpoint, free_port, learner_config, registry_of, trust_of, wait_until};
use tokio::sync::mpsc;

const SITES: usize = 2;
const EDGES_PER_SITE: usize = 2;
const RECORDS_PER_EDGE: usize = 3;

async fn router(connect: &[String], listen: &[String]) -> zenoh::Session {
    let cfg = hri_net::zenoh_config(&ZenohEndpoints::new(connect, listen), ZenohMode::Router)
        .expect("router config");
    zenoh::open(cfg).await.expect("open a router")
}

async fn client(ep: &str) -> zenoh::Session {
    let ends = ZenohEndpoints {
        mode: Some(ZenohMode::Client),
        ..ZenohEndpoints::connecting(&[ep.to_owned()])
    };
    hri_net::open(&ends).await.expect("open a client")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn records_from_every_site_arrive_once_and_a_rollout_reaches_every_site() {
    let dir = tempfile::tempdir().unwrap();
    let central = endpoint(free_port());
    let _central = router(&[], std::slice::from_ref(&central)).await;
    let mut site_routers = Vec::new();
    let mut site_eps = Vec::new();
    for _ in 0..SITES {
        let ep = endpoint(free_port());
        site_routers.push(router(std::slice::from_ref(&central), std::slice::from_ref(&ep)).await);
        site_eps.push(ep);
    }

    // A small signed bundle, registered before the learner starts.
    let layout = StoreLayout::load(
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../configs/stores/store-a.toml"
        )
        .as_ref(),
    )
    .unwrap();
    let mut fc = FitConfig::new(PredictorKind::Nb1);
    fc.version = "v1".into();
    let (_, bundle) = fit(
        &human_sessions(&layout, &SimParams::default(), 12, 4),
        &fc,
        &mut |_| {},
    )
    .unwrap();
    let lc = LearnerConfig {
        zenoh: ZenohEndpoints::connecting(std::slice::from_ref(&central)),
        mode: ZenohMode::Client,
        ..learner_config(&dir.path().join("fleet"), free_port())
    };
    registry_of(&lc).put("v1", &bundle).unwrap();
    let (learner, mut events) = Learner::start(&lc).await.unwrap();

    let keys = Keys::default();
    // A generous timeout: a retry would be a legitimate Duplicate, and
    // this test counts copies.
    let patient = UplinkConfig {
        query_timeout: Duration::from_secs(60),
        ..UplinkConfig::default()
    };
    let (tx, mut installed) = mpsc::channel(SITES * EDGES_PER_SITE);
    let mut edges = Vec::new();
    let mut expected = Vec::new();
    for (s, ep) in site_eps.iter().enumerate() {
        for e in 0..EDGES_PER_SITE {
            let (store, robot) = (format!("site{s}-shop{e}"), "robot-1".to_owned());
            let home = dir.path().join(&store);
            let outbox = Outbox::open(&home.join("outbox")).unwrap();
            for r in 0..RECORDS_PER_EDGE {
                let id = format!("{store}/2026/{r:04}");
                outbox
                    .push_session(&keys, &robot, &sample_session(&store, &id, 0.0, 4))
                    .unwrap();
                expected.push(id);
            }
            let session = client(ep).await;
            let mut rc = ReceiverConfig::new(&store, &robot, &home.join("models"), trust_of(&lc));
            rc.poll = Duration::from_secs(2);
            let models = ModelReceiver::spawn(session.clone(), keys.clone(), rc, None, tx.clone());
            let (uplink, _) = Uplink::spawn(session, outbox.clone(), patient.clone());
            edges.push((outbox, uplink, models));
        }
    }

    let all_sent = wait_until(Duration::from_secs(120), || {
        edges.iter().all(|(o, _, _)| o.depth() == 0)
    })
    .await;
    assert!(
        all_sent,
        "some outbox did not drain through its site router"
    );
    let mut stored = learner
        .store()
        .list(&Default::default())
        .unwrap()
        .into_iter()
        .map(|e| e.session)
        .collect::<Vec<_>>();
    stored.sort();
    expected.sort();
    assert_eq!(stored, expected, "every record of every site, once each");
    // What ingest saw: one Stored per record and nothing else (a second
    // copy over another route would show as a Duplicate).
    let mut seen: BTreeMap<String, Vec<String>> = BTreeMap::new();
    while let Ok(ev) = events.try_recv() {
        let (key, what) = match ev {
            IngestEvent::Stored(e) => (e.session, "stored"),
            IngestEvent::Duplicate { key } => (key, "duplicate"),
            IngestEvent::Conflict { key, .. } => (key, "conflict"),
            IngestEvent::Rejected { key, .. } => (key, "rejected"),
            IngestEvent::Failed { key, .. } => (key, "failed"),
        };
        seen.entry(key).or_default().push(what.to_owned());
    }
    let stored_events: usize = seen.values().flatten().filter(|w| *w == "stored").count();
    assert_eq!(stored_events, expected.len(), "{seen:?}");
    assert!(
        seen.values().flatten().all(|w| w == "stored"),
        "something other than one store per record: {seen:?}"
    );

    // A rollout to everyone, announced at the centre, reaches both sites.
    learner.start_rollout("v1", Some(Vec::new())).await.unwrap();
    let mut got = 0;
    while got < edges.len() {
        match tokio::time::timeout(Duration::from_secs(60), installed.recv()).await {
            Ok(Some(i)) => {
                assert_eq!(i.manifest.version, "v1");
                got += 1;
            }
            _ => break,
        }
    }
    assert_eq!(got, edges.len(), "the rollout did not reach every edge");
    for (s, _) in site_eps.iter().enumerate() {
        for e in 0..EDGES_PER_SITE {
            let current = dir
                .path()
                .join(format!("site{s}-shop{e}/models/current.hri"));
            assert!(current.exists(), "{} not installed", current.display());
        }
    }
    for (_, uplink, models) in edges {
        models.stop().await;
        uplink.stop().await;
    }
    learner.stop().await.unwrap();
}
