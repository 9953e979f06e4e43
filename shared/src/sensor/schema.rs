//! The JSON Schema (draft 2020-12) of each sensor-log channel, so Foxglove
//! and the `mcap` tools can show a log without knowing `hri`.

use serde_json::{Value, json};

use super::{Role, Topic};

/// The schema of one topic's messages, as written into MCAP schema records.
pub fn schema_json(topic: Topic) -> Value {
    let num = json!({"type": "number"});
    let st = json!({"type": "string"});
    let id = json!({"type": "string", "minLength": 1});
    let nst = json!({"type": ["string", "null"]});
    let roles: Vec<&str> = Role::ALL.iter().map(|r| r.as_str()).collect();
    let role = json!({"enum": roles});
    let (title, properties, required) = match topic {
        Topic::Session => (
            "A customer enters or leaves",
            json!({
                "t": with(&num, "seconds"),
                "event": {"enum": ["begin", "end"]},
                "session": st,
                "store": st,
            }),
            json!(["t", "event", "session", "store"]),
        ),
        Topic::Tracks => (
            "One tracker frame",
            json!({
                "t": with(&num, "seconds"),
                "people": {
                    "type": "array",
                    "items": object(
                        json!({
                            "id": id,
                            "role": role,
                            "x": with(&num, "metres, store map frame"),
                            "y": with(&num, "metres, store map frame"),
                            "theta": with(&num, "body orientation, radians"),
                        }),
                        json!(["id", "role", "x", "y", "theta"]),
                    ),
                },
            }),
            json!(["t", "people"]),
        ),
        Topic::Speech => (
            "One recognized utterance",
            json!({
                "t_start": with(&num, "seconds"),
                "t_end": with(&num, "seconds"),
                "speaker": id,
                "role": role,
                "text": with(&st, "the recognizer's hypothesis"),
            }),
            json!(["t_start", "t_end", "speaker", "role", "text"]),
        ),
        Topic::Truth => (
            "What a simulated speaker meant (evaluation only)",
            json!({
                "t": with(&num, "seconds"),
                "speaker": id,
                "intent": st,
                "topic": nst,
                "product": nst,
                "clean_text": st,
            }),
            json!(["t", "speaker", "intent", "clean_text"]),
        ),
    };
    let mut s = object(properties, required);
    if let Value::Object(m) = &mut s {
        m.insert(
            "$schema".into(),
            json!("https://json-schema.org/draft/2020-12/schema"),
        );
        m.insert("title".into(), json!(topic.schema_name()));
        m.insert("description".into(), json!(title));
    }
    s
}

fn object(properties: Value, required: Value) -> Value {
    json!({"type": "object", "properties": properties, "required": required})
}

fn with(base: &Value, description: &str) -> Value {
    let mut v = base.clone();
    if let Value::Object(m) = &mut v {
        m.insert("description".into(), json!(description));
    }
    v
}
