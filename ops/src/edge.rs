//! `hri edge --config configs/stores/X.toml`: the shop agent as a
//! process. The store file's `[edge]` table says how it runs; flags
//! override it for one run.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::Ordering::Relaxed;
use std::time::Duration;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use hri_edge::Outbox;
use hri_edge::UplinkConfig;
use hri_edge::brain::BrainConfig;
use hri_edge::log::LiveView;
use hri_edge::{Agent, AgentSetup};
use hri_edge::{AgentReport, Wiring, run};
use hri_edge::{LiveSource, Pacing, ReplaySource, Source, SourceOptions, sim_sources};
use hri_edge::{OperatorModel, load_last_good, load_operator_model};
use hri_policies::abstraction::StoreCalibration;
use hri_policies::predict::Runtime;
use hri_shared::config::{EdgeConfig, EdgeMode, StoreLayout, ZenohEndpoints, ZenohMode};
use hri_shared::keys::Keys;
use hri_shared::signing::Trust;
use hri_sim::SimParams;

use crate::abstract_cmd::mcap_files;
use crate::edge_report::{print_report, progress};

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum SourceKind {
    /// `<prefix>/<store>/sensors/*` on Zenoh.
    Live,
    /// MCAP sensor logs (--log).
    Replay,
    /// Simulated human-human visits, generated in process.
    Sim,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Mode {
    Collect,
    Serve,
}

#[derive(Args)]
pub struct EdgeArgs {
    /// The store file (configs/stores/*.toml) with its [edge] table.
    #[arg(long, env = "HRI_STORE_CONFIG")]
    config: PathBuf,
    /// Override the configured mode.
    #[arg(long, value_enum)]
    mode: Option<Mode>,
    /// Override the configured robot id.
    #[arg(long)]
    robot: Option<String>,
    #[arg(long, value_enum, default_value = "live")]
    source: SourceKind,
    /// Sensor logs for --source replay (files or folders of *.mcap).
    #[arg(long = "log")]
    logs: Vec<PathBuf>,
    /// Replay speed, 1 = real time; 0 = as fast as the agent takes them.
    #[arg(long, default_value_t = 1.0)]
    speed: f64,
    /// --source sim: how many visits, from which seed.
    #[arg(long, default_value_t = 10)]
    sessions: u64,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// A bundle to serve with when no good one is kept on disk.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Override the configured Zenoh endpoints.
    #[arg(long)]
    connect: Vec<String>,
    #[arg(long)]
    listen: Vec<String>,
    /// A Zenoh JSON5 file with this shop's identity, on a secured fleet
    /// (`configs/secure/store-a.json5`); overrides `[edge.zenoh]`
    /// (the file's endpoints too, unless --connect or --listen is given).
    #[arg(long)]
    zenoh_config: Option<PathBuf>,
    /// No Zenoh: commands go nowhere, records wait in the outbox.
    #[arg(long)]
    offline: bool,
    /// Override the configured data folder (outbox, models, visit logs).
    #[arg(long)]
    data_dir: Option<PathBuf>,
    /// After a replay or simulation, stay up (status, rollout, uplink)
    /// until Ctrl-C, listening to the live sensor keys.
    #[arg(long)]
    keep_running: bool,
    /// With --keep-running, print a progress line this often (s; 0: never):
    /// visit logs written, records waiting in the outbox, installed model.
    #[arg(long, default_value_t = 30)]
    progress_every: u64,
    /// When a replay or simulation ends, wait this long (s) for the
    /// outbox to drain.
    #[arg(long, default_value_t = 10)]
    drain: u64,
    /// Serve Prometheus metrics on this address (host:port); overrides
    /// the store file's `[edge] metrics`.
    #[arg(long, value_name = "ADDR")]
    metrics: Option<std::net::SocketAddr>,
    /// Serve the visit logs live to Foxglove on this address (host:port;
    /// in Foxglove: Open connection, Foxglove WebSocket, ws://ADDR);
    /// overrides the store file's `[edge] foxglove_ws`.
    #[arg(long, value_name = "ADDR")]
    foxglove_ws: Option<std::net::SocketAddr>,
}

/// The store's motion calibration named in `[edge]`, if any.
pub fn load_calibration(cfg: &EdgeConfig, store: &StoreLayout) -> Result<Option<StoreCalibration>> {
    let Some(p) = &cfg.calibration else {
        return Ok(None);
    };
    let bytes = std::fs::read(p).with_context(|| format!("reading {}", p.display()))?;
    let c = StoreCalibration::from_json(&bytes, &store.store)
        .with_context(|| format!("loading {}", p.display()))?;
    Ok(Some(c))
}

/// The operator's own file, checked by [`load_operator_model`]: refused
/// when signed by a key not pinned here or altered; served with a warning
/// when unsigned (a model `hri train` wrote) or when nothing is pinned.
fn load_model(path: &Path, trust: &Trust) -> Result<(String, Runtime)> {
    let (i, how) = load_operator_model(path, trust)
        .with_context(|| format!("refusing the model {}", path.display()))?;
    match how {
        OperatorModel::Signed => {}
        OperatorModel::Unsigned => tracing::warn!(
            "serving {}: an unsigned bundle given by the operator (the fleet's are signed)",
            path.display()
        ),
        OperatorModel::NothingPinned => tracing::warn!(
            "serving {}: no edge.learner_keys pinned, so its signature is not checked",
            path.display()
        ),
    }
    Ok((i.manifest.version, i.runtime))
}

/// The last good bundle kept on disk, else the configured file.
/// The installed one is verified against the pinned learner keys, as a
/// fetched one is; the configured file as [`load_model`] says.
fn starting_model(
    models: &Path,
    trust: &Trust,
    fallback: Option<&Path>,
) -> Result<Option<(String, Runtime)>> {
    if let Some(i) = load_last_good(models, trust) {
        return Ok(Some((i.manifest.version, i.runtime)));
    }
    fallback.map(|p| load_model(p, trust)).transpose()
}

pub fn run_edge(mut a: EdgeArgs) -> Result<ExitCode> {
    a.config = crate::configs::resolve(&a.config)?;
    let store = StoreLayout::load(&a.config)?;
    let mut cfg = EdgeConfig::load(&a.config)?;
    apply_args(&mut cfg, &a);
    cfg.check(&a.config)?;
    if let Some(addr) = a.metrics.or(cfg.metrics) {
        let labels = [
            ("store", store.store.as_str()),
            ("robot", cfg.robot.as_str()),
        ];
        crate::metrics::serve(addr, &labels)?;
    }
    let foxglove_ws = a.foxglove_ws.or(cfg.foxglove_ws);
    if foxglove_ws.is_some() && !cfg.session_logs {
        bail!(
            "{}: the live Foxglove view shows the visit logs, and [edge] session_logs = false writes none",
            a.config.display()
        );
    }
    if (a.source == SourceKind::Live || a.keep_running) && a.offline {
        bail!("--source live and --keep-running need Zenoh; drop --offline");
    }
    let dir = cfg.robot_dir(&store.store);
    let calibration = load_calibration(&cfg, &store)?;
    if calibration.is_none() && cfg.mode == EdgeMode::Collect {
        bail!(
            "{}: collect mode needs [edge] calibration = \"...\" (fit one with `hri abstract --fit-calibration`)",
            a.config.display()
        );
    }
    let models_dir = dir.join("models");
    let trust = Trust::load(&cfg.learner_keys).context("edge.learner_keys")?;
    let model = if cfg.mode == EdgeMode::Serve {
        starting_model(&models_dir, &trust, cfg.model.as_deref())?
    } else {
        None
    };
    let outbox = Outbox::open(&dir.join("outbox"))?;
    let log_dir = cfg.session_logs.then(|| dir.join("logs"));
    if let Some(d) = &log_dir {
        std::fs::create_dir_all(d).with_context(|| format!("creating {}", d.display()))?;
    }
    let pacing = if a.speed == 0.0 {
        Pacing::Fast
    } else {
        Pacing::real_time(a.speed)?
    };
    let setup = AgentSetup {
        store: store.clone(),
        robot: cfg.robot.clone(),
        mode: cfg.mode,
        brain: BrainConfig {
            yields: cfg.yields,
            ..BrainConfig::default()
        },
        calibration,
        log_dir: log_dir.clone(),
        record_id_seed: None,
    };
    let keys = Keys::new(&cfg.prefix)?;
    if trust.is_empty() {
        eprintln!(
            "warning: no edge.learner_keys in {}: models from the fleet will be refused",
            a.config.display()
        );
    }
    eprintln!(
        "edge {}/{} in {} mode, model {}, data in {}",
        store.store,
        cfg.robot,
        cfg.mode.as_str(),
        model
            .as_ref()
            .map_or("none (waiting for a rollout)", |m| m.0.as_str()),
        dir.display()
    );
    let mut agent = Agent::new(setup, model);
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    let live = match foxglove_ws {
        Some(addr) => {
            let name = format!("hri edge {}/{}", store.store, cfg.robot);
            let view = rt.block_on(LiveView::start(addr, &name))?;
            eprintln!(
                "Foxglove live view on ws://{} (Foxglove: Open connection, Foxglove WebSocket)",
                view.addr()
            );
            agent = agent.with_live_view(view.feed());
            Some(view)
        }
        None => None,
    };
    let report = rt.block_on(async {
        let session = if a.offline {
            None
        } else {
            Some(hri_net::open(&cfg.zenoh).await?)
        };
        if session.is_some()
            && let Some(key) = twin(&cfg, &keys, &store.store).await?
        {
            bail!(
                "another agent is already running as {}/{} (its liveliness token {key} is up): stop it, or give this one another robot id",
                store.store,
                cfg.robot
            );
        }
        let opts = SourceOptions::default();
        let mut sources = open_sources(&a, session.as_ref(), &keys, &store, pacing, opts).await?;
        if a.keep_running && a.source != SourceKind::Live {
            let s = session.as_ref().context("--keep-running needs zenoh")?;
            sources.push(Source::Live(
                LiveSource::subscribe(s, &keys, &store.store, opts).await?,
            ));
        }
        let (stop_tx, stop) = tokio::sync::watch::channel(false);
        tokio::spawn(async move {
            if stop_signal().await {
                eprintln!("stopping (the open visit is closed and kept)");
                let _ = stop_tx.send(true);
            }
        });
        if a.keep_running && a.progress_every > 0 {
            tokio::spawn(progress(
                Duration::from_secs(a.progress_every),
                outbox.clone(),
                log_dir.clone(),
                models_dir.clone(),
                trust.clone(),
            ));
        }
        let wiring = Wiring {
            session,
            keys: keys.clone(),
            outbox: Some(outbox),
            models_dir: Some(models_dir),
            uplink: UplinkConfig::default(),
            model_poll: Duration::from_secs(10),
            drain: Duration::from_secs(a.drain),
            trust,
            bundle_bytes: cfg.limits.bundle_bytes,
        };
        Ok::<AgentReport, anyhow::Error>(run(agent, sources, wiring, stop).await)
    })?;
    if let Some(view) = live {
        let c = view.feed();
        let (sent, dropped) = (
            c.counters().sent.load(Relaxed),
            c.counters().dropped.load(Relaxed),
        );
        println!("live view: messages sent {sent}, dropped (viewer behind) {dropped}");
        rt.block_on(view.stop());
    }
    print_report(&report, log_dir.as_deref());
    if let Some(other) = &report.contested {
        bail!(
            "another agent runs as {}/{} (instance {}, up {:.0} s) and keeps that identity: this one stopped; give it another robot id",
            store.store,
            cfg.robot,
            other.instance.as_deref().unwrap_or("of an older version"),
            other.uptime_secs
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The command line's settings over the config file's.
fn apply_args(cfg: &mut EdgeConfig, a: &EdgeArgs) {
    if let Some(m) = a.mode {
        cfg.mode = match m {
            Mode::Collect => EdgeMode::Collect,
            Mode::Serve => EdgeMode::Serve,
        };
    }
    if let Some(r) = &a.robot {
        cfg.robot = r.clone();
    }
    if let Some(d) = &a.data_dir {
        cfg.data_dir = d.clone();
    }
    if let Some(m) = &a.model {
        cfg.model = Some(m.clone());
    }
    if !a.connect.is_empty() || !a.listen.is_empty() {
        cfg.zenoh.connect = a.connect.clone();
        cfg.zenoh.listen = a.listen.clone();
    }
    if let Some(z) = &a.zenoh_config {
        // The file's endpoints, unless given on the command line.
        cfg.zenoh.config = Some(z.clone());
        if a.connect.is_empty() && a.listen.is_empty() {
            cfg.zenoh.connect.clear();
            cfg.zenoh.listen.clear();
        }
    }
}

/// The visits the agent serves: live tracks and speech from Zenoh,
/// sensor logs replayed, or simulated visits.
async fn open_sources(
    a: &EdgeArgs,
    session: Option<&zenoh::Session>,
    keys: &Keys,
    store: &StoreLayout,
    pacing: Pacing,
    opts: SourceOptions,
) -> Result<Vec<Source>> {
    Ok(match a.source {
        SourceKind::Live => {
            let s = session.context("live needs zenoh")?;
            vec![Source::Live(
                LiveSource::subscribe(s, keys, &store.store, opts).await?,
            )]
        }
        SourceKind::Replay => {
            let files = mcap_files(&a.logs)?;
            if files.is_empty() {
                bail!("--source replay needs --log FILE or a folder of *.mcap");
            }
            files
                .iter()
                .map(|f| Ok(Source::Replay(ReplaySource::open(f, pacing, opts)?)))
                .collect::<Result<Vec<_>>>()?
        }
        SourceKind::Sim => sim_sources(
            store,
            &SimParams::default(),
            a.seed,
            0..a.sessions,
            pacing,
            opts,
        )?,
    })
}

/// The liveliness key of an agent already up as this store and robot.
/// Asked through a short-lived client session: two peers behind a router
/// do not see each other's tokens, a client does. An endpoint that cannot
/// be reached yet is no evidence of a twin (the agent retries later).
async fn twin(cfg: &EdgeConfig, keys: &Keys, store: &str) -> Result<Option<String>> {
    if cfg.zenoh.connect.is_empty() {
        return Ok(None);
    }
    let probe = ZenohEndpoints {
        listen: Vec::new(),
        mode: Some(ZenohMode::Client),
        ..cfg.zenoh.clone()
    };
    let Ok(Ok(session)) = tokio::time::timeout(Duration::from_secs(3), hri_net::open(&probe)).await
    else {
        return Ok(None);
    };
    let found =
        hri_edge::already_alive(&session, keys, store, &cfg.robot, Duration::from_secs(3)).await;
    let _ = session.close().await;
    Ok(found?)
}

/// Ctrl-C, or SIGTERM (what `kill` and service managers send): either
/// ends the agent cleanly, with its report.
async fn stop_signal() -> bool {
    #[cfg(unix)]
    {
        use tokio::signal::unix::{SignalKind, signal};
        let Ok(mut term) = signal(SignalKind::terminate()) else {
            return tokio::signal::ctrl_c().await.is_ok();
        };
        tokio::select! {
            r = tokio::signal::ctrl_c() => r.is_ok(),
            _ = term.recv() => true,
        }
    }
    #[cfg(not(unix))]
    {
        tokio::signal::ctrl_c().await.is_ok()
    }
}
