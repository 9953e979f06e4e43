//! The fleet secured as shipped (`configs/secure/`: mutual TLS with the
//! fleet CA's certificates, the router's user/password dictionary and
//! access control, one identity file per process), attacked over real
//! Zenoh on loopback (`tls/127.0.0.1:PORT`): a shop cannot write
//! another shop's records; an anonymous client or a shop cannot call
//! admin, announce a rollout or answer a model fetch; a spoofed canary
//! (liveliness token and status for another shop's robot) is not seen by
//! the gate; and the official Python client, written by nobody here, is
//! refused the same way.

use std::path::PathBuf;
use std::time::Duration;

use hri_fleet::admin::{self, AdminError};
use hri_fleet::{Learner, LearnerConfig};
use hri_shared::config::{ZenohEndpoints, ZenohMode};
use hri_shared::envelope;
use hri_shared::keys::Keys;
use hri_shared::record::sample_session;
use hri_shared::status::RobotStatus;
use hri_shared::wire::IngestReply;
use hri_tests::*;

const LIMIT: Duration = Duration::from_secs(30);
/// How long a refused message is given to arrive anyway.
const GRACE: Duration = Duration::from_secs(2);

fn shipped(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/secure")).join(name)
}

/// The shipped router config, on a port of this test.
async fn router(port: u16) -> zenoh::Session {
    let e = ZenohEndpoints {
        config: Some(shipped("router.json5")),
        ..ZenohEndpoints::listening(&[tls_endpoint(port)])
    };
    hri_net::open_router_with(&e)
        .await
        .expect("the secured router")
}

/// One identity's endpoints (`None`: anonymous, no credentials).
fn as_identity(who: Option<&str>, port: u16) -> ZenohEndpoints {
    ZenohEndpoints {
        config: who.map(|w| shipped(&format!("{w}.json5"))),
        ..ZenohEndpoints::connecting(&[tls_endpoint(port)])
    }
}

async fn session(who: Option<&str>, port: u16) -> zenoh::Session {
    hri_net::open(&as_identity(who, port))
        .await
        .expect("a peer session")
}

/// The learner with the shipped learner identity, a client of the router.
fn learner(dir: &std::path::Path, port: u16) -> LearnerConfig {
    let mut c = learner_config(dir, port);
    c.zenoh = as_identity(Some("learner"), port);
    c.mode = ZenohMode::Client;
    c
}

