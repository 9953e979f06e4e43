//! Attacks on the model path over real Zenoh on loopback: an impostor
//! peer that the edge also reaches answers every model fetch with forged
//! bundles (unsigned, re-hashed under the learner's signature, signed by
//! its own key, a genuine older bundle under the new name) and publishes
//! forged and replayed rollout announcements (unsigned, a huge seq, its
//! own key, an old signed one). The edge installs only what the learner
//! signed and asked for, keeps serving its model otherwise, and is never
//! locked out; a replay after a restart is still refused.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use hri_edge::{Installed, ModelReceiver, ReceiverConfig};
use hri_fleet::Learner;
use hri_shared::bundle;
use hri_shared::envelope;
use hri_shared::keys::Keys;
use hri_shared::signing::Signer;
use hri_shared::wire::{Rollout, SignedRollout};
use hri_tests::*;
use tokio::sync::mpsc;

const LIMIT: Duration = Duration::from_secs(60);

/// Every forgery of `genuine` (a learner-signed bundle) that keeps its
/// version name.
fn forgeries(genuine: &[u8], attacker: &Signer) -> Vec<Vec<u8>> {
    let (m, body) = bundle::decode(genuine).unwrap();
    let mut evil = body.to_vec();
    let mid = evil.len() / 2;
    evil[mid] ^= 0x5a;
    let unsigned = bundle::encode(&m, &evil);
    // The edited body, its hash recomputed, under the learner's signature.
    let mut rehashed = unsigned.clone();
    rehashed[8..10].copy_from_slice(&bundle::FORMAT_SIGNED.to_le_bytes());
    rehashed.extend_from_slice(&genuine[genuine.len() - 96..]);
    let theirs = bundle::sign(&unsigned, attacker).unwrap();
    vec![unsigned, rehashed, theirs]
}

/// Bundles an impostor answers with, by the version asked for.
type Answers = Arc<Mutex<Vec<(String, Vec<u8>)>>>;

struct Impostor {
    session: zenoh::Session,
    /// What it answers for `hri/fleet/model/<v>`: by version.
    models: Answers,
    /// What it answers for `hri/fleet/rollout`.
    announcements: Arc<Mutex<Vec<Vec<u8>>>>,
}

/// Listens on `port` (the edge reaches it) and connects to the learner,
/// so it hears the learner's own announcements.
async fn impostor(port: u16, learner: u16) -> Impostor {
    let cfg = hri_net::peer_config(&[endpoint(learner)], &[endpoint(port)]).unwrap();
    let session = zenoh::open(cfg).await.unwrap();
    let models: Answers = Arc::default();
    let announcements: Arc<Mutex<Vec<Vec<u8>>>> = Arc::default();
    let m = Arc::clone(&models);
    let q = session
        .declare_queryable("hri/fleet/model/*")
        .await
        .unwrap();
    tokio::spawn(async move {
        while let Ok(q) = q.recv_async().await {
            let key = q.key_expr().as_str().to_owned();
            let want = key.rsplit('/').next().unwrap_or_default().to_owned();
            let answers: Vec<Vec<u8>> = m
                .lock()
                .unwrap()
                .iter()
                .filter(|(v, _)| *v == want)
                .map(|(_, b)| b.clone())
                .collect();
            for b in answers {
                let _ = q.reply(&key, b).await;
            }
        }
    });
    let a = Arc::clone(&announcements);
    let q = session
        .declare_queryable("hri/fleet/rollout")
        .await
        .unwrap();
    tokio::spawn(async move {
        while let Ok(q) = q.recv_async().await {
            let answers = a.lock().unwrap().clone();
            for b in answers {
                let _ = q.reply("hri/fleet/rollout", b).await;
            }
        }
    });
    Impostor {
        session,
        models,
        announcements,
    }
}

struct Edge {
    receiver: ModelReceiver,
    session: zenoh::Session,
    runs: Arc<Mutex<Option<String>>>,
}

/// A model receiver connected to the learner and to the impostor.
async fn edge(
    ports: &[u16],
    dir: &std::path::Path,
    trust: hri_shared::signing::Trust,
    current: Option<String>,
) -> Edge {
    let eps: Vec<String> = ports.iter().map(|p| endpoint(*p)).collect();
    let cfg = hri_net::peer_config(&eps, &[]).unwrap();
    let session = zenoh::open(cfg).await.unwrap();
    let mut rc = ReceiverConfig::new("store-a", "robot-1", dir, trust);
    rc.poll = Duration::from_millis(300);
    rc.fetch_timeout = Duration::from_secs(3);
    let (tx, mut rx) = mpsc::channel::<Installed>(4);
    let runs = Arc::new(Mutex::new(current.clone()));
    let r = Arc::clone(&runs);
    tokio::spawn(async move {
        while let Some(i) = rx.recv().await {
            *r.lock().unwrap() = Some(i.manifest.version);
        }
    });
    let receiver = ModelReceiver::spawn(session.clone(), Keys::default(), rc, current, tx);
    Edge {
        receiver,
        session,
        runs,
    }
}

