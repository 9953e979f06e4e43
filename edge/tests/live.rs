//! The live source with two real Zenoh sessions on loopback: one publishes
//! sensor bodies (some malformed), the other's source delivers exactly the
//! valid ones.

use std::time::Duration;

use hri_edge::log::{LogEntry, publish_log};
use hri_edge::{LiveSource, Pacing, Source, SourceEnd, SourceOptions};
use hri_net::peer_config;
use hri_shared::keys::Keys;
use hri_shared::sensor::{
    Role, SensorMessage, SensorStats, SessionEvent, SessionEventKind, SkipReason, SpeechEvent,
    Topic, TrackFrame, TrackedPerson, seconds_to_ns,
};
use tokio::time::timeout;

const STORE: &str = "store-live";

fn free_port() -> u16 {
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    l.local_addr().unwrap().port()
}

/// A listening session and one connected to it.
async fn pair() -> (zenoh::Session, zenoh::Session) {
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    let listener = zenoh::open(peer_config(&[], std::slice::from_ref(&ep)).unwrap())
        .await
        .unwrap();
    let dialer = zenoh::open(peer_config(&[ep], &[]).unwrap()).await.unwrap();
    (listener, dialer)
}

fn frame(t: f64, x: f64) -> SensorMessage {
    SensorMessage::Tracks(TrackFrame {
        t,
        people: vec![TrackedPerson {
            id: "4".into(),
            role: Role::Customer,
            x,
            y: 0.0,
            theta: 1.0,
        }],
    })
}

fn entry(topic: Topic, t: f64, data: Vec<u8>) -> LogEntry {
    LogEntry {
        topic: topic.name().to_owned(),
        log_time: seconds_to_ns(t).unwrap(),
        data,
    }
}

/// Polls the counters until `done` holds (the source runs on its own task).
async fn wait_for(
    counters: &hri_edge::SourceCounters,
    done: impl Fn(&SensorStats) -> bool,
) -> SensorStats {
    timeout(Duration::from_secs(10), async {
        loop {
            let s = counters.snapshot();
            if done(&s) {
                return s;
            }
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
    })
    .await
    .expect("the source never counted every message")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_live_source_delivers_exactly_the_valid_messages() {
    let (agent, sensors) = pair().await;
    let keys = Keys::default();
    let live = LiveSource::subscribe(&agent, &keys, STORE, SourceOptions::default())
        .await
        .unwrap();
    let (mut rx, counters, task) = Source::Live(live).spawn(64);

    let valid = vec![
        SensorMessage::Session(SessionEvent {
            t: 1.0,
            event: SessionEventKind::Begin,
            session: "store-live/1".into(),
            store: STORE.into(),
        }),
        frame(1.0, 0.0),
        frame(1.05, 0.05),
        SensorMessage::Speech(SpeechEvent {
            t_start: 0.5,
            t_end: 1.1,
            speaker: "4".into(),
            role: Role::Customer,
            text: "hello".into(),
        }),
        frame(1.10, 0.10),
    ];
    let mut entries = vec![
        entry(Topic::Session, 1.0, valid[0].to_json()),
        entry(Topic::Tracks, 1.0, valid[1].to_json()),
        entry(Topic::Tracks, 1.02, b"\xff\xfe not json".to_vec()),
        entry(
            Topic::Tracks,
            1.03,
            br#"{"t":1.03,"people":[{"id":"4","role":"customer","x":Infinity,"y":0,"theta":0}]}"#
                .to_vec(),
        ),
        entry(Topic::Tracks, 1.05, valid[2].to_json()),
        entry(
            Topic::Speech,
            1.06,
            br#"{"t_start":1,"t_end":1.06,"speaker":"4","role":"alien","text":"x"}"#.to_vec(),
        ),
        entry(Topic::Tracks, 1.07, frame(0.2, 0.0).to_json()),
        entry(Topic::Speech, 1.1, valid[3].to_json()),
        entry(Topic::Tracks, 1.1, valid[4].to_json()),
    ];
    // Truth has no live key: the publisher leaves it out.
    entries.push(entry(Topic::Truth, 1.2, b"{}".to_vec()));
    let report = publish_log(
        &sensors,
        &keys,
        STORE,
        &entries,
        Pacing::Fast,
        Duration::from_secs(5),
    )
    .await
    .unwrap();
    assert!(report.subscriber_seen);
    assert_eq!(report.published, [1, 6, 2]);
    assert_eq!(report.not_published, 1);
    // A stream that is not ours, on the subscribed key space.
    sensors
        .put(keys.sensors(STORE, "weather").unwrap(), "{}")
        .await
        .unwrap();

    let mut got = Vec::new();
    while got.len() < valid.len() {
        let m = timeout(Duration::from_secs(10), rx.recv())
            .await
            .expect("a valid message never arrived")
            .expect("the source stopped early");
        got.push(m);
    }
    let stats = wait_for(&counters, |s| s.total_skipped() == 5).await;
    // Zenoh keeps order per key, not across keys: compare per topic.
    for t in Topic::LIVE {
        let of = |v: &[SensorMessage]| {
            v.iter()
                .filter(|m| m.topic() == t)
                .cloned()
                .collect::<Vec<_>>()
        };
        assert_eq!(of(&got), of(&valid), "{t}");
    }
    assert!(rx.try_recv().is_err(), "an invalid message was delivered");
    for (reason, n) in [
        (SkipReason::BadJson, 1),
        (SkipReason::NonFinite, 1),
        (SkipReason::UnknownRole, 1),
        (SkipReason::TimeBackwards, 1),
        (SkipReason::UnknownTopic, 1),
    ] {
        assert_eq!(stats.skipped(reason), n, "{reason}");
    }
    assert_eq!(stats.total_accepted(), valid.len() as u64);

    drop(rx);
    let (end, _) = timeout(Duration::from_secs(10), task)
        .await
        .unwrap()
        .unwrap()
        .unwrap();
    assert_eq!(end, SourceEnd::ReceiverClosed);
    agent.close().await.unwrap();
    sensors.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn another_store_is_not_heard() {
    let (agent, sensors) = pair().await;
    let keys = Keys::default();
    let live = LiveSource::subscribe(&agent, &keys, STORE, SourceOptions::default())
        .await
        .unwrap();
    let (mut rx, counters, _task) = Source::Live(live).spawn(8);
    let entries = [entry(Topic::Tracks, 1.0, frame(1.0, 0.0).to_json())];
    // Nobody listens to store-other: the publisher gives up waiting.
    let other = publish_log(
        &sensors,
        &keys,
        "store-other",
        &entries,
        Pacing::Fast,
        Duration::from_millis(200),
    )
    .await
    .unwrap();
    assert!(!other.subscriber_seen);
    let mine = publish_log(
        &sensors,
        &keys,
        STORE,
        &entries,
        Pacing::Fast,
        Duration::from_secs(5),
    )
    .await
    .unwrap();
    assert!(mine.subscriber_seen);
    let m = timeout(Duration::from_secs(10), rx.recv())
        .await
        .unwrap()
        .unwrap();
    assert_eq!(m, frame(1.0, 0.0));
    assert!(
        timeout(Duration::from_millis(200), rx.recv())
            .await
            .is_err()
    );
    assert_eq!(counters.snapshot().total_accepted(), 1);
    assert_eq!(counters.snapshot().total_skipped(), 0);
    agent.close().await.unwrap();
    sensors.close().await.unwrap();
}
