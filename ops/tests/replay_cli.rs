//! `hri replay` and `hri log publish` run as a user would: the real binary
//! on a real log, publishing to a real live source.

mod common;
use common::hri;

use std::path::Path;
use std::time::Duration;

use hri_edge::{LiveSource, Source, SourceOptions};
use hri_net::open_peer;
use hri_shared::keys::Keys;
use hri_shared::sensor::SensorLogWriter;
use hri_shared::sensor::{
    Role, SensorMessage, SessionEvent, SessionEventKind, SpeechEvent, Topic, TrackFrame,
    TrackedPerson, TruthEvent, seconds_to_ns,
};

fn session(t: f64, event: SessionEventKind) -> SensorMessage {
    SensorMessage::Session(SessionEvent {
        t,
        event,
        session: "store-a/1".into(),
        store: "store-a".into(),
    })
}

/// Two customers' worth of a log, one malformed frame and one truth.
fn write_log(path: &Path) -> Vec<SensorMessage> {
    let mut msgs = vec![session(5.0, SessionEventKind::Begin)];
    for i in 0..20 {
        let t = 5.0 + 0.05 * i as f64;
        msgs.push(SensorMessage::Tracks(TrackFrame {
            t,
            people: vec![
                TrackedPerson {
                    id: "1".into(),
                    role: Role::Customer,
                    x: 0.0,
                    y: 0.01 * i as f64,
                    theta: 0.0,
                },
                TrackedPerson {
                    id: "2".into(),
                    role: Role::Shopkeeper,
                    x: 3.0,
                    y: 1.0,
                    theta: 3.1,
                },
            ],
        }));
    }
    msgs.push(SensorMessage::Speech(SpeechEvent {
        t_start: 5.2,
        t_end: 5.9,
        speaker: "2".into(),
        role: Role::Shopkeeper,
        text: "may i help you".into(),
    }));
    msgs.push(session(6.0, SessionEventKind::End));
    let mut w = SensorLogWriter::create(path).unwrap();
    for m in &msgs {
        w.write(m).unwrap();
    }
    w.write(&SensorMessage::Truth(TruthEvent {
        t: 5.9,
        speaker: "2".into(),
        intent: "greet".into(),
        topic: None,
        product: None,
        clean_text: "may i help you".into(),
    }))
    .unwrap();
    w.write_raw(
        Topic::Tracks,
        seconds_to_ns(6.0).unwrap(),
        b"{\"t\":6.0,\"people\":[{\"id\":\"1\",\"role\":\"yeti\",\"x\":0,\"y\":0,\"theta\":0}]}",
    )
    .unwrap();
    w.close().unwrap();
    msgs
}

#[test]
fn replay_summary_counts_topics_skips_people_and_sessions() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("visit.mcap");
    write_log(&log);
    let (code, out, err) = hri(&["replay", log.to_str().unwrap(), "--summary"]);
    assert_eq!(code, 0, "{out}{err}");
    for want in [
        "/hri/tracks         20        0",
        "/hri/truth           0        1",
        "unknown_role",
        "people seen     2 ids (1 customer, 1 shopkeeper)",
        "store-a/1 [store-a] 5.000 s .. 6.000 s (1.0 s)",
    ] {
        assert!(out.contains(want), "missing {want:?} in\n{out}");
    }
    // Without --summary the messages go to stdout as JSON lines.
    let (code, out, err) = hri(&["replay", log.to_str().unwrap(), "--truth"]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<serde_json::Value> = out
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 24);
    assert_eq!(lines[0]["topic"], "/hri/session");
    assert!(lines.iter().any(|l| l["topic"] == "/hri/truth"));
    assert!(err.contains("skipped         1"), "{err}");

    let (code, _, err) = hri(&["replay", "/nonexistent.mcap"]);
    assert_ne!(code, 0);
    assert!(err.contains("/nonexistent.mcap"), "{err}");
    let (code, _, _) = hri(&[
        "replay",
        log.to_str().unwrap(),
        "--realtime",
        "--speed",
        "0",
    ]);
    assert_ne!(code, 0);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn log_publish_drives_a_live_source() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("visit.mcap");
    let msgs = write_log(&log);
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let ep = format!("tcp/127.0.0.1:{port}");
    let agent = open_peer(&[], std::slice::from_ref(&ep)).await.unwrap();
    let live = LiveSource::subscribe(
        &agent,
        &Keys::default(),
        "store-a",
        SourceOptions::default(),
    )
    .await
    .unwrap();
    let (mut rx, counters, _task) = Source::Live(live).spawn(64);
    let log_arg = log.to_str().unwrap().to_owned();
    let publish = tokio::task::spawn_blocking(move || {
        hri(&[
            "log",
            "publish",
            &log_arg,
            "--connect",
            &ep,
            "--store",
            "store-a",
            "--realtime",
            "--speed",
            "4",
        ])
    });
    let mut got = Vec::new();
    while got.len() < msgs.len() {
        let m = tokio::time::timeout(Duration::from_secs(20), rx.recv())
            .await
            .unwrap()
            .unwrap();
        got.push(m);
    }
    let (code, out, err) = publish.await.unwrap();
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("/hri/tracks          21 published"), "{out}");
    assert!(out.contains("1 not published"), "{out}");
    for t in Topic::LIVE {
        let of = |v: &[SensorMessage]| {
            v.iter()
                .filter(|m| m.topic() == t)
                .cloned()
                .collect::<Vec<_>>()
        };
        assert_eq!(of(&got), of(&msgs), "{t}");
    }
    tokio::time::timeout(Duration::from_secs(10), async {
        while counters.snapshot().total_skipped() < 1 {
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
    })
    .await
    .unwrap();
    agent.close().await.unwrap();
}
