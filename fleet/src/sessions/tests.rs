use super::*;
use hri_shared::record::{Source, sample_session};

fn count_files(dir: &std::path::Path) -> usize {
    std::fs::read_dir(dir).map_or(0, |rd| {
        rd.flatten()
            .map(|e| {
                if e.path().is_dir() {
                    count_files(&e.path())
                } else {
                    1
                }
            })
            .sum()
    })
}

fn rec(n: usize) -> Session {
    sample_session("store-a", &format!("store-a/2026/{n:04}"), 100.0, 3 + n % 4)
}

#[test]
fn stores_lists_and_refuses_duplicates() {
    let dir = tempfile::tempdir().unwrap();
    let store = SessionStore::open(dir.path()).unwrap();
    assert!(store.is_empty().unwrap());
    let out = store.put("r1", &rec(1)).unwrap();
    let PutOutcome::Stored(e) = out else {
        panic!("expected Stored, got {out:?}")
    };
    assert_eq!(e.robot, "r1");
    assert_eq!(e.actions, 4);
    let path = store.sessions_dir().join(&e.path);
    assert!(path.ends_with("store-a/r1/store-a/2026/0001.jsonl"));
    let before = std::fs::read(&path).unwrap();
    assert_eq!(store.read(&e).unwrap(), rec(1));

    // The same record again: a duplicate. Other content, or the same
    // from another robot, under that id: a conflict, kept aside; the
    // stored file is not rewritten either way.
    assert_eq!(store.put("r1", &rec(1)).unwrap(), PutOutcome::Duplicate);
    let mut changed = rec(1);
    changed.header.demonstrator = Some("sk-9".into());
    for (robot, s) in [("r1", &changed), ("r1", &changed), ("r9", &rec(1))] {
        let PutOutcome::Conflict { kept, reason } = store.put(robot, s).unwrap() else {
            panic!("expected a conflict for {robot}");
        };
        assert!(reason.contains("already stored"), "{reason}");
        assert!(kept.starts_with(dir.path().join("conflicts")), "{kept:?}");
        assert_eq!(
            std::fs::read_to_string(&kept).unwrap(),
            hri_shared::record::write_session(s)
        );
    }
    assert_eq!(std::fs::read(&path).unwrap(), before);
    let kept = count_files(&dir.path().join("conflicts"));
    assert_eq!(kept, 2, "one file per distinct conflicting copy");
    assert_eq!(store.len().unwrap(), 1, "conflicts are never indexed");

    let batch: Vec<Incoming> = [2, 3, 2]
        .iter()
        .map(|&n| Incoming {
            robot: if n == 3 { "r2".into() } else { "r1".into() },
            session: rec(n),
        })
        .collect();
    let out = store.put_batch(&batch).unwrap();
    assert!(matches!(out[0], PutOutcome::Stored(_)));
    assert!(matches!(out[1], PutOutcome::Stored(_)));
    assert_eq!(out[2], PutOutcome::Duplicate, "a repeat within one batch");
    assert_eq!(store.len().unwrap(), 3);
    let r2 = store
        .list(&SessionFilter {
            robot: Some("r2".into()),
            ..Default::default()
        })
        .unwrap();
    assert_eq!(r2.len(), 1);
    assert_eq!(r2[0].session, "store-a/2026/0003");
    let none = store
        .list(&SessionFilter {
            source: Some(Source::HumanRobot),
            ..Default::default()
        })
        .unwrap();
    assert!(none.is_empty());
}

#[test]
fn index_is_rebuilt_from_the_files_after_deletion() {
    let dir = tempfile::tempdir().unwrap();
    let listed = {
        let store = SessionStore::open(dir.path()).unwrap();
        for n in 0..5 {
            store.put("r1", &rec(n)).unwrap();
        }
        store.list(&SessionFilter::default()).unwrap()
    };
    std::fs::remove_file(dir.path().join("sessions.redb")).unwrap();
    let store = SessionStore::open(dir.path()).unwrap();
    assert_eq!(store.recovery().indexed, 5);
    let rebuilt = store.list(&SessionFilter::default()).unwrap();
    assert_eq!(rebuilt.len(), 5);
    for (a, b) in listed.iter().zip(&rebuilt) {
        assert_eq!(a.session, b.session);
        assert_eq!(a.path, b.path);
        assert_eq!((a.robot.as_str(), a.actions), (b.robot.as_str(), b.actions));
    }
    assert_eq!(store.put("r1", &rec(3)).unwrap(), PutOutcome::Duplicate);
}

