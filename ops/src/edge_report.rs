//! What a running `hri edge` tells its user: progress while it runs
//! (from what is on disk) and the report when it ends.

use std::path::{Path, PathBuf};
use std::time::Duration;

use hri_edge::{AgentReport, Latencies, Outbox, load_last_good};
use hri_shared::signing::Trust;

use crate::abstract_cmd::mcap_files;

/// A long-running agent says what it has done so far, from what is on
/// disk: visit logs, the outbox, the installed model.
pub(crate) async fn progress(
    every: Duration,
    outbox: Outbox,
    logs: Option<PathBuf>,
    models: PathBuf,
    trust: Trust,
) {
    let mut tick = tokio::time::interval(every);
    tick.tick().await;
    loop {
        tick.tick().await;
        let visits = logs.as_deref().map_or("-".to_owned(), |d| {
            mcap_files(&[d.to_owned()]).map_or("-".to_owned(), |f| f.len().to_string())
        });
        let model =
            load_last_good(&models, &trust).map_or("none".to_owned(), |i| i.manifest.version);
        println!(
            "progress: visit logs {visits}, records waiting in the outbox {}, model {model}",
            outbox.depth()
        );
    }
}

fn us(v: &[u32], q: f64) -> String {
    Latencies::quantile(v, q).map_or("-".into(), |x| format!("{x} µs"))
}

pub(crate) fn print_report(r: &AgentReport, logs: Option<&Path>) {
    for rec in &r.recovered {
        println!("{}", rec.describe());
    }
    let s = &r.stats;
    println!(
        "visits {}, records {} ({} not built), cut short and dropped {}, decisions {}, commands {}, model {}",
        s.visits,
        s.records,
        s.record_failures,
        s.visits_dropped,
        s.decisions,
        s.commands,
        r.model_version.as_deref().unwrap_or("none")
    );
    println!(
        "sensor messages accepted {}, skipped {}; decision errors {}; outbox depth {}",
        r.accepted,
        r.skipped,
        s.predict_errors,
        r.outbox_depth.unwrap_or(0)
    );
    println!(
        "processing: decide p50 {} p99 {}, command p50 {} p99 {}",
        us(&r.latencies.decide_us, 0.5),
        us(&r.latencies.decide_us, 0.99),
        us(&r.latencies.command_us, 0.5),
        us(&r.latencies.command_us, 0.99)
    );
    if let Some(u) = &r.uplink {
        println!(
            "uplink: stored {}, duplicates {}, rejected {}, failed attempts {}",
            u.stored, u.duplicates, u.rejected, u.failures
        );
    }
    if let Some(d) = logs {
        println!("visit logs (MCAP, open in Foxglove): {}", d.display());
    }
}
