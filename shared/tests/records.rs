//! Record format: every validation rule has a fixture that breaks it, and
//! good records survive JSONL and postcard round trips byte for byte.

use std::path::{Path, PathBuf};

use hri_shared::envelope;
use hri_shared::record::{self, RecordError, Session};

fn fixture(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(p)
}

fn problems(name: &str) -> Vec<(usize, String, String)> {
    match record::read_session(&fixture(&format!("bad/{name}.jsonl"))) {
        Ok(_) => panic!("{name} should not validate"),
        Err(e) => e
            .problems()
            .iter()
            .map(|p| (p.line, p.field.clone(), p.message.clone()))
            .collect(),
    }
}

#[test]
fn each_broken_fixture_names_its_line_field_and_expectation() {
    // (fixture, line, field, part of the message)
    let cases: &[(&str, usize, &str, &str)] = &[
        ("unknown_version", 1, "record", "expected `hri.session/1`"),
        ("time_backwards", 5, "t", "time goes backwards"),
        (
            "landmark_not_in_header",
            4,
            "customer.at",
            "\"leica\" is not in the header",
        ),
        (
            "target_formation_on_customer",
            4,
            "target_formation",
            "expected null on a customer action",
        ),
        ("time_outside_session", 12, "t", "within the session"),
        ("wrong_type", 3, "moved", "expected a boolean"),
        ("missing_field", 6, "", "missing field `actor`"),
        ("unknown_actor", 6, "actor", "unknown variant `manager`"),
        ("robot_in_human_human", 5, "actor", "found robot"),
        (
            "present_object_without_target",
            7,
            "formation.target",
            "expects the product",
        ),
        (
            "stopped_with_from",
            7,
            "shopkeeper",
            "expects from and to to be null",
        ),
        (
            "nothing_happens",
            6,
            "speech",
            "expected speech, or moved = true",
        ),
        ("empty_text", 6, "speech.text", "empty string"),
        ("moved_but_stopped", 5, "shopkeeper", "to be moving"),
        ("bad_store_id", 1, "store", "contains '/'"),
        ("bad_landmark_id", 1, "landmarks[6]", "snake_case"),
        ("duplicate_landmark", 1, "landmarks[6]", "listed twice"),
        ("human_robot_without_robot", 1, "robot", "names the robot"),
        ("nan_time", 4, "t", "expected value"),
        ("overflow_time", 4, "t", "out of range"),
        ("not_json", 8, "actor", "EOF while parsing"),
        ("trailing_garbage", 8, "", "trailing characters"),
        ("empty", 1, "", "empty file"),
    ];
    let dir = fixture("bad");
    let on_disk = std::fs::read_dir(&dir).unwrap().count();
    assert_eq!(
        on_disk,
        cases.len(),
        "every fixture in {} has a case here",
        dir.display()
    );
    for &(name, line, field, msg) in cases {
        let got = problems(name);
        assert!(
            got.iter()
                .any(|(l, f, m)| *l == line && f == field && m.contains(msg)),
            "{name}: expected line {line} field {field:?} with {msg:?}, got {got:?}"
        );
    }
}

#[test]
fn the_error_message_names_the_file_and_line() {
    let path = fixture("bad/time_backwards.jsonl");
    let err = record::read_session(&path).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains(&format!("{}:5: `t`: time goes backwards", path.display())),
        "{text}"
    );
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let err = record::read_session(Path::new("/no/such/record.jsonl")).unwrap_err();
    assert!(matches!(err, RecordError::Io { .. }));
    assert!(err.to_string().starts_with("/no/such/record.jsonl: "));
}

fn good(name: &str) -> Session {
    record::read_session(&fixture(&format!("good/{name}.jsonl"))).unwrap()
}

#[test]
fn unknown_fields_are_accepted() {
    let s = good("extra_fields");
    assert_eq!(s, good("example"));
}

#[test]
fn jsonl_round_trip_is_byte_stable() {
    let s = good("example");
    let text = record::write_session(&s);
    let back = record::parse_session(&text).unwrap();
    assert_eq!(back, s);
    assert_eq!(record::write_session(&back), text);
    // Absent optional fields stay absent rather than turning into nulls.
    assert!(!text.contains("\"keywords\":null") && !text.contains("\"truth\""));
}

#[test]
fn postcard_round_trip_is_byte_stable() {
    let s = good("example");
    let bytes = envelope::encode(&s);
    let back: Session = envelope::decode(&bytes).unwrap();
    assert_eq!(back, s);
    assert_eq!(envelope::encode(&back), bytes);
}

#[test]
fn truth_survives_both_forms_and_is_stripped_on_demand() {
    let mut s = good("example");
    s.actions[2].truth = Some(record::Truth {
        intent: Some("answer".into()),
        topic: Some("storage".into()),
        product: Some("canon".into()),
        clean_text: Some("ok the canon can hold 10000 photos".into()),
        acceptable: vec![record::Meaning {
            intent: "answer".into(),
            topic: Some("storage".into()),
            product: Some("canon".into()),
        }],
        verdict: None,
    });
    let text = record::write_session(&s);
    assert_eq!(record::parse_session(&text).unwrap(), s);
    let back: Session = envelope::decode(&envelope::encode(&s)).unwrap();
    assert_eq!(back, s);
    assert!(s.without_truth().actions.iter().all(|a| a.truth.is_none()));
}

#[test]
fn folders_are_searched_for_jsonl_in_sorted_order() {
    let files = record::collect_record_files(&[fixture("good")]).unwrap();
    let names: Vec<_> = files
        .iter()
        .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["example.jsonl", "extra_fields.jsonl"]);
}

#[test]
fn atomic_write_then_read_gives_the_same_record() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a/b/session.jsonl");
    let s = good("example");
    record::write_session_file(&path, &s).unwrap();
    assert_eq!(record::read_session(&path).unwrap(), s);
    assert!(!path.with_extension("jsonl.tmp").exists());
}

#[test]
fn stats_count_actors_gaps_and_visits() {
    let mut st = record::RecordStats::default();
    st.add(&good("example"));
    use hri_shared::record::Actor;
    assert_eq!(st.sessions, 1);
    assert_eq!(st.actions[&Actor::Customer], 5);
    assert_eq!(st.actions[&Actor::Shopkeeper], 6);
    // 122.4 -> 131.9 is the only clerk action followed by a clerk action.
    assert_eq!(st.clerk_gaps.len(), 1);
    assert!((st.mean_clerk_gap().unwrap() - 9.5).abs() < 1e-9);
    assert_eq!(st.customer_visits["canon"], 1);
}

#[test]
fn formation_kinds_index_their_place_and_spell_as_the_format_says() {
    for (i, k) in record::FormationKind::ALL.into_iter().enumerate() {
        assert_eq!(k.index(), i, "{k:?}: a one-hot slot or confusion row");
        let json = serde_json::to_string(&k).expect("a kind serializes");
        assert_eq!(
            json,
            format!("\"{}\"", k.as_str()),
            "docs/session-record.md spelling"
        );
    }
}
