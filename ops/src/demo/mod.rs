//! `hri demo`: the whole fleet on one machine, in one command. An
//! embedded Zenoh router; the learner; three simulated shops with
//! different layouts, each with its edge agent. Phase 1: human clerks
//! serve simulated customers, the agents abstract the visits and upload
//! the records; after each half of the visits the learner retrains, gates
//! the candidate against production and rolls it out (canary first). Phase 2: each shop's robot serves
//! simulated customers with the bundle its agent installed from the
//! rollout, and its human-robot records go up for monitoring. Everything
//! is written under one folder.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use clap::Args;
use hri_edge::load_last_good;
use hri_fleet::Stage;
use hri_fleet::SystemClock;
use hri_fleet::ingest::IngestEvent;
use hri_fleet::train::LearnConfig;
use hri_fleet::{Learner, LearnerConfig};
use hri_policies::predict::{FitConfig, PredictorKind};
use hri_policies::text::Dim;
use hri_shared::config::ZenohEndpoints;
use hri_shared::keys::Keys;
use hri_shared::record::Source as RecordSource;
use indicatif::{ProgressBar, ProgressStyle};

const ROBOT: &str = "robot-1";
/// As `hri train` and the fleet learner by default.
const LSA_DIM: usize = 100;
const STORES: [&str; 3] = ["store-a", "store-b", "store-c"];

mod shop;
mod summary;
use shop::{serve_shop, start_shop};
use summary::{Row, first_visit_log, history, runs_chart, size_of, summary_json, table};

#[derive(Args)]
pub struct DemoArgs {
    /// The folder for everything the demo writes (default: a new
    /// data/demo-<time> folder here; `data/` is git-ignored).
    #[arg(long)]
    out: Option<PathBuf>,
    /// The project's configs folder (store files, calibrations); when
    /// `./configs` is not there, the built-in copy (see `HRI_CONFIGS`).
    #[arg(long, env = "HRI_CONFIGS", default_value = "configs")]
    configs: PathBuf,
    /// Human-served visits per shop in phase 1; the learner retrains after
    /// each half of them.
    #[arg(long, default_value_t = 120)]
    sessions: u64,
    /// Robot-served visits per shop in phase 2.
    #[arg(long, default_value_t = 40)]
    robot_sessions: u64,
    #[arg(long, value_enum, default_value = "dnn-3-am")]
    predictor: crate::learn::Predictor,
    #[arg(long, default_value_t = 60)]
    max_epochs: usize,
    /// Seconds the canary must stay healthy before everyone gets the model.
    #[arg(long, default_value_t = 5)]
    canary_window: u64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// No identities: a router on plain TCP without authentication or access control
    /// (the demo is secured by default, `docs/security.md`).
    #[arg(long)]
    insecure: bool,
}

fn free_port() -> Result<u16> {
    let l = std::net::TcpListener::bind("127.0.0.1:0").context("finding a free port")?;
    Ok(l.local_addr()?.port())
}

fn spinner(msg: &str) -> ProgressBar {
    let b = ProgressBar::new_spinner();
    b.set_style(ProgressStyle::with_template("{spinner} {elapsed:>4} {msg}").expect("template"));
    b.enable_steady_tick(Duration::from_millis(200));
    b.set_message(msg.to_owned());
    b
}

