//! Attacks on ingest and admin over real Zenoh on loopback, from a raw
//! Zenoh session that plays the attacker: a forged record sent first under
//! a visit's id does not make the edge delete the real one (a conflict,
//! kept on both sides); a 50 MB record is refused with its size; admin
//! refuses a rollout that skips the canaries or names bad canaries.

use std::time::Duration;

use hri_fleet::Learner;
use hri_shared::envelope;
use hri_shared::keys::Keys;
use hri_shared::record::sample_session;
use hri_shared::wire::IngestReply;
use hri_tests::*;

const LIMIT: Duration = Duration::from_secs(30);

/// One record query as an attacker's raw client sends it.
async fn send(session: &zenoh::Session, key: &str, payload: Vec<u8>) -> IngestReply {
    let replies = session
        .get(key)
        .payload(payload)
        .timeout(LIMIT)
        .await
        .unwrap();
    let r = replies.recv_async().await.expect("a reply");
    let bytes = r.result().expect("not an error reply").payload().to_bytes();
    envelope::decode(&bytes).unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_forgery_sent_first_is_a_kept_conflict_and_a_huge_record_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let lc = learner_config(&dir.path().join("fleet"), port);
    let (learner, _ev) = Learner::start(&lc).await.unwrap();
    let keys = Keys::default();
    let attacker = edge_session(port).await;

    // The attacker guesses a visit's id and sends its record first.
    let id = "store-a/20261213/0007";
    let real = sample_session("store-a", id, 100.0, 6);
    let mut forged = real.clone();
    forged.actions.truncate(3);
    let key = keys.record("store-a", "robot-1", id).unwrap();
    assert_eq!(
        send(&attacker, &key, envelope::encode(&forged)).await,
        IngestReply::Stored
    );
    // The same bytes again are a harmless duplicate.
    assert_eq!(
        send(&attacker, &key, envelope::encode(&forged)).await,
        IngestReply::Duplicate
    );

    // The real edge sends its record: a conflict, and it keeps its copy.
    let (outbox, uplink, _e) = start_edge(&dir.path().join("edge"), port, fast_uplink()).await;
    outbox.push_session(&keys, "robot-1", &real).unwrap();
    assert!(wait_until(LIMIT, || outbox.depth() == 0).await);
    let kept = outbox.rejected().unwrap();
    assert_eq!(kept.len(), 1, "the edge's copy is set aside, not deleted");
    assert!(
        kept[0].reason.contains("already stored"),
        "{}",
        kept[0].reason
    );
    let conflicts = jsonl_files(&dir.path().join("fleet/conflicts"));
    assert_eq!(conflicts.len(), 1);
    let copy = hri_shared::record::read_session(&conflicts[0]).unwrap();
    assert_eq!(
        copy, real,
        "the learner keeps the second record for the operator"
    );
    let stored = learner.store().get(id).unwrap().unwrap();
    assert_eq!(
        stored.actions,
        forged.actions.len() as u64,
        "the first is not replaced"
    );

    // A 50 MB record: refused unread, with its size and the limit's name.
    let mut huge = sample_session("store-a", "store-a/big/1", 100.0, 3);
    huge.header.demonstrator = Some("x".repeat(50 << 20));
    let key = keys.record("store-a", "robot-1", "store-a/big/1").unwrap();
    let payload = envelope::encode(&huge);
    let n = payload.len();
    let IngestReply::Rejected { reason } = send(&attacker, &key, payload).await else {
        panic!("a 50 MB record was not rejected");
    };
    assert!(
        reason.contains(&format!("{n} bytes")) && reason.contains("limits.record_bytes"),
        "{reason}"
    );
    assert!(learner.store().get("store-a/big/1").unwrap().is_none());

    // Admin: a rollout that skips the canaries, or names bad ones, is
    // refused; with force it is accepted.
    registry_of(&lc).put("v1", &tiny_bundle()).unwrap();
    for (body, why) in [
        (serde_json::json!({"version": "v1", "canary": []}), "force"),
        (
            serde_json::json!({"version": "v1", "canary": ["../../etc"]}),
            "canary[0]",
        ),
        (
            serde_json::json!({"version": "v1", "canary": ["store-a"]}),
            "store/robot",
        ),
    ] {
        let e = hri_fleet::admin::request(&attacker, &keys, "rollout", Some(body), LIMIT)
            .await
            .unwrap_err()
            .to_string();
        assert!(e.contains(why), "{e}");
    }
    assert_eq!(learner.rollout().default, None, "nothing was rolled out");
    let body = serde_json::json!({"version": "v1", "canary": [], "force": true});
    hri_fleet::admin::request(&attacker, &keys, "rollout", Some(body), LIMIT)
        .await
        .unwrap();
    assert_eq!(learner.rollout().default.as_deref(), Some("v1"));

    uplink.stop().await;
    attacker.close().await.unwrap();
    learner.stop().await.unwrap();
}

/// A bundle small enough to fit in a second.
fn tiny_bundle() -> Vec<u8> {
    use hri_policies::predict::{FitConfig, PredictorKind, fit};
    use hri_policies::text::Dim;
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/stores/store-a.toml"
    );
    let store = hri_shared::config::StoreLayout::load(path.as_ref()).unwrap();
    let sessions = hri_sim::human_sessions(&store, &hri_sim::SimParams::default(), 10, 5);
    let mut c = FitConfig::new(PredictorKind::Nb1);
    c.customer_text.dim = Dim::Fixed(8);
    c.clerk_text.dim = Dim::Fixed(8);
    c.keywords.lsa.dim = Dim::Fixed(4);
    c.version = "v1".into();
    fit(&sessions, &c, &mut |_| {}).unwrap().1
}
