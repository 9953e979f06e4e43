//! Counters of what a sanitizer accepted and why it skipped the rest: the
//! numbers an agent's status shows so an operator sees a sick sensor.

use std::collections::BTreeMap;
use std::fmt;

use serde::{Serialize, Serializer};

use super::Topic;

/// Why a message was skipped; one counter each.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SkipReason {
    /// The topic or live key is not one of the sensor log's.
    UnknownTopic,
    /// Not JSON at all, or truncated.
    BadJson,
    /// `NaN`, `Infinity` or a number too large for a float.
    NonFinite,
    /// A `role` outside the four of the format.
    UnknownRole,
    /// A required field is absent.
    MissingField,
    /// A field of the wrong type or an impossible value (empty id, an
    /// utterance ending before it starts, an unknown session event).
    BadField,
    /// A time before 0 or absurdly far in the future.
    TimeOutOfRange,
    /// Earlier than the previous accepted message of the same topic.
    TimeBackwards,
    /// Two people with the same id in one frame.
    DuplicateId,
    /// A position far outside the store, or a person moving faster than
    /// anyone can.
    Jump,
}

impl SkipReason {
    /// Every reason, in declaration order.
    pub const ALL: [SkipReason; 10] = [
        SkipReason::UnknownTopic,
        SkipReason::BadJson,
        SkipReason::NonFinite,
        SkipReason::UnknownRole,
        SkipReason::MissingField,
        SkipReason::BadField,
        SkipReason::TimeOutOfRange,
        SkipReason::TimeBackwards,
        SkipReason::DuplicateId,
        SkipReason::Jump,
    ];

    /// The counter's name, e.g. `bad_json`.
    pub fn as_str(self) -> &'static str {
        match self {
            SkipReason::UnknownTopic => "unknown_topic",
            SkipReason::BadJson => "bad_json",
            SkipReason::NonFinite => "non_finite",
            SkipReason::UnknownRole => "unknown_role",
            SkipReason::MissingField => "missing_field",
            SkipReason::BadField => "bad_field",
            SkipReason::TimeOutOfRange => "time_out_of_range",
            SkipReason::TimeBackwards => "time_backwards",
            SkipReason::DuplicateId => "duplicate_id",
            SkipReason::Jump => "jump",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

impl fmt::Display for SkipReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Accepted messages per topic, skipped ones per reason, and notes that are
/// not errors. Plain counters, `Copy`, so a source can publish a snapshot
/// after every message without allocating.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SensorStats {
    accepted: [u64; 4],
    skipped: [u64; SkipReason::ALL.len()],
    /// Messages of a topic the consumer does not want (truth, for an agent).
    ignored: [u64; 4],
    /// People present in one frame and absent from the next.
    pub vanished: u64,
    /// Topic clocks restarted after a run of "backwards" messages.
    pub resyncs: u64,
}

impl SensorStats {
    /// Messages of `topic` accepted.
    pub fn accepted(&self, topic: Topic) -> u64 {
        self.accepted[topic.index()]
    }

    /// Messages skipped for `reason`.
    pub fn skipped(&self, reason: SkipReason) -> u64 {
        self.skipped[reason.index()]
    }

    /// Messages of `topic` the consumer did not want.
    pub fn ignored(&self, topic: Topic) -> u64 {
        self.ignored[topic.index()]
    }

    /// Accepted messages of every topic.
    pub fn total_accepted(&self) -> u64 {
        self.accepted.iter().sum()
    }

    /// Skipped messages of every reason.
    pub fn total_skipped(&self) -> u64 {
        self.skipped.iter().sum()
    }

    /// Reasons with a non-zero count, in [`SkipReason::ALL`] order.
    pub fn skipped_by_reason(&self) -> impl Iterator<Item = (SkipReason, u64)> + '_ {
        SkipReason::ALL
            .into_iter()
            .map(|r| (r, self.skipped(r)))
            .filter(|(_, n)| *n > 0)
    }

    /// One more accepted message of `topic`.
    pub fn count_accepted(&mut self, topic: Topic) {
        self.accepted[topic.index()] += 1;
    }

    /// One more message skipped for `reason`.
    pub fn count_skipped(&mut self, reason: SkipReason) {
        self.skipped[reason.index()] += 1;
    }

    /// One more unwanted message of `topic`.
    pub fn count_ignored(&mut self, topic: Topic) {
        self.ignored[topic.index()] += 1;
    }
}

/// Status JSON: `{"accepted": {"tracks": 12, ...}, "skipped": {"bad_json":
/// 1}, "ignored": {...}, "vanished": 0, "resyncs": 0}`, zero counts left out.
impl Serialize for SensorStats {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        #[derive(Serialize)]
        struct View {
            accepted: BTreeMap<&'static str, u64>,
            skipped: BTreeMap<&'static str, u64>,
            ignored: BTreeMap<&'static str, u64>,
            vanished: u64,
            resyncs: u64,
        }
        let per_topic = |a: &[u64; 4]| {
            Topic::ALL
                .into_iter()
                .filter(|t| a[t.index()] > 0)
                .map(|t| (t.stream(), a[t.index()]))
                .collect()
        };
        View {
            accepted: per_topic(&self.accepted),
            skipped: self
                .skipped_by_reason()
                .map(|(r, n)| (r.as_str(), n))
                .collect(),
            ignored: per_topic(&self.ignored),
            vanished: self.vanished,
            resyncs: self.resyncs,
        }
        .serialize(s)
    }
}
