//! `hri log publish`: drives a live agent without hardware by publishing a
//! sensor log's bodies to `<prefix>/<store>/sensors/*`.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, Result};
use clap::Subcommand;
use hri_edge::log::{self, publish_to};
use hri_edge::source::Pacing;
use hri_shared::keys::Keys;
use hri_shared::sensor::Topic;

#[derive(Debug, Subcommand)]
pub enum LogCommand {
    /// Publish a log's session, tracks and speech messages (byte for byte,
    /// malformed ones included) to the live sensor keys of one store.
    Publish {
        /// The sensor log (MCAP).
        log: PathBuf,
        /// Zenoh endpoint(s) to connect to, e.g. tcp/127.0.0.1:7447.
        #[arg(long, required = true)]
        connect: Vec<String>,
        /// Store whose sensor keys to publish on.
        #[arg(long)]
        store: String,
        /// Key prefix.
        #[arg(long, default_value = hri_shared::keys::DEFAULT_PREFIX)]
        prefix: String,
        /// Publish at recorded speed (times --speed) instead of at once.
        #[arg(long)]
        realtime: bool,
        /// Speed factor of --realtime.
        #[arg(long, default_value_t = 1.0, requires = "realtime")]
        speed: f64,
        /// Seconds to wait for a subscriber before publishing anyway.
        #[arg(long, default_value_t = 5.0)]
        wait_secs: f64,
    },
}

pub fn run(cmd: LogCommand) -> Result<ExitCode> {
    let LogCommand::Publish {
        log,
        connect,
        store,
        prefix,
        realtime,
        speed,
        wait_secs,
    } = cmd;
    let keys = Keys::new(&prefix)?;
    keys.sensors(&store, "tracks")?;
    let pacing = if realtime {
        Pacing::real_time(speed)?
    } else {
        Pacing::Fast
    };
    let wait = Duration::try_from_secs_f64(wait_secs)
        .with_context(|| format!("--wait-secs {wait_secs} is not a duration"))?;
    let contents = log::read_log(&log)?;
    if let Some(d) = &contents.damage {
        eprintln!("warning: {}: {d}", log.display());
    }
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    let report = rt
        .block_on(publish_to(
            &connect,
            &keys,
            &store,
            &contents.entries,
            pacing,
            wait,
        ))
        .with_context(|| format!("publishing to {}", connect.join(", ")))?;
    if !report.subscriber_seen {
        eprintln!(
            "warning: no subscriber on {} within {wait_secs} s; published anyway",
            keys.sensors_all(&store)?
        );
    }
    for (t, n) in Topic::LIVE.iter().zip(report.published) {
        println!("{:<14} {n:>8} published", t.name());
    }
    println!(
        "{:<14} {:>8} not published (truth or unknown topic)",
        "other", report.not_published
    );
    Ok(ExitCode::SUCCESS)
}
