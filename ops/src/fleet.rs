//! `hri fleet`: run the fleet learner (ingest, training, rollout until
//! Ctrl-C); `hri fleet sessions`: list what it has stored; `status`,
//! `train-now`, `rollout`, `rollback`: talk to the running learner.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use std::time::Duration;

use hri_fleet::Stage;
use hri_fleet::admin::{self, FleetStatus, RolloutRequest};
use hri_fleet::ingest::IngestEvent;
use hri_fleet::{Learner, LearnerConfig};
use hri_fleet::{SessionFilter, SessionStore};
use hri_shared::config::{FleetConfig, ZenohEndpoints};
use hri_shared::record::Source;
use tokio::sync::broadcast::error::RecvError;

#[derive(Args)]
pub struct FleetArgs {
    /// The fleet configuration (TOML).
    #[arg(
        long,
        global = true,
        env = "HRI_FLEET_CONFIG",
        default_value = "configs/fleet.toml"
    )]
    config: PathBuf,
    /// Serve Prometheus metrics on this address (host:port) while the
    /// learner runs; overrides the config's `metrics`.
    #[arg(long, value_name = "ADDR")]
    metrics: Option<std::net::SocketAddr>,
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
        #[arg(long, value_enum)]
        source: Option<SourceArg>,
    },
    /// The training runs: data (sessions, hash of the session set),
    /// parameters, scores and the gate's decision; or two side by side.
    Runs {
        /// Two run ids (`run-00001 run-00002`).
        #[arg(long, num_args = 2, value_names = ["A", "B"])]
        compare: Option<Vec<String>>,
    },
    /// Stores, robots (alive, model version, outbox), production version
    /// and rollout stage of the running learner.
    Status(Remote),
    /// Train now and print the run's record (waits for the run).
    TrainNow(Remote),
    /// Roll a registered version out, to the canaries first.
    Rollout {
        version: String,
        /// `store/robot`; repeatable. Default: the configured canaries.
        #[arg(long)]
        canary: Vec<String>,
        /// No canaries: the version goes to everyone at once.
        #[arg(long, conflicts_with = "canary")]
        force: bool,
        #[command(flatten)]
        remote: Remote,
    },
    /// End a trial, or return everyone to the previous production version.
    Rollback(Remote),
    /// After rotating the learner's key (docs/bundle.md, "Keys"): sign
    /// every registered bundle anew with the config's `signing_key`, so a
    /// rollback to one installs on edges that pin only the new key. Each
    /// must verify with a `--previous-key` first. Run it with the learner
    /// stopped.
    Resign {
        /// A public key pinned before the rotation (`learner.pub`); repeatable.
        #[arg(long = "previous-key", required = true)]
        previous_key: Vec<PathBuf>,
    },
}

/// Which sessions `fleet sessions --source` lists.
#[derive(Clone, Copy, clap::ValueEnum)]
enum SourceArg {
    /// Served by a human clerk.
    HumanHuman,
    /// Served by a robot.
    HumanRobot,
}

#[derive(Args)]
struct Remote {
    /// The learner's endpoint; default: the config's connect endpoints
    /// (a router), else its listen endpoints.
    #[arg(long)]
    connect: Vec<String>,
    /// A Zenoh JSON5 file with the operator's identity, on a secured
    /// fleet (`configs/secure/operator.json5`); its endpoints apply unless
    /// --connect is given.
    #[arg(long)]
    zenoh_config: Option<std::path::PathBuf>,
    /// Seconds to wait for the learner.
    #[arg(long, default_value_t = 30)]
    timeout: u64,
}

pub fn run(args: &FleetArgs) -> Result<ExitCode> {
    let cfg = FleetConfig::load(&crate::configs::resolve(&args.config)?)?;
    match &args.command {
        None => {
            if let Some(addr) = args.metrics.or(cfg.metrics) {
                crate::metrics::serve(addr, &[("service", "fleet")])?;
            }
            serve(&cfg)
        }
        Some(FleetCommand::Sessions {
            store,
            robot,
            source,
        }) => {
            let source = source.map(|s| match s {
                SourceArg::HumanHuman => Source::HumanHuman,
                SourceArg::HumanRobot => Source::HumanRobot,
            });
            let filter = SessionFilter {
                store: store.clone(),
                robot: robot.clone(),
                source,
            };
            sessions(&cfg, &filter)
        }
        Some(FleetCommand::Runs { compare }) => crate::runs::run(&cfg.data_dir, compare.as_deref()),
        Some(FleetCommand::Status(r)) => remote(&cfg, r, "status", None),
        Some(FleetCommand::TrainNow(r)) => remote(&cfg, r, "train-now", None),
        Some(FleetCommand::Rollout {
            version,
            canary,
            force,
            remote: r,
        }) => {
            let req = RolloutRequest {
                version: version.clone(),
                canary: if *force {
                    Some(Vec::new())
                } else {
                    (!canary.is_empty()).then(|| canary.clone())
                },
                force: *force,
            };
            remote(&cfg, r, "rollout", Some(serde_json::to_value(req)?))
        }
        Some(FleetCommand::Rollback(r)) => remote(&cfg, r, "rollback", None),
        Some(FleetCommand::Resign { previous_key }) => resign(&cfg, previous_key),
    }
}

