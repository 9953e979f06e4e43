//! The two Foxglove message types a session log uses, as JSON with JSON
//! schemas (`foxglove.SceneUpdate` for the 3D panel, `foxglove.Log` for
//! the log panel). Foxglove recognizes them by schema name; the schemas
//! below are the subset of the published ones that we fill, so the
//! `mcap` tools can still validate the messages. Written by hand: the
//! `foxglove` crate would bring its own websocket and protobuf stack for
//! two small structs.

use serde::Serialize;
use serde::ser::{SerializeMap, SerializeSeq};
use serde_json::{Value, json};

/// The schema name Foxglove's 3D panel recognizes.
pub const SCENE_SCHEMA: &str = "foxglove.SceneUpdate";
/// The schema name Foxglove's log panel recognizes.
pub const LOG_SCHEMA: &str = "foxglove.Log";

/// Log levels of `foxglove.Log`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Ordinary events (speech, decisions, commands).
    Info = 2,
    /// Something went wrong in the agent; the visit goes on.
    Warning = 3,
}

/// A filled marker: what a person, the robot or a display looks like.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Stable across frames, so Foxglove moves the marker instead of adding one.
    pub id: String,
    /// Metres, shop frame.
    pub x: f64,
    /// Metres, shop frame.
    pub y: f64,
    /// Heading, radians.
    pub theta: f64,
    /// Colour, each in 0..=1 (role colours: customer blue, clerk green, robot orange).
    pub rgba: [f64; 4],
    /// Shown beside the marker.
    pub label: String,
    /// Cylinders for people and robots, cubes for furniture.
    pub person: bool,
}

fn time(t: f64) -> Value {
    let t = t.max(0.0);
    let sec = t.floor();
    json!({"sec": sec as u64, "nsec": ((t - sec) * 1e9) as u64})
}

/// One `foxglove.SceneUpdate` with an entity per marker in frame `map`.
/// `lifetime` 0 keeps the entities until replaced (the store's furniture).
/// Typed and borrowed rather than a JSON tree: the visit-log writer makes
/// one for 30 tracked people five times a second, and building the tree
/// (a map and its allocations per field) was most of the writer's time,
/// enough that a fast replay filled its queue and the decisions waited.
pub fn scene(t: f64, markers: &[Marker], lifetime: f64) -> SceneUpdate<'_> {
    SceneUpdate {
        t,
        markers,
        lifetime,
    }
}

/// A `foxglove.SceneUpdate` as [`scene`] fills it; serializes to the
/// JSON that `scene_schema` describes.
#[derive(Debug, Clone, Copy)]
pub struct SceneUpdate<'a> {
    t: f64,
    markers: &'a [Marker],
    lifetime: f64,
}

#[derive(Serialize)]
struct Time {
    sec: u64,
    nsec: u64,
}

impl Time {
    fn of(t: f64) -> Time {
        let t = t.max(0.0);
        let sec = t.floor();
        Time {
            sec: sec as u64,
            nsec: ((t - sec) * 1e9) as u64,
        }
    }
}

#[derive(Serialize)]
struct Xyz {
    x: f64,
    y: f64,
    z: f64,
}

#[derive(Serialize)]
struct Quat {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

#[derive(Serialize)]
struct Pose {
    position: Xyz,
    orientation: Quat,
}

impl Pose {
    fn of(x: f64, y: f64, z: f64, theta: f64) -> Pose {
        let h = theta / 2.0;
        Pose {
            position: Xyz { x, y, z },
            orientation: Quat {
                x: 0.0,
                y: 0.0,
                z: h.sin(),
                w: h.cos(),
            },
        }
    }
}

#[derive(Serialize)]
struct Rgba {
    r: f64,
    g: f64,
    b: f64,
    a: f64,
}

impl Rgba {
    fn of(c: [f64; 4]) -> Rgba {
        Rgba {
            r: c[0],
            g: c[1],
            b: c[2],
            a: c[3],
        }
    }
}

#[derive(Serialize)]
struct Shape {
    pose: Pose,
    size: Xyz,
    color: Rgba,
    #[serde(skip_serializing_if = "Option::is_none")]
    bottom_scale: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    top_scale: Option<f64>,
}

#[derive(Serialize)]
struct Text<'a> {
    pose: Pose,
    billboard: bool,
    font_size: f64,
    scale_invariant: bool,
    color: Rgba,
    text: &'a str,
}

/// A field that is always an empty list.
struct Empty;

impl Serialize for Empty {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_seq(Some(0))?.end()
    }
}

#[derive(Serialize)]
struct Entity<'a> {
    timestamp: Time,
    frame_id: &'static str,
    id: &'a str,
    lifetime: Time,
    frame_locked: bool,
    metadata: Empty,
    arrows: Empty,
    cubes: Vec<Shape>,
    spheres: Empty,
    cylinders: Vec<Shape>,
    lines: Empty,
    triangles: Empty,
    texts: [Text<'a>; 1],
    models: Empty,
}

