//! The shop agent end to end over real Zenoh on loopback: simulated
//! visits replayed into a serving agent come out as the commands its core
//! decides, on the documented keys; a collecting agent's records leave its
//! outbox only when a learner acknowledges them, and a backlog gathered
//! offline drains later with nothing lost or doubled.

use std::collections::BTreeSet;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Duration;

use hri_edge::Outbox;
use hri_edge::brain::BrainConfig;
use hri_edge::{Agent, AgentSetup};
use hri_edge::{Pacing, ReplaySource, Source, SourceOptions, sim_log, sim_sources};
use hri_edge::{Wiring, run};
use hri_policies::abstraction::{SessionLog, StoreCalibration};
use hri_policies::motion::MotionConfig;
use hri_policies::predict::{FitConfig, PredictorKind, Runtime, fit};
use hri_policies::text::Dim;
use hri_shared::command::{CommandBody, RobotCommand};
use hri_shared::config::{EdgeMode, StoreLayout};
use hri_shared::envelope;
use hri_shared::keys::Keys;
use hri_shared::record::Session;
use hri_shared::sensor::SensorMessage;
use hri_shared::wire::IngestReply;
use hri_sim::{Interpreter, SimParams, human_sessions};
use hri_tests::*;
use rand::SeedableRng;
use tokio::sync::watch;

const LIMIT: Duration = Duration::from_secs(30);

fn store() -> StoreLayout {
    let p = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/stores/store-a.toml"
    );
    StoreLayout::load(p.as_ref()).unwrap()
}

/// The model's fit settings; the same seed and data give the same net.
fn fit_config(kind: PredictorKind, version: &str) -> FitConfig {
    let mut cfg = FitConfig::new(kind);
    cfg.customer_text.dim = Dim::Fixed(24);
    cfg.clerk_text.dim = Dim::Fixed(24);
    cfg.keywords.lsa.dim = Dim::Fixed(16);
    cfg.train.max_epochs = 40;
    cfg.version = version.into();
    cfg
}

fn training_sessions() -> Vec<Session> {
    human_sessions(&store(), &SimParams::default(), 80, 31)
}

/// A small DNN-1 (run by tract) and a calibration, fitted once per binary.
fn fixtures() -> &'static (Vec<u8>, StoreCalibration) {
    static F: OnceLock<(Vec<u8>, StoreCalibration)> = OnceLock::new();
    F.get_or_init(|| {
        let store = store();
        let params = SimParams::default();
        let (_, bytes) = fit(
            &training_sessions(),
            &fit_config(PredictorKind::Dnn1, "v-test"),
            &mut |_| {},
        )
        .unwrap();
        let interp = Interpreter::new(&store.catalog);
        let logs: Vec<SessionLog> = (0..8)
            .map(|i| {
                let c = sim_log(&store, &params, &interp, 41, i).unwrap();
                let mut log = SessionLog::default();
                ReplaySource::new(c, Pacing::Fast, SourceOptions::default())
                    .for_each(|m| log.push(&m));
                log
            })
            .collect();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let cal = StoreCalibration::fit(&store, &logs, &MotionConfig::default(), &mut rng).unwrap();
        (bytes, cal)
    })
}

fn agent(mode: EdgeMode, with_model: bool) -> Agent {
    agent_logging(mode, with_model, None)
}

fn agent_logging(mode: EdgeMode, with_model: bool, log_dir: Option<&std::path::Path>) -> Agent {
    let (bytes, cal) = fixtures();
    let model = with_model.then(|| ("v-test".to_owned(), Runtime::load(bytes).unwrap().1));
    Agent::new(
        AgentSetup {
            store: store(),
            robot: "robot-1".into(),
            mode,
            brain: BrainConfig::default(),
            calibration: Some(cal.clone()),
            log_dir: log_dir.map(|d| d.to_owned()),
            record_id_seed: None,
        },
        model,
    )
}

/// Every accepted message of simulated visits `indices` (seed 77).
fn messages(indices: std::ops::Range<u64>) -> Vec<SensorMessage> {
    let store = store();
    let params = SimParams::default();
    let interp = Interpreter::new(&store.catalog);
    let mut out = Vec::new();
    for i in indices {
        let c = sim_log(&store, &params, &interp, 77, i).unwrap();
        ReplaySource::new(c, Pacing::Fast, SourceOptions::default()).for_each(|m| out.push(m));
    }
    out
}

