//! The agent's Prometheus series, named in one place so the call sites in
//! the loop stay one line each. They go through the `metrics` facade: with
//! no recorder installed (no `metrics` address configured) every call is a
//! no-op, so the library never opens a port by itself. The binary installs
//! the exporter and labels every series with the store and robot.

use hri_shared::sensor::{SensorStats, SkipReason};

/// Decisions made (one per decision point the predictor answered).
pub const DECISIONS: &str = "hri_edge_decisions_total";
/// From taking a sensor message to its decisions made, seconds.
pub const DECISION_SECONDS: &str = "hri_edge_decision_seconds";
/// Sensor messages accepted by the sanitizer.
pub const INPUTS_ACCEPTED: &str = "hri_edge_inputs_accepted_total";
/// Sensor messages skipped, labelled by `reason` (docs/sensor-log.md).
pub const INPUTS_SKIPPED: &str = "hri_edge_inputs_skipped_total";
/// Records waiting in the durable outbox.
pub const OUTBOX_DEPTH: &str = "hri_edge_outbox_depth";
/// Uplink attempts that got no verdict and will be retried.
pub const UPLINK_RETRIES: &str = "hri_edge_uplink_retries_total";
/// Learner verdicts on records, labelled by `reply`.
pub const UPLINK_REPLIES: &str = "hri_edge_uplink_replies_total";
/// Robot commands published, labelled by `verb`.
pub const COMMANDS: &str = "hri_edge_commands_total";
/// Model bundles installed from the fleet.
pub const MODELS_INSTALLED: &str = "hri_edge_models_installed_total";
/// What the edge refused on security grounds (a bundle or announcement
/// not signed by a pinned key, a downgrade, a replay), by `reason`.
pub const SECURITY_REFUSALS: &str = "hri_edge_security_refusals_total";

/// Why the edge refused a bundle or an announcement: the `reason` label
/// of [`SECURITY_REFUSALS`] (docs/metrics.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refusal {
    /// No signature where one is required.
    Unsigned,
    /// Signed by a key this edge does not pin.
    UnknownSigner,
    /// A signature that does not verify: forged or altered.
    BadSignature,
    /// Not a well-formed bundle or announcement (bad container, hash, envelope).
    Malformed,
    /// A bundle larger than `edge.limits.bundle_bytes`.
    TooLarge,
    /// An older version without a signed rollback.
    Downgrade,
    /// An announcement older than the highest one followed.
    Replayed,
    /// A signed bundle that is not the version asked for.
    WrongVersion,
}

impl Refusal {
    /// The label value.
    pub fn as_str(self) -> &'static str {
        match self {
            Refusal::Unsigned => "unsigned",
            Refusal::UnknownSigner => "unknown_signer",
            Refusal::BadSignature => "bad_signature",
            Refusal::Malformed => "malformed",
            Refusal::TooLarge => "too_large",
            Refusal::Downgrade => "downgrade",
            Refusal::Replayed => "replayed",
            Refusal::WrongVersion => "wrong_version",
        }
    }

    /// The reason of a signature check that failed.
    pub fn from_sign(e: &hri_shared::signing::SignError) -> Self {
        use hri_shared::signing::SignError as S;
        match e {
            S::Unsigned(_) => Refusal::Unsigned,
            S::UnknownSigner { .. } => Refusal::UnknownSigner,
            S::BadSignature { .. } => Refusal::BadSignature,
            _ => Refusal::Malformed,
        }
    }

    /// The reason of a bundle that did not verify.
    pub fn from_bundle(e: &hri_shared::bundle::BundleError) -> Self {
        match e {
            hri_shared::bundle::BundleError::Signature { source, .. } => Self::from_sign(source),
            _ => Refusal::Malformed,
        }
    }
}

/// One refusal on security grounds; the caller logs it with its reason.
pub fn refused(r: Refusal) {
    metrics::counter!(SECURITY_REFUSALS, "reason" => r.as_str()).increment(1);
}

/// Messages the live Foxglove view could not take (its queue was full).
pub const LIVE_DROPPED: &str = "hri_edge_foxglove_dropped_total";

/// Visit-log messages that found their writer's queue full and waited
/// for room: the decision thread was held up (nothing is dropped).
pub const LOG_QUEUE_WAITS: &str = "hri_edge_log_queue_waits_total";

/// HELP lines for the exposition; call once after installing a recorder.
pub fn describe() {
    use metrics::{describe_counter, describe_gauge, describe_histogram};
    describe_counter!(DECISIONS, "Decision points the predictor answered.");
    describe_histogram!(
        DECISION_SECONDS,
        metrics::Unit::Seconds,
        "From taking a sensor message to its decisions made."
    );
    describe_counter!(INPUTS_ACCEPTED, "Sensor messages the sanitizer accepted.");
    describe_counter!(INPUTS_SKIPPED, "Sensor messages skipped, by reason.");
    describe_gauge!(OUTBOX_DEPTH, "Records waiting in the durable outbox.");
    describe_counter!(UPLINK_RETRIES, "Record uploads without a verdict, retried.");
    describe_counter!(UPLINK_REPLIES, "Learner verdicts on uploaded records.");
    describe_counter!(COMMANDS, "Robot commands published, by verb.");
    describe_counter!(MODELS_INSTALLED, "Model bundles installed from the fleet.");
    describe_counter!(
        SECURITY_REFUSALS,
        "Bundles and rollout announcements refused on security grounds, by reason."
    );
    describe_counter!(
        LIVE_DROPPED,
        "Messages the live Foxglove view dropped because its viewer fell behind."
    );
    describe_counter!(
        LOG_QUEUE_WAITS,
        "Visit-log messages that waited for room in the log writer's queue (none dropped)."
    );
}

/// `n` decisions made `seconds` after their message arrived.
pub fn decided(n: u64, seconds: f64) {
    if n > 0 {
        metrics::counter!(DECISIONS).increment(n);
        metrics::histogram!(DECISION_SECONDS).record(seconds);
    }
}

/// What a running source has counted since the last call: sources publish
/// running totals, the counters take the difference.
#[derive(Debug, Default)]
pub struct InputsSeen {
    accepted: u64,
    skipped: [u64; SkipReason::ALL.len()],
}

impl InputsSeen {
    /// Adds what `now` counts beyond the previous snapshot of one source.
    pub fn update(&mut self, now: &SensorStats) {
        let a = now.total_accepted();
        metrics::counter!(INPUTS_ACCEPTED).increment(a.saturating_sub(self.accepted));
        self.accepted = a;
        for (i, r) in SkipReason::ALL.into_iter().enumerate() {
            let n = now.skipped(r);
            if n > self.skipped[i] {
                metrics::counter!(INPUTS_SKIPPED, "reason" => r.as_str())
                    .increment(n - self.skipped[i]);
                self.skipped[i] = n;
            }
        }
    }
}