fn entity(t: f64, m: &Marker, lifetime: f64) -> Entity<'_> {
    let (h, size) = if m.person {
        (
            1.6,
            Xyz {
                x: 0.5,
                y: 0.5,
                z: 1.6,
            },
        )
    } else {
        (
            1.0,
            Xyz {
                x: 0.8,
                y: 0.5,
                z: 1.0,
            },
        )
    };
    let shape = Shape {
        pose: Pose::of(m.x, m.y, h / 2.0, m.theta),
        size,
        color: Rgba::of(m.rgba),
        bottom_scale: m.person.then_some(1.0),
        top_scale: m.person.then_some(0.6),
    };
    let (cubes, cylinders) = if m.person {
        (Vec::new(), vec![shape])
    } else {
        (vec![shape], Vec::new())
    };
    Entity {
        timestamp: Time::of(t),
        frame_id: "map",
        id: &m.id,
        lifetime: Time::of(lifetime),
        frame_locked: false,
        metadata: Empty,
        arrows: Empty,
        cubes,
        spheres: Empty,
        cylinders,
        lines: Empty,
        triangles: Empty,
        texts: [Text {
            pose: Pose::of(m.x, m.y, h + 0.3, 0.0),
            billboard: true,
            font_size: 14.0,
            scale_invariant: true,
            color: Rgba::of([1.0, 1.0, 1.0, 1.0]),
            text: &m.label,
        }],
        models: Empty,
    }
}

impl Serialize for SceneUpdate<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(2))?;
        map.serialize_entry("deletions", &Empty)?;
        map.serialize_entry("entities", &Entities(*self))?;
        map.end()
    }
}

struct Entities<'a>(SceneUpdate<'a>);

impl Serialize for Entities<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let SceneUpdate {
            t,
            markers,
            lifetime,
        } = self.0;
        s.collect_seq(markers.iter().map(|m| entity(t, m, lifetime)))
    }
}

/// One `foxglove.Log` line; `name` is who speaks or decides.
pub fn log(t: f64, level: Level, name: &str, message: &str) -> Value {
    json!({
        "timestamp": time(t),
        "level": level as u8,
        "message": message,
        "name": name,
        "file": "",
        "line": 0,
    })
}

fn object(props: Value, required: &[&str]) -> Value {
    json!({"type": "object", "properties": props, "required": required})
}

fn time_schema() -> Value {
    object(
        json!({"sec": {"type": "integer"}, "nsec": {"type": "integer"}}),
        &["sec", "nsec"],
    )
}

fn pose_schema() -> Value {
    let n = json!({"type": "number"});
    let xyz = object(json!({"x": n, "y": n, "z": n}), &["x", "y", "z"]);
    let q = object(
        json!({"x": n, "y": n, "z": n, "w": n}),
        &["x", "y", "z", "w"],
    );
    object(
        json!({"position": xyz, "orientation": q}),
        &["position", "orientation"],
    )
}

/// The subset of `foxglove.SceneUpdate` that [`scene`] fills, so MCAP tools can validate it.
pub fn scene_schema() -> Value {
    let n = json!({"type": "number"});
    let rgba = object(
        json!({"r": n, "g": n, "b": n, "a": n}),
        &["r", "g", "b", "a"],
    );
    let size = object(json!({"x": n, "y": n, "z": n}), &["x", "y", "z"]);
    let prim = object(
        json!({"pose": pose_schema(), "size": size, "color": rgba}),
        &["pose", "size", "color"],
    );
    let text = object(
        json!({"pose": pose_schema(), "billboard": {"type": "boolean"},
               "font_size": n, "scale_invariant": {"type": "boolean"},
               "color": rgba, "text": {"type": "string"}}),
        &["pose", "text"],
    );
    let list = |item: &Value| json!({"type": "array", "items": item});
    let any = json!({"type": "array"});
    let entity = object(
        json!({
            "timestamp": time_schema(), "frame_id": {"type": "string"},
            "id": {"type": "string"}, "lifetime": time_schema(),
            "frame_locked": {"type": "boolean"}, "metadata": any,
            "arrows": any, "cubes": list(&prim), "spheres": any,
            "cylinders": list(&prim), "lines": any, "triangles": any,
            "texts": list(&text), "models": any,
        }),
        &["timestamp", "frame_id", "id"],
    );
    let mut s = object(
        json!({"deletions": any, "entities": list(&entity)}),
        &["entities"],
    );
    s["title"] = json!(SCENE_SCHEMA);
    s
}

