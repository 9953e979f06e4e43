//! The scriptable command line, run as a script would run it: the `--json`
//! documents parsed (docs/cli.md), exit codes for bad input and for
//! failures, `-` for stdin and stdout, `HRI_*` overrides, the built-in
//! configs outside the checkout, completions, and a quiet demo whose only
//! stdout under `--json` is its document.

mod common;

use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

use serde_json::Value;

fn configs(rel: &str) -> String {
    format!("{}/../configs/{rel}", env!("CARGO_MANIFEST_DIR"))
}

/// `hri args...` with `stdin` fed and extra environment: (code, stdout, stderr).
fn run(
    args: &[&str],
    stdin: &str,
    env: &[(&str, &str)],
    cwd: Option<&Path>,
) -> (i32, String, String) {
    let mut c = Command::new(env!("CARGO_BIN_EXE_hri"));
    c.args(args)
        .env_remove("RUST_LOG")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    for (k, v) in env {
        c.env(k, v);
    }
    if let Some(d) = cwd {
        c.current_dir(d);
    }
    let mut child = c.spawn().unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The one JSON document of a `--json` run, checked to be alone on stdout.
fn doc(stdout: &str, format: &str) -> Value {
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 1, "one document on stdout: {stdout}");
    let v: Value = serde_json::from_str(lines[0]).unwrap();
    assert_eq!(v["format"], format, "{v}");
    v
}