#[test]
fn index_behind_the_files_is_caught_up_and_temporaries_ignored() {
    let dir = tempfile::tempdir().unwrap();
    {
        let store = SessionStore::open(dir.path()).unwrap();
        store.put("r1", &rec(1)).unwrap();
    }
    // A crash after the file but before the index: the file is there, the
    // index does not know it.
    let root = dir.path().join("sessions");
    let rel = relative_path("store-a", "r1", "store-a/2026/0002").unwrap();
    record::write_session_file(&root.join(&rel), &rec(2)).unwrap();
    // A crash during a write: half a temporary file.
    let half = root.join("store-a/r1/store-a/2026/0003.jsonl.tmp");
    std::fs::write(&half, b"{\"record\": \"hri.sess").unwrap();
    // Something that is not a record at all.
    let junk = root.join("store-a/r1/store-a/2026/0004.jsonl");
    std::fs::write(&junk, b"not json\n").unwrap();

    let store = SessionStore::open(dir.path()).unwrap();
    let r = store.recovery();
    assert_eq!((r.indexed, r.temporaries, r.unreadable.len()), (1, 1, 1));
    assert!(!half.exists());
    let ids: Vec<String> = store
        .list(&SessionFilter::default())
        .unwrap()
        .into_iter()
        .map(|e| e.session)
        .collect();
    assert_eq!(ids, ["store-a/2026/0001", "store-a/2026/0002"]);
    assert!(store.get("store-a/2026/0003").unwrap().is_none());
}

#[test]
fn missing_files_are_forgotten_and_a_broken_index_is_replaced() {
    let dir = tempfile::tempdir().unwrap();
    {
        let store = SessionStore::open(dir.path()).unwrap();
        store.put("r1", &rec(1)).unwrap();
        store.put("r1", &rec(2)).unwrap();
    }
    let root = dir.path().join("sessions");
    std::fs::remove_file(root.join(relative_path("store-a", "r1", "store-a/2026/0001").unwrap()))
        .unwrap();
    {
        let store = SessionStore::open(dir.path()).unwrap();
        assert_eq!(store.recovery().forgotten, 1);
        assert_eq!(store.len().unwrap(), 1);
    }
    std::fs::write(dir.path().join("sessions.redb"), b"garbage, not redb").unwrap();
    let store = SessionStore::open(dir.path()).unwrap();
    assert_eq!(store.len().unwrap(), 1);
    assert!(dir.path().join("sessions.redb.broken").exists());
}

#[test]
fn ids_that_cannot_name_a_file_fail_before_any_write() {
    let dir = tempfile::tempdir().unwrap();
    let store = SessionStore::open(dir.path()).unwrap();
    let items = [
        Incoming {
            robot: "r1".into(),
            session: rec(1),
        },
        Incoming {
            robot: "r1".into(),
            session: sample_session("store-a", "store-a/..", 1.0, 1),
        },
    ];
    assert!(matches!(
        store.put_batch(&items),
        Err(StoreError::BadIds { .. })
    ));
    assert!(store.is_empty().unwrap());
    assert!(layout::scan(store.sessions_dir()).unwrap().0.is_empty());
}

/// Every state a kill can leave while a broken index is set aside (before
/// the rename, after it, after the new file is created, with an older
/// `.broken` still there) is one the next open repairs from the files.
#[test]
fn a_kill_at_any_step_of_replacing_a_broken_index_is_repaired_on_open() {
    let index = |d: &Path| d.join("sessions.redb");
    let broken = |d: &Path| d.join("sessions.redb.broken");
    type Craft = fn(&Path);
    let crafted: [(&str, Craft); 4] = [
        ("before the rename", |d| {
            std::fs::write(d.join("sessions.redb"), b"garbage").unwrap();
        }),
        ("after the rename", |d| {
            std::fs::rename(d.join("sessions.redb"), d.join("sessions.redb.broken")).unwrap();
        }),
        (
            "after creating the new file, before its first commit",
            |d| {
                std::fs::rename(d.join("sessions.redb"), d.join("sessions.redb.broken")).unwrap();
                std::fs::write(d.join("sessions.redb"), b"").unwrap();
            },
        ),
        ("a second breakage over an older .broken", |d| {
            std::fs::write(d.join("sessions.redb.broken"), b"older").unwrap();
            std::fs::write(d.join("sessions.redb"), b"garbage").unwrap();
        }),
    ];
    for (step, craft) in crafted {
        let dir = tempfile::tempdir().unwrap();
        {
            let store = SessionStore::open(dir.path()).unwrap();
            for n in 0..3 {
                store.put("r1", &rec(n)).unwrap();
            }
        }
        craft(dir.path());
        let store = SessionStore::open(dir.path()).unwrap_or_else(|e| panic!("{step}: {e}"));
        assert_eq!(store.len().unwrap(), 3, "{step}");
        assert_eq!(
            store.put("r1", &rec(1)).unwrap(),
            PutOutcome::Duplicate,
            "{step}"
        );
        assert!(index(dir.path()).exists(), "{step}");
        if step != "after creating the new file, before its first commit" {
            assert!(broken(dir.path()).exists(), "{step}");
        }
    }
}

