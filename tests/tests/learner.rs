//! The learning loop over real Zenoh on loopback: records ingested from a
//! shop trigger a retrain, the bundle is registered and announced, edges
//! fetch, verify and install it, a canary gets it first and the others
//! after the window, and a rollback returns everyone to the previous
//! version. The gate keeps a worse candidate out.

use std::sync::Arc;
use std::time::Duration;

use hri_edge::models::{Installed, ModelReceiver, ReceiverConfig, load_last_good};
use hri_edge::status::{StatusBoard, StatusServer};
use hri_fleet::learner::Learner;
use hri_fleet::registry::Registry;
use hri_fleet::rollout::Stage;
use hri_fleet::schedule::{ManualClock, Trigger};
use hri_fleet::store::SessionStore;
use hri_fleet::train::{self, LearnConfig};
use hri_policies::predict::{FitConfig, PredictorKind};
use hri_policies::text::Dim;
use hri_shared::config::StoreLayout;
use hri_shared::keys::Keys;
use hri_shared::record::Session;
use hri_shared::signing::Trust;
use hri_sim::SimParams;
use hri_tests::*;
use tokio::sync::mpsc;

const LIMIT: Duration = Duration::from_secs(60);

fn sessions(n: u64, seed: u64) -> Vec<Session> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/stores/store-a.toml"
    );
    let store = StoreLayout::load(path.as_ref()).unwrap();
    hri_sim::run::human_sessions(&store, &SimParams::default(), n, seed)
}

fn tiny_fit() -> FitConfig {
    let mut c = FitConfig::new(PredictorKind::Nb1);
    c.customer_text.dim = Dim::Fixed(24);
    c.clerk_text.dim = Dim::Fixed(24);
    c.keywords.lsa.dim = Dim::Fixed(16);
    c
}

/// One robot: status board and server, a model receiver, and an owner
/// task that swaps models in (as the decision loop would).
struct Robot {
    board: Arc<StatusBoard>,
    receiver: ModelReceiver,
    server: StatusServer,
    session: zenoh::Session,
}

async fn robot(port: u16, name: &str, dir: &std::path::Path, trust: Trust) -> Robot {
    let session = edge_session(port).await;
    let keys = Keys::default();
    let board = StatusBoard::new("store-a", name);
    board.set_mode("serving");
    let last = load_last_good(dir);
    board.set_model_version(last.as_ref().map(|i| i.manifest.version.as_str()));
    let server = StatusServer::start(&session, &keys, Arc::clone(&board))
        .await
        .unwrap();
    let (tx, mut rx) = mpsc::channel::<Installed>(2);
    let mut cfg = ReceiverConfig::new("store-a", name, dir, trust);
    cfg.poll = Duration::from_millis(300);
    cfg.fetch_timeout = Duration::from_secs(5);
    let receiver = ModelReceiver::spawn(
        session.clone(),
        keys,
        cfg,
        last.map(|i| i.manifest.version),
        tx,
    );
    let b = Arc::clone(&board);
    tokio::spawn(async move {
        while let Some(inst) = rx.recv().await {
            b.set_model_version(Some(&inst.manifest.version));
            b.decided();
        }
    });
    Robot {
        board,
        receiver,
        server,
        session,
    }
}

/// The learner has seen every canary healthy (the window is running).
fn canary_healthy(l: &Learner) -> bool {
    matches!(
        l.stage(),
        Stage::Canary {
            healthy_since: Some(_),
            ..
        }
    )
}

