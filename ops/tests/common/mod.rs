//! What the command-line tests share: running the real `hri` binary.

use std::process::Command;

/// Runs `hri args...` to completion: (exit code, stdout, stderr).
#[allow(dead_code)] // not every test binary runs short commands
pub fn hri(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hri"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Starts a long-running `hri args...` with stderr appended to `log`; its
/// stdout lines arrive on the returned channel as they are printed.
#[allow(dead_code)] // not every test binary starts long-running processes
pub fn spawn_lines(
    args: &[&str],
    log: &std::path::Path,
) -> (std::process::Child, std::sync::mpsc::Receiver<String>) {
    use std::io::{BufRead, BufReader};
    let stderr = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(log)
        .unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_hri"))
        .env("RUST_LOG", "warn")
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::from(stderr))
        .spawn()
        .unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    let out = child.stdout.take().unwrap();
    std::thread::spawn(move || {
        for line in BufReader::new(out).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    (child, rx)
}

/// Whether `python3` can import `module`, installing `pip_spec` with pip
/// when it cannot; `false` (with the reason printed) when pip is
/// unreachable, so a test that needs a Python peer skips instead of
/// failing on a machine without network.
#[allow(dead_code)] // only the tests with a Python peer use it
pub fn python_module(module: &str, pip_spec: &str) -> bool {
    let import = || {
        Command::new("python3")
            .args(["-c", &format!("import {module}")])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if import() {
        return true;
    }
    let pip = Command::new("python3")
        .args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
        ])
        .arg(pip_spec)
        .output();
    if import() {
        return true;
    }
    let why = match pip {
        Ok(o) => String::from_utf8_lossy(&o.stderr).trim().to_owned(),
        Err(e) => format!("python3 -m pip: {e}"),
    };
    println!("skipped: python3 cannot import {module} and `pip install {pip_spec}` failed: {why}");
    false
}