/// Every answer to one query: the payloads of the good ones, and the error
/// replies other than the timeout.
async fn answers(
    s: &zenoh::Session,
    key: &str,
    payload: Option<Vec<u8>>,
    wait: Duration,
) -> (Vec<Vec<u8>>, Vec<String>) {
    let mut get = s.get(key).timeout(wait);
    if let Some(p) = payload {
        get = get.payload(p);
    }
    let replies = get.await.expect("a query");
    let (mut ok, mut err) = (Vec::new(), Vec::new());
    while let Ok(r) = replies.recv_async().await {
        match r.result() {
            Ok(s) => ok.push(s.payload().to_bytes().to_vec()),
            Err(e) => {
                let m = String::from_utf8_lossy(&e.payload().to_bytes()).into_owned();
                if !m.contains("Timeout") {
                    err.push(m);
                }
            }
        }
    }
    (ok, err)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_shop_cannot_write_another_shops_records() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let _router = router(port).await;
    let (learner, _ev) = Learner::start(&learner(&dir.path().join("fleet"), port))
        .await
        .unwrap();
    let keys = Keys::default();
    let a = session(Some("store-a"), port).await;
    let b = session(Some("store-b"), port).await;
    let anonymous = session(None, port).await;

    // store-a's own record goes through: the path is up.
    let id = "store-a/20261213/0007";
    let rec = envelope::encode(&sample_session("store-a", id, 100.0, 6));
    let key = keys.record("store-a", "robot-1", id).unwrap();
    let mut stored = false;
    for _ in 0..30 {
        let (ok, _) = answers(&a, &key, Some(rec.clone()), Duration::from_secs(1)).await;
        if let Some(r) = ok.first() {
            assert_eq!(
                envelope::decode::<IngestReply>(r).unwrap(),
                IngestReply::Stored
            );
            stored = true;
            break;
        }
    }
    assert!(stored, "store-a's record was never answered");

    // store-b and an anonymous client, with store-a's keys: no answer at
    // all, and nothing stored.
    let forged_id = "store-a/20261213/0008";
    let forged = envelope::encode(&sample_session("store-a", forged_id, 100.0, 3));
    let forged_key = keys.record("store-a", "robot-1", forged_id).unwrap();
    for (who, s) in [("store-b", &b), ("anonymous", &anonymous)] {
        let (ok, err) = answers(s, &forged_key, Some(forged.clone()), GRACE).await;
        assert!(ok.is_empty() && err.is_empty(), "{who}: {ok:?} {err:?}");
    }
    assert!(learner.store().get(forged_id).unwrap().is_none());

    // store-b under its own key, naming store-a in the record: the
    // learner refuses what the key and the record disagree on.
    let own_key = keys.record("store-b", "robot-1", forged_id).unwrap();
    let (ok, _) = answers(&b, &own_key, Some(forged), LIMIT).await;
    let reply = envelope::decode::<IngestReply>(&ok[0]).unwrap();
    assert!(
        matches!(&reply, IngestReply::Rejected { reason } if reason.contains("store")),
        "{reply:?}"
    );
    assert!(learner.store().get(forged_id).unwrap().is_none());
    learner.stop().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn only_the_operator_calls_admin_and_only_the_learner_announces_and_serves_models() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let _router = router(port).await;
    let (learner, _ev) = Learner::start(&learner(&dir.path().join("fleet"), port))
        .await
        .unwrap();
    let keys = Keys::default();

    // The operator reaches admin (retried while the links come up).
    let short = Duration::from_secs(2);
    let mut reached = false;
    for _ in 0..15 {
        let op = as_identity(Some("operator"), port);
        if admin::call_as("hri", &op, "status", None, short)
            .await
            .is_ok()
        {
            reached = true;
            break;
        }
    }
    assert!(reached, "the operator never reached the learner's admin");
    for who in [Some("store-a"), None] {
        for verb in ["status", "train-now", "rollback"] {
            let e = admin::call_as("hri", &as_identity(who, port), verb, None, short).await;
            assert!(
                matches!(e, Err(AdminError::NoAnswer(_))),
                "{who:?} {verb}: {e:?}"
            );
        }
    }

    // Impostors answer model fetches and the rollout query, and publish
    // announcements; store-a hears only the learner.
    let a = session(Some("store-a"), port).await;
    let b = session(Some("store-b"), port).await;
    let anonymous = session(None, port).await;
    let mut impostors = Vec::new();
    for s in [&b, &anonymous] {
        for key in [keys.all_models(), keys.rollout()] {
            let q = s.declare_queryable(&key).await.unwrap();
            impostors.push(tokio::spawn(async move {
                while let Ok(q) = q.recv_async().await {
                    let _ = q.reply(q.key_expr().clone(), "forged").await;
                }
            }));
        }
    }
    let heard = a.declare_subscriber(keys.rollout()).await.unwrap();
    // A second session of the learner's identity, as the learner is: the
    // router's client (between two peers a router does not relay).
    let real = hri_net::open(&ZenohEndpoints {
        mode: Some(ZenohMode::Client),
        ..as_identity(Some("learner"), port)
    })
    .await
    .unwrap();
    tokio::time::sleep(GRACE).await;
    for s in [&b, &anonymous] {
        s.put(keys.rollout(), "forged").await.unwrap();
    }
    // The learner's answer (no such version: an error reply) is the only one.
    let (ok, err) = answers(&a, &keys.model("v1").unwrap(), None, Duration::from_secs(5)).await;
    assert!(ok.is_empty(), "a model reply came from an impostor: {ok:?}");
    assert_eq!(err.len(), 1, "the learner's refusal only: {err:?}");
    let (ok, _) = answers(&a, &keys.rollout(), None, Duration::from_secs(5)).await;
    assert!(
        ok.iter().all(|r| r != b"forged"),
        "a rollout answer from an impostor"
    );
    real.put(keys.rollout(), "from-the-learner").await.unwrap();
    let first = tokio::time::timeout(LIMIT, heard.recv_async())
        .await
        .expect("the learner's announcement")
        .unwrap();
    assert_eq!(first.payload().to_bytes().as_ref(), b"from-the-learner");
    tokio::time::sleep(GRACE).await;
    assert!(heard.try_recv().unwrap().is_none(), "a forged announcement");
    for t in impostors {
        t.abort();
    }
    learner.stop().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_spoofed_canary_is_not_seen_by_the_gate() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let _router = router(port).await;
    let (learner, _ev) = Learner::start(&learner(&dir.path().join("fleet"), port))
        .await
        .unwrap();
    let keys = Keys::default();
    let healthy = |store: &str, robot: &str| RobotStatus {
        store: store.into(),
        robot: robot.into(),
        mode: "serve".into(),
        model_version: Some("v1".into()),
        decisions: 500,
        uptime_secs: 600.0,
        ..Default::default()
    };
    let b = session(Some("store-b"), port).await;
    let anonymous = session(None, port).await;
    let mut held = Vec::new();
    let mut tasks = Vec::new();
    // (session, key's store and robot, the status it claims)
    let claims = [
        (&b, ("store-a", "robot-1"), healthy("store-a", "robot-1")),
        (
            &anonymous,
            ("store-a", "robot-1"),
            healthy("store-a", "robot-1"),
        ),
        // Under its own key, store-b claims store-a's robot.
        (&b, ("store-b", "robot-2"), healthy("store-a", "robot-1")),
        // The honest one: store-b's own robot.
        (&b, ("store-b", "robot-1"), healthy("store-b", "robot-1")),
    ];
    for (s, (store, robot), st) in claims {
        held.push(
            s.liveliness()
                .declare_token(keys.alive(store, robot).unwrap())
                .await
                .unwrap(),
        );
        let key = keys.status(store, robot).unwrap();
        let q = s.declare_queryable(&key).await.unwrap();
        let body = serde_json::to_string(&st).unwrap();
        tasks.push(tokio::spawn(async move {
            while let Ok(q) = q.recv_async().await {
                let _ = q.reply(&key, body.clone()).await;
            }
        }));
    }
    let row = |st: &hri_fleet::admin::FleetStatus, s: &str, r: &str| {
        st.robots
            .iter()
            .find(|x| x.store == s && x.robot == r)
            .cloned()
    };
    let mut seen = None;
    for _ in 0..30 {
        let st = learner.status().await;
        if row(&st, "store-b", "robot-1").is_some_and(|r| r.alive && r.status.is_some()) {
            seen = Some(st);
            break;
        }
        tokio::time::sleep(Duration::from_millis(300)).await;
    }
    let st = seen.expect("the learner never saw store-b's honest robot");
    let spoofed = row(&st, "store-a", "robot-1");
    assert!(
        spoofed
            .as_ref()
            .is_none_or(|r| !r.alive && r.status.is_none()),
        "{spoofed:?}"
    );
    // What the gate reads, through the learner's identity.
    let probe = hri_net::open(&ZenohEndpoints {
        mode: Some(ZenohMode::Client),
        ..as_identity(Some("learner"), port)
    })
    .await
    .unwrap();
    tokio::time::sleep(GRACE).await;
    let canaries = ["store-a/robot-1".to_owned(), "store-b/robot-1".to_owned()];
    let health = hri_fleet::probe::canaries(&probe, &keys, &canaries, Duration::from_secs(3)).await;
    let a = &health["store-a/robot-1"];
    assert!(!a.alive && a.status.is_none(), "{a:?}");
    assert!(health["store-b/robot-1"].alive && health["store-b/robot-1"].status.is_some());
    for t in tasks {
        t.abort();
    }
    learner.stop().await.unwrap();
}

