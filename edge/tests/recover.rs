//! Visit logs cut short by a crash: whatever byte the file ends at, the
//! rebuild is a valid MCAP holding exactly the messages of the complete
//! chunks before the cut, and the agent's restart finishes, rebuilds or
//! reports every unfinished log it finds.

use std::path::{Path, PathBuf};

use hri_edge::log::{self, VisitLog, part_path};
use hri_edge::{LogOutcome, recover_dir};
use hri_shared::config::StoreLayout;
use hri_shared::sensor::ChunkPolicy;
use hri_shared::sensor::{Role, SensorMessage, TrackFrame, TrackedPerson};

fn store() -> StoreLayout {
    StoreLayout::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/stores/store-a.toml"
    )))
    .unwrap()
}

fn frame(t: f64) -> SensorMessage {
    SensorMessage::Tracks(TrackFrame {
        t,
        people: vec![TrackedPerson {
            id: "7".into(),
            role: Role::Customer,
            x: 2.0 + 0.01 * t,
            y: 1.0,
            theta: 0.0,
        }],
    })
}

/// One-second chunks, frames at 20 Hz from t = 100 s for `seconds`, all
/// taken by the log's writer.
fn open_log(path: &Path, seconds: f64) -> VisitLog {
    let policy = ChunkPolicy::new(1.0, 1 << 20).unwrap();
    let mut v = VisitLog::create_with(path, &store(), "robot-1", 100.0, policy).unwrap();
    let frames = (seconds * 20.0) as usize;
    for i in 0..frames {
        v.sensor(frame(100.0 + 0.05 * i as f64), None).unwrap();
    }
    // The writer thread has taken every frame: what a kill leaves from
    // here on is the file as it stands.
    v.written().unwrap();
    v
}

fn entries(bytes: &[u8]) -> Vec<(String, u64, Vec<u8>)> {
    let c = log::parse_log(bytes).unwrap();
    assert!(c.damage.is_none(), "{:?}", c.damage);
    c.entries
        .into_iter()
        .map(|e| (e.topic, e.log_time, e.data))
        .collect()
}

#[test]
fn a_log_cut_at_any_byte_rebuilds_to_the_messages_of_its_complete_chunks() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("v.mcap");
    let closed = open_log(&path, 12.0).close().unwrap();
    assert_eq!(closed, path);
    assert!(!part_path(&path).exists(), "renamed when closed");
    let full = std::fs::read(&path).unwrap();
    assert!(log::is_complete(&full));
    let all = entries(&full);
    assert!(all.len() > 240, "{} messages", all.len());

    let mut last_kept = 0;
    let step = full.len() / 150;
    for cut in (0..full.len()).step_by(step).chain([full.len()]) {
        let (out, rec) = log::rebuild(&full[..cut], &Default::default()).unwrap();
        assert!(log::is_complete(&out), "cut at {cut}");
        let kept = entries(&out);
        assert_eq!(kept.len() as u64, rec.messages);
        assert_eq!(kept[..], all[..kept.len()], "cut at {cut}: not a prefix");
        assert!(
            kept.len() >= last_kept,
            "cut at {cut}: kept less than before"
        );
        assert!(rec.bytes_kept <= cut as u64);
        last_kept = kept.len();
        if cut == full.len() {
            assert!(rec.complete && rec.damage.is_none(), "{rec:?}");
            assert_eq!(kept.len(), all.len());
        } else if cut > 8 {
            // Bytes left behind are always explained; a cut in the middle
            // of a record is damage, one that falls between two records
            // is a clean early end. Complete means the data was all there.
            assert!(
                rec.bytes_kept == cut as u64 || rec.damage.is_some(),
                "cut at {cut}: {rec:?}"
            );
            assert!(!(rec.complete && rec.damage.is_some()), "cut at {cut}");
            assert!(!rec.complete || kept.len() == all.len(), "cut at {cut}");
        }
    }
    assert!(matches!(
        log::rebuild(b"not an mcap file", &Default::default()),
        Err(log::RecoverError::NotMcap)
    ));
}

#[test]
fn an_open_log_is_on_disk_up_to_its_open_chunk() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("open.mcap");
    let v = open_log(&path, 10.0);
    // What a killed process leaves: the .part as the OS has it.
    let bytes = std::fs::read(part_path(&path)).unwrap();
    assert!(!log::is_complete(&bytes));
    let (out, rec) = log::rebuild(&bytes, &Default::default()).unwrap();
    let kept = entries(&out);
    let last = kept.iter().map(|e| e.1).max().unwrap();
    let written_last = 100.0 + 0.05 * 199.0;
    // A chunk is at most 1 s of log time; only the open one is missing.
    assert!(
        last as f64 / 1e9 >= written_last - 1.0 - 0.05,
        "kept up to {} s of {written_last} s ({})",
        last as f64 / 1e9,
        rec.describe()
    );
    std::mem::forget(v);
}

fn part_of(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!("{name}.mcap.part"))
}

#[test]
fn the_restart_renames_finished_logs_and_rebuilds_cut_ones() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Closed, but the crash came before the rename.
    let done = open_log(&d.join("done.mcap"), 3.0).close().unwrap();
    std::fs::rename(&done, part_of(d, "done")).unwrap();
    // Killed mid-visit: nothing after the last flushed chunk reached the
    // file, and no destructor ran.
    std::mem::forget(open_log(&d.join("cut.mcap"), 6.0));
    // Killed before anything was flushed.
    std::fs::write(part_of(d, "empty"), b"").unwrap();
    // A rebuilt file whose write never returned, and a file that is no MCAP.
    std::fs::write(d.join("cut.mcap.tmp"), b"half").unwrap();
    std::fs::write(part_of(d, "junk"), b"garbage").unwrap();

    let found = recover_dir(d).unwrap();
    let by_name = |n: &str| {
        found
            .iter()
            .find(|r| r.part == part_of(d, n))
            .unwrap_or_else(|| panic!("{n} not found: {found:?}"))
    };
    assert_eq!(found.len(), 4);
    assert_eq!(by_name("done").outcome, LogOutcome::Renamed);
    let LogOutcome::Dropped(cut) = &by_name("cut").outcome else {
        panic!("{:?}", by_name("cut"));
    };
    assert!(cut.messages > 80 && cut.damage.is_some(), "{cut:?}");
    let LogOutcome::Dropped(empty) = &by_name("empty").outcome else {
        panic!("{:?}", by_name("empty"));
    };
    assert_eq!((empty.messages, empty.bytes_in), (0, 0));
    assert!(matches!(by_name("junk").outcome, LogOutcome::Failed(_)));
    assert!(part_of(d, "junk").exists(), "left for a person");
    assert!(!d.join("cut.mcap.tmp").exists());

    for name in ["done", "cut", "empty"] {
        assert!(!part_of(d, name).exists(), "{name}");
        let bytes = std::fs::read(d.join(format!("{name}.mcap"))).unwrap();
        assert!(log::is_complete(&bytes), "{name}");
        let note = log::recovery_note(&bytes);
        if name == "done" {
            assert!(note.is_none());
        } else {
            let note = note.unwrap();
            assert_eq!(note["visit"], "dropped", "{name}");
            assert!(note["rule"].contains("no record"));
        }
    }
    // A second start finds nothing new to do.
    let again = recover_dir(d).unwrap();
    assert_eq!(again.len(), 1, "only the junk remains: {again:?}");
}
