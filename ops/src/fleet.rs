//! `hri fleet`: run the fleet learner (ingest until Ctrl-C), and
//! `hri fleet sessions`: list what it has stored.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use hri_fleet::ingest::IngestEvent;
use hri_fleet::learner::{Learner, LearnerConfig};
use hri_fleet::store::{SessionFilter, SessionStore};
use hri_shared::config::FleetConfig;
use hri_shared::record::Source;
use tokio::sync::broadcast::error::RecvError;

#[derive(Args)]
pub struct FleetArgs {
    /// The fleet configuration (TOML).
    #[arg(long, global = true, default_value = "configs/fleet.toml")]
    config: PathBuf,
    #[command(subcommand)]
    command: Option<FleetCommand>,
}

#[derive(Subcommand)]
enum FleetCommand {
    /// List the stored sessions (the learner must not be running: the
    /// index is opened exclusively).
    Sessions {
        #[arg(long)]
        store: Option<String>,
        #[arg(long)]
        robot: Option<String>,
        /// human-human or human-robot.
        #[arg(long)]
        source: Option<String>,
    },
}

pub fn run(args: &FleetArgs) -> Result<ExitCode> {
    let cfg = FleetConfig::load(&args.config)?;
    match &args.command {
        None => serve(&cfg),
        Some(FleetCommand::Sessions {
            store,
            robot,
            source,
        }) => {
            let source = source
                .as_deref()
                .map(|s| {
                    serde_json::from_value::<Source>(serde_json::Value::String(s.to_owned()))
                        .map_err(|_| {
                            anyhow::anyhow!(
                                "--source: expected human-human or human-robot, found {s:?}"
                            )
                        })
                })
                .transpose()?;
            let filter = SessionFilter {
                store: store.clone(),
                robot: robot.clone(),
                source,
            };
            sessions(&cfg, &filter)
        }
    }
}

fn serve(cfg: &FleetConfig) -> Result<ExitCode> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    rt.block_on(async {
        let (learner, mut events) = Learner::start(&LearnerConfig::from(cfg)).await?;
        let stored = learner.store().len()?;
        println!(
            "hri fleet: ingesting on {} (listen {}), {stored} session(s) in {}",
            hri_shared::keys::Keys::new(&cfg.prefix)?.all_records(),
            cfg.zenoh.listen.join(", "),
            cfg.data_dir.display()
        );
        std::io::stdout().flush().ok();
        loop {
            tokio::select! {
                _ = tokio::signal::ctrl_c() => break,
                ev = events.recv() => match ev {
                    Ok(ev) => print_event(&ev),
                    Err(RecvError::Lagged(n)) => println!("({n} event(s) not shown)"),
                    Err(RecvError::Closed) => break,
                },
            }
            std::io::stdout().flush().ok();
        }
        println!("hri fleet: stopping");
        learner.stop().await?;
        Ok(ExitCode::SUCCESS)
    })
}

fn print_event(ev: &IngestEvent) {
    match ev {
        IngestEvent::Stored(e) => println!(
            "stored {} from {}/{} ({} actions, {})",
            e.session,
            e.store,
            e.robot,
            e.actions,
            source_name(e.source)
        ),
        IngestEvent::Duplicate { key } => println!("duplicate {key} (already stored)"),
        IngestEvent::Rejected { key, reason } => println!("rejected {key}: {reason}"),
        IngestEvent::Failed { key, error } => println!("failed {key}: {error} (will be resent)"),
    }
}

fn source_name(s: Source) -> &'static str {
    match s {
        Source::HumanHuman => "human-human",
        Source::HumanRobot => "human-robot",
    }
}

fn sessions(cfg: &FleetConfig, filter: &SessionFilter) -> Result<ExitCode> {
    let store = SessionStore::open(&cfg.data_dir).with_context(|| {
        format!(
            "opening the session store in {} (is `hri fleet` running?)",
            cfg.data_dir.display()
        )
    })?;
    let list = store.list(filter)?;
    println!(
        "{:<32} {:<12} {:<12} {:<11} {:>14} {:>7} {:>14}",
        "session", "store", "robot", "source", "started", "actions", "ingested_at"
    );
    let mut actions = 0;
    for e in &list {
        actions += e.actions;
        println!(
            "{:<32} {:<12} {:<12} {:<11} {:>14.1} {:>7} {:>14.1}",
            e.session,
            e.store,
            e.robot,
            source_name(e.source),
            e.started,
            e.actions,
            e.ingested_at
        );
    }
    println!("{} session(s), {actions} action(s)", list.len());
    Ok(ExitCode::SUCCESS)
}
