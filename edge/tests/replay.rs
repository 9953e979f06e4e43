//! Sensor logs through real files: write, replay, malformed input, damage,
//! pacing, and the in-process source.

use std::path::{Path, PathBuf};

use hri_edge::log;
use hri_edge::{MemorySource, Pacing, ReplaySource, Source, SourceEnd, SourceOptions};
use hri_shared::sensor::SensorLogWriter;
use hri_shared::sensor::{
    Role, SensorMessage, SessionEvent, SessionEventKind, SkipReason, SpeechEvent, Topic,
    TrackFrame, TrackedPerson, TruthEvent, seconds_to_ns,
};

fn person(id: &str, role: Role, x: f64, y: f64) -> TrackedPerson {
    TrackedPerson {
        id: id.to_owned(),
        role,
        x,
        y,
        theta: 0.25,
    }
}

fn frame(t: f64, people: Vec<TrackedPerson>) -> SensorMessage {
    SensorMessage::Tracks(TrackFrame { t, people })
}

/// A short visit: begin, frames at 20 Hz, one utterance with its truth, end.
fn visit() -> Vec<SensorMessage> {
    let mut v = vec![SensorMessage::Session(SessionEvent {
        t: 10.0,
        event: SessionEventKind::Begin,
        session: "store-a/20261213/0001".into(),
        store: "store-a".into(),
    })];
    for i in 0..10 {
        let t = 10.0 + 0.05 * i as f64;
        v.push(frame(
            t,
            vec![
                person("1", Role::Customer, 1.0 + 0.01 * i as f64, 2.0),
                person("2", Role::Shopkeeper, 4.0, -1.0 / 3.0),
            ],
        ));
        if i == 5 {
            v.push(SensorMessage::Speech(SpeechEvent {
                t_start: 9.5,
                t_end: t,
                speaker: "1".into(),
                role: Role::Customer,
                text: "how much is the nikon".into(),
            }));
            v.push(SensorMessage::Truth(TruthEvent {
                t,
                speaker: "1".into(),
                intent: "ask_price".into(),
                topic: Some("price".into()),
                product: Some("nikon".into()),
                clean_text: "how much is the nikon".into(),
            }));
        }
    }
    v.push(SensorMessage::Session(SessionEvent {
        t: 10.5,
        event: SessionEventKind::End,
        session: "store-a/20261213/0001".into(),
        store: "store-a".into(),
    }));
    v
}

fn write_log(dir: &Path, name: &str, msgs: &[SensorMessage]) -> PathBuf {
    let path = dir.join(name);
    let mut w = SensorLogWriter::create(&path).unwrap();
    for m in msgs {
        w.write(m).unwrap();
    }
    w.close().unwrap();
    path
}

async fn replay_all(
    path: &Path,
    pacing: Pacing,
    opts: SourceOptions,
) -> (
    Vec<SensorMessage>,
    SourceEnd,
    hri_shared::sensor::SensorStats,
) {
    let src = Source::Replay(ReplaySource::open(path, pacing, opts).unwrap());
    let (mut rx, counters, task) = src.spawn(4);
    let mut got = Vec::new();
    while let Some(m) = rx.recv().await {
        got.push(m);
    }
    let (end, stats) = task.await.unwrap().unwrap();
    assert_eq!(counters.snapshot(), stats);
    (got, end, stats)
}

#[tokio::test]
async fn messages_survive_a_round_trip_through_an_mcap_file() {
    let dir = tempfile::tempdir().unwrap();
    let msgs = visit();
    let path = write_log(dir.path(), "visit.mcap", &msgs);
    let all = SourceOptions {
        include_truth: true,
        ..SourceOptions::default()
    };
    let (got, end, stats) = replay_all(&path, Pacing::Fast, all).await;
    assert_eq!(end, SourceEnd::Exhausted);
    assert_eq!(got, msgs);
    assert_eq!(stats.total_skipped(), 0);
    assert_eq!(stats.accepted(Topic::Tracks), 10);

    // The agent's view: the same minus truth, which is counted as ignored.
    let (got, _, stats) = replay_all(&path, Pacing::Fast, SourceOptions::default()).await;
    let no_truth: Vec<_> = msgs
        .iter()
        .filter(|m| m.topic() != Topic::Truth)
        .cloned()
        .collect();
    assert_eq!(got, no_truth);
    assert_eq!(stats.ignored(Topic::Truth), 1);
}

