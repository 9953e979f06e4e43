//! `hri ros2-bridge` against a ROS 2 client nobody here wrote: a robot
//! written with `zenoh-ros2-sdk` (PyPI; `ros2/tests/sdk_robot.py`), through
//! a real `hri router`. The test plays the edge agent on hri's keys: its
//! commands must reach the SDK as standard messages, and the SDK's tracker
//! frames, pose and speech-done must come back on hri's keys, and so must
//! the person and the speech it publishes on REP-155 topics (`hri_msgs`),
//! as the edge's own sensor decoder reads them.
//!
//! Needs `python3` with `zenoh-ros2-sdk` and `eclipse-zenoh` (`.ci/run`
//! installs them); without them the test says so and skips.

mod common;

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use hri_ros2::msgs::{
    IdsList, LiveSpeech, People, PointStamped, PoseStamped, RosMessage, StringMsg, TfMessage,
};
use hri_shared::command::{CommandBody, RobotCommand};
use hri_shared::config::{ZenohEndpoints, ZenohMode};
use hri_shared::deictic::Pointing;
use hri_shared::feedback::{FeedbackEvent, RobotFeedback};
use hri_shared::sensor::{
    Role, SensorMessage, SpeechEvent, TOPIC_SPEECH, TOPIC_TRACKS, TrackFrame,
};
use serde_json::Value;