fn sources(indices: std::ops::Range<u64>) -> Vec<Source> {
    sim_sources(
        &store(),
        &SimParams::default(),
        77,
        indices,
        Pacing::Fast,
        SourceOptions::default(),
    )
    .unwrap()
}

fn wiring(session: Option<zenoh::Session>, outbox: Option<Outbox>, drain: Duration) -> Wiring {
    Wiring {
        session,
        keys: Keys::default(),
        outbox,
        models_dir: None,
        uplink: fast_uplink(),
        model_poll: Duration::from_secs(1),
        drain,
        trust: Default::default(),
        bundle_bytes: hri_edge::DEFAULT_MAX_BUNDLE_BYTES,
    }
}

#[test]
fn a_serving_agent_answers_customers_and_reports_a_human_robot_record() {
    let logs = tempfile::tempdir().unwrap();
    let mut a = agent_logging(EdgeMode::Serve, true, Some(logs.path()));
    let msgs = messages(0..3);
    let mut commands = Vec::new();
    let mut records = Vec::new();
    let mut decisions = Vec::new();
    let mut files = Vec::new();
    for m in &msgs {
        let p = a.handle(m);
        commands.extend(p.commands);
        decisions.extend(p.decisions);
        records.extend(p.record);
        files.extend(p.log);
        // A visit with a record leaves its log open until the record is
        // queued; this test queues nothing, so it closes the log itself.
        if let Some(open) = p.open_log {
            files.push(open.close().unwrap());
        }
    }
    // One MCAP per visit, with the sensor channels and the agent's own.
    assert_eq!(files.len(), 3);
    let log = hri_edge::log::read_log(&files[0]).unwrap();
    assert!(log.damage.is_none());
    let topics: BTreeSet<&str> = log.entries.iter().map(|e| e.topic.as_str()).collect();
    for t in [
        "/hri/tracks",
        "/hri/speech",
        "/hri/session",
        "/hri/decision",
        "/hri/command",
        "/hri/action",
        "/foxglove/scene",
        "/foxglove/log",
    ] {
        assert!(topics.contains(t), "{t} missing from {topics:?}");
    }
    let says: Vec<&RobotCommand> = commands
        .iter()
        .filter(|c| matches!(c.body, CommandBody::Say { .. }))
        .collect();
    let customer_utterances = msgs
        .iter()
        .filter(|m| matches!(m, SensorMessage::Speech(s) if s.role == hri_shared::sensor::Role::Customer))
        .count();
    eprintln!(
        "{} messages, {customer_utterances} customer utterances, {} decisions, {} commands ({} says), stats {:?}",
        msgs.len(),
        decisions.len(),
        commands.len(),
        says.len(),
        a.stats
    );
    assert!(customer_utterances > 10);
    assert!(
        decisions.len() >= customer_utterances,
        "every customer utterance is a decision point: {} decisions, {customer_utterances} utterances",
        decisions.len()
    );
    assert!(
        says.len() * 4 >= customer_utterances,
        "{} says for {customer_utterances} customer utterances",
        says.len()
    );
    // A say is a decision's chosen text, said no earlier than it was due.
    for s in &says {
        let CommandBody::Say { text } = &s.body else {
            unreachable!()
        };
        let d = decisions
            .iter()
            .rev()
            .find(|d| d.t <= s.t && d.text.as_deref() == Some(text.as_str()))
            .unwrap_or_else(|| panic!("say {text:?} at {} was never decided", s.t));
        assert!(s.t + 1e-9 >= d.due.unwrap(), "said before due: {s:?} {d:?}");
    }
    let (w, h) = (a.store().size.width, a.store().size.depth);
    for c in &commands {
        if let CommandBody::GoTo { x, y, .. } = c.body {
            assert!((0.0..=w).contains(&x) && (0.0..=h).contains(&y), "{c:?}");
        }
    }
    let seqs: Vec<u64> = commands.iter().map(|c| c.seq).collect();
    assert_eq!(seqs, (1..=commands.len() as u64).collect::<Vec<_>>());
    assert_eq!(records.len(), 3, "{:?}", a.stats);
    for r in &records {
        assert_eq!(r.header.source, hri_shared::record::Source::HumanRobot);
        assert!(
            r.actions
                .iter()
                .any(|x| x.actor == hri_shared::record::Actor::Robot)
        );
        assert!(
            r.actions
                .iter()
                .any(|x| x.actor == hri_shared::record::Actor::Customer)
        );
    }
}

