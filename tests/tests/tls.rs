//! Mutual TLS as shipped (`configs/secure/`), over real Zenoh on
//! loopback (`tls/127.0.0.1:PORT`): a process without a certificate of
//! the fleet's CA gets no link at all, even with a shop's password; a
//! shop does not connect to a router the fleet's CA did not certify; and
//! an identity needs its own certificate *and* its own password, so a
//! shop's certificate with another shop's password can neither write
//! either shop's records nor call admin. The official Python client is
//! refused the same way.

use std::path::{Path, PathBuf};
use std::time::Duration;

use hri_fleet::admin::{self, AdminError};
use hri_fleet::{Learner, LearnerConfig};
use hri_shared::config::{ZenohEndpoints, ZenohMode};
use hri_shared::envelope;
use hri_shared::keys::Keys;
use hri_shared::record::sample_session;
use hri_shared::wire::IngestReply;
use hri_tests::*;
use serde_json::Value;

const LIMIT: Duration = Duration::from_secs(30);
/// How long a refused link is given to come up anyway.
const GRACE: Duration = Duration::from_secs(3);

fn shipped(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/secure")).join(name)
}

async fn router(config: PathBuf, port: u16) -> zenoh::Session {
    let e = ZenohEndpoints {
        config: Some(config),
        ..ZenohEndpoints::listening(&[tls_endpoint(port)])
    };
    hri_net::open_router_with(&e).await.expect("the router")
}

fn identity(file: PathBuf, port: u16) -> ZenohEndpoints {
    ZenohEndpoints {
        config: Some(file),
        ..ZenohEndpoints::connecting(&[tls_endpoint(port)])
    }
}

fn learner(dir: &Path, port: u16) -> LearnerConfig {
    let mut c = learner_config(dir, port);
    c.zenoh = identity(shipped("learner.json5"), port);
    c.mode = ZenohMode::Client;
    c
}

/// A shipped identity file as JSON, to be changed and written elsewhere.
fn shipped_json(name: &str) -> Value {
    let text = std::fs::read_to_string(shipped(&format!("{name}.json5"))).unwrap();
    serde_json::from_str(text.split_once('\n').unwrap().1).unwrap()
}

/// `cfg` with its TLS files: the shipped CA, and `cert` (its `.cert.pem`
/// and `.key.pem` paths without the suffix), or none at all.
fn with_tls(mut cfg: Value, cert: Option<&Path>) -> Value {
    let mut tls = serde_json::json!({
        "root_ca_certificate": shipped("ca.cert.pem"),
    });
    if let Some(c) = cert {
        tls["enable_mtls"] = true.into();
        tls["connect_certificate"] = format!("{}.cert.pem", c.display()).into();
        tls["connect_private_key"] = format!("{}.key.pem", c.display()).into();
    }
    cfg["transport"]["link"] = serde_json::json!({ "tls": tls });
    cfg
}

fn write(dir: &Path, name: &str, cfg: &Value) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, format!("// test identity\n{cfg:#}\n")).unwrap();
    p
}

async fn routers(s: &zenoh::Session) -> usize {
    s.info().routers_zid().await.count()
}