#[tokio::test]
async fn a_log_written_out_of_order_replays_in_log_time_order() {
    let dir = tempfile::tempdir().unwrap();
    let msgs = visit();
    let mut shuffled = msgs.clone();
    shuffled.reverse();
    let path = write_log(dir.path(), "reversed.mcap", &shuffled);
    let contents = log::read_log(&path).unwrap();
    assert!(contents.damage.is_none());
    let times: Vec<u64> = contents.entries.iter().map(|e| e.log_time).collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]));
    let mut got = Vec::new();
    let opts = SourceOptions {
        include_truth: true,
        ..SourceOptions::default()
    };
    let stats = ReplaySource::new(contents, Pacing::Fast, opts).for_each(|m| got.push(m));
    // Speech and truth share a log time; reversed writing reverses them.
    assert_eq!(got.len(), msgs.len());
    assert_eq!(stats.total_skipped(), 0);
    let got_times: Vec<f64> = got.iter().map(SensorMessage::time).collect();
    let want_times: Vec<f64> = msgs.iter().map(SensorMessage::time).collect();
    assert_eq!(got_times, want_times);
}

#[tokio::test]
async fn malformed_messages_are_skipped_and_counted_by_reason() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.mcap");
    let good = |t: f64| frame(t, vec![person("1", Role::Customer, 1.0, 1.0)]);
    // (log time, topic, body): a recorder stamps undecodable bodies with
    // their arrival time, so the file's order is the arrival order.
    let mut rows: Vec<(f64, Topic, Vec<u8>)> = vec![
        (1.0, Topic::Tracks, good(1.0).to_json()),
        (1.05, Topic::Tracks, b"{\"t\": 1.05, \"people\": [".to_vec()),
        (1.10, Topic::Tracks, br#"{"t":NaN,"people":[]}"#.to_vec()),
        (
            1.15,
            Topic::Tracks,
            br#"{"t":1.15,"people":[{"id":"1","role":"ghost","x":1,"y":1,"theta":0}]}"#.to_vec(),
        ),
        (1.20, Topic::Tracks, good(0.5).to_json()),
        (
            1.25,
            Topic::Tracks,
            frame(
                1.25,
                vec![
                    person("1", Role::Customer, 1.0, 1.0),
                    person("1", Role::Robot, 2.0, 1.0),
                ],
            )
            .to_json(),
        ),
        (
            1.30,
            Topic::Speech,
            br#"{"t_start":1.0,"t_end":1.3,"role":"customer","text":"hi"}"#.to_vec(),
        ),
        (
            1.35,
            Topic::Tracks,
            frame(1.35, vec![person("1", Role::Customer, 90.0, 1.0)]).to_json(),
        ),
        (1.40, Topic::Tracks, good(1.40).to_json()),
        (1.45, Topic::Tracks, frame(1.45, vec![]).to_json()),
    ];
    let mut w = SensorLogWriter::create(&path).unwrap();
    for (t, topic, body) in rows.drain(..) {
        w.write_raw(topic, seconds_to_ns(t).unwrap(), &body)
            .unwrap();
    }
    w.close().unwrap();

    let (got, end, stats) = replay_all(&path, Pacing::Fast, SourceOptions::default()).await;
    assert_eq!(end, SourceEnd::Exhausted);
    let times: Vec<f64> = got.iter().map(SensorMessage::time).collect();
    // 1.35 jumped 89 m in 0.35 s; 1.40 is back where the track was... but
    // the jump restarted the track at 90 m, so 1.40 is a jump too.
    assert_eq!(times, vec![1.0, 1.45]);
    for (reason, n) in [
        (SkipReason::BadJson, 1),
        (SkipReason::NonFinite, 1),
        (SkipReason::UnknownRole, 1),
        (SkipReason::TimeBackwards, 1),
        (SkipReason::DuplicateId, 1),
        (SkipReason::MissingField, 1),
        (SkipReason::Jump, 2),
    ] {
        assert_eq!(stats.skipped(reason), n, "{reason}");
    }
    assert_eq!(stats.total_skipped(), 8);
    // The person present at 1.0 is absent at 1.45.
    assert_eq!(stats.vanished, 1);
}

