//! One simulated shop of the demo: its edge agent collecting (phase 1)
//! and its robot serving with the installed bundle (phase 2).

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result};
use hri_edge::Outbox;
use hri_edge::UplinkConfig;
use hri_edge::brain::{Brain, BrainConfig, World};
use hri_edge::load_last_good;
use hri_edge::{Agent, AgentSetup};
use hri_edge::{AgentReport, Wiring, run};
use hri_edge::{LiveSource, Pacing, Source, SourceOptions, sim_sources};
use hri_edge::{RobotClerk, run_robot};
use hri_shared::config::{EdgeConfig, EdgeMode, StoreLayout, ZenohEndpoints};
use hri_shared::keys::Keys;
use hri_sim::{Measures, SimParams};
use indicatif::{ProgressBar, ProgressStyle};
use tokio::sync::watch;

use super::{DemoArgs, ROBOT};

pub(super) struct Shop {
    pub store: StoreLayout,
    pub dir: PathBuf,
    pub outbox: Outbox,
    pub stop: watch::Sender<bool>,
    pub task: tokio::task::JoinHandle<AgentReport>,
}

/// How every shop reaches the fleet: where to connect, the key layout,
/// and the learner keys it pins.
pub(super) struct FleetLink<'a> {
    pub connect: &'a ZenohEndpoints,
    pub keys: &'a Keys,
    pub trust: &'a hri_shared::signing::Trust,
    /// Each store's Zenoh identity file (empty with `--insecure`).
    pub identities: &'a [(String, std::path::PathBuf)],
}

pub(super) async fn start_shop(
    a: &DemoArgs,
    path: &Path,
    out: &Path,
    link: &FleetLink<'_>,
    k: u64,
    visits: std::ops::Range<u64>,
) -> Result<Shop> {
    let FleetLink {
        connect,
        keys,
        trust,
        identities,
    } = *link;
    let store = StoreLayout::load(path)?;
    let cfg = EdgeConfig::load(path)?;
    let calibration = crate::edge::load_calibration(&cfg, &store)?
        .with_context(|| format!("{}: no [edge] calibration", path.display()))?;
    let dir = out.join("edge").join(&store.store).join(ROBOT);
    let outbox = Outbox::open(&dir.join("outbox"))?;
    let logs = dir.join("logs");
    std::fs::create_dir_all(&logs)?;
    let mut endpoints = connect.clone();
    endpoints.config = identities
        .iter()
        .find(|(s, _)| *s == store.store)
        .map(|(_, p)| p.clone());
    let session = hri_net::open(&endpoints).await?;
    let mut sources = sim_sources(
        &store,
        &SimParams::default(),
        a.seed * 100 + k,
        visits,
        Pacing::Fast,
        SourceOptions::default(),
    )?;
    // Then the shop stays up (status, rollout) until the demo ends.
    sources.push(Source::Live(
        LiveSource::subscribe(&session, keys, &store.store, SourceOptions::default()).await?,
    ));
    let agent = Agent::new(
        AgentSetup {
            store: store.clone(),
            robot: ROBOT.into(),
            mode: EdgeMode::Collect,
            brain: BrainConfig::default(),
            calibration: Some(calibration),
            log_dir: Some(logs),
            record_id_seed: Some(a.seed * 100 + k),
        },
        None,
    );
    let (stop, stop_rx) = watch::channel(false);
    let wiring = Wiring {
        session: Some(session),
        keys: keys.clone(),
        outbox: Some(outbox.clone()),
        models_dir: Some(dir.join("models")),
        uplink: UplinkConfig::default(),
        model_poll: Duration::from_secs(2),
        drain: Duration::from_secs(30),
        trust: trust.clone(),
        bundle_bytes: cfg.limits.bundle_bytes,
    };
    let task = tokio::spawn(run(agent, sources, wiring, stop_rx));
    Ok(Shop {
        store,
        dir,
        outbox,
        stop,
        task,
    })
}

/// The shop's robot serves closed-loop visits with its installed bundle;
/// its records go into the shop's outbox.
pub(super) async fn serve_shop(
    a: &DemoArgs,
    s: &Shop,
    keys: &Keys,
    trust: &hri_shared::signing::Trust,
    k: u64,
    out: &Path,
) -> Result<Measures> {
    let inst = load_last_good(&s.dir.join("models"), trust).context("no installed model")?;
    let store = s.store.clone();
    let outbox = s.outbox.clone();
    let keys = keys.clone();
    let n = a.robot_sessions;
    let seed = 10_000 + a.seed * 100 + k;
    let dir = out.join("robot").join(&store.store);
    let bar = ProgressBar::new(n);
    bar.set_style(
        ProgressStyle::with_template("{elapsed:>4} {msg} {pos}/{len} {bar:30}").expect("template"),
    );
    bar.set_message(format!("{} robot visits", store.store));
    let b = bar.clone();
    let m = tokio::task::spawn_blocking(move || {
        let brain = Brain::new(
            inst.runtime,
            World::from_store(&store),
            BrainConfig::default(),
            None,
        );
        let mut clerk = RobotClerk::new(brain, ROBOT);
        run_robot(
            &store,
            &SimParams::default(),
            &mut clerk,
            n,
            seed,
            Some(&dir),
            |i, rec| {
                b.set_position(i);
                if let Err(e) = outbox.push_session(&keys, ROBOT, rec) {
                    tracing::error!("robot record not queued: {e}");
                }
            },
        )
    })
    .await
    .context("the robot task")??;
    bar.finish();
    Ok(m)
}
