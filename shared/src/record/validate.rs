//! The rules a record must keep beyond its JSON shape, each reported as a
//! [`Problem`] naming the line and field.

use std::collections::HashSet;

use super::{
    Action, Actor, Formation, FormationKind, Problem, Session, SessionHeader, Source, SpatialState,
};
use crate::ids;

/// Every problem of a parsed record; empty when it is valid. Lines are
/// numbered as in the JSONL file: the header is line 1, action `i` is line
/// `i + 2`.
pub fn validate(session: &Session) -> Vec<Problem> {
    let mut out = Vec::new();
    let h = &session.header;
    header(h, &mut out);
    let known: HashSet<&str> = h.landmarks.iter().map(String::as_str).collect();
    let mut prev_t = f64::NEG_INFINITY;
    for (i, a) in session.actions.iter().enumerate() {
        let mut p = |field: &str, msg: String| out.push(Problem::new(i + 2, field, msg));
        if !a.t.is_finite() {
            p(
                "t",
                format!("expected a finite time in seconds, found {}", a.t),
            );
        } else {
            if a.t < prev_t {
                p(
                    "t",
                    format!("time goes backwards: {} after {}", a.t, prev_t),
                );
            }
            if h.started.is_finite() && h.ended.is_finite() && (a.t < h.started || a.t > h.ended) {
                p(
                    "t",
                    format!(
                        "expected a time within the session [{}, {}], found {}",
                        h.started, h.ended, a.t
                    ),
                );
            }
            prev_t = prev_t.max(a.t);
        }
        action(h, &known, a, &mut p);
    }
    out
}

fn header(h: &SessionHeader, out: &mut Vec<Problem>) {
    let mut p = |field: &str, msg: String| out.push(Problem::new(1, field, msg));
    if let Err(e) = ids::check_session(&h.session) {
        p("session", e.to_string());
    }
    if let Err(e) = ids::check_chunk("store", &h.store) {
        p("store", e.to_string());
    }
    match (&h.robot, h.source) {
        (Some(r), _) => {
            if let Err(e) = ids::check_chunk("robot", r) {
                p("robot", e.to_string());
            }
        }
        (None, Source::HumanRobot) => p(
            "robot",
            "a human-robot session names the robot that served; found null".into(),
        ),
        (None, Source::HumanHuman) => {}
    }
    for (field, v) in [("started", h.started), ("ended", h.ended)] {
        if !v.is_finite() {
            p(
                field,
                format!("expected a finite time in seconds, found {v}"),
            );
        }
    }
    if h.started > h.ended {
        p(
            "ended",
            format!(
                "expected a time at or after started ({}), found {}",
                h.started, h.ended
            ),
        );
    }
    if h.landmarks.is_empty() {
        p(
            "landmarks",
            "expected at least one landmark, found an empty list".into(),
        );
    }
    let mut seen = HashSet::new();
    for (i, l) in h.landmarks.iter().enumerate() {
        if let Err(e) = ids::check_snake("landmark", l) {
            p(&format!("landmarks[{i}]"), e.to_string());
        }
        if !seen.insert(l) {
            p(
                &format!("landmarks[{i}]"),
                format!("landmark {l:?} is listed twice"),
            );
        }
    }
}

fn action(h: &SessionHeader, known: &HashSet<&str>, a: &Action, p: &mut impl FnMut(&str, String)) {
    if a.actor == Actor::Robot && h.source == Source::HumanHuman {
        p(
            "actor",
            "expected customer or shopkeeper in a human-human session, found robot".into(),
        );
    }
    match &a.speech {
        Some(s) => {
            if s.text.trim().is_empty() {
                p(
                    "speech.text",
                    "expected the recognized text, found an empty string (use \"speech\": null)"
                        .into(),
                );
            }
            for (i, k) in s.keywords.iter().flatten().enumerate() {
                if k.trim().is_empty() {
                    p(
                        &format!("speech.keywords[{i}]"),
                        "expected a keyword, found an empty string".into(),
                    );
                }
            }
        }
        None if !a.moved => p(
            "speech",
            "an action is an utterance or the start of a move: expected speech, or moved = true"
                .into(),
        ),
        None => {}
    }
    spatial("customer", &a.customer, known, p);
    spatial("shopkeeper", &a.shopkeeper, known, p);
    let own = if a.actor == Actor::Customer {
        ("customer", &a.customer)
    } else {
        ("shopkeeper", &a.shopkeeper)
    };
    if a.moved && !own.1.is_moving() {
        p(
            own.0,
            format!(
                "moved = true starts a movement: expected the {} to be moving (at = null, from set)",
                a.actor.as_str()
            ),
        );
    }
    formation("formation", &a.formation, known, p);
    match (&a.target_formation, a.actor) {
        (Some(_), Actor::Customer) => p(
            "target_formation",
            "expected null on a customer action (it belongs to clerk actions)".into(),
        ),
        (Some(f), _) => formation("target_formation", f, known, p),
        (None, _) => {}
    }
}

fn spatial(who: &str, s: &SpatialState, known: &HashSet<&str>, p: &mut impl FnMut(&str, String)) {
    match (&s.at, &s.from, &s.to) {
        (Some(_), None, None) | (None, Some(_), _) => {}
        (Some(_), _, _) => p(
            who,
            "stopped (at set) expects from and to to be null".into(),
        ),
        (None, None, _) => p(
            who,
            "expected at (stopped) or from (moving), found neither".into(),
        ),
    }
    for (key, l) in s.landmarks() {
        if !known.contains(l) {
            p(
                &format!("{who}.{key}"),
                format!("landmark {l:?} is not in the header's landmarks"),
            );
        }
    }
}

fn formation(field: &str, f: &Formation, known: &HashSet<&str>, p: &mut impl FnMut(&str, String)) {
    match (f.kind, &f.target) {
        (FormationKind::PresentObject, None) => p(
            &format!("{field}.target"),
            "present_object expects the product as target, found null".into(),
        ),
        (FormationKind::PresentObject, Some(t)) if !known.contains(t.as_str()) => p(
            &format!("{field}.target"),
            format!("landmark {t:?} is not in the header's landmarks"),
        ),
        (k, Some(t)) if k != FormationKind::PresentObject => p(
            &format!("{field}.target"),
            format!("{} has no target, expected null, found {t:?}", k.as_str()),
        ),
        _ => {}
    }
}