fn resign(cfg: &FleetConfig, previous: &[PathBuf]) -> Result<ExitCode> {
    let Some(key) = &cfg.signing_key else {
        anyhow::bail!("re-signing needs signing_key in the fleet config: the new key's secret");
    };
    let signer = hri_shared::signing::Signer::load(key).context("signing_key")?;
    let trust = hri_shared::signing::Trust::load(previous).context("--previous-key")?;
    let public = signer.public();
    let reg =
        hri_fleet::Registry::open(&cfg.data_dir)?.with_signer(Some(std::sync::Arc::new(signer)));
    let done = reg.resign_all(&trust)?;
    if crate::output::json() {
        crate::output::print_json(
            "hri.cli.fleet-resign/1",
            &serde_json::json!({ "key": public.to_string(), "resigned": done }),
        );
    } else {
        println!(
            "re-signed {} bundle(s) with key {public}: {}",
            done.len(),
            done.join(", ")
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn remote(
    cfg: &FleetConfig,
    r: &Remote,
    verb: &str,
    body: Option<serde_json::Value>,
) -> Result<ExitCode> {
    let (connect, from) = match (&r.zenoh_config, r.connect.is_empty()) {
        (Some(_), true) => (Vec::new(), "--zenoh-config"),
        _ => endpoints(cfg, r),
    };
    if connect.is_empty() && r.zenoh_config.is_none() {
        anyhow::bail!(
            "no endpoint to reach the learner: pass --connect tcp/HOST:PORT, or set [zenoh] connect or listen in the fleet config"
        );
    }
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    let reply = rt
        .block_on(admin::call_as(
            &cfg.prefix,
            &ZenohEndpoints {
                config: r.zenoh_config.clone(),
                ..ZenohEndpoints::connecting(&connect)
            },
            verb,
            body,
            Duration::from_secs(r.timeout),
        ))
        .with_context(|| {
            format!(
                "asking the learner for {verb} through {} ({from}, prefix {:?}, {} s)",
                match (&r.zenoh_config, connect.is_empty()) {
                    (Some(f), true) => format!("the endpoints of {}", f.display()),
                    _ => connect.join(", "),
                },
                cfg.prefix,
                r.timeout
            )
        })?;
    if crate::output::json() {
        crate::output::print_json(&format!("hri.cli.fleet-{verb}/1"), &reply);
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(st) = &reply.status {
        print_status(st);
    }
    if let Some(run) = &reply.run {
        println!("{}", serde_json::to_string_pretty(run)?);
    }
    if !reply.message.is_empty() {
        println!("{}", reply.message);
    }
    Ok(ExitCode::SUCCESS)
}

/// Where to reach the learner, as an edge would: `--connect`, else the
/// config's `connect` endpoints (a site router, when the learner is its
/// client), else the ones it listens on; and which of these it was.
fn endpoints(cfg: &FleetConfig, r: &Remote) -> (Vec<String>, &'static str) {
    if !r.connect.is_empty() {
        (r.connect.clone(), "--connect")
    } else if !cfg.zenoh.connect.is_empty() {
        (cfg.zenoh.connect.clone(), "the config's [zenoh] connect")
    } else {
        (cfg.zenoh.listen.clone(), "the config's [zenoh] listen")
    }
}

fn print_status(st: &FleetStatus) {
    println!("production: {}", st.production.as_deref().unwrap_or("none"));
    match &st.stage {
        Stage::Stable => println!("rollout: stable"),
        Stage::Canary {
            version,
            canaries,
            healthy_since,
            ..
        } => println!(
            "rollout: {version} on trial on {} ({})",
            canaries.join(", "),
            if healthy_since.is_some() {
                "healthy, window running"
            } else {
                "waiting for healthy canaries"
            }
        ),
    }
    println!("versions: {}", st.versions.join(" "));
    println!(
        "training: {}, {} new training session(s) since the last run",
        if st.training { "running" } else { "idle" },
        st.pending_sessions
    );
    if let Some(r) = &st.last_run {
        println!(
            "last run: {} {} ({})",
            r.id,
            if r.promoted {
                "promoted"
            } else {
                "not promoted"
            },
            r.reason
        );
    }
    println!(
        "{:<12} {:<12} {:>8} {:<5} {:<9} {:<8} {:>9} {:>6} {:>7}",
        "store", "robot", "sessions", "alive", "mode", "model", "decisions", "errors", "outbox"
    );
    for r in &st.robots {
        let s = r.status.as_ref();
        println!(
            "{:<12} {:<12} {:>8} {:<5} {:<9} {:<8} {:>9} {:>6} {:>7}",
            r.store,
            r.robot,
            r.sessions,
            if r.alive { "yes" } else { "no" },
            s.map(|s| s.mode.as_str()).unwrap_or("-"),
            s.and_then(|s| s.model_version.as_deref()).unwrap_or("-"),
            s.map(|s| s.decisions.to_string())
                .unwrap_or_else(|| "-".into()),
            s.map(|s| s.errors.to_string())
                .unwrap_or_else(|| "-".into()),
            s.and_then(|s| s.outbox_depth)
                .map(|d| d.to_string())
                .unwrap_or_else(|| "-".into()),
        );
    }
}

fn serve(cfg: &FleetConfig) -> Result<ExitCode> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    rt.block_on(async {
        let mut lc = LearnerConfig::from(cfg);
        match &cfg.signing_key {
            Some(p) => {
                let s = hri_shared::signing::Signer::load(p).context("signing_key")?;
                println!("hri fleet: signing with key {}", s.public());
                lc.signer = Some(std::sync::Arc::new(s));
            }
            None => eprintln!(
                "warning: no signing_key in the fleet config: edges will refuse every model \
                 (make one with `hri keys new-learner --out DIR`)"
            ),
        }
        let (learner, mut events) = Learner::start(&lc).await?;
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
        IngestEvent::Conflict { key, reason } => println!("CONFLICT {key}: {reason}"),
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
    if crate::output::json() {
        crate::output::print_json(
            "hri.cli.fleet-sessions/1",
            &serde_json::json!({ "sessions": list }),
        );
        return Ok(ExitCode::SUCCESS);
    }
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