/// Waits until `s` has a router, up to `limit`.
async fn linked(s: &zenoh::Session, limit: Duration) -> bool {
    let t0 = std::time::Instant::now();
    while t0.elapsed() < limit {
        if routers(s).await > 0 {
            return true;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    false
}

/// The learner's answers to a record query (none when refused on the way).
async fn send_record(
    s: &zenoh::Session,
    store: &str,
    id: &str,
    wait: Duration,
) -> Vec<IngestReply> {
    let keys = Keys::default();
    let key = keys.record(store, "robot-1", id).unwrap();
    let rec = envelope::encode(&sample_session(store, id, 100.0, 4));
    let replies = s.get(&key).payload(rec).timeout(wait).await.unwrap();
    let mut out = Vec::new();
    while let Ok(r) = replies.recv_async().await {
        if let Ok(ok) = r.result() {
            out.push(envelope::decode::<IngestReply>(&ok.payload().to_bytes()).unwrap());
        }
    }
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn no_link_without_a_certificate_of_the_fleets_ca() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let _router = router(shipped("router.json5"), port).await;
    let (learner, _ev) = Learner::start(&learner(&dir.path().join("fleet"), port))
        .await
        .unwrap();
    // Another fleet's CA, which issued its own store-a.
    let other = dir.path().join("other");
    hri_net::write_fleet(&other, "hri", &["store-a"], &tls_endpoint(port)).unwrap();

    // The control: store-a as shipped gets its link and its record stored.
    let a = hri_net::open(&identity(shipped("store-a.json5"), port))
        .await
        .unwrap();
    assert!(
        linked(&a, LIMIT).await,
        "store-a never linked to the router"
    );
    let mut stored = false;
    for _ in 0..20 {
        let r = send_record(
            &a,
            "store-a",
            "store-a/20261218/0001",
            Duration::from_secs(2),
        )
        .await;
        if r == [IngestReply::Stored] {
            stored = true;
            break;
        }
    }
    assert!(stored, "store-a's own record was never stored");

    // With store-a's password: no certificate; another CA's certificate
    // for store-a; and no TLS settings at all (the router's certificate
    // is then unknown to the client).
    let a_json = shipped_json("store-a");
    let attackers = [
        ("no certificate", with_tls(a_json.clone(), None)),
        (
            "another CA's certificate",
            with_tls(a_json.clone(), Some(&other.join("store-a"))),
        ),
        ("no TLS settings", {
            let mut c = a_json.clone();
            c["transport"].as_object_mut().unwrap().remove("link");
            c
        }),
    ];
    for (i, (what, cfg)) in attackers.into_iter().enumerate() {
        let file = write(dir.path(), &format!("attacker-{i}.json5"), &cfg);
        let s = hri_net::open(&identity(file, port)).await.unwrap();
        assert!(!linked(&s, GRACE).await, "{what}: linked to the router");
        let id = format!("store-a/20261218/01{i:02}");
        let r = send_record(&s, "store-a", &id, Duration::from_secs(1)).await;
        assert!(r.is_empty(), "{what}: {r:?}");
        assert!(learner.store().get(&id).unwrap().is_none(), "{what}");
        let e = admin::call_as(
            "hri",
            &identity(dir.path().join(format!("attacker-{i}.json5")), port),
            "status",
            None,
            Duration::from_secs(1),
        )
        .await;
        assert!(matches!(e, Err(AdminError::NoAnswer(_))), "{what}: {e:?}");
        s.close().await.unwrap();
    }
    learner.stop().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_shop_does_not_link_to_a_router_of_another_ca() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    // A router certified by another fleet's CA, admitting its own users.
    let other = dir.path().join("other");
    let files = hri_net::write_fleet(&other, "hri", &["store-a"], &tls_endpoint(port)).unwrap();
    let _router = router(files.router, port).await;
    // Its own shop links: the router is up and speaks TLS.
    let own = hri_net::open(&identity(files.stores[0].1.clone(), port))
        .await
        .unwrap();
    assert!(
        linked(&own, LIMIT).await,
        "the other fleet's own shop never linked"
    );
    let shipped_a = hri_net::open(&identity(shipped("store-a.json5"), port))
        .await
        .unwrap();
    assert!(
        !linked(&shipped_a, GRACE).await,
        "store-a linked to a router its CA did not certify"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_identity_needs_its_own_certificate_and_its_own_password() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let _router = router(shipped("router.json5"), port).await;
    let (learner, _ev) = Learner::start(&learner(&dir.path().join("fleet"), port))
        .await
        .unwrap();
    // store-b's certificate (valid: the fleet's CA signed it) with
    // store-a's password (valid too): the link comes up, but no rule's
    // subject names that pair.
    let mixed = with_tls(shipped_json("store-a"), Some(&shipped("store-b")));
    let file = write(dir.path(), "mixed.json5", &mixed);
    let m = hri_net::open(&identity(file.clone(), port)).await.unwrap();
    assert!(linked(&m, LIMIT).await, "the mixed identity never linked");
    // The honest store-b, for the control.
    let b = hri_net::open(&identity(shipped("store-b.json5"), port))
        .await
        .unwrap();
    let mut answered = false;
    for _ in 0..20 {
        let r = send_record(
            &b,
            "store-b",
            "store-b/20261218/0001",
            Duration::from_secs(2),
        )
        .await;
        if r == [IngestReply::Stored] {
            answered = true;
            break;
        }
    }
    assert!(answered, "store-b's own record was never stored");
    for (store, id) in [
        ("store-a", "store-a/20261218/0002"),
        ("store-b", "store-b/20261218/0002"),
    ] {
        let r = send_record(&m, store, id, GRACE).await;
        assert!(r.is_empty(), "under {store}'s keys: {r:?}");
        assert!(learner.store().get(id).unwrap().is_none());
    }
    // An operator's certificate with the operator's password reaches admin;
    // with store-b's certificate it does not.
    let op_mixed = with_tls(shipped_json("operator"), Some(&shipped("store-b")));
    let op_file = write(dir.path(), "op-mixed.json5", &op_mixed);
    let e = admin::call_as("hri", &identity(op_file, port), "status", None, GRACE).await;
    assert!(matches!(e, Err(AdminError::NoAnswer(_))), "{e:?}");
    let mut reached = false;
    for _ in 0..10 {
        let op = identity(shipped("operator.json5"), port);
        if admin::call_as("hri", &op, "status", None, Duration::from_secs(2))
            .await
            .is_ok()
        {
            reached = true;
            break;
        }
    }
    assert!(reached, "the operator never reached admin");
    learner.stop().await.unwrap();
}

/// One attempt of the Python attacker.
#[derive(serde::Deserialize, Debug)]
struct Attempt {
    who: String,
    routers: usize,
    answers: usize,
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_official_python_client_without_the_right_certificate_is_refused() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/python/tls_attack.py");
    let check = std::process::Command::new("python3")
        .args(["-c", "import zenoh; zenoh.Config"])
        .output();
    match &check {
        Ok(o) if o.status.success() => {}
        _ => {
            println!(
                "skipped: the Python client is not installed (python3 -m pip install eclipse-zenoh==1.10.2)"
            );
            return;
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let _router = router(shipped("router.json5"), port).await;
    let (learner, _ev) = Learner::start(&learner(&dir.path().join("fleet"), port))
        .await
        .unwrap();
    let other = dir.path().join("other");
    hri_net::write_fleet(&other, "hri", &["store-b"], &tls_endpoint(port)).unwrap();
    let creds = &shipped_json("store-b")["transport"]["auth"]["usrpwd"];
    let path = |p: PathBuf| p.to_string_lossy().into_owned();
    let args = [
        script.to_owned(),
        tls_endpoint(port),
        creds["user"].as_str().unwrap().to_owned(),
        creds["password"].as_str().unwrap().to_owned(),
        path(shipped("ca.cert.pem")),
        path(shipped("store-b")),
        path(other.join("store-b")),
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
    assert_eq!(attempts.len(), 3, "{attempts:?}");
    for t in &attempts {
        let honest = t.who == "store-b";
        assert_eq!(t.routers > 0, honest, "{t:?}");
        assert_eq!(t.answers > 0, honest, "{t:?}");
    }
    learner.stop().await.unwrap();
}
