//! What short, fsynced chunks cost a visit log: the same simulated visits
//! written through the agent's `VisitLog` with `ChunkPolicy::SHORT` (2 s
//! or 256 KiB, fsync per chunk) or `ChunkPolicy::WHOLE` (the writer before
//! crash safety: 1 MiB chunks, one flush at the end), or not written at all
//! (`none`: the cost of making the visits, to subtract). Prints the bytes
//! written and the chunks; time the process from outside for CPU, e.g.
//!
//! `cargo run -p hri-tests --example log_chunks_bench -- short|whole|none [visits] [rounds] [dir]`
//!
//! (`/usr/bin/time -v`, alternating the modes on the same machine).

use std::path::PathBuf;

use hri_edge::log::VisitLog;
use hri_edge::sim_log;
use hri_shared::config::StoreLayout;
use hri_shared::sensor::ChunkPolicy;
use hri_shared::sensor::decode;
use hri_sim::{Interpreter, SimParams};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mode = args.get(1).map(String::as_str).unwrap_or("short");
    let policy = match mode {
        "short" => Some(ChunkPolicy::SHORT),
        "whole" => Some(ChunkPolicy::WHOLE),
        "none" => None,
        other => panic!("mode {other:?}: expected short, whole or none"),
    };
    let num = |i: usize, d: u64| args.get(i).and_then(|a| a.parse().ok()).unwrap_or(d);
    let (visits, rounds) = (num(2, 3), num(3, 5));
    let dir = args
        .get(4)
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join(format!("log_chunks_bench-{mode}")));
    std::fs::create_dir_all(&dir).expect("bench folder");
    let store = StoreLayout::load(
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../configs/stores/store-a.toml"
        )
        .as_ref(),
    )
    .expect("store-a");
    let interp = Interpreter::new(&store.catalog);
    let params = SimParams::default();
    let logs: Vec<_> = (0..visits)
        .map(|i| {
            let c = sim_log(&store, &params, &interp, 7, i).expect("a simulated visit");
            c.entries
                .iter()
                .filter_map(|e| decode(&e.topic, &e.data).ok())
                .collect::<Vec<_>>()
        })
        .collect();
    let Some(policy) = policy else {
        println!("none: {} visits made, nothing written", logs.len());
        return;
    };
    let (mut bytes, mut messages) = (0u64, 0u64);
    for r in 0..rounds {
        for (i, msgs) in logs.iter().enumerate() {
            let path = dir.join(format!("{r}-{i}.mcap"));
            let t0 = msgs.first().map_or(0.0, |m| m.time());
            let mut v = VisitLog::create_with(&path, &store, "robot-1", t0, policy)
                .expect("create the log");
            for m in msgs {
                v.sensor(m.clone(), None).expect("log a message");
                messages += 1;
            }
            let path = v.close().expect("close the log");
            bytes += std::fs::metadata(&path).expect("the log").len();
            std::fs::remove_file(&path).expect("remove the log");
        }
    }
    println!(
        "{mode}: {rounds} x {} visits, {messages} sensor messages, {bytes} bytes ({:.1} bytes per message)",
        logs.len(),
        bytes as f64 / messages.max(1) as f64
    );
}
