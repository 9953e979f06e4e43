//! `hri log publish`: drives a live agent without hardware by publishing a
//! sensor log's bodies to `<prefix>/<store>/sensors/*`. `hri log recover`:
//! rebuilds MCAP files a crash cut short, with the agent's own recovery.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, Result};
use clap::Subcommand;
use hri_edge::Pacing;
use hri_edge::log::{self, publish_to};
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
    /// Rebuild MCAP files that their writer never finished (a crash, a
    /// robot's own recorder killed): every complete chunk is kept, the file
    /// gets its summary and footer again, and an `hri.recovery` metadata
    /// record says what was kept. Writes `NAME.recovered.mcap` beside each
    /// file (or into --out); the input is never changed. A file that is
    /// already complete is left alone.
    Recover {
        /// MCAP files (an agent's `*.mcap.part` included).
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Folder for the rebuilt files (default: beside each input).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// Where `hri log recover` writes the rebuilt `input`.
fn recovered_path(input: &Path, out: Option<&Path>) -> PathBuf {
    let name = input
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = name.strip_suffix(".part").unwrap_or(&name);
    let stem = name.strip_suffix(".mcap").unwrap_or(name);
    let file = format!("{stem}.recovered.mcap");
    match out {
        Some(dir) => dir.join(file),
        None => input.with_file_name(file),
    }
}

fn recover(files: &[PathBuf], out: Option<&Path>) -> Result<ExitCode> {
    let mut failed = 0;
    for f in files {
        let bytes = match std::fs::read(f) {
            Ok(b) => b,
            Err(e) => {
                eprintln!("{}: {e}", f.display());
                failed += 1;
                continue;
            }
        };
        if log::is_complete(&bytes) {
            println!("{}: complete, nothing to recover", f.display());
            continue;
        }
        let target = recovered_path(f, out);
        let note = BTreeMap::from([
            ("tool".to_owned(), "hri log recover".to_owned()),
            ("source".to_owned(), f.display().to_string()),
        ]);
        match log::recover_file(f, &target, &note) {
            Ok(r) => println!("{} -> {}: {}", f.display(), target.display(), r.describe()),
            Err(e) => {
                eprintln!("{e}");
                failed += 1;
            }
        }
    }
    Ok(if failed > 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

pub fn run(cmd: LogCommand) -> Result<ExitCode> {
    let (log, connect, store, prefix, realtime, speed, wait_secs) = match cmd {
        LogCommand::Recover { files, out } => return recover(&files, out.as_deref()),
        LogCommand::Publish {
            log,
            connect,
            store,
            prefix,
            realtime,
            speed,
            wait_secs,
        } => (log, connect, store, prefix, realtime, speed, wait_secs),
    };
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
