//! The README's demo command (`cargo run -p hri-ops`) and its test command
//! (`cargo test --workspace`) must resolve the same features for every
//! dependency, or running one after the other recompiles Zenoh and tract.
//! `ops/feature-diff.sh` lists the dependencies that differ; this keeps the
//! list empty when someone adds a dev-dependency with new features.

use std::path::Path;
use std::process::Command;

#[test]
fn demo_and_test_commands_share_one_build() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let cargo = Path::new(env!("CARGO"));
    let path = std::env::var_os("PATH").unwrap_or_default();
    let mut dirs = vec![cargo.parent().expect("cargo has a folder").to_path_buf()];
    dirs.extend(std::env::split_paths(&path));
    let out = Command::new("bash")
        .arg(root.join("ops/feature-diff.sh"))
        .env("PATH", std::env::join_paths(dirs).expect("PATH joins"))
        .output()
        .expect("bash runs ops/feature-diff.sh");
    assert!(
        out.status.success(),
        "ops/feature-diff.sh failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let diff = String::from_utf8_lossy(&out.stdout);
    assert!(
        diff.trim().is_empty(),
        "features differ between `cargo run -p hri-ops` and `cargo test --workspace`; \
         add them to the feature-unification block of ops/Cargo.toml:\n{diff}"
    );
}