#[test]
fn acknowledged_records_survive_a_power_cut_that_kept_only_the_journal() {
    let dir = tempfile::tempdir().unwrap();
    let (live, cut) = (dir.path().join("live"), dir.path().join("cut"));
    let store = SessionStore::open(&live).unwrap();
    let batch: Vec<Incoming> = (1..=5)
        .map(|n| Incoming {
            robot: "r1".into(),
            session: rec(n),
        })
        .collect();
    store.put_batch(&batch[..3]).unwrap();
    store.put_batch(&batch[3..]).unwrap();
    // The worst a power cut can leave: the session files and the index
    // never reached the disk; the fsynced journal did.
    std::fs::create_dir_all(&cut).unwrap();
    std::fs::copy(live.join(JOURNAL), cut.join(JOURNAL)).unwrap();
    drop(store);

    let back = SessionStore::open(&cut).unwrap();
    let r = back.recovery();
    assert_eq!((r.replayed.frames, r.replayed.files), (2, 5));
    assert_eq!(r.indexed, 5);
    for n in 1..=5 {
        let e = back.get(&rec(n).header.session).unwrap().expect("indexed");
        assert_eq!(back.read(&e).unwrap(), rec(n));
    }
    assert_eq!(
        std::fs::metadata(cut.join(JOURNAL)).unwrap().len(),
        0,
        "replayed, then emptied"
    );
}

#[test]
fn a_checkpoint_empties_the_journal_and_a_clean_close_leaves_none() {
    let dir = tempfile::tempdir().unwrap();
    let store = SessionStore::open(dir.path()).unwrap();
    store.put("r1", &rec(1)).unwrap();
    store.put("r1", &rec(2)).unwrap();
    let journal = dir.path().join(JOURNAL);
    assert!(std::fs::metadata(&journal).unwrap().len() > 0);
    assert_eq!(store.checkpoint().unwrap(), 2);
    assert_eq!(std::fs::metadata(&journal).unwrap().len(), 0);
    store.put("r1", &rec(3)).unwrap();
    drop(store);
    assert_eq!(std::fs::metadata(&journal).unwrap().len(), 0);
    let store = SessionStore::open(dir.path()).unwrap();
    assert_eq!(store.recovery().replayed, journal::Replayed::default());
    assert_eq!(store.len().unwrap(), 3);
}

#[test]
fn a_batch_journaled_while_a_checkpoint_flushes_is_kept_and_flushed_before_the_journal_empties() {
    let dir = tempfile::tempdir().unwrap();
    let store = SessionStore::open(dir.path()).unwrap();
    store.put("r1", &rec(1)).unwrap();
    let lock = || store.write.lock().unwrap();
    let pending = lock().take_pending().expect("a checkpoint starts");
    // The writers' lock is free while the checkpoint flushes: a batch
    // goes through, and no second checkpoint starts.
    let late = Incoming {
        robot: "r1".into(),
        session: rec(2),
    };
    assert!(matches!(
        store.put_batch(&[late]).unwrap()[..],
        [PutOutcome::Stored(_)]
    ));
    assert!(lock().take_pending().is_none());
    assert_eq!(store.checkpoint().unwrap(), 0, "one checkpoint at a time");
    assert_eq!(pending.flush().unwrap(), 1);
    let journal = dir.path().join(JOURNAL);
    assert!(std::fs::metadata(&journal).unwrap().len() > 0);
    // Ending it flushes the late file too, then empties the journal.
    assert_eq!(lock().finish(|| Ok(())).unwrap(), 1);
    assert_eq!(std::fs::metadata(&journal).unwrap().len(), 0);
    drop(store);
    let store = SessionStore::open(dir.path()).unwrap();
    assert_eq!(store.recovery().replayed, journal::Replayed::default());
    assert_eq!(store.len().unwrap(), 2);
}
