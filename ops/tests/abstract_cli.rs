//! `hri abstract` and the abstraction it wires: records from simulated
//! sensor logs validate and agree with the simulator's own records, the
//! calibration file round-trips, malformed messages do not break it.

use std::io::Cursor;
use std::path::Path;
use std::process::Command;

use hri_edge::log::parse_log;
use hri_edge::{Pacing, ReplaySource, SourceOptions};
use hri_policies::abstraction::{
    AbstractParams, AbstractionReport, SessionLog, StoreCalibration, abstract_session,
};
use hri_policies::motion::MotionConfig;
use hri_shared::config::StoreLayout;
use hri_shared::record::{self, Session};
use hri_shared::sensor::SensorLogWriter;
use hri_shared::sensor::Topic;
use hri_sim::human_session;
use hri_sim::write_mcap;
use hri_sim::{Interpreter, SimParams};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn store() -> StoreLayout {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/stores/store-a.toml");
    StoreLayout::load(&p).expect("store layout")
}

/// Visit `index` of `seed`: its MCAP bytes and the simulator's record.
fn simulate(store: &StoreLayout, seed: u64, index: u64) -> (Vec<u8>, Session) {
    let params = SimParams::default();
    let interp = Interpreter::new(&store.catalog);
    let o = human_session(store, &params, &interp, seed, index, true);
    let mut buf = Cursor::new(Vec::new());
    write_mcap(o.log.as_ref().unwrap(), &params.tracker, &mut buf).unwrap();
    (buf.into_inner(), o.session)
}

fn read(bytes: &[u8]) -> SessionLog {
    let src = ReplaySource::new(
        parse_log(bytes).unwrap(),
        Pacing::Fast,
        SourceOptions::default(),
    );
    let mut log = SessionLog::default();
    src.for_each(|m| log.push(&m));
    log
}

fn calibrate(store: &StoreLayout, n: u64) -> StoreCalibration {
    let logs: Vec<SessionLog> = (0..n).map(|i| read(&simulate(store, 1, i).0)).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    StoreCalibration::fit(store, &logs, &MotionConfig::default(), &mut rng).unwrap()
}

#[test]
fn held_out_records_validate_and_agree_with_the_simulator() {
    let store = store();
    let cal = calibrate(&store, 8);
    let mut report = AbstractionReport::default();
    for i in 0..5 {
        let (bytes, truth) = simulate(&store, 2, i);
        let out = abstract_session(&read(&bytes), &cal, &AbstractParams::default()).unwrap();
        let problems = record::validate(&out.session);
        assert!(problems.is_empty(), "session {i}: {problems:?}");
        assert_eq!(out.session.header.session, truth.header.session);
        report.add(&out, &truth, 1.0, 3.0);
    }
    let (p, r) = (report.precision().unwrap(), report.recall().unwrap());
    let f = report.formation.accuracy().unwrap();
    let m = report.target_hit_rate().unwrap();
    eprintln!("precision {p:.3} recall {r:.3} formation {f:.3} target {m:.3}");
    // Floors a little below what this test measured (precision 1.000,
    // recall 0.956, formation 0.979, motion target 0.704).
    assert!(p > 0.95 && r > 0.9, "precision {p}, recall {r}");
    assert!(f > 0.9, "formation {f}");
    assert!(m > 0.6, "motion target {m}");
    let speech = report.table().find(|(n, _)| *n == "speech.text").unwrap().1;
    assert!(speech.share().unwrap() > 0.95);
}

#[test]
fn calibration_round_trips_through_its_file() {
    let store = store();
    let cal = calibrate(&store, 3);
    let back = StoreCalibration::from_json(&cal.to_json(), "store-a").unwrap();
    assert_eq!(back, cal);
    assert!(StoreCalibration::from_json(&cal.to_json(), "store-b").is_err());
    assert!(StoreCalibration::from_json(b"{\"format\":\"x\"}", "store-a").is_err());
}