impl Edge {
    fn runs(&self) -> Option<String> {
        self.runs.lock().unwrap().clone()
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn forged_rehashed_unsigned_and_downgraded_models_and_announcements_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (port, evil_port) = (free_port(), free_port());
    let lc = learner_config(&dir.path().join("fleet"), port);
    let reg = registry_of(&lc);
    reg.put("v1", &tiny_bundle("v1", 1)).unwrap();
    reg.put("v2", &tiny_bundle("v2", 2)).unwrap();
    let (v1, v2) = (reg.get("v1").unwrap(), reg.get("v2").unwrap());
    let (learner, _ev) = Learner::start(&lc).await.unwrap();
    let attacker = Signer::generate().unwrap();
    let evil = impostor(evil_port, port).await;
    {
        let mut m = evil.models.lock().unwrap();
        for (v, genuine) in [("v1", &v1), ("v2", &v2)] {
            for f in forgeries(genuine, &attacker) {
                m.push((v.to_owned(), f));
            }
        }
        // A genuine, signed older bundle offered under the newer name.
        m.push(("v2".into(), v1.clone()));
    }
    // The impostor keeps every genuine announcement it sees, to replay.
    let seen: Arc<Mutex<Vec<SignedRollout>>> = Arc::default();
    let sub = evil
        .session
        .declare_subscriber("hri/fleet/rollout")
        .await
        .unwrap();
    let s = Arc::clone(&seen);
    tokio::spawn(async move {
        while let Ok(x) = sub.recv_async().await {
            if let Ok(a) = envelope::decode::<SignedRollout>(&x.payload().to_bytes()) {
                s.lock().unwrap().push(a);
            }
        }
    });
    let trust = trust_of(&lc);
    let models = dir.path().join("edge");
    let e = edge(&[port, evil_port], &models, trust.clone(), None).await;

    // v1, then v2: only the learner's signed bundles are installed,
    // however the impostor answers.
    for v in ["v1", "v2"] {
        learner.start_rollout(v, Some(Vec::new())).await.unwrap();
        assert!(
            wait_until(LIMIT, || e.runs().as_deref() == Some(v)).await,
            "{v}"
        );
        let genuine = reg.get(v).unwrap();
        assert_eq!(std::fs::read(models.join("current.hri")).unwrap(), genuine);
    }
    assert_eq!(e.receiver.status().installs, 2);
    assert!(wait_until(LIMIT, || seen.lock().unwrap().len() >= 2).await);

    // Forged announcements: back to v1 unsigned, with a huge seq, signed
    // by the impostor's key, and the learner's v1 announcement replayed.
    let back = |seq| Rollout {
        seq,
        version: Some("v1".into()),
        default: Some("v1".into()),
        rollback: true,
        ..Rollout::default()
    };
    let mut huge = seen.lock().unwrap().last().unwrap().clone();
    huge.rollout = back(u64::MAX);
    let replay = seen
        .lock()
        .unwrap()
        .iter()
        .find(|a| a.rollout.default.as_deref() == Some("v1"))
        .cloned()
        .unwrap();
    let forged = [
        envelope::encode(&SignedRollout {
            rollout: back(u64::MAX),
            signer: Vec::new(),
            signature: Vec::new(),
        }),
        envelope::encode(&huge),
        envelope::encode(&SignedRollout::sign("hri", back(u64::MAX), &attacker)),
        envelope::encode(&replay),
    ];
    *evil.announcements.lock().unwrap() = forged.to_vec();
    let ignored0 = e.receiver.status().ignored;
    for f in &forged {
        evil.session
            .put("hri/fleet/rollout", f.clone())
            .await
            .unwrap();
    }
    // Published once and answered to every poll: well over 8 refusals.
    assert!(wait_until(LIMIT, || e.receiver.status().ignored >= ignored0 + 8).await);
    assert_eq!(e.runs().as_deref(), Some("v2"), "kept serving v2");
    assert_eq!(e.receiver.status().installs, 2);

    // The huge seq locked nobody out: the learner's signed rollback is
    // followed (from the kept previous bundle).
    learner.rollback().await.unwrap();
    assert!(wait_until(LIMIT, || e.runs().as_deref() == Some("v1")).await);
    assert_eq!(e.receiver.status().installs, 3);

    // The learner goes away; the edge restarts. The impostor replays the
    // learner's own signed v2 announcement and serves the genuine signed
    // v2 bundle: the seq kept on disk refuses the replay.
    let v2_ann = seen
        .lock()
        .unwrap()
        .iter()
        .find(|a| a.rollout.default.as_deref() == Some("v2"))
        .cloned()
        .unwrap();
    evil.models.lock().unwrap().push(("v2".into(), v2.clone()));
    *evil.announcements.lock().unwrap() = vec![envelope::encode(&v2_ann)];
    learner.stop().await.unwrap();
    e.receiver.stop().await;
    e.session.close().await.unwrap();
    let e = edge(&[evil_port], &models, trust, Some("v1".into())).await;
    assert!(wait_until(LIMIT, || e.receiver.status().ignored >= 3).await);
    assert_eq!(e.runs().as_deref(), Some("v1"));
    assert_eq!(e.receiver.status().installs, 0);

    e.receiver.stop().await;
    e.session.close().await.unwrap();
    evil.session.close().await.unwrap();
}

/// An edge without a pinned key follows nothing from the fleet.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_edge_without_a_pinned_key_installs_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let lc = learner_config(&dir.path().join("fleet"), port);
    registry_of(&lc).put("v1", &tiny_bundle("v1", 1)).unwrap();
    let (learner, _ev) = Learner::start(&lc).await.unwrap();
    learner.start_rollout("v1", Some(Vec::new())).await.unwrap();
    let e = edge(&[port], &dir.path().join("edge"), Default::default(), None).await;
    assert!(wait_until(LIMIT, || e.receiver.status().ignored >= 2).await);
    let st = e.receiver.status();
    assert_eq!((st.installs, e.runs()), (0, None));
    assert!(
        st.last_error.unwrap().contains("no learner key"),
        "pinned nothing"
    );
    e.receiver.stop().await;
    e.session.close().await.unwrap();
    learner.stop().await.unwrap();
}
