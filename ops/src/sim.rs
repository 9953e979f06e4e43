//! `hri sim`: simulated human-human sessions of one store, as records (and
//! sensor logs with `--logs`), with a progress bar.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::Args;
use hri_shared::config::StoreLayout;
use hri_sim::{SimParams, generate};
use indicatif::{ProgressBar, ProgressStyle};

#[derive(Args)]
pub struct SimArgs {
    /// The store layout (configs/stores/*.toml).
    #[arg(long)]
    store: PathBuf,
    #[arg(long, default_value_t = 100)]
    sessions: u64,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Folder for NNNNN.jsonl records (and NNNNN.mcap sensor logs).
    #[arg(long)]
    out: PathBuf,
    /// Also write MCAP sensor logs.
    #[arg(long)]
    logs: bool,
}

pub fn run(a: SimArgs) -> Result<ExitCode> {
    let store = StoreLayout::load(&a.store)?;
    let bar = ProgressBar::new(a.sessions);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} sessions {elapsed} (eta {eta})")
            .context("progress bar template")?,
    );
    let params = SimParams::default();
    let m = generate(&store, &params, a.sessions, a.seed, &a.out, a.logs, |n| {
        bar.set_position(n)
    })?;
    bar.finish_and_clear();
    println!(
        "{} sessions of {} written to {}; human clerk: behaviour correctness {:.1} %, proactivity {:.1} %, ASR correctness {:.1} %",
        a.sessions,
        store.store,
        a.out.display(),
        100.0 * m.behaviour_correctness(),
        100.0 * m.proactivity(),
        100.0 * m.asr_correctness()
    );
    Ok(ExitCode::SUCCESS)
}
