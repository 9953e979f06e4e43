//! The learner's memory while it trains on many sessions: fills a real
//! session store with simulated visits of the three shops, then runs one
//! training run exactly as the schedule does (load every human-human
//! session, hold out, fit, evaluate candidate, register), and prints the
//! process's resident memory before and at its peak (Linux /proc).
//!
//! `cargo run -p hri-tests --example train_memory -- [sessions] [predictor] [epochs] [window] [store dir]`
//! (`window` > 0: train on the most recent that many, `[train] window_sessions`;
//! a store dir that already holds sessions is trained on as it is;
//! predictor `fill` only fills the store and exits, so that a measured run
//! starts from a filled store).

use std::time::Instant;

use hri_fleet::Registry;
use hri_fleet::Trigger;
use hri_fleet::train::{LearnConfig, run};
use hri_fleet::{Incoming, SessionStore};
use hri_policies::predict::{FitConfig, PredictorKind};
use hri_shared::config::StoreLayout;
use hri_sim::{Interpreter, SimParams, human_session};

fn rss_mb(field: &str) -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with(field))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

/// Simulates `n` visits of the three shops into the store at `data`, one
/// visit at a time in batches of 100 (holding them all first would put
/// the simulator's memory into the learner's peak when run in one go).
fn fill(data: &std::path::Path, n: u64) {
    let store = SessionStore::open(data).expect("store");
    let mut done = 0u64;
    for (k, name) in ["store-a", "store-b", "store-c"].iter().enumerate() {
        let layout = StoreLayout::load(
            format!(
                "{}/../configs/stores/{name}.toml",
                env!("CARGO_MANIFEST_DIR")
            )
            .as_ref(),
        )
        .expect("layout");
        let params = SimParams::default();
        let interp = Interpreter::new(&layout.catalog);
        let share = n / 3 + u64::from((k as u64) < n % 3);
        let seed = 40 + k as u64;
        let mut batch = Vec::with_capacity(100);
        for i in 0..share {
            let session = human_session(&layout, &params, &interp, seed, i, false).session;
            batch.push(Incoming {
                robot: "robot-1".to_owned(),
                session,
            });
            if batch.len() == 100 || i + 1 == share {
                store.put_batch(&batch).expect("put");
                store.checkpoint_if_due().expect("checkpoint");
                done += batch.len() as u64;
                batch.clear();
                if done.is_multiple_of(1000) {
                    eprintln!("filled {done} of {n}");
                }
            }
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: u64 = args.first().and_then(|a| a.parse().ok()).unwrap_or(2000);
    let kind = args
        .get(1)
        .and_then(|a| PredictorKind::parse(a))
        .unwrap_or(PredictorKind::Dnn3Am);
    let epochs: usize = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(60);
    let window: usize = args.get(3).and_then(|a| a.parse().ok()).unwrap_or(0);
    let dir = tempfile::tempdir().expect("temp dir");
    // A kept store (fifth argument) is filled once and reused: simulating
    // 20,000 visits takes longer than training on them.
    let data = args
        .get(4)
        .map_or_else(|| dir.path().join("fleet"), std::path::PathBuf::from);
    let filled = data.join("sessions.redb").exists();
    if !filled {
        fill(&data, n);
    }
    if args.get(1).map(String::as_str) == Some("fill") {
        return;
    }
    // Only the store and registry stay open from here, as in the learner.
    let store = SessionStore::open(&data).expect("store");
    let registry = Registry::open(&data).expect("registry");
    let mut fit = FitConfig::new(kind);
    fit.train.max_epochs = epochs;
    // At 300 dims, the learner's default until `lsa_dim` became 100, so the
    // memory figures stay comparable with earlier runs.
    fit.customer_text.dim = hri_policies::text::Dim::Fixed(300);
    fit.clerk_text.dim = hri_policies::text::Dim::Fixed(300);
    let cfg = LearnConfig {
        fit,
        window,
        ..LearnConfig::default()
    };
    let before = rss_mb("VmRSS:");
    let t0 = Instant::now();
    let rec = run(
        &store,
        &registry,
        &cfg,
        None,
        "run-bench",
        Trigger::Command,
        0.0,
    )
    .expect("run");
    let secs = t0.elapsed().as_secs_f64();
    eprintln!(
        "run: promoted {} ({}), {} training sessions",
        rec.promoted, rec.reason, rec.data.train_sessions
    );
    // The bundle's body hash: the same data must give the same bytes
    // before and after a change to how the fit reads its sessions.
    let body = rec
        .version
        .as_deref()
        .and_then(|v| registry.manifest(v))
        .map_or_else(|| "-".to_owned(), |m| m.body_sha256);
    println!(
        "| stored | trained on | predictor | epochs | decision points (held out) | time | RSS before | peak RSS | body sha256 |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    println!(
        "| {n} | {} | {} | {epochs} | {} | {secs:.0} s | {before:.0} MB | {:.0} MB | {body} |",
        rec.data.sessions,
        kind.as_str(),
        rec.candidate.as_ref().map_or(0, |c| c.points),
        rss_mb("VmHWM:"),
    );
}
