use super::*;

fn frame(t: f64, people: &[(&str, f64, f64)]) -> SensorMessage {
    SensorMessage::Tracks(TrackFrame {
        t,
        people: people
            .iter()
            .map(|&(id, x, y)| TrackedPerson {
                id: id.to_owned(),
                role: Role::Customer,
                x,
                y,
                theta: 0.0,
            })
            .collect(),
    })
}

fn reason(topic: &str, body: &str) -> SkipReason {
    match decode(topic, body.as_bytes()) {
        Ok(m) => panic!("{body} decoded as {m:?}"),
        Err(e) => e.reason(),
    }
}

#[test]
fn spec_bodies_decode_and_encode_back() {
    let cases = [
        (
            TOPIC_SESSION,
            r#"{"t":1.5,"event":"begin","session":"s-a/1","store":"s-a"}"#,
        ),
        (
            TOPIC_TRACKS,
            r#"{"t":2.0,"people":[{"id":"7","role":"shopkeeper","x":1.0,"y":-2.5,"theta":3.0}]}"#,
        ),
        (
            TOPIC_SPEECH,
            r#"{"t_start":3.0,"t_end":4.25,"speaker":"7","role":"robot","text":"hello"}"#,
        ),
        (
            TOPIC_TRUTH,
            r#"{"t":4.25,"speaker":"7","intent":"greet","topic":null,"product":"nikon","clean_text":"hello"}"#,
        ),
    ];
    for (topic, body) in cases {
        let m = decode(topic, body.as_bytes()).unwrap();
        assert_eq!(m.topic().name(), topic);
        assert_eq!(String::from_utf8(m.to_json()).unwrap(), body);
    }
}

