//! `hri records` run as a user would: the real binary on real files.

use std::path::Path;
use std::process::Command;

fn hri(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hri"))
        .args(args)
        .output()
        .unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    (out.status.code().unwrap_or(-1), text)
}

fn fixtures() -> std::path::PathBuf {
    // The workspace's own hri-shared crate, not anything outside the checkout.
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("ops/ has a parent");
    workspace.join("shared/tests/fixtures")
}

#[test]
fn validate_accepts_the_example_and_names_the_broken_line() {
    let good = fixtures().join("good/example.jsonl");
    let (code, out) = hri(&["records", "validate", good.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("1 file(s) checked, 1 valid, 0 invalid"),
        "{out}"
    );

    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(&good).unwrap();
    let broken: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 6 {
                l.replace("\"t\": 122.4", "\"t\": 99.0")
            } else {
                l.to_owned()
            }
        })
        .collect();
    let path = dir.path().join("broken.jsonl");
    std::fs::write(&path, broken.join("\n")).unwrap();
    let (code, out) = hri(&["records", "validate", dir.path().to_str().unwrap()]);
    assert_eq!(code, 1, "{out}");
    assert!(
        out.contains(&format!("{}:7: `t`: time goes backwards", path.display())),
        "{out}"
    );
}

#[test]
fn validate_without_records_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let (code, out) = hri(&["records", "validate", dir.path().to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(out.contains("no record files"), "{out}");
}

#[test]
fn stats_print_the_thesis_figures() {
    let (code, out) = hri(&[
        "records",
        "stats",
        fixtures().join("good").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("sessions                 2"), "{out}");
    assert!(out.contains("mean clerk-clerk gap     9.50 s"), "{out}");
    assert!(out.contains("present_object"), "{out}");
}

/// On simulated records with truth, stats report the speech figures of
/// issue 12: words per utterance, distinct share, vocabulary, and the
/// recognizer's word, utterance and sentence-level accuracy.
#[test]
fn stats_on_simulated_records_report_speech_and_recognition() {
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let store = workspace.join("configs/stores/store-a.toml");
    let (code, text) = hri(&[
        "sim",
        "--store",
        store.to_str().unwrap(),
        "--sessions",
        "6",
        "--seed",
        "2",
        "--out",
        out,
    ]);
    assert_eq!(code, 0, "{text}");
    let catalog = workspace.join("configs/catalog.toml");
    let (code, text) = hri(&[
        "records",
        "stats",
        out,
        "--catalog",
        catalog.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("distinct"), "{text}");
    assert!(text.contains("in the first 2500"), "{text}");
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("customer") && l.contains("word accuracy"))
        .unwrap_or_else(|| panic!("no recognition line for customers:\n{text}"));
    let pct = |key: &str| -> f64 {
        let rest = &line[line.find(key).unwrap_or_else(|| panic!("{key}: {line}")) + key.len()..];
        rest.trim_start()
            .split(' ')
            .next()
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("{key}: {line}"))
    };
    // Noisy but not hopeless on a handful of visits.
    assert!((50.0..100.0).contains(&pct("word accuracy")), "{line}");
    assert!((0.0..100.0).contains(&pct("utterance accuracy")), "{line}");
    assert!((40.0..100.0).contains(&pct("ASR correctness")), "{line}");
    // Without the catalog the coder cannot judge sentences.
    let (code, text) = hri(&[
        "records",
        "stats",
        out,
        "--catalog",
        "/nonexistent/catalog.toml",
    ]);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("not judged"), "{text}");
}
