//! `hri train`: fit a model bundle from session records.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;
use hri_policies::predict::fit;

use crate::learn::{FitArgs, FitProgress, load_sessions};

#[derive(Args)]
pub struct TrainArgs {
    /// Folders or files of session records.
    #[arg(long, required = true, num_args = 1..)]
    sessions: Vec<PathBuf>,
    /// The bundle to write.
    #[arg(long)]
    out: PathBuf,
    /// Also train on human-robot sessions.
    #[arg(long)]
    include_robot: bool,
    #[command(flatten)]
    fit: FitArgs,
}

pub fn run(a: TrainArgs) -> Result<ExitCode> {
    let cfg = a.fit.config()?;
    let sessions = load_sessions(&a.sessions, !a.include_robot)?;
    let progress = FitProgress::new(cfg.predictor.as_str());
    let (manifest, bytes) = fit(&sessions, &cfg, &mut |p| progress.update(p))?;
    progress.finish();
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    std::fs::write(&a.out, &bytes).with_context(|| format!("writing {}", a.out.display()))?;
    println!(
        "{}: {} {} from {} sessions ({} decision points, {} classes), {} bytes, sha256 {}",
        a.out.display(),
        manifest.predictor,
        manifest.version,
        manifest.sessions,
        manifest.decision_points,
        manifest.classes,
        bytes.len(),
        &manifest.body_sha256[..16]
    );
    for (k, v) in &manifest.metrics {
        println!("  {k:<16} {v:.4}");
    }
    Ok(ExitCode::SUCCESS)
}
