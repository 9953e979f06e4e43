//! The Prometheus endpoint of `hri fleet` and `hri edge`: the exporter's
//! own HTTP listener (GET any path answers the text exposition format),
//! started only when an address is configured or passed.

use std::net::SocketAddr;

use anyhow::{Context, Result};
use metrics_exporter_prometheus::{Matcher, PrometheusBuilder};

/// Buckets of the decision latency, seconds: a decision is tens of
/// microseconds to a few milliseconds; past a second something is wrong.
const DECISION_BUCKETS: &[f64] = &[
    1e-5, 2.5e-5, 5e-5, 1e-4, 2.5e-4, 5e-4, 1e-3, 2.5e-3, 5e-3, 1e-2, 2.5e-2, 0.1, 1.0,
];
/// Buckets of a training run, seconds.
const RUN_BUCKETS: &[f64] = &[1.0, 5.0, 15.0, 60.0, 300.0, 900.0, 3600.0];

/// Serves every series of this process on `addr`, each labelled with
/// `labels` (which learner or which store and robot it is).
pub fn serve(addr: SocketAddr, labels: &[(&str, &str)]) -> Result<()> {
    let mut b = PrometheusBuilder::new()
        .with_http_listener(addr)
        .set_buckets_for_metric(
            Matcher::Full(hri_edge::metrics::DECISION_SECONDS.into()),
            DECISION_BUCKETS,
        )?
        .set_buckets_for_metric(
            Matcher::Full(hri_fleet::metrics::RUN_SECONDS.into()),
            RUN_BUCKETS,
        )?;
    for (k, v) in labels {
        b = b.add_global_label(*k, *v);
    }
    b.install()
        .with_context(|| format!("serving metrics on {addr}"))?;
    hri_edge::metrics::describe();
    hri_fleet::metrics::describe();
    eprintln!("metrics on http://{addr}/metrics");
    Ok(())
}
