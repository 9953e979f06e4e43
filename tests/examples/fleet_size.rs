//! How many shops one router carries: a real `hri router` and a real
//! `hri fleet` learner (each its own process, so their CPU and memory are
//! their own), and N edges, each a real Zenoh session (client of the
//! router) with its liveliness token, status queryable, uplink (one record
//! to deliver) and model receiver, as `hri edge` runs them. The edges share
//! this process, as they never would in a shop: their cost is printed on
//! its own line.
//!
//! At each step (N = 10, 100, 250, 500, 1000 below the first argument,
//! then the argument itself) it
//! prints the router's and the learner's CPU over an idle 5 s window and
//! their memory, the records stored, how long `hri fleet status` takes and
//! how many alive robots it lists. At the end, a rollout of a signed
//! nb-1 bundle to everyone at once and the time until the last edge has
//! installed it. The first row (10 edges) is the baseline the others are
//! read against, in the same run.
//!
//! `cargo run -p hri-tests --example fleet_size -- [max edges]`
//! (needs `hri` built: `cargo build --workspace --bin hri`). Zenoh's
//! default `transport/unicast/max_sessions` is 1000 per router: with the
//! learner that leaves room for 999 edges, and the 1000th one's open
//! waits for ever; past that the router's config must raise it.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use hri_edge::Outbox;
use hri_edge::Uplink;
use hri_edge::{ModelReceiver, ReceiverConfig};
use hri_edge::{StatusBoard, StatusServer};
use hri_policies::predict::{FitConfig, PredictorKind, fit};
use hri_shared::config::{StoreLayout, ZenohEndpoints, ZenohMode};
use hri_shared::keys::Keys;
use hri_shared::record::sample_session;
use hri_shared::signing::{Signer, Trust};
use hri_sim::{SimParams, human_sessions};
use hri_tests::{fast_uplink, free_port, jsonl_files, wait_until};
use tokio::sync::mpsc;

const STEPS: [usize; 5] = [10, 100, 250, 500, 1000];

/// The `hri` binary beside this example's folder (`target/debug/hri`).
fn hri_bin() -> PathBuf {
    let exe = std::env::current_exe().expect("own path");
    let bin = exe
        .parent()
        .and_then(Path::parent)
        .map(|d| d.join("hri"))
        .expect("target folder");
    assert!(
        bin.exists(),
        "{} not found: cargo build --workspace --bin hri",
        bin.display()
    );
    bin
}

fn spawn(args: &[&str], log: &Path) -> Child {
    let out = std::fs::File::create(log).expect("log file");
    Command::new(hri_bin())
        .args(args)
        .stdout(out.try_clone().expect("log file"))
        .stderr(out)
        .spawn()
        .expect("spawn hri")
}

/// CPU seconds (user + system) and resident MB (now, peak) of a process.
fn usage(pid: u32) -> Option<(f64, f64, f64)> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let f: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let cpu = (f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?) / 100.0;
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let kb = |key: &str| -> Option<f64> {
        status
            .lines()
            .find(|l| l.starts_with(key))?
            .split_whitespace()
            .nth(1)?
            .parse::<f64>()
            .ok()
    };
    Some((cpu, kb("VmRSS:")? / 1024.0, kb("VmHWM:")? / 1024.0))
}

/// One edge as `hri edge` wires it, minus the agent.
struct Edge {
    status: StatusServer,
    uplink: Uplink,
    models: ModelReceiver,
}

async fn start_edge(i: usize, ep: &str, dir: &Path, trust: &Trust, tx: mpsc::Sender<()>) -> Edge {
    let (store, robot) = (format!("store-{}", i % 50), format!("robot-{i}"));
    let keys = Keys::default();
    let ends = ZenohEndpoints {
        mode: Some(ZenohMode::Client),
        ..ZenohEndpoints::connecting(&[ep.to_owned()])
    };
    let session = hri_net::open(&ends).await.expect("edge session");
    let home = dir.join(format!("edge-{i}"));
    let outbox = Outbox::open(&home.join("outbox")).expect("outbox");
    let s = sample_session(&store, &format!("{store}/{robot}/0001"), 0.0, 20);
    outbox.push_session(&keys, &robot, &s).expect("push");
    let board = StatusBoard::new(&store, &robot);
    board.set_mode("serve");
    let status = StatusServer::start(&session, &keys, board)
        .await
        .expect("status");
    let (uplink, _) = Uplink::spawn(session.clone(), outbox, fast_uplink());
    let mut rc = ReceiverConfig::new(&store, &robot, &home.join("models"), trust.clone());
    rc.poll = Duration::from_secs(120);
    let (itx, mut irx) = mpsc::channel(1);
    tokio::spawn(async move {
        while irx.recv().await.is_some() {
            let _ = tx.send(()).await;
        }
    });
    let models = ModelReceiver::spawn(session, keys, rc, None, itx);
    Edge {
        status,
        uplink,
        models,
    }
}