fn runs(r: &Robot) -> Option<String> {
    r.board.snapshot().model_version
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn retrain_register_canary_everyone_and_rollback() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let clock = ManualClock::at(1_000_000.0);
    let mut cfg = learner_config(&dir.path().join("fleet"), port);
    cfg.learn = LearnConfig {
        fit: tiny_fit(),
        every_sessions: 8,
        canary: vec!["store-a/robot-1".into()],
        window_secs: 30.0,
        check_every: Duration::from_millis(100),
        // Any candidate passes, so a second version appears for the rollback.
        max_drop: 1.0,
        seed: 3,
        ..LearnConfig::default()
    };
    cfg.clock = Arc::new(clock.clone());
    let (learner, _ev) = Learner::start(&cfg).await.unwrap();
    let r1 = robot(port, "robot-1", &dir.path().join("r1"), trust_of(&cfg)).await;
    let r2 = robot(port, "robot-2", &dir.path().join("r2"), trust_of(&cfg)).await;

    let keys = Keys::default();
    let (outbox, uplink, _e) = start_edge(&dir.path().join("edge"), port, fast_uplink()).await;
    let recs = sessions(8, 11);
    for s in &recs[..7] {
        outbox.push_session(&keys, "robot-1", s).unwrap();
    }
    assert!(wait_until(LIMIT, || outbox.depth() == 0).await);
    tokio::time::sleep(Duration::from_millis(500)).await;
    assert!(learner.registry().versions().unwrap().is_empty(), "7 < 8");
    outbox.push_session(&keys, "robot-1", &recs[7]).unwrap();

    // The 8th session triggers a run; v1 goes to the canary only.
    assert!(wait_until(LIMIT, || runs(&r1).as_deref() == Some("v1")).await);
    assert_eq!(learner.registry().versions().unwrap(), vec![1]);
    let ann = learner.rollout();
    assert_eq!(ann.desired("store-a", "robot-1"), Some("v1"));
    assert_eq!(ann.desired("store-a", "robot-2"), None);
    assert!(wait_until(LIMIT, || canary_healthy(&learner)).await);
    tokio::time::sleep(Duration::from_millis(300)).await;
    assert_eq!(runs(&r2), None, "not before the window");
    let run = train::read_records(&dir.path().join("fleet"))
        .pop()
        .unwrap();
    assert_eq!(
        (run.trigger, run.promoted, run.data.sessions),
        (Trigger::Sessions, true, 8)
    );
    assert!(run.data.held_out >= 1 && run.candidate.unwrap().points > 0);

    // A late joiner asks for the announcement and the bundle; the kept
    // bundle verifies.
    assert!(load_last_good(&dir.path().join("r1")).is_some());

    clock.advance(31.0);
    assert!(wait_until(LIMIT, || runs(&r2).as_deref() == Some("v1")).await);
    let st = learner.status().await;
    assert_eq!(st.production.as_deref(), Some("v1"));
    assert_eq!(st.stage, Stage::Stable);
    let row = st.robots.iter().find(|r| r.robot == "robot-2").unwrap();
    assert!(row.alive);
    assert_eq!(
        row.status.as_ref().unwrap().model_version.as_deref(),
        Some("v1")
    );

    // The operator's view over Zenoh, as `hri fleet status` gets it.
    let reply = hri_fleet::admin::request(&r1.session, &keys, "status", None, LIMIT)
        .await
        .unwrap();
    assert_eq!(reply.status.unwrap().production.as_deref(), Some("v1"));

    // train-now over Zenoh: v2, canary first, then everyone.
    for s in &sessions(4, 12) {
        outbox.push_session(&keys, "robot-2", s).unwrap();
    }
    assert!(wait_until(LIMIT, || outbox.depth() == 0).await);
    let reply = hri_fleet::admin::request(&r1.session, &keys, "train-now", None, LIMIT)
        .await
        .unwrap();
    let run = reply.run.unwrap();
    assert_eq!(
        (run.trigger, run.version.as_deref()),
        (Trigger::Command, Some("v2"))
    );
    assert_eq!(run.production.unwrap().version.as_deref(), Some("v1"));
    assert!(wait_until(LIMIT, || runs(&r1).as_deref() == Some("v2")).await);
    assert_eq!(runs(&r2).as_deref(), Some("v1"));
    assert!(wait_until(LIMIT, || canary_healthy(&learner)).await);
    clock.advance(31.0);
    assert!(wait_until(LIMIT, || runs(&r2).as_deref() == Some("v2")).await);

    // Rollback: everyone returns to v1, from the bundle kept on disk.
    let reply = hri_fleet::admin::request(&r1.session, &keys, "rollback", None, LIMIT)
        .await
        .unwrap();
    assert!(reply.message.contains("v1"), "{}", reply.message);
    assert!(
        wait_until(LIMIT, || runs(&r1).as_deref() == Some("v1")
            && runs(&r2).as_deref() == Some("v1"))
        .await
    );
    assert_eq!(r2.receiver.status().installs, 3);

    // A canary that never reports the trial version fails the rollout.
    let msg = learner
        .start_rollout("v2", Some(vec!["store-a/robot-9".into()]))
        .await
        .unwrap();
    assert!(msg.contains("robot-9"), "{msg}");
    clock.advance(31.0);
    assert!(wait_until(LIMIT, || learner.rollout().targets.is_empty()).await);
    assert_eq!(learner.rollout().default.as_deref(), Some("v1"));

    uplink.stop().await;
    for r in [r1, r2] {
        r.receiver.stop().await;
        r.server.stop().await;
        r.session.close().await.unwrap();
    }
    learner.stop().await.unwrap();
}

#[test]
fn the_gate_keeps_a_worse_candidate_out() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = LearnConfig {
        fit: tiny_fit(),
        seed: 1,
        ..LearnConfig::default()
    };
    // Production: trained on 30 sessions.
    let big = dir.path().join("big");
    let store = SessionStore::open(&big).unwrap();
    for s in &sessions(30, 21) {
        store.put("robot-1", s).unwrap();
    }
    let reg = Registry::open(&big).unwrap();
    let first = train::run(&store, &reg, &cfg, None, "run-1", Trigger::Command, 0.0).unwrap();
    assert!(first.promoted, "{}", first.reason);
    let prod = reg.get("v1").unwrap();

    // A candidate deaf to the customer (one LSA dimension for customer
    // speech and keywords; the clerk side, and so the action space, is
    // unchanged), judged on the same held-out sessions.
    let mut deaf = cfg.clone();
    deaf.fit.customer_text.dim = Dim::Fixed(1);
    deaf.fit.keywords.lsa.dim = Dim::Fixed(1);
    let rec = train::run(
        &store,
        &reg,
        &deaf,
        Some("v1"),
        "run-2",
        Trigger::Command,
        0.0,
    )
    .unwrap();
    let (c, p) = (
        rec.candidate.clone().unwrap(),
        rec.production.clone().unwrap(),
    );
    assert_eq!(c.points, p.points, "the same held-out set for both");
    assert!(c.accuracy < p.accuracy, "{} vs {}", c.accuracy, p.accuracy);
    assert!(!rec.promoted && rec.version.is_none(), "{}", rec.reason);
    assert_eq!(reg.versions().unwrap(), vec![1]);
    assert_eq!(reg.get("v1").unwrap(), prod);
    assert_eq!(train::read_records(&big), vec![first, rec]);
}