#[test]
fn each_malformation_has_its_reason() {
    let tracks = |p: &str| format!(r#"{{"t":1.0,"people":[{p}]}}"#);
    assert_eq!(reason(TOPIC_TRACKS, "{\"t\":1.0,"), SkipReason::BadJson);
    assert_eq!(reason(TOPIC_TRACKS, ""), SkipReason::BadJson);
    assert_eq!(
        reason(TOPIC_TRACKS, r#"{"t":1,"people":[]} x"#),
        SkipReason::BadJson
    );
    assert_eq!(
        reason(TOPIC_TRACKS, r#"{"t":NaN,"people":[]}"#),
        SkipReason::NonFinite
    );
    assert_eq!(
        reason(TOPIC_TRACKS, r#"{"t":1e999,"people":[]}"#),
        SkipReason::NonFinite
    );
    let bad_role = tracks(r#"{"id":"1","role":"cat","x":0,"y":0,"theta":0}"#);
    assert_eq!(reason(TOPIC_TRACKS, &bad_role), SkipReason::UnknownRole);
    let no_theta = tracks(r#"{"id":"1","role":"robot","x":0,"y":0}"#);
    assert_eq!(reason(TOPIC_TRACKS, &no_theta), SkipReason::MissingField);
    assert_eq!(
        reason(
            TOPIC_SESSION,
            r#"{"t":1,"event":"pause","session":"a","store":"b"}"#
        ),
        SkipReason::BadField
    );
    assert_eq!(
        reason(TOPIC_TRACKS, r#"{"t":"noon","people":[]}"#),
        SkipReason::BadField
    );
    assert_eq!(
        reason(TOPIC_TRACKS, r#"{"t":-1,"people":[]}"#),
        SkipReason::TimeOutOfRange
    );
    assert_eq!(
        reason(
            TOPIC_SPEECH,
            r#"{"t_start":5,"t_end":4,"speaker":"1","role":"customer","text":""}"#
        ),
        SkipReason::BadField
    );
    assert_eq!(reason("/hri/other", "{}"), SkipReason::UnknownTopic);
}

#[test]
fn errors_name_the_field_and_what_was_expected() {
    let body = r#"{"t":1.0,"people":[{"id":"1","role":"robot","x":0,"y":0,"theta":0},{"id":"2","role":"cat","x":0,"y":0,"theta":0}]}"#;
    let e = decode(TOPIC_TRACKS, body.as_bytes())
        .unwrap_err()
        .to_string();
    assert!(e.contains("people[1].role"), "{e}");
    assert!(e.contains("\"cat\"") && e.contains("shopkeeper"), "{e}");
    let e = decode(
        TOPIC_SPEECH,
        br#"{"t_start":1,"t_end":2,"role":"robot","text":""}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("missing field `speaker`"), "{e}");
    let e = decode(
        TOPIC_TRACKS,
        br#"{"t":1,"people":[{"id":"1","role":"robot","x":NaN}]}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("NaN") && e.contains("line 1"), "{e}");
}

#[test]
fn nan_inside_a_string_is_text_not_a_number() {
    let body = r#"{"t_start":1,"t_end":2,"speaker":"1","role":"customer","text":"NaN \"Infinity"}"#;
    let m = decode(TOPIC_SPEECH, body.as_bytes()).unwrap();
    assert!(matches!(m, SensorMessage::Speech(s) if s.text == "NaN \"Infinity"));
}

#[test]
fn extra_fields_are_ignored_and_truth_options_may_be_absent() {
    let body = r#"{"t":1,"speaker":"1","intent":"greet","clean_text":"hi","mood":"happy"}"#;
    let m = decode(TOPIC_TRUTH, body.as_bytes()).unwrap();
    assert!(matches!(m, SensorMessage::Truth(t) if t.topic.is_none() && t.product.is_none()));
}

#[test]
fn sanitizer_rejects_backwards_time_per_topic_only() {
    let mut s = Sanitizer::default();
    s.accept(frame(2.0, &[])).unwrap();
    let e = s.accept(frame(1.0, &[])).unwrap_err();
    assert_eq!(e.reason(), SkipReason::TimeBackwards);
    // Another topic has its own clock; an equal time is not backwards.
    let speech = SensorMessage::Speech(SpeechEvent {
        t_start: 0.5,
        t_end: 1.0,
        speaker: "1".into(),
        role: Role::Customer,
        text: "hi".into(),
    });
    s.accept(speech).unwrap();
    s.accept(frame(2.0, &[])).unwrap();
    assert_eq!(s.stats().accepted(Topic::Tracks), 2);
    assert_eq!(s.stats().accepted(Topic::Speech), 1);
    assert_eq!(s.stats().skipped(SkipReason::TimeBackwards), 1);
}

#[test]
fn sanitizer_rejects_duplicates_jumps_and_nan_structs() {
    let mut s = Sanitizer::default();
    let dup = s.accept(frame(1.0, &[("a", 0.0, 0.0), ("a", 1.0, 1.0)]));
    assert!(matches!(dup, Err(SensorError::DuplicateId { ref id, .. }) if id == "a"));
    s.accept(frame(1.0, &[("a", 0.0, 0.0)])).unwrap();
    // 0.05 s later, 30 m away: nobody runs 600 m/s.
    let jump = s.accept(frame(1.05, &[("a", 30.0, 0.0)])).unwrap_err();
    assert_eq!(jump.reason(), SkipReason::Jump);
    // The track restarted at the new place: the next frame is fine.
    s.accept(frame(1.10, &[("a", 30.1, 0.0)])).unwrap();
    // A walk of 1.4 m/s is fine.
    s.accept(frame(2.10, &[("a", 31.5, 0.0)])).unwrap();
    let far = s.accept(frame(2.15, &[("b", 5000.0, 0.0)])).unwrap_err();
    assert_eq!(far.reason(), SkipReason::Jump);
    let nan = s.accept(frame(2.2, &[("a", f64::NAN, 0.0)])).unwrap_err();
    assert_eq!(nan.reason(), SkipReason::NonFinite);
    assert!(nan.to_string().contains("people[0].x"), "{nan}");
    let st = s.stats();
    assert_eq!(st.accepted(Topic::Tracks), 3);
    assert_eq!(st.skipped(SkipReason::DuplicateId), 1);
    assert_eq!(st.skipped(SkipReason::Jump), 2);
    assert_eq!(st.total_skipped(), 4);
}

#[test]
fn a_vanished_person_is_counted_not_rejected() {
    let mut s = Sanitizer::default();
    s.accept(frame(1.0, &[("a", 0.0, 0.0), ("b", 1.0, 0.0)]))
        .unwrap();
    s.accept(frame(1.05, &[("a", 0.0, 0.0)])).unwrap();
    s.accept(frame(1.10, &[])).unwrap();
    // Back after a dropout, somewhere plausible.
    s.accept(frame(3.0, &[("b", 2.0, 0.0)])).unwrap();
    assert_eq!(s.stats().vanished, 2);
    assert_eq!(s.stats().total_skipped(), 0);
}

#[test]
fn stats_serialize_as_named_counts() {
    let mut s = Sanitizer::default();
    s.accept(frame(1.0, &[])).unwrap();
    let _ = s.decode(TOPIC_TRACKS, b"oops");
    s.ignore(Topic::Truth);
    let v = serde_json::to_value(s.stats()).unwrap();
    assert_eq!(
        v,
        serde_json::json!({"accepted": {"tracks": 1}, "skipped": {"bad_json": 1},
            "ignored": {"truth": 1}, "vanished": 0})
    );
}

#[test]
fn schemas_require_exactly_the_fields_the_types_always_write() {
    let samples = [
        frame(1.0, &[("a", 0.0, 0.0)]),
        SensorMessage::Session(SessionEvent {
            t: 0.0,
            event: SessionEventKind::End,
            session: "s".into(),
            store: "st".into(),
        }),
        SensorMessage::Speech(SpeechEvent {
            t_start: 0.0,
            t_end: 1.0,
            speaker: "1".into(),
            role: Role::Unknown,
            text: String::new(),
        }),
        SensorMessage::Truth(TruthEvent {
            t: 0.0,
            speaker: "1".into(),
            intent: "greet".into(),
            topic: None,
            product: None,
            clean_text: String::new(),
        }),
    ];
    for m in samples {
        let schema = schema_json(m.topic());
        let body: serde_json::Value = serde_json::from_slice(&m.to_json()).unwrap();
        let props = schema["properties"].as_object().unwrap();
        let keys: Vec<&String> = body.as_object().unwrap().keys().collect();
        assert_eq!(keys, props.keys().collect::<Vec<_>>(), "{:?}", m.topic());
        for r in schema["required"].as_array().unwrap() {
            assert!(body.get(r.as_str().unwrap()).is_some());
        }
        assert_eq!(schema["title"], m.topic().schema_name());
    }
}

#[test]
fn topics_round_trip_through_names_and_streams() {
    for t in Topic::ALL {
        assert_eq!(Topic::from_name(t.name()), Some(t));
        assert_eq!(Topic::from_stream(t.stream()), Some(t));
    }
    assert_eq!(seconds_to_ns(1.5), Some(1_500_000_000));
    assert_eq!(seconds_to_ns(-1.0), None);
    assert_eq!(seconds_to_ns(f64::NAN), None);
}