#[test]
fn records_train_and_eval_speak_json_and_take_dashes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sim = d.join("sim");
    let (code, _, err) = common::hri(&[
        "sim",
        "--store",
        &configs("stores/store-b.toml"),
        "--sessions",
        "6",
        "--seed",
        "3",
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let sim = sim.to_str().unwrap();

    let (code, out, err) = run(
        &[
            "records",
            "stats",
            sim,
            "--json",
            "--catalog",
            &configs("catalog.toml"),
        ],
        "",
        &[],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let st = doc(&out, "hri.cli.records-stats/1");
    assert_eq!(st["sessions"], 6);
    let customer = &st["by_actor"]["customer"];
    assert!(customer["actions"].as_u64().unwrap() > 0, "{st}");
    assert!(customer["utterances"].as_u64().unwrap() <= customer["actions"].as_u64().unwrap());
    let sc = customer["asr"]["sentence_correctness"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&sc), "{st}");

    // One record on stdin: the same figures as from its file.
    let file = std::fs::read_dir(sim)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|x| x == "jsonl"))
        .unwrap();
    let text = std::fs::read_to_string(&file).unwrap();
    let (code, from_stdin, _) = run(
        &[
            "--json",
            "records",
            "stats",
            "-",
            "--catalog",
            &configs("catalog.toml"),
        ],
        &text,
        &[],
        None,
    );
    assert_eq!(code, 0);
    let (_, from_file, _) = run(
        &[
            "--json",
            "records",
            "stats",
            file.to_str().unwrap(),
            "--catalog",
            &configs("catalog.toml"),
        ],
        "",
        &[],
        None,
    );
    assert_eq!(
        doc(&from_stdin, "hri.cli.records-stats/1"),
        doc(&from_file, "hri.cli.records-stats/1")
    );
    assert_eq!(doc(&from_file, "hri.cli.records-stats/1")["sessions"], 1);

    // A broken record on stdin: found (exit 1), with the line of the problem.
    let broken = text.replacen("\"hri.session/1\"", "\"hri.session/9\"", 1);
    let (code, out, _) = run(&["records", "validate", "-", "--json"], &broken, &[], None);
    assert_eq!(code, 1, "{out}");
    let v = doc(&out, "hri.cli.records-validate/1");
    assert_eq!(
        (v["files"].as_u64(), v["valid"].as_u64()),
        (Some(1), Some(0))
    );
    assert_eq!(v["invalid"][0]["file"], "-");
    assert_eq!(v["invalid"][0]["problems"][0]["line"], 1, "{v}");
    // A file that is not there is bad input (exit 2), as is an unknown choice.
    let (code, _, err) = run(
        &["records", "validate", "/nonexistent/x.jsonl"],
        "",
        &[],
        None,
    );
    assert_eq!(code, 2, "{err}");
    let (code, _, err) = run(
        &[
            "train",
            "--sessions",
            sim,
            "--out",
            "x",
            "--predictor",
            "svm",
        ],
        "",
        &[],
        None,
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("dnn-3-am") && err.contains("nb-1"),
        "the choices are listed: {err}"
    );

    let model = d.join("m.hri");
    let (code, out, err) = run(
        &[
            "train",
            "--json",
            "--sessions",
            sim,
            "--predictor",
            "nb-1",
            "--lsa-dim",
            "30",
            "--out",
            model.to_str().unwrap(),
            "--catalog",
            &configs("catalog.toml"),
        ],
        "",
        &[],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let t = doc(&out, "hri.cli.train/1");
    assert_eq!(t["manifest"]["sessions"], 6);
    assert_eq!(t["manifest"]["predictor"], "nb-1");
    assert_eq!(
        t["bytes"].as_u64().unwrap(),
        std::fs::metadata(&model).unwrap().len()
    );
    // `hri train` bundles name no run.
    assert!(t["manifest"].get("run").is_none(), "{t}");

    // The bundle on stdout is the same bytes as the file.
    let piped = Command::new(env!("CARGO_BIN_EXE_hri"))
        .args([
            "train",
            "--sessions",
            sim,
            "--predictor",
            "nb-1",
            "--lsa-dim",
            "30",
            "--out",
            "-",
            "--catalog",
            &configs("catalog.toml"),
        ])
        .output()
        .unwrap();
    assert!(piped.status.success());
    assert_eq!(piped.stdout, std::fs::read(&model).unwrap());

    let preds = d.join("p.jsonl");
    let (code, out, err) = run(
        &[
            "eval",
            "--json",
            "--model",
            model.to_str().unwrap(),
            "--sessions",
            sim,
            "--out",
            preds.to_str().unwrap(),
            "--catalog",
            &configs("catalog.toml"),
        ],
        "",
        &[],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let e = doc(&out, "hri.cli.eval/1");
    let points = e["decision_points"].as_u64().unwrap();
    assert!(points > 0);
    let exact = &e["exact"];
    assert_eq!(exact["trials"].as_u64(), Some(points));
    assert!(
        exact["low"].as_f64() <= exact["share"].as_f64()
            && exact["share"].as_f64() <= exact["high"].as_f64()
    );
    let (code, out, _) = run(
        &[
            "eval",
            "--model",
            model.to_str().unwrap(),
            "--sessions",
            sim,
            "--out",
            "-",
            "--catalog",
            &configs("catalog.toml"),
        ],
        "",
        &[],
        None,
    );
    assert_eq!(code, 0);
    assert_eq!(
        out,
        std::fs::read_to_string(&preds).unwrap(),
        "the same lines on stdout"
    );
    assert_eq!(out.lines().count() as u64, points);
    // Both want stdout: refused as bad input.
    let (code, _, err) = run(
        &[
            "eval",
            "--json",
            "--model",
            model.to_str().unwrap(),
            "--sessions",
            sim,
            "--out",
            "-",
        ],
        "",
        &[],
        None,
    );
    assert_eq!(code, 2, "{err}");
}

#[test]
fn outside_the_checkout_the_built_in_configs_are_used() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let data = d.join("xdg");
    let env = [("XDG_DATA_HOME", data.to_str().unwrap())];
    // No ./configs here: `configs/stores/store-c.toml` is the built-in one.
    let (code, _, err) = run(
        &[
            "sim",
            "--store",
            "configs/stores/store-c.toml",
            "--sessions",
            "2",
            "--out",
            "sim",
        ],
        "",
        &env,
        Some(d),
    );
    assert_eq!(code, 0, "{err}");
    assert!(data.join("hri/configs/catalog.toml").is_file());
    assert_eq!(
        std::fs::read_to_string(data.join("hri/configs/stores/store-c.toml")).unwrap(),
        std::fs::read_to_string(configs("stores/store-c.toml")).unwrap()
    );
    // The default catalog resolves too, so speech is judged.
    let (code, out, err) = run(&["records", "stats", "sim", "--json"], "", &env, Some(d));
    assert_eq!(code, 0, "{err}");
    let st = doc(&out, "hri.cli.records-stats/1");
    assert!(
        st["by_actor"]["customer"]["asr"]["sentence_correctness"].is_f64(),
        "{st}"
    );
    // HRI_CATALOG wins over the default: a missing one is reported by name.
    let (code, _, err) = run(
        &["records", "stats", "sim"],
        "",
        &[("HRI_CATALOG", "/nonexistent/catalog.toml")],
        Some(d),
    );
    assert_eq!(code, 0);
    assert!(err.contains("/nonexistent/catalog.toml"), "{err}");
    // A config that does not parse is bad input, exit 2, naming file and line.
    std::fs::write(
        d.join("fleet.toml"),
        "data_dir = \"f\"\n[train]\npredictor = 3\n",
    )
    .unwrap();
    let (code, _, err) = run(
        &["fleet", "runs"],
        "",
        &[("HRI_FLEET_CONFIG", d.join("fleet.toml").to_str().unwrap())],
        Some(d),
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("fleet.toml:3"), "{err}");
}

#[test]
fn completions_list_the_commands_and_choices() {
    let (code, out, _) = common::hri(&["completions", "bash"]);
    assert_eq!(code, 0);
    for w in [
        "records",
        "fleet",
        "runs",
        "--predictor",
        "dnn-3-am",
        "human-robot",
    ] {
        assert!(out.contains(w), "{w} missing from the bash completions");
    }
    let (code, _, _) = common::hri(&["completions", "tcsh"]);
    assert_eq!(code, 2);
}

