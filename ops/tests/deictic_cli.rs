//! Runs the real `hri deictic` on scene files and checks what it prints.

use std::path::Path;
use std::process::{Command, Output};

fn hri(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hri"))
        .args(args)
        .output()
        .expect("hri runs")
}

const SCENE: &str = r#"{"scene": "hri.deictic/1",
 "robot": {"x": 0.0, "y": 0.0, "theta": 0.0},
 "listener": {"x": 0.8, "y": -0.5},
 "referent": {"kind": "person", "id": "p7", "x": 5.72, "y": 0.0,
              "known": false, "name": null,
              "attributes": {"badge": "blue", "near": "coffee_shop"}},
 "people": [{"id": "p1", "x": 4.0, "y": 0.7}, {"id": "p2", "x": 3.0, "y": 2.0},
            {"id": "p3", "x": 4.0, "y": -2.5}, {"id": "p4", "x": 1.0, "y": 3.0},
            {"id": "p5", "x": 2.0, "y": -4.0}, {"id": "p6", "x": -2.0, "y": 1.0},
            {"id": "p7", "x": 5.72, "y": 0.0}],
 "conversation": "open",
 "params": {}}"#;

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("temp file");
    path.to_str().expect("utf-8 path").to_string()
}

#[test]
fn answers_a_scene_with_the_spec_output() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scene = write(dir.path(), "scene.json", SCENE);
    let plot = dir.path().join("curves.svg");
    let out = hri(&[
        "deictic",
        "--scene",
        &scene,
        "--plot",
        plot.to_str().expect("utf-8"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_eq!(v["choice"]["pointing"], "casual");
    assert_eq!(v["choice"]["descriptive"], true);
    assert_eq!(v["choice"]["utterance"], "the person with the blue badge");
    let rows = v["behaviours"].as_array().expect("array");
    assert_eq!(rows.len(), 6);
    let gaze = &rows[0];
    assert_eq!(gaze["pointing"], "gaze");
    assert_eq!(gaze["descriptive"], false);
    assert_eq!(gaze["d_h"], 6);
    let d_e = gaze["d_e"].as_f64().expect("number");
    assert!((d_e - 26.33).abs() < 0.005, "{d_e}");
    for key in [
        "d_t",
        "t_reaction",
        "understandability",
        "social_utility",
        "utility",
    ] {
        assert!(gaze[key].is_f64(), "{key}");
    }
    assert_eq!(rows[5]["pointing"], "precise");
    assert_eq!(rows[5]["d_h"], 2);
    let svg = std::fs::read_to_string(&plot).expect("plot written");
    assert!(svg.starts_with("<svg") && svg.matches("<polyline").count() == 6);
}

#[test]
fn baseline_points_precisely() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scene = write(dir.path(), "scene.json", SCENE);
    let out = hri(&["deictic", "--scene", &scene, "--baseline"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["choice"]["pointing"], "precise");
}

#[test]
fn broken_scene_files_fail_with_the_file_and_the_expectation() {
    let dir = tempfile::tempdir().expect("temp dir");
    let truncated = write(dir.path(), "truncated.json", &SCENE[..120]);
    let out = hri(&["deictic", "--scene", &truncated]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("truncated.json"), "{err}");
    assert!(err.contains("hri.deictic/1"), "{err}");
    assert!(err.contains("line"), "{err}");
    assert!(out.stdout.is_empty());

    let future = write(
        dir.path(),
        "future.json",
        &SCENE.replace("hri.deictic/1", "hri.deictic/9"),
    );
    let out = hri(&["deictic", "--scene", &future]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("future.json") && err.contains("hri.deictic/9"),
        "{err}"
    );

    let missing = dir.path().join("absent.json");
    let out = hri(&["deictic", "--scene", missing.to_str().expect("utf-8")]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("absent.json"));
}

#[test]
fn crowd_report_is_markdown_and_reproducible() {
    let a = hri(&["deictic", "--crowd-report", "--seed", "3", "--scenes", "40"]);
    let b = hri(&["deictic", "--crowd-report", "--seed", "3", "--scenes", "40"]);
    assert!(a.status.success());
    assert_eq!(a.stdout, b.stdout);
    let text = String::from_utf8_lossy(&a.stdout);
    assert!(text.contains("| Open/Known | this model |"));
    assert!(text.contains("people (4.1)"));
}
