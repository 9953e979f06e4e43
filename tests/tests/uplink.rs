//! The record path from a shop to the learner over real Zenoh on loopback:
//! two sessions in one process, the learner listening, the edge connecting.

use std::time::Duration;

use hri_edge::UplinkEvent;
use hri_fleet::Learner;
use hri_fleet::SessionFilter;
use hri_shared::keys::Keys;
use hri_shared::record::{Session, sample_session};
use hri_shared::wire::IngestReply;
use hri_tests::*;

const LIMIT: Duration = Duration::from_secs(20);

fn records(n: usize) -> Vec<Session> {
    (0..n)
        .map(|i| sample_session("store-a", &format!("store-a/2026/{i:04}"), 100.0, 2 + i % 5))
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_record_is_stored_once_and_resending_gives_duplicate() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let (learner, _ev) = Learner::start(&learner_config(&dir.path().join("fleet"), port))
        .await
        .unwrap();
    let keys = Keys::default();
    let (outbox, uplink, _events) = start_edge(&dir.path().join("edge"), port, fast_uplink()).await;
    let recs = records(12);
    for r in &recs {
        outbox.push_session(&keys, "robot-1", r).unwrap();
    }
    assert!(
        wait_until(LIMIT, || outbox.depth() == 0).await,
        "{:?}",
        uplink.status()
    );
    let st = uplink.status();
    assert_eq!((st.stored, st.duplicates, st.rejected), (12, 0, 0));
    let listed = learner.store().list(&SessionFilter::default()).unwrap();
    assert_eq!(listed.len(), 12);
    assert!(
        listed
            .iter()
            .all(|e| e.robot == "robot-1" && e.store == "store-a")
    );
    let stored = learner.store().read(&listed[3]).unwrap();
    assert_eq!(
        recs.iter()
            .find(|r| r.header.session == stored.header.session),
        Some(&stored)
    );

    for r in &recs {
        outbox.push_session(&keys, "robot-1", r).unwrap();
    }
    assert!(
        wait_until(LIMIT, || uplink.status().duplicates == 12).await,
        "{:?}",
        uplink.status()
    );
    assert_eq!(outbox.depth(), 0);
    assert_eq!(learner.store().len().unwrap(), 12);
    assert_eq!(
        jsonl_files(&dir.path().join("fleet/sessions")).len(),
        12,
        "no second copy"
    );
    uplink.stop().await;
    learner.stop().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_offline_backlog_drains_when_the_learner_starts() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let keys = Keys::default();
    let (outbox, uplink, _events) = start_edge(&dir.path().join("edge"), port, fast_uplink()).await;
    for r in &records(15) {
        outbox.push_session(&keys, "robot-1", r).unwrap();
    }
    // No learner: attempts fail, nothing leaves the outbox.
    assert!(wait_until(LIMIT, || uplink.status().failures >= 3).await);
    let st = uplink.status();
    assert_eq!((st.depth, st.stored, st.reachable), (15, 0, false));
    assert!(st.last_error.is_some());
    for r in &records(20)[15..] {
        outbox.push_session(&keys, "robot-1", r).unwrap();
    }
    assert_eq!(outbox.depth(), 20, "the outbox grows offline");

    let (learner, _ev) = Learner::start(&learner_config(&dir.path().join("fleet"), port))
        .await
        .unwrap();
    assert!(
        wait_until(LIMIT, || outbox.depth() == 0).await,
        "{:?}",
        uplink.status()
    );
    let st = uplink.status();
    assert_eq!((st.stored, st.duplicates, st.rejected), (20, 0, 0));
    assert!(st.reachable);
    assert_eq!(learner.store().len().unwrap(), 20);
    assert_eq!(jsonl_files(&dir.path().join("fleet/sessions")).len(), 20);
    uplink.stop().await;
    learner.stop().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_records_are_rejected_with_a_reason_and_set_aside() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let (learner, _ev) = Learner::start(&learner_config(&dir.path().join("fleet"), port))
        .await
        .unwrap();
    let keys = Keys::default();
    let (outbox, uplink, mut events) =
        start_edge(&dir.path().join("edge"), port, fast_uplink()).await;

    let mut backwards = sample_session("store-a", "store-a/bad/1", 100.0, 4);
    backwards.actions[3].t = 50.0;
    outbox.push_session(&keys, "robot-1", &backwards).unwrap();
    let mut other_robot = sample_session("store-a", "store-a/bad/2", 100.0, 2);
    other_robot.header.robot = Some("robot-9".into());
    outbox.push_session(&keys, "robot-1", &other_robot).unwrap();
    let key = keys.record("store-a", "robot-1", "store-a/bad/3").unwrap();
    outbox.push(&key, b"\x00garbage bytes".to_vec()).unwrap();
    let good = sample_session("store-a", "store-a/good/1", 100.0, 3);
    outbox.push_session(&keys, "robot-1", &good).unwrap();

    assert!(
        wait_until(LIMIT, || outbox.depth() == 0).await,
        "{:?}",
        uplink.status()
    );
    let st = uplink.status();
    assert_eq!((st.stored, st.rejected), (1, 3));
    let ids: Vec<String> = learner
        .store()
        .list(&SessionFilter::default())
        .unwrap()
        .into_iter()
        .map(|e| e.session)
        .collect();
    assert_eq!(ids, ["store-a/good/1"], "rejected records are never stored");

    let rejected = outbox.rejected().unwrap();
    assert_eq!(rejected.len(), 3);
    assert!(
        rejected[0].reason.contains("time goes backwards"),
        "{:?}",
        rejected[0]
    );
    assert!(
        rejected[1].reason.contains("key/header mismatch"),
        "{:?}",
        rejected[1]
    );
    assert!(
        rejected[2].reason.contains("not an hri envelope"),
        "{:?}",
        rejected[2]
    );
    assert!(dir.path().join("edge/rejected").read_dir().unwrap().count() == 6);

    let mut verdicts = Vec::new();
    while let Ok(ev) = events.try_recv() {
        match ev {
            UplinkEvent::Acked { reply, .. } => verdicts.push(reply),
            UplinkEvent::Rejected { reason, .. } => verdicts.push(IngestReply::Rejected { reason }),
            UplinkEvent::Failed { .. } => {}
        }
    }
    assert_eq!(verdicts.len(), 4);
    assert_eq!(verdicts[3], IngestReply::Stored);
    uplink.stop().await;
    learner.stop().await.unwrap();
}
