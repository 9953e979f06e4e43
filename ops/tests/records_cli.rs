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