struct Kill(Child);
impl Drop for Kill {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn sdk_missing() -> Option<String> {
    let out = Command::new("python3")
        .args(["-c", "import zenoh, zenoh_ros2_sdk"])
        .output();
    match out {
        Err(e) => Some(format!("python3 not runnable: {e}")),
        Ok(o) if !o.status.success() => Some(format!(
            "zenoh-ros2-sdk not installed (pip install zenoh-ros2-sdk eclipse-zenoh==1.10.2): {}",
            String::from_utf8_lossy(&o.stderr)
                .lines()
                .last()
                .unwrap_or_default()
        )),
        Ok(_) => None,
    }
}

fn wait_line(rx: &mpsc::Receiver<String>, what: &str, prefix: &str) {
    let deadline = Instant::now() + Duration::from_secs(20);
    while let Some(left) = deadline.checked_duration_since(Instant::now()) {
        match rx.recv_timeout(left) {
            Ok(l) if l.starts_with(prefix) => return,
            Ok(_) => {}
            Err(_) => break,
        }
    }
    panic!("{what} never printed {prefix:?}");
}

#[tokio::test(flavor = "multi_thread")]
async fn a_ros2_robot_written_with_the_sdk_takes_commands_and_reports_back() {
    if let Some(why) = sdk_missing() {
        eprintln!("SKIPPED: {why}");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let port = hri_tests::free_port();
    let ep = format!("tcp/127.0.0.1:{port}");
    let log = dir.path().join("stderr.log");
    let (router, rx) = common::spawn_lines(&["router", "--listen", &ep], &log);
    let _router = Kill(router);
    wait_line(&rx, "hri router", "hri router: listening");
    let config = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/stores/store-a.toml"
    );
    let (bridge, brx) = common::spawn_lines(
        &[
            "ros2-bridge",
            "--config",
            config,
            "--connect",
            &ep,
            "--progress-every",
            "0",
        ],
        &log,
    );
    let _bridge = Kill(bridge);
    wait_line(&brx, "hri ros2-bridge", "hri ros2-bridge: node /hri_bridge");

    // The edge's side of hri's keys.
    let mut edge = ZenohEndpoints::connecting(std::slice::from_ref(&ep));
    edge.mode = Some(ZenohMode::Client);
    let session = hri_net::open(&edge).await.unwrap();
    let tracks = session
        .declare_subscriber("hri/store-a/sensors/tracks")
        .await
        .unwrap();
    let feedback = session
        .declare_subscriber("hri/store-a/robot-1/feedback")
        .await
        .unwrap();
    let speech = session
        .declare_subscriber("hri/store-a/sensors/speech")
        .await
        .unwrap();

    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/../ros2/tests/sdk_robot.py");
    let mut robot = Command::new("python3")
        .args([
            script,
            &port.to_string(),
            &dir.path().join("msgs").display().to_string(),
            "25",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::from(
            std::fs::File::create(dir.path().join("sdk.log")).unwrap(),
        ))
        .spawn()
        .unwrap();
    let (tx, events) = mpsc::channel::<Value>();
    let out = robot.stdout.take().unwrap();
    let _robot = Kill(robot);
    std::thread::spawn(move || {
        for l in BufReader::new(out).lines().map_while(Result::ok) {
            if let Ok(v) = serde_json::from_str::<Value>(&l) {
                let _ = tx.send(v);
            }
        }
    });

    // The SDK computes its type hashes from the .msg files: they must be ours,
    // or its keys would never meet the bridge's.
    let ours: BTreeMap<&str, String> = [
        (StringMsg::TYPE.name, StringMsg::type_hash().unwrap()),
        (PoseStamped::TYPE.name, PoseStamped::type_hash().unwrap()),
        (PointStamped::TYPE.name, PointStamped::type_hash().unwrap()),
        (People::TYPE.name, People::type_hash().unwrap()),
        (IdsList::TYPE.name, IdsList::type_hash().unwrap()),
        (TfMessage::TYPE.name, TfMessage::type_hash().unwrap()),
        (LiveSpeech::TYPE.name, LiveSpeech::type_hash().unwrap()),
    ]
    .into();
    let mut got: BTreeMap<String, Vec<Value>> = BTreeMap::new();
    let deadline = Instant::now() + Duration::from_secs(20);
    while !got.contains_key("ready") {
        let left = deadline
            .checked_duration_since(Instant::now())
            .unwrap_or_default();
        let log = || std::fs::read_to_string(dir.path().join("sdk.log")).unwrap_or_default();
        let v = events
            .recv_timeout(left)
            .unwrap_or_else(|_| panic!("the SDK robot never got ready:\n{}", log()));
        let event = v["event"].as_str().unwrap().to_owned();
        if event == "hash" {
            let ty = v["type"].as_str().unwrap();
            assert_eq!(
                v["hash"].as_str(),
                ours.get(ty).map(String::as_str),
                "type hash of {ty}"
            );
        }
        got.entry(event).or_default().push(v);
    }
    assert_eq!(
        got["hash"].len(),
        10,
        "three subscriptions, seven publishers"
    );

    let cmd_pub = |verb: &'static str| {
        let s = session.clone();
        async move {
            s.declare_publisher(format!("hri/store-a/robot-1/cmd/{verb}"))
                .await
                .unwrap()
        }
    };
    let (go, sayp, point) = (
        cmd_pub("go_to").await,
        cmd_pub("say").await,
        cmd_pub("point").await,
    );
    let commands = [
        RobotCommand::new(
            1,
            12.5,
            Some("v"),
            CommandBody::GoTo {
                x: 1.9,
                y: 3.1,
                theta: 3.0,
                replan: false,
            },
        ),
        RobotCommand::new(
            2,
            12.5,
            Some("v"),
            CommandBody::Say {
                text: "This one is the lightest.".into(),
            },
        ),
        RobotCommand::new(
            3,
            13.0,
            Some("v"),
            CommandBody::Point {
                pointing: Pointing::Casual,
                descriptive: true,
                x: 0.9,
                y: 3.0,
                utterance: "Over there.".into(),
            },
        ),
    ];
    let (mut frames, mut reports) = (Vec::<TrackFrame>::new(), Vec::<RobotFeedback>::new());
    let mut heard = Vec::<SpeechEvent>::new();
    // REP-155's person, as the bridge must have assembled it from the
    // tracked list and the TF frame, and its voice's final result.
    let rep155_person = |f: &[TrackFrame]| f.iter().any(|f| f.people.iter().any(|p| p.id == "p-3"));
    // Spoken from the partial result's stamp to the final's.
    let whole = |s: &SpeechEvent| s.speaker == "p-3" && (s.t_end - s.t_start - 0.5).abs() < 1e-6;
    let rep155_speech = |h: &[SpeechEvent]| h.iter().any(whole);
    let deadline = Instant::now() + Duration::from_secs(20);
    let done = |g: &BTreeMap<String, Vec<Value>>,
                f: &[TrackFrame],
                r: &[RobotFeedback],
                h: &[SpeechEvent]| {
        ["goal", "say", "point"].iter().all(|k| g.contains_key(*k))
            // Both sentences (the point's goes to the speech topic too):
            // each publisher is discovered on its own, so one may cross
            // twice before the other crosses once.
            && ["This one is the lightest.", "Over there."]
                .iter()
                .all(|t| g["say"].iter().any(|v| v["text"].as_str() == Some(*t)))
            && !f.is_empty()
            && r.iter()
                .any(|x| matches!(x.event, FeedbackEvent::Pose { .. }))
            && r.iter().any(|x| x.event == FeedbackEvent::SpeechDone)
            && rep155_person(f)
            && rep155_speech(h)
    };
    // Discovery takes a moment: commands are resent until the robot has them.
    while !done(&got, &frames, &reports, &heard) {
        assert!(
            Instant::now() < deadline,
            "not everything crossed the bridge: {got:?} {frames:?} {reports:?} {heard:?}"
        );
        go.put(commands[0].to_json()).await.unwrap();
        sayp.put(commands[1].to_json()).await.unwrap();
        point.put(commands[2].to_json()).await.unwrap();
        tokio::time::sleep(Duration::from_millis(300)).await;
        while let Ok(v) = events.try_recv() {
            got.entry(v["event"].as_str().unwrap().to_owned())
                .or_default()
                .push(v);
        }
        // Through the edge's own decoder: what it would accept.
        while let Ok(Some(s)) = tracks.try_recv() {
            match hri_shared::sensor::decode(TOPIC_TRACKS, &s.payload().to_bytes()) {
                Ok(SensorMessage::Tracks(f)) => frames.push(f),
                other => panic!("tracks the edge refuses: {other:?}"),
            }
        }
        while let Ok(Some(s)) = speech.try_recv() {
            match hri_shared::sensor::decode(TOPIC_SPEECH, &s.payload().to_bytes()) {
                Ok(SensorMessage::Speech(u)) => heard.push(u),
                other => panic!("speech the edge refuses: {other:?}"),
            }
        }
        while let Ok(Some(s)) = feedback.try_recv() {
            reports.push(RobotFeedback::from_json(&s.payload().to_bytes()).unwrap());
        }
    }
    let g = &got["goal"][0];
    assert_eq!((g["x"].as_f64(), g["y"].as_f64()), (Some(1.9), Some(3.1)));
    assert!((g["theta"].as_f64().unwrap() - 3.0).abs() < 1e-9, "{g}");
    assert_eq!(
        (g["stamp"].as_f64(), g["frame"].as_str()),
        (Some(12.5), Some("map"))
    );
    let said: Vec<&str> = got["say"]
        .iter()
        .filter_map(|v| v["text"].as_str())
        .collect();
    assert!(
        said.contains(&"This one is the lightest.") && said.contains(&"Over there."),
        "{said:?}"
    );
    let p = &got["point"][0];
    assert_eq!((p["x"].as_f64(), p["y"].as_f64()), (Some(0.9), Some(3.0)));

    let p = frames
        .iter()
        .flat_map(|f| &f.people)
        .find(|p| p.id == "p-3")
        .unwrap();
    assert_eq!((p.role, p.x, p.y), (Role::Customer, 2.0, 1.0), "{p:?}");
    assert!((p.theta - 1.0).abs() < 1e-9, "TF yaw: {p:?}");
    let u = heard.iter().find(|&s| whole(s)).unwrap();
    assert_eq!(
        (u.role, u.text.as_str()),
        (Role::Customer, "how much is this camera")
    );
    assert!(
        u.t_end > 200.0 && (u.t_end.fract() - 0.5).abs() < 1e-6,
        "{u:?}"
    );

    let f = frames
        .iter()
        .find(|f| f.people.iter().any(|p| p.id == "c-7"))
        .unwrap();
    assert!(
        f.t > 100.0 && (f.t.fract() - 0.25).abs() < 1e-6,
        "stamp sec + nanosec: {}",
        f.t
    );
    assert_eq!(f.people.len(), 1);
    let c = &f.people[0];
    assert_eq!(
        (c.id.as_str(), c.role, c.x, c.y, c.theta),
        ("c-7", Role::Customer, 1.5, 2.5, 0.5)
    );
    let pose = reports.iter().find_map(|r| match r.event {
        FeedbackEvent::Pose { x, y, theta } => Some((x, y, theta)),
        _ => None,
    });
    assert_eq!(pose, Some((0.75, -1.0, 0.0)));
}