#[tokio::test]
async fn a_truncated_log_replays_what_precedes_the_damage() {
    let dir = tempfile::tempdir().unwrap();
    let path = write_log(dir.path(), "full.mcap", &visit());
    let bytes = std::fs::read(&path).unwrap();
    // A crash mid-write: the tail, with the chunk in progress, is lost.
    // Cut in the middle of the data section (compressed chunks are small
    // beside the summary, so half the file may hold all the data).
    let data_end = mcap::read::footer(&bytes).unwrap().summary_start as usize;
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..data_end / 2]).unwrap();
    let contents = log::read_log(&cut).unwrap();
    assert!(contents.damage.is_some());
    let (got, end, _) = replay_all(&cut, Pacing::Fast, SourceOptions::default()).await;
    assert_eq!(end, SourceEnd::Exhausted);
    // Whatever survives is the log's own beginning, in order: nothing
    // invented, nothing reordered, nothing from after the damage.
    let agent_view: Vec<_> = visit()
        .into_iter()
        .filter(|m| m.topic() != Topic::Truth)
        .collect();
    assert!(
        got.len() < agent_view.len(),
        "half a file cannot hold it all"
    );
    assert_eq!(got, agent_view[..got.len()]);

    let junk = dir.path().join("junk.mcap");
    std::fs::write(&junk, b"this is not mcap").unwrap();
    let e = log::read_log(&junk).unwrap_err().to_string();
    assert!(
        e.contains("junk.mcap") && e.contains("not a readable MCAP"),
        "{e}"
    );
}

// On tokio's paused clock, which advances only to the next timer, the
// replay's pacing is exact: no wall clock, no machine load in the result.
#[tokio::test(start_paused = true)]
async fn real_time_replay_takes_the_log_span_over_the_speed() {
    let dir = tempfile::tempdir().unwrap();
    let msgs: Vec<_> = (0..5)
        .map(|i| {
            frame(
                100.0 + 0.1 * i as f64,
                vec![person("1", Role::Unknown, 0.0, 0.0)],
            )
        })
        .collect();
    let path = write_log(dir.path(), "paced.mcap", &msgs);
    let start = tokio::time::Instant::now();
    let (got, _, _) = replay_all(
        &path,
        Pacing::real_time(2.0).unwrap(),
        SourceOptions::default(),
    )
    .await;
    // A 0.4 s log at twice real time takes 0.2 s of (virtual) time.
    let took = start.elapsed().as_secs_f64();
    assert!((took - 0.2).abs() < 1e-3, "took {took} s of tokio time");
    assert_eq!(got, msgs);
    assert!(Pacing::real_time(0.0).is_err());
    assert!(Pacing::real_time(f64::NAN).is_err());
    assert!(Pacing::real_time(-1.0).is_err());
}

#[tokio::test]
async fn a_dropped_receiver_stops_the_source() {
    let msgs: Vec<_> = (0..100).map(|i| frame(i as f64, vec![])).collect();
    let src = Source::Memory(MemorySource::new(
        msgs,
        Pacing::Fast,
        SourceOptions::default(),
    ));
    let (mut rx, counters, task) = src.spawn(1);
    assert!(rx.recv().await.is_some());
    drop(rx);
    let (end, _) = task.await.unwrap().unwrap();
    assert_eq!(end, SourceEnd::ReceiverClosed);
    assert!(counters.snapshot().accepted(Topic::Tracks) < 100);
}

#[tokio::test]
async fn the_in_process_source_sanitizes_typed_messages() {
    let msgs = vec![
        frame(1.0, vec![person("1", Role::Customer, 0.0, 0.0)]),
        frame(1.05, vec![person("1", Role::Customer, f64::NAN, 0.0)]),
        frame(f64::INFINITY, vec![]),
        frame(1.10, vec![person("1", Role::Customer, 0.05, 0.0)]),
    ];
    let src = Source::Memory(MemorySource::new(
        msgs.clone(),
        Pacing::real_time(1.0).unwrap(),
        SourceOptions::default(),
    ));
    let (mut rx, _, task) = src.spawn(8);
    let mut got = Vec::new();
    while let Some(m) = rx.recv().await {
        got.push(m);
    }
    let (_, stats) = task.await.unwrap().unwrap();
    assert_eq!(got, vec![msgs[0].clone(), msgs[3].clone()]);
    assert_eq!(stats.skipped(SkipReason::NonFinite), 2);
}