/// The attacker script's findings, one JSON object per attempt.
#[derive(serde::Deserialize, Debug)]
struct Attempt {
    who: String,
    what: String,
    ok: usize,
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_official_python_client_is_refused_too() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/python/acl_attack.py");
    let check = std::process::Command::new("python3")
        .args(["-c", "import zenoh; zenoh.Config"])
        .output();
    match &check {
        Ok(o) if o.status.success() => {}
        Ok(o) => {
            println!(
                "skipped: the Python client is not installed (python3 -m pip install eclipse-zenoh==1.10.2): {}",
                String::from_utf8_lossy(&o.stderr)
                    .lines()
                    .last()
                    .unwrap_or("")
            );
            return;
        }
        Err(e) => {
            println!("skipped: no python3 ({e})");
            return;
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let _router = router(port).await;
    let (learner, _ev) = Learner::start(&learner(&dir.path().join("fleet"), port))
        .await
        .unwrap();
    let keys = Keys::default();
    let a = session(Some("store-a"), port).await;
    let heard = a.declare_subscriber(keys.rollout()).await.unwrap();
    let b = std::fs::read_to_string(shipped("store-b.json5")).unwrap();
    let b: serde_json::Value = serde_json::from_str(b.split_once('\n').unwrap().1).unwrap();
    let creds = &b["transport"]["auth"]["usrpwd"];
    let args = [
        script.to_owned(),
        tls_endpoint(port),
        creds["user"].as_str().unwrap().to_owned(),
        creds["password"].as_str().unwrap().to_owned(),
        shipped("").to_string_lossy().into_owned(),
    ];
    let out = tokio::task::spawn_blocking(move || {
        std::process::Command::new("python3").args(args).output()
    })
    .await
    .unwrap()
    .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let attempts: Vec<Attempt> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(attempts.len(), 7, "{attempts:?}");
    for t in &attempts {
        let expected = usize::from(t.who == "store-b" && t.what == "own record");
        assert_eq!(t.ok, expected, "{t:?}");
    }
    tokio::time::sleep(GRACE).await;
    assert!(heard.try_recv().unwrap().is_none(), "a forged announcement");
    assert!(
        learner
            .store()
            .get("store-a/20261213/0099")
            .unwrap()
            .is_none()
    );
    learner.stop().await.unwrap();
}