/// `hri fleet status` against the learner: seconds, alive robots listed.
fn status(cfg: &Path) -> (f64, usize) {
    let t0 = Instant::now();
    let out = Command::new(hri_bin())
        .args(["fleet", "--config"])
        .arg(cfg)
        .args(["status", "--timeout", "60"])
        .stderr(Stdio::null())
        .output()
        .expect("hri fleet status");
    let secs = t0.elapsed().as_secs_f64();
    let text = String::from_utf8_lossy(&out.stdout);
    let alive = text
        .lines()
        .filter(|l| l.starts_with("store-") && l.contains(" yes "))
        .count();
    (secs, alive)
}

#[tokio::main(flavor = "multi_thread", worker_threads = 2)]
async fn main() {
    let max: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1000);
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let ep = format!("tcp/127.0.0.1:{}", free_port());
    let signer = Signer::generate().expect("key");
    signer.write_pair(&d.join("keys"), "learner").expect("keys");
    let trust = Trust::new(vec![signer.public()]);

    eprintln!("fitting an nb-1 bundle on 20 simulated visits ...");
    let layout = StoreLayout::load(
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../configs/stores/store-a.toml"
        )
        .as_ref(),
    )
    .expect("store-a");
    let mut fc = FitConfig::new(PredictorKind::Nb1);
    fc.version = "v1".into();
    let train = human_sessions(&layout, &SimParams::default(), 20, 3);
    let (_, bytes) = fit(&train, &fc, &mut |_| {}).expect("fit");
    hri_fleet::Registry::open(&d.join("fleet"))
        .expect("registry")
        .with_signer(Some(std::sync::Arc::new(signer)))
        .put("v1", &bytes)
        .expect("register v1");

    let cfg = d.join("fleet.toml");
    std::fs::write(
        &cfg,
        format!(
            "data_dir = \"fleet\"\nsigning_key = \"keys/learner.key\"\n\
             [zenoh]\nconnect = [\"{ep}\"]\nmode = \"client\"\n\
             [train]\npredictor = \"nb-1\"\nevery_sessions = 1000000\n"
        ),
    )
    .expect("fleet.toml");
    let mut router = spawn(&["router", "--listen", &ep], &d.join("router.log"));
    tokio::time::sleep(Duration::from_millis(500)).await;
    let mut learner = spawn(
        &["fleet", "--config", cfg.to_str().expect("utf-8")],
        &d.join("fleet.log"),
    );
    tokio::time::sleep(Duration::from_secs(2)).await;

    let (tx, mut installed) = mpsc::channel(max.max(1));
    let mut edges = Vec::new();
    println!(
        "| edges | router CPU idle | router RSS | learner CPU idle | learner RSS | edges' process RSS | records stored | `hri fleet status` | alive listed |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let sessions_dir = d.join("fleet/sessions");
    let mut steps: Vec<usize> = STEPS.iter().copied().filter(|&n| n < max).collect();
    steps.push(max);
    for n in steps {
        let t0 = Instant::now();
        while edges.len() < n {
            let i = edges.len();
            edges.push(start_edge(i, &ep, d, &trust, tx.clone()).await);
        }
        let opened = t0.elapsed().as_secs_f64();
        let stored = wait_until(Duration::from_secs(120), || {
            jsonl_files(&sessions_dir).len() >= n
        })
        .await;
        let (r0, l0) = (usage(router.id()), usage(learner.id()));
        tokio::time::sleep(Duration::from_secs(5)).await;
        let (r1, l1) = (usage(router.id()), usage(learner.id()));
        let pct = |a: Option<(f64, f64, f64)>, b: Option<(f64, f64, f64)>| {
            a.zip(b).map_or("?".into(), |(a, b)| {
                format!("{:.1} %", (b.0 - a.0) / 5.0 * 100.0)
            })
        };
        let mb = |u: Option<(f64, f64, f64)>| u.map_or("?".into(), |u| format!("{:.0} MB", u.1));
        let (secs, alive) = status(&cfg);
        println!(
            "| {n} (opened in {opened:.1} s) | {} | {} | {} | {} | {} | {}{} | {secs:.2} s | {alive} |",
            pct(r0, r1),
            mb(r1),
            pct(l0, l1),
            mb(l1),
            mb(usage(std::process::id())),
            jsonl_files(&sessions_dir).len(),
            if stored { "" } else { " (not all)" },
        );
    }

    let n = edges.len();
    let t0 = Instant::now();
    let out = Command::new(hri_bin())
        .args(["fleet", "--config"])
        .arg(&cfg)
        .args(["rollout", "v1", "--force"])
        .output()
        .expect("hri fleet rollout");
    assert!(out.status.success(), "rollout: {out:?}");
    let mut got = 0;
    let mut first = None;
    while got < n {
        match tokio::time::timeout(Duration::from_secs(180), installed.recv()).await {
            Ok(Some(())) => {
                got += 1;
                first.get_or_insert(t0.elapsed().as_secs_f64());
            }
            _ => break,
        }
    }
    println!(
        "rollout of v1 ({} kB, signed) to {n} edges: first installed after {:.2} s, {got} of {n} after {:.2} s (from `hri fleet rollout` starting)",
        bytes.len() / 1000,
        first.unwrap_or(f64::NAN),
        t0.elapsed().as_secs_f64()
    );
    for e in edges {
        e.models.stop().await;
        e.uplink.stop().await;
        e.status.stop().await;
    }
    let _ = learner.kill();
    let _ = router.kill();
    let _ = learner.wait();
    let _ = router.wait();
}
