//! The learner's Prometheus series, named in one place so each call site
//! is one line. Through the `metrics` facade: a no-op until the binary
//! installs an exporter (the `metrics` key of fleet.toml).

use crate::registry::version_number;
use crate::rollout::{RolloutState, Stage};
use crate::train::RunRecord;

/// Ingest answers, labelled by `outcome`: `stored`, `duplicate`,
/// `refused`, `conflict`, `failed` (not stored, the edge resends).
pub const INGEST: &str = "hri_fleet_ingest_total";
/// Training runs, labelled by `outcome`: `finished` or `failed`.
pub const RUNS: &str = "hri_fleet_training_runs_total";
/// How long a finished run took, seconds.
pub const RUN_SECONDS: &str = "hri_fleet_training_run_seconds";
/// The last finished run's held-out agreement, labelled by `model`
/// (`candidate`, `production`).
pub const AGREEMENT: &str = "hri_fleet_run_agreement";
/// Decision points the last run's gate judged.
pub const POINTS: &str = "hri_fleet_run_points";
/// Gate decisions, labelled by `decision`: `promoted` or `kept`.
pub const GATE: &str = "hri_fleet_gate_decisions_total";
/// The production version's number (0: none).
pub const PRODUCTION: &str = "hri_fleet_rollout_production_version";
/// The version on trial (0: none, the rollout is stable).
pub const TRIAL: &str = "hri_fleet_rollout_trial_version";
/// Robots the version on trial is on.
pub const CANARIES: &str = "hri_fleet_rollout_canaries";
/// The sequence number of the last announcement.
pub const SEQ: &str = "hri_fleet_rollout_seq";
/// What the learner refused on security grounds, by `reason`:
/// `not_the_senders` (a record whose header names another store, robot or
/// session than its key, i.e. than the sender's identity), `too_large`
/// (`limits.record_bytes`), `too_many_actions` (`limits.actions`),
/// `status_not_its_robot` (a status answering for another robot than its
/// key's).
pub const SECURITY_REFUSALS: &str = "hri_fleet_security_refusals_total";

/// HELP lines for the exposition; call once after installing a recorder.
pub fn describe() {
    use metrics::{describe_counter, describe_gauge, describe_histogram};
    describe_counter!(INGEST, "Records answered by ingest, by outcome.");
    describe_counter!(RUNS, "Training runs, by outcome.");
    describe_histogram!(
        RUN_SECONDS,
        metrics::Unit::Seconds,
        "Duration of finished training runs."
    );
    describe_gauge!(
        AGREEMENT,
        "Held-out agreement with the clerk in the last run."
    );
    describe_gauge!(POINTS, "Decision points the last run's gate judged.");
    describe_counter!(GATE, "Gate decisions on candidates.");
    describe_gauge!(
        PRODUCTION,
        "Number of the production model version (0: none)."
    );
    describe_gauge!(TRIAL, "Number of the version on trial (0: stable).");
    describe_gauge!(CANARIES, "Robots the version on trial runs on.");
    describe_gauge!(SEQ, "Sequence number of the last rollout announcement.");
    describe_counter!(
        SECURITY_REFUSALS,
        "Records and statuses refused on security grounds, by reason."
    );
}

/// One refusal on security grounds; the caller logs it with its reason.
pub fn security_refused(reason: &'static str) {
    metrics::counter!(SECURITY_REFUSALS, "reason" => reason).increment(1);
}

/// One ingest answer.
pub fn ingested(outcome: &'static str) {
    metrics::counter!(INGEST, "outcome" => outcome).increment(1);
}

/// A run's end: its outcome, scores and the gate's decision.
pub fn run_finished(res: &Result<RunRecord, String>) {
    let r = match res {
        Ok(r) => r,
        Err(_) => {
            metrics::counter!(RUNS, "outcome" => "failed").increment(1);
            return;
        }
    };
    metrics::counter!(RUNS, "outcome" => "finished").increment(1);
    metrics::histogram!(RUN_SECONDS).record(r.duration_secs);
    let decision = if r.promoted { "promoted" } else { "kept" };
    metrics::counter!(GATE, "decision" => decision).increment(1);
    for (model, s) in [("candidate", &r.candidate), ("production", &r.production)] {
        if let Some(s) = s {
            metrics::gauge!(AGREEMENT, "model" => model).set(s.agreement);
        }
    }
    if let Some(s) = &r.candidate {
        metrics::gauge!(POINTS).set(s.points as f64);
    }
}

/// The rollout state just published.
pub fn rollout(state: &RolloutState) {
    let number = |v: Option<&str>| v.and_then(version_number).unwrap_or(0) as f64;
    metrics::gauge!(PRODUCTION).set(number(state.production.as_deref()));
    let (trial, canaries) = match &state.stage {
        Stage::Stable => (None, 0),
        Stage::Canary {
            version, canaries, ..
        } => (Some(version.as_str()), canaries.len()),
    };
    metrics::gauge!(TRIAL).set(number(trial));
    metrics::gauge!(CANARIES).set(canaries as f64);
    metrics::gauge!(SEQ).set(state.seq as f64);
}