#[test]
fn a_quiet_demo_then_its_runs_and_sessions_as_json() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = d.join("demo");
    // No RUST_LOG: the defaults must keep the libraries quiet.
    let (code, stdout, stderr) = run(
        &[
            "demo",
            "--json",
            "--out",
            out.to_str().unwrap(),
            "--configs",
            &configs(""),
            "--sessions",
            "6",
            "--robot-sessions",
            "2",
            "--predictor",
            "nb-1",
            "--canary-window",
            "1",
        ],
        "",
        &[],
        None,
    );
    assert_eq!(code, 0, "{stderr}");
    let demo = doc(&stdout, "hri.cli.demo/1");
    assert!(
        !stderr.contains('\x1b') && !stdout.contains('\x1b'),
        "no colour off a terminal: {stderr}"
    );
    for noise in [" INFO ", " DEBUG ", "Scouting", "Gossip"] {
        assert!(
            !stderr.contains(noise),
            "{noise:?} in the demo's console:\n{stderr}"
        );
    }
    assert!(
        stderr.contains("phase 1") && stderr.contains("phase 2"),
        "{stderr}"
    );
    let hint = stderr
        .lines()
        .find(|l| l.contains("Foxglove"))
        .unwrap_or_default();
    assert!(
        hint.ends_with(".mcap"),
        "the demo ends saying how to open a log: {stderr}"
    );
    let foxglove_log = hint.rsplit(' ').next().unwrap();
    assert!(Path::new(foxglove_log).is_file(), "{foxglove_log}");
    let shops = demo["shops"].as_array().unwrap();
    assert_eq!(shops.len(), 3);
    let collected: u64 = shops
        .iter()
        .map(|s| s["human_sessions_collected"].as_u64().unwrap())
        .sum();
    let uploaded: u64 = shops
        .iter()
        .map(|s| s["robot_sessions_uploaded"].as_u64().unwrap())
        .sum();
    assert_eq!(collected, 18, "{demo}");

    let fleet = d.join("fleet.toml");
    std::fs::write(
        &fleet,
        format!(
            "data_dir = {:?}\n[train]\npredictor = \"nb-1\"\n",
            out.join("fleet")
        ),
    )
    .unwrap();
    let env = [("HRI_FLEET_CONFIG", fleet.to_str().unwrap())];
    let (code, s, err) = run(&["fleet", "sessions", "--json"], "", &env, None);
    assert_eq!(code, 0, "{err}");
    let sessions = doc(&s, "hri.cli.fleet-sessions/1");
    assert_eq!(
        sessions["sessions"].as_array().unwrap().len() as u64,
        collected + uploaded
    );
    let (_, s, _) = run(
        &["fleet", "sessions", "--json", "--source", "human-robot"],
        "",
        &env,
        None,
    );
    assert_eq!(
        doc(&s, "hri.cli.fleet-sessions/1")["sessions"]
            .as_array()
            .unwrap()
            .len() as u64,
        uploaded
    );

    let (code, r, err) = run(&["fleet", "runs", "--json"], "", &env, None);
    assert_eq!(code, 0, "{err}");
    let runs = doc(&r, "hri.cli.fleet-runs/1");
    let runs = runs["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2, "one run per half of the visits");
    assert!(runs[1]["sessions"].as_u64() > runs[0]["sessions"].as_u64());
    assert_ne!(runs[0]["data_sha256"], runs[1]["data_sha256"]);
    // A promoted bundle's manifest names its run and the same data hash.
    for r in runs.iter().filter(|r| r["promoted"] == true) {
        let v = r["version"].as_str().unwrap();
        let bytes = std::fs::read(out.join(format!("fleet/models/{v}.hri"))).unwrap();
        let m = hri_shared::bundle::manifest(&bytes).unwrap();
        assert_eq!(m.run.as_deref(), r["id"].as_str());
        assert_eq!(m.data_sha256.as_deref(), r["data_sha256"].as_str());
    }
    let (a, b) = (
        runs[0]["id"].as_str().unwrap(),
        runs[1]["id"].as_str().unwrap(),
    );
    let (code, c, err) = run(
        &["fleet", "runs", "--json", "--compare", a, b],
        "",
        &env,
        None,
    );
    assert_eq!(code, 0, "{err}");
    let c = doc(&c, "hri.cli.fleet-runs-compare/1");
    assert_eq!(c["data"]["same_sessions"], false);
    assert_eq!(
        c["data"]["only_in_a"], 0,
        "the second half adds to the first: {c}"
    );
    assert!(c["data"]["only_in_b"].as_u64().unwrap() > 0);
    let differ: Vec<&str> = c["differ"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(Value::as_str)
        .collect();
    assert!(
        differ.contains(&"sessions") && differ.contains(&"id"),
        "{differ:?}"
    );
    assert!(!differ.contains(&"parameters.predictor"), "{differ:?}");
    // The table for people names both runs and marks differences.
    let (code, table, _) = run(&["fleet", "runs", "--compare", a, b], "", &env, None);
    assert_eq!(code, 0);
    assert!(
        table.contains(a) && table.contains(b) && table.contains("*sessions"),
        "{table}"
    );
    let (code, _, err) = run(
        &["fleet", "runs", "--compare", a, "run-99999"],
        "",
        &env,
        None,
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("run-99999") && err.contains(a), "{err}");
}
