//! The learning loop over real Zenoh on loopback: records ingested from a
//! shop trigger a retrain, the bundle is registered and announced, edges
//! fetch, verify and install it, a canary gets it first and the others
//! after the window, and a rollback returns everyone to the previous
//! version. The gate keeps a worse candidate out.

use std::sync::Arc;
use std::time::Duration;

use hri_edge::{Installed, ModelReceiver, ReceiverConfig, load_last_good};
use hri_edge::{StatusBoard, StatusServer};
use hri_fleet::Learner;
use hri_fleet::Registry;
use hri_fleet::SessionStore;
use hri_fleet::Stage;
use hri_fleet::gate::{GateRule, ProductionTraining};
use hri_fleet::train::{self, LearnConfig};
use hri_fleet::{ManualClock, Trigger};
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
    hri_sim::human_sessions(&store, &SimParams::default(), n, seed)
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
    let last = load_last_good(dir, &trust);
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
        gate: GateRule {
            max_drop: 1.0,
            min_points: 0,
            alpha: 0.05,
        },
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
    // The control loop has counted all seven (it starts a run in the same
    // step as it counts the eighth): nothing is training or registered.
    assert!(
        wait_until_async(LIMIT, || async {
            learner.status().await.pending_sessions == 7
        })
        .await
    );
    let st = learner.status().await;
    assert!(!st.training && st.last_run.is_none(), "7 < 8: {st:?}");
    assert!(learner.registry().versions().unwrap().is_empty(), "7 < 8");
    outbox.push_session(&keys, "robot-1", &recs[7]).unwrap();

    // The 8th session triggers a run; v1 goes to the canary only.
    assert!(wait_until(LIMIT, || runs(&r1).as_deref() == Some("v1")).await);
    assert_eq!(learner.registry().versions().unwrap(), vec![1]);
    let ann = learner.rollout();
    assert_eq!(ann.desired("store-a", "robot-1"), Some("v1"));
    assert_eq!(ann.desired("store-a", "robot-2"), None);
    assert!(wait_until(LIMIT, || canary_healthy(&learner)).await);
    // robot-2 has read the announcement that put v1 on the canary, and it
    // asks nothing of robot-2: not before the window.
    let seq = learner.rollout().seq;
    assert!(wait_until(LIMIT, || r2.receiver.status().seq >= Some(seq)).await);
    let st2 = r2.receiver.status();
    assert_eq!(
        (st2.desired, st2.installs),
        (None, 0),
        "not before the window"
    );
    assert_eq!(runs(&r2), None, "not before the window");
    let run = train::read_records(&dir.path().join("fleet"))
        .pop()
        .unwrap();
    assert_eq!(
        (run.trigger, run.promoted, run.data.sessions),
        (Trigger::Sessions, true, 8)
    );
    // The stable partition decides what is held out (here perhaps none of
    // 8); the first model is promoted either way.
    let held = recs
        .iter()
        .filter(|s| hri_policies::predict::compare::held_out(&s.header.session, 0.2))
        .count();
    assert_eq!(run.data.held_out, held);
    assert_eq!(run.data.trained_on.as_ref().map(Vec::len), Some(8 - held));

    // A late joiner asks for the announcement and the bundle; the kept
    // bundle verifies.
    assert!(load_last_good(&dir.path().join("r1"), &trust_of(&cfg)).is_some());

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

/// A store of `n` simulated sessions and its registry.
fn filled(dir: &std::path::Path, n: u64, seed: u64) -> (SessionStore, Registry) {
    let store = SessionStore::open(dir).unwrap();
    for s in &sessions(n, seed) {
        store.put("robot-1", s).unwrap();
    }
    (store, Registry::open(dir).unwrap())
}

fn gate_config(min_points: usize) -> LearnConfig {
    LearnConfig {
        fit: tiny_fit(),
        seed: 1,
        gate: GateRule {
            max_drop: 0.0,
            min_points,
            alpha: 0.05,
        },
        ..LearnConfig::default()
    }
}

#[test]
fn the_gate_keeps_a_worse_candidate_out() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = gate_config(20);
    // Production: trained on the training side of 120 sessions (at 60 the
    // deaf candidate below was worse on 6 points and better on 1 of 186:
    // too few for McNemar at 0.05).
    let big = dir.path().join("big");
    let (store, reg) = filled(&big, 120, 21);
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
    assert_eq!(c.points, p.points, "the same held-out points for both");
    assert!(c.points >= 20, "{} points", c.points);
    assert!(
        c.agreement < p.agreement,
        "{} vs {}",
        c.agreement,
        p.agreement
    );
    let gate = rec.gate.clone().unwrap();
    let t = gate.test.unwrap();
    assert!(
        t.c > t.b && t.p_value < 0.05,
        "{t:?} on {} points",
        c.points
    );
    assert!(!rec.promoted && rec.version.is_none(), "{}", rec.reason);
    assert!(rec.reason.contains("worse"), "{}", rec.reason);
    assert_eq!(reg.versions().unwrap(), vec![1]);
    assert_eq!(reg.get("v1").unwrap(), prod);
    assert_eq!(train::read_records(&big), vec![first, rec]);
}

