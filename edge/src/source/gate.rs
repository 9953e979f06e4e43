//! The gate every source's input passes: truth filtering, the sanitizer,
//! logging of skips (without flooding the log) and the shared counters.

use hri_shared::sensor::{Sanitizer, SensorError, SensorMessage, SensorStats, Topic};

use super::{SourceCounters, SourceOptions};

/// Skips of one reason logged at `warn` before the log goes quiet; after
/// that, every `WARN_EVERY`th is logged so a persistent fault stays visible.
const WARN_FIRST: u64 = 10;
const WARN_EVERY: u64 = 1000;

/// One source's sanitizer and counters: every message a source delivers passes
/// [`Gate::bytes`] or [`Gate::message`].
pub struct Gate {
    sanitizer: Sanitizer,
    counters: SourceCounters,
    include_truth: bool,
    /// Names the source in log lines ("replay", "live").
    source: &'static str,
}

impl Gate {
    /// A gate for a source named `source` in log lines.
    pub fn new(opts: &SourceOptions, counters: SourceCounters, source: &'static str) -> Self {
        Self {
            sanitizer: Sanitizer::new(opts.limits),
            counters,
            include_truth: opts.include_truth,
            source,
        }
    }

    /// Accepted and skipped counts so far.
    pub fn stats(&self) -> SensorStats {
        *self.sanitizer.stats()
    }

    /// A JSON body of a topic (`None`: a topic or key that is not ours,
    /// named by `what` in the log line).
    pub fn bytes(
        &mut self,
        topic: Option<Topic>,
        what: &str,
        body: &[u8],
    ) -> Option<SensorMessage> {
        let r = match topic {
            Some(Topic::Truth) if !self.include_truth => {
                self.sanitizer.ignore(Topic::Truth);
                self.counters.publish(self.sanitizer.stats());
                return None;
            }
            Some(t) => self.sanitizer.decode_as(t, body),
            None => self.sanitizer.decode(what, body),
        };
        self.finish(r)
    }

    /// A message built in process.
    pub fn message(&mut self, msg: SensorMessage) -> Option<SensorMessage> {
        if msg.topic() == Topic::Truth && !self.include_truth {
            self.sanitizer.ignore(Topic::Truth);
            self.counters.publish(self.sanitizer.stats());
            return None;
        }
        let r = self.sanitizer.accept(msg);
        self.finish(r)
    }

    fn finish(&mut self, r: Result<SensorMessage, SensorError>) -> Option<SensorMessage> {
        self.counters.publish(self.sanitizer.stats());
        match r {
            Ok(m) => Some(m),
            Err(e) => {
                let reason = e.reason();
                let n = self.sanitizer.stats().skipped(reason);
                if n <= WARN_FIRST || n % WARN_EVERY == 0 {
                    tracing::warn!(source = self.source, %reason, count = n, "skipped sensor message: {e}");
                } else {
                    tracing::debug!(source = self.source, %reason, count = n, "skipped sensor message: {e}");
                }
                None
            }
        }
    }
}
