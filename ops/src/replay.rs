//! `hri replay LOG.mcap`: replays a sensor log through the agent's source
//! and sanitizer; prints the accepted messages as JSON lines and a summary.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use hri_edge::log::{self, LogSummary};
use hri_edge::{Pacing, ReplaySource, SourceOptions};
use hri_shared::sensor::SensorMessage;

/// Arguments of `hri replay`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReplayArgs {
    /// The sensor log (MCAP, docs/sensor-log.md).
    pub log: PathBuf,
    /// Deliver at recorded speed (times --speed) instead of as fast as possible.
    #[arg(long)]
    pub realtime: bool,
    /// Speed factor of --realtime (2: twice as fast).
    #[arg(long, default_value_t = 1.0, requires = "realtime")]
    pub speed: f64,
    /// Print only the summary, not the messages.
    #[arg(long)]
    pub summary: bool,
    /// Deliver /hri/truth too (the agent never reads it).
    #[arg(long)]
    pub truth: bool,
}

pub fn run(args: &ReplayArgs) -> Result<ExitCode> {
    let pacing = if args.realtime {
        Pacing::real_time(args.speed)?
    } else {
        Pacing::Fast
    };
    let opts = SourceOptions {
        include_truth: args.truth,
        ..SourceOptions::default()
    };
    let contents = log::read_log(&args.log)?;
    let damage = contents.damage.clone();
    let source = ReplaySource::new(contents, pacing, opts);
    let mut summary = LogSummary::default();
    let mut out = std::io::stdout().lock();
    let mut emit = |m: SensorMessage| -> Result<()> {
        summary.add(&m);
        if !args.summary {
            let line = serde_json::json!({
                "topic": m.topic().name(),
                "msg": serde_json::from_slice::<serde_json::Value>(&m.to_json())?,
            });
            writeln!(out, "{line}").context("writing to standard output")?;
        }
        Ok(())
    };
    let stats = match pacing {
        Pacing::Fast => {
            let mut failed = None;
            let stats = source.for_each(|m| {
                if failed.is_none() {
                    failed = emit(m).err();
                }
            });
            if let Some(e) = failed {
                return Err(e);
            }
            stats
        }
        Pacing::RealTime { .. } => {
            let rt = tokio::runtime::Builder::new_current_thread()
                .enable_time()
                .build()?;
            rt.block_on(async {
                let (tx, mut rx) = tokio::sync::mpsc::channel(64);
                let task = tokio::spawn(source.run(tx));
                while let Some(m) = rx.recv().await {
                    emit(m)?;
                }
                let (_, stats) = task.await?;
                anyhow::Ok(stats)
            })?
        }
    };
    drop(out);
    let table = summary.table(&stats, damage.as_deref());
    if args.summary {
        print!("{table}");
    } else {
        eprint!("{table}");
    }
    Ok(ExitCode::SUCCESS)
}