#[test]
fn a_candidate_identical_to_production_is_promoted_not_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let (store, reg) = filled(dir.path(), 30, 21);
    let cfg = gate_config(1);
    let first = train::run(&store, &reg, &cfg, None, "run-1", Trigger::Command, 0.0).unwrap();
    assert!(first.promoted, "{}", first.reason);
    // Same sessions, same seed: the same bundle, judged against itself.
    let rec = train::run(
        &store,
        &reg,
        &cfg,
        Some("v1"),
        "run-2",
        Trigger::Command,
        0.0,
    )
    .unwrap();
    let body = |v: &str| {
        hri_shared::bundle::manifest(&reg.get(v).unwrap())
            .unwrap()
            .body_sha256
    };
    assert_eq!(body("v1"), body("v2"), "the same model under two names");
    let (c, p) = (rec.candidate.unwrap(), rec.production.unwrap());
    assert!(c.points > 0);
    assert_eq!((c.agreeing, c.points), (p.agreeing, p.points));
    let t = rec.gate.unwrap().test.unwrap();
    assert_eq!((t.b, t.c, t.p_value), (0, 0, 1.0));
    assert!(rec.promoted, "{}", rec.reason);
}

#[test]
fn production_is_never_scored_on_its_own_training_sessions() {
    let dir = tempfile::tempdir().unwrap();
    let (store, reg) = filled(dir.path(), 30, 21);
    let cfg = gate_config(1);
    let first = train::run(&store, &reg, &cfg, None, "run-1", Trigger::Command, 0.0).unwrap();
    let trained: Vec<String> = first.data.trained_on.clone().unwrap();
    // A larger held-out share: some of production's training sessions are
    // now held out; the gate must leave them out of the comparison.
    let wider = LearnConfig {
        holdout: 0.6,
        ..cfg.clone()
    };
    let rec = train::run(
        &store,
        &reg,
        &wider,
        Some("v1"),
        "run-2",
        Trigger::Command,
        0.0,
    )
    .unwrap();
    let gate = rec.gate.clone().unwrap();
    assert_eq!(gate.production_training, ProductionTraining::RunRecord);
    assert!(
        !gate.excluded.is_empty(),
        "the wider share reaches v1's training sessions"
    );
    assert!(gate.excluded.iter().all(|id| trained.contains(id)));
    assert!(
        gate.sessions.iter().all(|id| !trained.contains(id)),
        "{:?}",
        gate.sessions
    );
    assert_eq!(gate.sessions.len() + gate.excluded.len(), rec.data.held_out);

    // A production model whose record does not list its sessions (an
    // older record): everything ingested before its bundle is left out.
    let mut old = first.clone();
    old.data.trained_on = None;
    train::write_record(dir.path(), &old).unwrap();
    let rec = train::run(
        &store,
        &reg,
        &wider,
        Some("v1"),
        "run-3",
        Trigger::Command,
        0.0,
    )
    .unwrap();
    let gate = rec.gate.unwrap();
    assert_eq!(gate.production_training, ProductionTraining::IngestedBefore);
    assert!(gate.sessions.is_empty(), "every session predates v1");
    assert!(!rec.promoted, "{}", rec.reason);
}

#[test]
fn the_held_out_partition_does_not_move_when_the_store_grows() {
    let dir = tempfile::tempdir().unwrap();
    let (store, reg) = filled(dir.path(), 20, 21);
    let cfg = gate_config(1);
    let first = train::run(&store, &reg, &cfg, None, "run-1", Trigger::Command, 0.0).unwrap();
    for s in &sessions(20, 99) {
        store.put("robot-1", s).unwrap();
    }
    let rec = train::run(
        &store,
        &reg,
        &cfg,
        Some("v1"),
        "run-2",
        Trigger::Command,
        0.0,
    )
    .unwrap();
    let before: Vec<String> = first.data.trained_on.unwrap();
    let after: Vec<String> = rec.data.trained_on.unwrap();
    assert!(after.len() > before.len());
    assert!(
        before.iter().all(|id| after.contains(id)),
        "training sessions stay training sessions"
    );
    assert!(
        rec.gate.unwrap().excluded.is_empty(),
        "so nothing had to be excluded"
    );
}

/// After a restart the schedule's progress is what the store holds beyond
/// what the last run saw, so "new sessions since the last run" goes on.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn schedule_progress_survives_a_learner_restart() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("fleet");
    let (store, reg) = filled(&data, 6, 31);
    let cfg = gate_config(1);
    train::run(&store, &reg, &cfg, None, "run-00001", Trigger::Command, 0.0).unwrap();
    assert_eq!(train::pending_sessions(&store, &data, false).unwrap(), 0);
    for s in &sessions(5, 32) {
        store.put("robot-1", s).unwrap();
    }
    assert_eq!(train::pending_sessions(&store, &data, false).unwrap(), 5);
    drop(store);

    let mut lc = learner_config(&data, free_port());
    lc.learn = LearnConfig {
        every_sessions: 50,
        ..gate_config(1)
    };
    let (learner, _ev) = Learner::start(&lc).await.unwrap();
    // The control task sets it as it starts: poll, with a deadline.
    let five = || async { learner.status().await.pending_sessions == 5 };
    assert!(
        wait_until_async(LIMIT, five).await,
        "counted from the store, not from 0: {}",
        learner.status().await.pending_sessions
    );
    learner.stop().await.unwrap();
}