#[test]
fn malformed_messages_are_skipped_and_the_rest_abstracted() {
    let store = store();
    let cal = calibrate(&store, 3);
    let (bytes, _) = simulate(&store, 2, 0);
    let clean = parse_log(&bytes).unwrap();
    let mut w = SensorLogWriter::new(Cursor::new(Vec::new())).unwrap();
    let garbage: [&[u8]; 5] = [
        b"{\"t\":",
        b"{\"t\":NaN,\"people\":[]}",
        b"{\"t\":1,\"people\":[{\"id\":\"1\",\"role\":\"cat\",\"x\":0,\"y\":0,\"theta\":0}]}",
        b"{\"t\":1e12,\"people\":[]}",
        b"\xff\xfe",
    ];
    for (k, e) in clean.entries.iter().enumerate() {
        let topic = Topic::from_name(&e.topic).unwrap();
        w.write_raw(topic, e.log_time, &e.data).unwrap();
        if k % 50 == 0 {
            w.write_raw(Topic::Tracks, e.log_time, garbage[k / 50 % garbage.len()])
                .unwrap();
            let far = format!(
                "{{\"t\":{},\"people\":[{{\"id\":\"1\",\"role\":\"customer\",\"x\":900,\"y\":0,\"theta\":0}}]}}",
                e.log_time as f64 * 1e-9 + 1e-4
            );
            w.write_raw(Topic::Tracks, e.log_time, far.as_bytes())
                .unwrap();
        }
    }
    let dirty = w.finish().unwrap().into_inner();
    let out = abstract_session(&read(&dirty), &cal, &AbstractParams::default()).unwrap();
    assert!(record::validate(&out.session).is_empty());
    assert!(out.session.actions.len() > 10);
    // No track at all, or no session event: an error, not a panic.
    let mut empty = SessionLog::default();
    assert!(abstract_session(&empty, &cal, &AbstractParams::default()).is_err());
    empty.session = Some("store-a/x/1".into());
    assert!(abstract_session(&empty, &cal, &AbstractParams::default()).is_err());
}

#[test]
fn the_command_fits_saves_reloads_and_compares() {
    let store = store();
    let dir = tempfile::tempdir().unwrap();
    let logs = dir.path().join("logs");
    std::fs::create_dir_all(&logs).unwrap();
    for i in 0..3 {
        let (bytes, truth) = simulate(&store, 1, i);
        std::fs::write(logs.join(format!("{i:05}.mcap")), bytes).unwrap();
        record::write_session_file(&logs.join(format!("{i:05}.jsonl")), &truth).unwrap();
    }
    let cal = dir.path().join("cal.json");
    let run = |args: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_hri"))
            .arg("abstract")
            .args(["--store", store_path().as_str()])
            .args(args)
            .output()
            .unwrap();
        let out = String::from_utf8_lossy(&o.stdout).into_owned();
        assert!(
            o.status.success(),
            "{out}{}",
            String::from_utf8_lossy(&o.stderr)
        );
        out
    };
    let (l, c) = (logs.to_str().unwrap(), cal.to_str().unwrap());
    let o1 = dir.path().join("o1");
    let o2 = dir.path().join("o2");
    run(&[
        l,
        "--fit-calibration",
        "--calibration",
        c,
        "--out",
        o1.to_str().unwrap(),
    ]);
    let text = run(&[
        l,
        "--calibration",
        c,
        "--out",
        o2.to_str().unwrap(),
        "--compare-with",
        l,
    ]);
    assert!(text.contains("3 records written"), "{text}");
    assert!(text.contains("formation of matched actions"), "{text}");
    assert!(text.contains("target_formation"), "{text}");
    for i in 0..3 {
        let name = format!("{i:05}.jsonl");
        let a = std::fs::read(o1.join(&name)).unwrap();
        assert_eq!(a, std::fs::read(o2.join(&name)).unwrap(), "{name}");
    }
    // Without a calibration to load or fit, the command says what to give.
    let o = Command::new(env!("CARGO_BIN_EXE_hri"))
        .args(["abstract", "--store", store_path().as_str(), l, "--out"])
        .arg(dir.path().join("o3"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--calibration"));
}

fn store_path() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/stores/store-a.toml")
        .to_string_lossy()
        .into_owned()
}
