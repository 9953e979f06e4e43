//! What the command-line tests share: running the real `hri` binary.

use std::process::Command;

/// Runs `hri args...` to completion: (exit code, stdout, stderr).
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