pub fn run_demo(mut a: DemoArgs) -> Result<ExitCode> {
    let kind = a.predictor.0;
    a.configs = crate::configs::resolve(&a.configs)?;
    let out = a.out.clone().unwrap_or_else(|| {
        let t = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        PathBuf::from("data").join(format!("demo-{t}"))
    });
    if out.exists() && std::fs::read_dir(&out).is_ok_and(|mut d| d.next().is_some()) {
        bail!(
            "{} exists and is not empty: pick another --out",
            out.display()
        );
    }
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    say!("hri demo: writing everything under {}", out.display());
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .context("starting the async runtime")?;
    let t0 = Instant::now();
    let rows = rt.block_on(demo(&a, kind, &out))?;
    let table = table(&rows);
    let mut history = history(&out);
    if let Some(svg) = runs_chart(&out) {
        std::fs::write(out.join("runs.svg"), svg)?;
        history.push_str("\n![candidate and production agreement per run](runs.svg)\n");
    }
    if crate::output::json() {
        crate::output::print_json("hri.cli.demo/1", &summary_json(&rows, &out));
    } else {
        print!("\n{table}{history}");
    }
    std::fs::write(
        out.join("summary.md"),
        format!("# hri demo (seed {})\n\n{table}{history}", a.seed),
    )?;
    say!(
        "\ndone in {:.0} s; {:.1} MB under {}; the tables are in summary.md, records in fleet/, visit logs in edge/*/robot-1/logs/",
        t0.elapsed().as_secs_f64(),
        size_of(&out) as f64 / 1e6,
        out.display()
    );
    if let Some(log) = first_visit_log(&out.join("edge")) {
        say!(
            "to watch a visit, open its log in Foxglove (desktop app: File > Open local file; \
             or drop it on the web app's window): {}",
            log.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

async fn demo(a: &DemoArgs, kind: PredictorKind, out: &Path) -> Result<Vec<Row>> {
    let port = free_port()?;
    // Secured, every link is mutual TLS: the router shows its certificate
    // and admits only certificates of the demo's own CA.
    let ep = match a.insecure {
        true => format!("tcp/127.0.0.1:{port}"),
        false => format!("tls/127.0.0.1:{port}"),
    };
    // Identities of the demo's own, as `hri keys new-fleet` makes them:
    // the router admits only these users and certificates and binds each
    // to its keys.
    let secure = match a.insecure {
        true => None,
        false => Some(crate::site::write_fleet(
            &out.join("secure"),
            "hri",
            &STORES,
            &ep,
        )?),
    };
    let router_endpoints = ZenohEndpoints {
        config: secure.as_ref().map(|f| f.router.clone()),
        ..ZenohEndpoints::listening(std::slice::from_ref(&ep))
    };
    let router = hri_net::open_router_with(&router_endpoints)
        .await
        .with_context(|| format!("starting the embedded router on {ep}"))?;
    match &secure {
        Some(f) => say!(
            "router listening on {ep}, with mutual TLS, user/password and access control ({})",
            f.router.display()
        ),
        None => say!("router listening on {ep}, insecure: anyone may connect"),
    }
    let connect = ZenohEndpoints::connecting(std::slice::from_ref(&ep));
    let mut fit = FitConfig::new(kind);
    fit.train.max_epochs = a.max_epochs;
    fit.customer_text.dim = Dim::Fixed(LSA_DIM);
    fit.clerk_text.dim = Dim::Fixed(LSA_DIM);
    fit.seed = a.seed;
    let total = a.sessions as usize * STORES.len();
    let learn = LearnConfig {
        fit,
        // The demo asks for a run after each half (below), so the runs see
        // the same sessions however fast the machine uploads.
        every_sessions: 0,
        canary: vec![format!("{}/{ROBOT}", STORES[0])],
        window_secs: a.canary_window as f64,
        check_every: Duration::from_secs(1),
        seed: a.seed,
        ..LearnConfig::default()
    };
    // A key pair of the demo's own, as `hri keys new-learner` makes it: the
    // learner signs, every shop pins the public half.
    let signer = hri_shared::signing::Signer::generate()?;
    let (_, public) = signer.write_pair(&out.join("keys"), "learner")?;
    let trust = hri_shared::signing::Trust::load(&[public])?;
    say!(
        "learner key {} (in {})",
        signer.public(),
        out.join("keys").display()
    );
    let (learner, mut events) = Learner::start(&LearnerConfig {
        prefix: "hri".into(),
        data_dir: out.join("fleet"),
        zenoh: ZenohEndpoints {
            config: secure.as_ref().map(|f| f.learner.clone()),
            ..connect.clone()
        },
        // Edges are peers; between two peers a router does not relay.
        mode: hri_shared::config::ZenohMode::Client,
        learn,
        clock: std::sync::Arc::new(SystemClock),
        signer: Some(std::sync::Arc::new(signer)),
        limits: Default::default(),
    })
    .await?;
    let keys = Keys::default();

    // Phase 1: human clerks; the agents collect and upload.
    say!(
        "phase 1: {} human-served visits in each of {}",
        a.sessions,
        STORES.join(", ")
    );
    // Each half of the visits is collected, stored and trained on before
    // the next starts: a run then sees the same sessions in every demo
    // with the same seed, however fast the machine uploads.
    let half = a.sessions.div_ceil(2);
    let identities = secure
        .as_ref()
        .map(|f| f.stores.clone())
        .unwrap_or_default();
    let link = shop::FleetLink {
        connect: &connect,
        keys: &keys,
        trust: &trust,
        identities: &identities,
    };
    let mut shops = Vec::new();
    let mut stored = 0;
    let mut version = String::new();
    for (round, visits) in [0..half, half..a.sessions].into_iter().enumerate() {
        for s in shops.drain(..) {
            let s: shop::Shop = s;
            let _ = s.stop.send(true);
            s.task.await.context("a shop's agent task")?;
        }
        for (k, name) in STORES.iter().enumerate() {
            let path = a.configs.join("stores").join(format!("{name}.toml"));
            shops.push(start_shop(a, &path, out, &link, k as u64, visits.clone()).await?);
        }
        let wanted = visits.end as usize * STORES.len();
        stored = collect(&mut events, stored, wanted, total).await?;
        let run = learner.train_now().await?;
        say!(
            "  {} on {} sessions: {}",
            run.id,
            run.data.train_sessions,
            run.reason
        );
        version = trained(&learner, kind, out, round + 1).await?;
    }
    let sp = spinner("waiting for every shop to install it");
    for s in &shops {
        let models = s.dir.join("models");
        while load_last_good(&models, &trust).is_none_or(|i| i.manifest.version != version) {
            tokio::time::sleep(Duration::from_millis(300)).await;
        }
    }
    sp.finish_with_message(format!("every shop runs {version}"));

    // Phase 2: the robots serve with what they installed.
    say!(
        "phase 2: {} robot-served visits in each shop",
        a.robot_sessions
    );
    let mut rows = Vec::new();
    for (k, s) in shops.iter().enumerate() {
        let m = serve_shop(a, s, &keys, &trust, k as u64, out).await?;
        rows.push(Row {
            store: s.store.store.clone(),
            name: s.store.name.clone(),
            collected: 0,
            version: version.clone(),
            robot: m,
            uploaded: 0,
        });
    }
    let sp = spinner("uploading the robots' records");
    let deadline = Instant::now() + Duration::from_secs(120);
    while shops.iter().any(|s| s.outbox.depth() > 0) && Instant::now() < deadline {
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    sp.finish_and_clear();
    let status = learner.status().await;
    for (row, shop) in rows.iter_mut().zip(shops) {
        let _ = shop.stop.send(true);
        let report = shop.task.await.context("a shop's agent task")?;
        tracing::debug!("{}: {:?}", row.store, report.stats);
        let r = status.robots.iter().find(|r| r.store == row.store);
        let sessions = learner
            .store()
            .list(&hri_fleet::SessionFilter {
                store: Some(row.store.clone()),
                ..Default::default()
            })
            .unwrap_or_default();
        row.collected = sessions
            .iter()
            .filter(|e| e.source == RecordSource::HumanHuman)
            .count();
        row.uploaded = sessions.len() - row.collected;
        if let Some(v) = r
            .and_then(|r| r.status.as_ref())
            .and_then(|s| s.model_version.clone())
        {
            row.version = v;
        }
    }
    learner.stop().await?;
    let _ = router.close().await;
    Ok(rows)
}

/// Waits until `wanted` human-human records are stored at the learner
/// (of `total` in the demo); returns the count.
async fn collect(
    events: &mut tokio::sync::broadcast::Receiver<IngestEvent>,
    mut stored: usize,
    wanted: usize,
    total: usize,
) -> Result<usize> {
    let bar = ProgressBar::new(total as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed:>4} records stored at the learner {pos}/{len} {bar:30}",
        )
        .expect("template"),
    );
    bar.set_position(stored as u64);
    while stored < wanted {
        match tokio::time::timeout(Duration::from_secs(120), events.recv()).await {
            Ok(Ok(IngestEvent::Stored(e))) if e.source == RecordSource::HumanHuman => {
                stored += 1;
                bar.set_position(stored as u64);
            }
            Ok(Ok(_)) => {}
            Ok(Err(tokio::sync::broadcast::error::RecvError::Lagged(n))) => stored += n as usize,
            Ok(Err(_)) => bail!("the learner stopped"),
            Err(_) => bail!("no record for 2 minutes ({stored} of {wanted} stored)"),
        }
    }
    bar.finish();
    Ok(stored)
}

/// Waits until the learner has finished `runs` runs and its rollout is
/// stable; returns the production version.
async fn trained(
    learner: &Learner,
    kind: PredictorKind,
    out: &Path,
    runs: usize,
) -> Result<String> {
    let sp = spinner(&format!(
        "training {} on the shops' sessions",
        kind.as_str()
    ));
    loop {
        let st = learner.status().await;
        let done = hri_fleet::train::read_records(&out.join("fleet")).len();
        match (&st.production, &st.stage) {
            (Some(v), Stage::Stable) if done >= runs && !st.training => {
                sp.finish_with_message(format!("run {done}: {v} is production"));
                return Ok(v.clone());
            }
            (None, Stage::Stable) if done >= runs && !st.training => bail!(
                "the learner promoted no model: {}",
                st.last_run.map_or("no run".into(), |r| r.reason)
            ),
            (_, Stage::Canary { version, .. }) => sp.set_message(format!(
                "run {done}: {version} on trial on {}/{ROBOT}",
                STORES[0]
            )),
            _ => sp.set_message(format!(
                "run {} of 2, production {}",
                done + 1,
                st.production.as_deref().unwrap_or("none")
            )),
        }
        tokio::time::sleep(Duration::from_millis(500)).await;
    }
}