#[test]
fn a_model_swap_under_load_loses_no_decision() {
    let msgs = messages(0..2);
    let (bytes, _) = fixtures();
    let run_all = |swap_every: Option<usize>| {
        let mut a = agent(EdgeMode::Serve, true);
        let mut ds = Vec::new();
        for (i, m) in msgs.iter().enumerate() {
            if swap_every.is_some_and(|k| i % k == k - 1) {
                a.install(format!("v{i}"), Runtime::load(bytes).unwrap().1);
            }
            ds.extend(a.handle(m).decisions);
        }
        (a, ds)
    };
    let (_, plain) = run_all(None);
    let (swapped_agent, swapped) = run_all(Some(97));
    assert!(swapped_agent.stats.swaps > 20, "{:?}", swapped_agent.stats);
    assert_eq!(plain.len(), swapped.len(), "a decision was lost or added");
    for (p, s) in plain.iter().zip(&swapped) {
        assert_eq!(
            (p.t, p.class, &p.text, p.due),
            (s.t, s.class, &s.text, s.due)
        );
    }
    let gens: Vec<u32> = swapped.iter().map(|d| d.model_generation).collect();
    assert!(gens.windows(2).all(|w| w[0] <= w[1]) && gens.last() > gens.first());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn commands_reach_a_robot_bridge_over_zenoh_as_the_core_decided() {
    let mut core = agent(EdgeMode::Serve, true);
    let mut expected = Vec::new();
    for m in &messages(0..2) {
        expected.extend(core.handle(m).commands);
    }
    assert!(!expected.is_empty());

    let port = free_port();
    let bridge = listening_session(port).await;
    let got = Arc::new(Mutex::new(Vec::<(String, RobotCommand)>::new()));
    let sink = got.clone();
    let _sub = bridge
        .declare_subscriber("hri/store-a/robot-1/cmd/*")
        .callback(move |s| {
            let c = RobotCommand::from_json(&s.payload().to_bytes()).expect("hri.cmd/1 JSON");
            sink.lock().unwrap().push((s.key_expr().to_string(), c));
        })
        .await
        .unwrap();
    let edge = edge_session(port).await;
    wait_for_subscriber(&edge, "hri/store-a/robot-1/cmd/say").await;
    let (_stop_tx, stop) = watch::channel(false);
    let report = run(
        agent(EdgeMode::Serve, true),
        sources(0..2),
        wiring(Some(edge), None, Duration::ZERO),
        stop,
    )
    .await;
    assert_eq!(report.stats.commands as usize, expected.len());
    assert!(wait_until(LIMIT, || got.lock().unwrap().len() >= expected.len()).await);
    let got = got.lock().unwrap();
    let bodies: Vec<&RobotCommand> = got.iter().map(|(_, c)| c).collect();
    assert_eq!(bodies, expected.iter().collect::<Vec<_>>());
    for (key, c) in got.iter() {
        assert_eq!(key, &format!("hri/store-a/robot-1/cmd/{}", c.body.verb()));
    }
    assert!(!report.latencies.command_us.is_empty());
}

/// Until `s` knows of a subscriber to `key` (Zenoh's matching status of a
/// publisher that never puts): a command sent from then on reaches it.
async fn wait_for_subscriber(s: &zenoh::Session, key: &'static str) {
    let probe = s.declare_publisher(key).await.unwrap();
    let matched = || async { probe.matching_status().await.is_ok_and(|m| m.matching()) };
    assert!(
        wait_until_async(LIMIT, matched).await,
        "no subscriber to {key}"
    );
    probe.undeclare().await.unwrap();
}

/// A stand-in learner: answers record queries with `Stored` only while
/// `ack` is set, and notes every session id it was offered.
async fn test_learner(
    port: u16,
    ack: Arc<AtomicBool>,
    offered: Arc<Mutex<Vec<String>>>,
    queries: Arc<AtomicUsize>,
) -> (zenoh::Session, tokio::task::JoinHandle<()>) {
    let s = listening_session(port).await;
    let keys = Keys::default();
    let q = s.declare_queryable(keys.all_records()).await.unwrap();
    let task = tokio::spawn(async move {
        while let Ok(query) = q.recv_async().await {
            queries.fetch_add(1, Ordering::SeqCst);
            if !ack.load(Ordering::SeqCst) {
                continue; // no answer: the edge times out and retries
            }
            let rec: Session = query
                .payload()
                .and_then(|p| envelope::decode(&p.to_bytes()).ok())
                .expect("an enveloped record");
            offered.lock().unwrap().push(rec.header.session.clone());
            let key = query.key_expr().clone();
            query
                .reply(key, envelope::encode(&IngestReply::Stored))
                .await
                .unwrap();
        }
    });
    (s, task)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn collected_records_leave_the_outbox_only_when_acknowledged() {
    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let outbox = Outbox::open(&dir.path().join("outbox")).unwrap();

    // Offline: the learner is not there; records wait on disk.
    let (_stop_tx, stop) = watch::channel(false);
    let r = run(
        agent(EdgeMode::Collect, false),
        sources(0..3),
        wiring(
            Some(edge_session(port).await),
            Some(outbox.clone()),
            Duration::ZERO,
        ),
        stop.clone(),
    )
    .await;
    assert_eq!(r.stats.records, 3, "{:?}", r.stats);
    assert_eq!(outbox.depth(), 3);

    // A learner that hears but does not acknowledge: nothing leaves.
    let (ack, offered, queries) = (
        Arc::new(AtomicBool::new(false)),
        Arc::new(Mutex::new(Vec::new())),
        Arc::new(AtomicUsize::new(0)),
    );
    let (_learner, _task) = test_learner(port, ack.clone(), offered.clone(), queries.clone()).await;
    // Reopened as a restarted agent would (one holder per folder).
    drop(outbox);
    let ob = Outbox::open(&dir.path().join("outbox")).unwrap();
    let edge = edge_session(port).await;
    let (up, _ev) = hri_edge::Uplink::spawn(edge.clone(), ob.clone(), fast_uplink());
    assert!(wait_until(LIMIT, || queries.load(Ordering::SeqCst) >= 2).await);
    assert_eq!(ob.depth(), 3, "a record left without an acknowledgement");
    up.stop().await;

    // Acknowledging now: the backlog and two new visits all arrive.
    ack.store(true, Ordering::SeqCst);
    let r = run(
        agent(EdgeMode::Collect, false),
        sources(3..5),
        wiring(Some(edge), Some(ob.clone()), LIMIT),
        stop,
    )
    .await;
    assert_eq!(r.stats.records, 2);
    assert_eq!(r.outbox_depth, Some(0), "{:?}", r.uplink);
    let offered = offered.lock().unwrap();
    let distinct: BTreeSet<&String> = offered.iter().collect();
    assert_eq!(distinct.len(), 5, "{offered:?}");
}

/// `(t, class, text, model generation)`: what says which model decided.
type Decided = (f64, u32, Option<String>, u32);

/// The decisions of the fixture's agent on `msgs`, with `v2` installed
/// once `swap_after` decisions have been taken (between two messages, as
/// the live loop installs).
fn decided_offline(
    msgs: &[SensorMessage],
    v2: &[u8],
    swap_after: Option<usize>,
) -> (Vec<Decided>, usize) {
    let mut a = agent(EdgeMode::Serve, true);
    let (mut ds, mut commands) = (Vec::new(), 0);
    let mut swapped = false;
    let mut take = |p: hri_edge::Produced, ds: &mut Vec<Decided>| {
        commands += p.commands.len();
        ds.extend(
            p.decisions
                .into_iter()
                .map(|d| (d.t, d.class, d.text, d.model_generation)),
        );
    };
    for m in msgs {
        if !swapped && swap_after.is_some_and(|k| ds.len() >= k) {
            a.install("v2".into(), Runtime::load(v2).unwrap().1);
            swapped = true;
        }
        take(a.handle(m), &mut ds);
    }
    take(a.close(), &mut ds);
    (ds, commands)
}

/// The decisions a live agent logged in its visit logs, in order.
fn decided_in_logs(logs: &[std::path::PathBuf]) -> Vec<Decided> {
    let mut out = Vec::new();
    for f in logs {
        let log = hri_edge::log::read_log(f).unwrap();
        for e in log.entries.iter().filter(|e| e.topic == "/hri/decision") {
            let v: serde_json::Value = serde_json::from_slice(&e.data).unwrap();
            out.push((
                v["t"].as_f64().unwrap(),
                v["class"].as_u64().unwrap() as u32,
                v["text"].as_str().map(str::to_owned),
                v["model_generation"].as_u64().unwrap() as u32,
            ));
        }
    }
    out
}

/// Each visit's log is written by a thread of its own behind a bounded
/// queue that never drops: after a run as fast as the replay goes (the
/// agent far ahead of 20 Hz, so the queue fills if the writer lags),
/// every visit's file is finished and holds every tracker frame, every
/// decision and every command, in order.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_fast_run_leaves_every_frame_decision_and_command_in_the_visit_logs() {
    let dir = tempfile::tempdir().unwrap();
    let msgs = messages(0..4);
    let (_stop_tx, stop) = watch::channel(false);
    let report = run(
        agent_logging(EdgeMode::Serve, true, Some(dir.path())),
        sources(0..4),
        wiring(None, None, Duration::ZERO),
        stop,
    )
    .await;
    assert_eq!(report.logs.len(), 4, "{:?}", report.stats);
    assert_eq!(report.stats.log_errors, 0);
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_none_or(|x| x != "mcap"))
        .collect();
    assert!(left.is_empty(), "unfinished logs: {left:?}");
    let mut by_topic: std::collections::BTreeMap<String, Vec<Vec<u8>>> = Default::default();
    for f in &report.logs {
        for e in hri_edge::log::read_log(f).unwrap().entries {
            by_topic.entry(e.topic).or_default().push(e.data);
        }
    }
    let count = |t: &str| by_topic.get(t).map_or(0, Vec::len);
    // The frames as the sanitizer passed them, in order.
    let frames: Vec<f64> = msgs
        .iter()
        .filter_map(|m| match m {
            SensorMessage::Tracks(f) => Some(f.t),
            _ => None,
        })
        .collect();
    let logged: Vec<f64> = by_topic["/hri/tracks"]
        .iter()
        .map(|d| {
            serde_json::from_slice::<serde_json::Value>(d).unwrap()["t"]
                .as_f64()
                .unwrap()
        })
        .collect();
    assert!(frames.len() > 500, "{} frames", frames.len());
    assert_eq!(logged, frames);
    let (offline, commands) = decided_offline(&msgs, &fixtures().0, None);
    assert!(!offline.is_empty());
    assert_eq!(report.stats.decisions as usize, offline.len());
    assert_eq!(decided_in_logs(&report.logs), offline);
    assert_eq!(count("/hri/command"), commands);
    assert_eq!(report.stats.commands as usize, commands);
    eprintln!(
        "{} frames, {} decisions, {commands} commands logged; {} messages waited for the writer",
        frames.len(),
        offline.len(),
        report.stats.log_waits
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_rollout_after_counted_decisions_hands_the_rest_to_the_new_model() {
    // v2 is another predictor on the same data, so it decides otherwise:
    // a decision after the swap shows which model took it.
    let (_, v2) = fit(
        &training_sessions(),
        &fit_config(PredictorKind::Nb1, "v2"),
        &mut |_| {},
    )
    .unwrap();
    let msgs = messages(0..3);
    let (v1_only, _) = decided_offline(&msgs, &v2, None);
    let count = v1_only.len() / 3;
    assert!(count > 0, "{} decisions", v1_only.len());

    let dir = tempfile::tempdir().unwrap();
    let port = free_port();
    let lc = learner_config(&dir.path().join("fleet"), port);
    registry_of(&lc).put("v2", &v2).unwrap();
    let (learner, _ev) = hri_fleet::Learner::start(&lc).await.unwrap();
    let mut w = wiring(Some(edge_session(port).await), None, Duration::ZERO);
    w.models_dir = Some(dir.path().join("models"));
    w.trust = trust_of(&lc);
    // Real time at 30x: the three visits take about 11 s, long enough to
    // count a third of the decisions and roll out during the rest.
    let srcs = sim_sources(
        &store(),
        &SimParams::default(),
        77,
        0..3,
        Pacing::real_time(30.0).unwrap(),
        SourceOptions::default(),
    )
    .unwrap();
    let logs = dir.path().join("logs");
    std::fs::create_dir_all(&logs).unwrap();
    let (_stop_tx, stop) = watch::channel(false);
    let task = tokio::spawn(run(
        agent_logging(EdgeMode::Serve, true, Some(&logs)),
        srcs,
        w,
        stop,
    ));
    // Count the robot's decisions as `hri fleet status` sees them.
    let decided = || async {
        learner
            .status()
            .await
            .robots
            .iter()
            .filter_map(|r| r.status.as_ref())
            .any(|s| s.decisions >= count as u64)
    };
    assert!(
        wait_until_async(LIMIT, decided).await,
        "never {count} decisions"
    );
    assert!(!task.is_finished(), "the replay ended before the rollout");
    learner.start_rollout("v2", Some(Vec::new())).await.unwrap();
    let report = task.await.unwrap();
    assert_eq!(
        report.model_version.as_deref(),
        Some("v2"),
        "{:?}",
        report.stats
    );
    assert_eq!(report.stats.swaps, 1);
    assert!(dir.path().join("models/current.hri").is_file());

    let live = decided_in_logs(&report.logs);
    assert_eq!(live.len(), report.stats.decisions as usize);
    let before = live.iter().take_while(|d| d.3 == 0).count();
    assert!(
        before >= count,
        "rolled out after {count}, v1 took {before}"
    );
    assert!(before < live.len(), "v2 took none of {}", live.len());
    assert!(live[before..].iter().all(|d| d.3 == 1), "{live:?}");
    // Before the swap exactly what v1 alone decides; after it exactly
    // what v2 decides from there on, which is not what v1 would have.
    let (swapped, commands) = decided_offline(&msgs, &v2, Some(before));
    assert_eq!(live[..before], v1_only[..before]);
    assert_eq!(live, swapped, "the live decisions are not v1 then v2");
    assert_eq!(report.stats.commands as usize, commands);
    let key_of = |d: &Decided| (d.0, d.1, d.2.clone());
    let differ = swapped[before..]
        .iter()
        .map(key_of)
        .ne(v1_only[before..].iter().map(key_of));
    assert!(
        differ,
        "v2 decided as v1 would have: the swap shows nothing"
    );
    eprintln!(
        "rolled out after {count} decisions: v1 took {before}, v2 the other {}",
        live.len() - before
    );
    learner.stop().await.unwrap();
}

/// A client session through `router_ep` with a chosen Zenoh id, so which
/// of two twins keeps the identity is known beforehand.
async fn session_with_id(router_ep: &str, id: &str) -> zenoh::Session {
    let e = hri_shared::config::ZenohEndpoints::connecting(&[router_ep.to_owned()]);
    let mut cfg = hri_net::zenoh_config(&e, hri_shared::config::ZenohMode::Client).unwrap();
    cfg.insert_json5("id", &format!("\"{id}\"")).unwrap();
    zenoh::open(cfg).await.unwrap()
}

/// Two agents started at once under one store and robot id both pass the
/// check made before declaring (neither is up yet); once up, each asks who
/// else answers, and exactly one stops: the same one on both sides.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn of_two_agents_started_at_once_under_one_identity_exactly_one_stops() {
    let port = free_port();
    let ep = endpoint(port);
    let _router = hri_net::open_router(std::slice::from_ref(&ep))
        .await
        .unwrap();
    let (keeps, yields) = (
        session_with_id(&ep, "a1").await,
        session_with_id(&ep, "b2").await,
    );
    let slow = || {
        sim_sources(
            &store(),
            &SimParams::default(),
            77,
            0..1,
            Pacing::RealTime { speed: 0.5 },
            SourceOptions::default(),
        )
        .unwrap()
    };
    let (stop_tx, stop) = watch::channel(false);
    let first = tokio::spawn(run(
        agent(EdgeMode::Collect, false),
        slow(),
        wiring(Some(keeps), None, Duration::ZERO),
        stop.clone(),
    ));
    let second = run(
        agent(EdgeMode::Collect, false),
        slow(),
        wiring(Some(yields), None, Duration::ZERO),
        stop,
    )
    .await;
    let other = second.contested.expect("the later instance stops");
    assert_eq!(other.instance.as_deref(), Some("a1"));
    assert_eq!(
        (other.store.as_str(), other.robot.as_str()),
        ("store-a", "robot-1")
    );
    assert!(
        !first.is_finished(),
        "the instance that keeps the id goes on"
    );
    stop_tx.send(true).unwrap();
    let first = first.await.unwrap();
    assert!(first.contested.is_none(), "{:?}", first.contested);
}
