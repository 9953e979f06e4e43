//! A kill between two durable steps leaves a state the next start
//! handles: each test crafts on disk exactly what the kill would leave and
//! starts again (a real learner over loopback Zenoh where one is involved).
//! The index's `.broken` rename is covered in `fleet/src/sessions/tests.rs`,
//! the visit logs in `edge/tests/recover.rs` and, with real kills, in
//! `ops/tests/edge_kill.rs`.

use std::time::Duration;

use hri_edge::Outbox;
use hri_edge::Uplink;
use hri_fleet::Learner;
use hri_fleet::{RolloutState, Stage};
use hri_fleet::{SessionFilter, SessionStore};
use hri_shared::durable;
use hri_shared::keys::Keys;
use hri_shared::record::sample_session;
use hri_tests::*;

const LIMIT: Duration = Duration::from_secs(20);

/// The learner stored a record and acknowledged it; the edge died before
/// its removal (or before the folder fsync that makes the removal
/// durable), so the entry is still in the outbox at the next start. It is
/// sent again, answered `Duplicate`, and forgotten; the learner keeps one
/// copy.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_acknowledged_entry_whose_removal_was_lost_is_resent_and_forgotten() {
    let dir = tempfile::tempdir().unwrap();
    let keys = Keys::default();
    let fleet = dir.path().join("fleet");
    let edge = dir.path().join("edge");
    let recs: Vec<_> = (0..3)
        .map(|i| sample_session("store-a", &format!("store-a/2026/{i:04}"), 10.0, 3))
        .collect();
    {
        // The learner had them (stored and fsynced, as before its reply).
        let store = SessionStore::open(&fleet).unwrap();
        for r in &recs[..2] {
            store.put("robot-1", r).unwrap();
        }
        let ob = Outbox::open(&edge).unwrap();
        for r in &recs {
            ob.push_session(&keys, "robot-1", r).unwrap();
        }
    }
    let port = free_port();
    let (learner, _ev) = Learner::start(&learner_config(&fleet, port)).await.unwrap();
    let outbox = Outbox::open(&edge).unwrap();
    assert_eq!(
        outbox.depth(),
        3,
        "nothing forgotten before the learner answered"
    );
    let session = edge_session(port).await;
    let (uplink, _events) = Uplink::spawn(session, outbox.clone(), fast_uplink());
    assert!(
        wait_until(LIMIT, || outbox.depth() == 0).await,
        "{:?}",
        uplink.status()
    );
    let st = uplink.status();
    assert_eq!((st.stored, st.duplicates, st.rejected), (1, 2, 0));
    assert_eq!(
        learner
            .store()
            .list(&SessionFilter::default())
            .unwrap()
            .len(),
        3
    );
    uplink.stop().await;
    drop(outbox);
    // The removals were durable: a third start has nothing to send.
    assert_eq!(Outbox::open(&edge).unwrap().depth(), 0);
}

/// A rejection writes the reason, then moves the entry: killed between
/// the two, the entry is still queued with a reason beside its future
/// place. The next start sends it again; the second rejection overwrites
/// the reason and the entry is listed once.
#[test]
fn a_rejection_killed_between_reason_and_move_is_redone() {
    let dir = tempfile::tempdir().unwrap();
    let ob = Outbox::open(dir.path()).unwrap();
    let seq = ob.push("hri/s/r/record/x", b"payload".to_vec()).unwrap();
    let why = dir.path().join(format!("rejected/{seq:020}.reason.txt"));
    durable::write_atomic(&why, b"first reason\n").unwrap();
    drop(ob);
    let ob = Outbox::open(dir.path()).unwrap();
    assert_eq!(ob.depth(), 1, "still queued");
    assert!(
        ob.rejected().unwrap().is_empty(),
        "a reason alone is no rejection"
    );
    let p = ob.oldest().unwrap().unwrap();
    ob.reject(p.seq, "second reason").unwrap();
    let rej = ob.rejected().unwrap();
    assert_eq!(rej.len(), 1);
    assert_eq!(rej[0].reason, "second reason");
    assert_eq!(ob.depth(), 0);
}

/// The rollout state is written to `rollout.json.tmp`, fsynced, renamed,
/// and the folder fsynced, before the learner announces it. Killed before
/// the rename (the temporary half or wholly written), the next start reads
/// the previous state, which is what the fleet was last told; after it,
/// the new one. A leftover temporary is overwritten by the next save.
#[test]
fn a_rollout_state_save_killed_before_its_rename_leaves_the_previous_state() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rollout.json");
    let tmp = durable::tmp_path(&path);
    let mut old = RolloutState::default();
    old.start("v1", &[], 0.0);
    old.save(&path).unwrap();
    let mut new = old.clone();
    new.start("v2", &["store-a/robot-1".to_owned()], 5.0);

    // Half written.
    std::fs::write(&tmp, b"{\"seq\": 2, \"produc").unwrap();
    assert_eq!(RolloutState::load(&path).unwrap(), old);
    // Wholly written, not renamed.
    std::fs::write(&tmp, serde_json::to_vec(&new).unwrap()).unwrap();
    assert_eq!(RolloutState::load(&path).unwrap(), old);
    // The next save goes through the same temporary and leaves none.
    new.save(&path).unwrap();
    assert!(!tmp.exists());
    let back = RolloutState::load(&path).unwrap();
    assert_eq!(back, new);
    assert!(matches!(back.stage, Stage::Canary { .. }));
    // Never saved at all: a first start.
    std::fs::remove_file(&path).unwrap();
    std::fs::write(&tmp, b"{").unwrap();
    assert_eq!(RolloutState::load(&path).unwrap(), RolloutState::default());
}