/// The subset of `foxglove.Log` that [`log`] fills.
pub fn log_schema() -> Value {
    let mut s = object(
        json!({
            "timestamp": time_schema(),
            "level": {"type": "integer", "minimum": 0, "maximum": 5},
            "message": {"type": "string"}, "name": {"type": "string"},
            "file": {"type": "string"}, "line": {"type": "integer"},
        }),
        &["timestamp", "level", "message"],
    );
    s["title"] = json!(LOG_SCHEMA);
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scene as a JSON tree, as it was built before [`SceneUpdate`]:
    /// the typed form must write the same bytes.
    fn scene_tree(t: f64, markers: &[Marker], lifetime: f64) -> Value {
        let entities: Vec<Value> = markers
            .iter()
            .map(|m| {
                let (h, size) = if m.person {
                    (1.6, json!({"x": 0.5, "y": 0.5, "z": 1.6}))
                } else {
                    (1.0, json!({"x": 0.8, "y": 0.5, "z": 1.0}))
                };
                let shape = json!({
                    "pose": pose(m.x, m.y, h / 2.0, m.theta),
                    "size": size,
                    "color": color(m.rgba),
                });
                let (mut cyl, mut cubes) = (Vec::new(), Vec::new());
                if m.person {
                    let mut c = shape;
                    c["bottom_scale"] = json!(1.0);
                    c["top_scale"] = json!(0.6);
                    cyl.push(c);
                } else {
                    cubes.push(shape);
                }
                json!({
                    "timestamp": time(t), "frame_id": "map", "id": m.id,
                    "lifetime": time(lifetime), "frame_locked": false,
                    "metadata": [], "arrows": [], "cubes": cubes, "spheres": [],
                    "cylinders": cyl, "lines": [], "triangles": [],
                    "texts": [{
                        "pose": pose(m.x, m.y, h + 0.3, 0.0), "billboard": true,
                        "font_size": 14.0, "scale_invariant": true,
                        "color": color([1.0, 1.0, 1.0, 1.0]), "text": m.label,
                    }],
                    "models": [],
                })
            })
            .collect();
        json!({"deletions": [], "entities": entities})
    }

    fn pose(x: f64, y: f64, z: f64, theta: f64) -> Value {
        let h = theta / 2.0;
        json!({
            "position": {"x": x, "y": y, "z": z},
            "orientation": {"x": 0.0, "y": 0.0, "z": h.sin(), "w": h.cos()},
        })
    }

    fn color(c: [f64; 4]) -> Value {
        json!({"r": c[0], "g": c[1], "b": c[2], "a": c[3]})
    }

    #[test]
    fn the_typed_scene_writes_the_bytes_of_the_json_tree() {
        let markers = [
            Marker {
                id: "person/c1".into(),
                x: 1.25,
                y: -2.5,
                theta: 0.7,
                rgba: [0.2, 0.4, 1.0, 1.0],
                label: "customer \"c1\"".into(),
                person: true,
            },
            Marker {
                id: "display/d1".into(),
                x: 3.0,
                y: 0.1,
                theta: -1.9,
                rgba: [0.5, 0.5, 0.5, 0.8],
                label: "d1".into(),
                person: false,
            },
        ];
        for (t, life) in [(0.0, 0.0), (12.345, 0.3), (-1.0, 1.5)] {
            let typed = serde_json::to_vec(&scene(t, &markers, life)).unwrap();
            let tree = serde_json::to_vec(&scene_tree(t, &markers, life)).unwrap();
            assert_eq!(
                String::from_utf8(typed).unwrap(),
                String::from_utf8(tree).unwrap()
            );
        }
        let none = serde_json::to_vec(&scene(1.0, &[], 0.0)).unwrap();
        assert_eq!(none, br#"{"deletions":[],"entities":[]}"#);
    }

    #[test]
    fn times_split_into_seconds_and_nanoseconds() {
        assert_eq!(time(12.25), json!({"sec": 12, "nsec": 250_000_000}));
        assert_eq!(time(-1.0), json!({"sec": 0, "nsec": 0}));
    }

    #[test]
    fn a_person_is_a_labelled_cylinder_in_the_map_frame() {
        let m = Marker {
            id: "c1".into(),
            x: 1.0,
            y: 2.0,
            theta: std::f64::consts::PI,
            rgba: [0.2, 0.4, 1.0, 1.0],
            label: "customer".into(),
            person: true,
        };
        let s = serde_json::to_value(scene(3.5, &[m], 0.2)).unwrap();
        let e = &s["entities"][0];
        assert_eq!(e["frame_id"], "map");
        assert_eq!(e["cylinders"].as_array().unwrap().len(), 1);
        assert_eq!(e["cubes"].as_array().unwrap().len(), 0);
        assert_eq!(e["texts"][0]["text"], "customer");
        let w = e["cylinders"][0]["pose"]["orientation"]["w"]
            .as_f64()
            .unwrap();
        assert!(w.abs() < 1e-9, "a half turn about z");
        assert_eq!(log(1.0, Level::Warning, "agent", "x")["level"], 3);
    }
}
