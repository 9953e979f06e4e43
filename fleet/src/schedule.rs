//! When the learner retrains: after every N new training sessions, at
//! configured times of day (UTC), or on command. The clock is injected so
//! tests can move time by hand.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// Seconds since the Unix epoch, UTC.
pub trait Clock: Send + Sync + std::fmt::Debug {
    /// Now, Unix seconds.
    fn now(&self) -> f64;
}

/// The machine's clock.
#[derive(Debug, Default, Clone, Copy)]
pub struct SystemClock;

impl Clock for SystemClock {
    fn now(&self) -> f64 {
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_secs_f64())
            .unwrap_or(0.0)
    }
}

/// A clock that moves only when told to (milliseconds, so `f64` seconds
/// round-trip), shared between a test and the learner.
#[derive(Debug, Default, Clone)]
pub struct ManualClock(Arc<AtomicU64>);

impl ManualClock {
    /// A clock reading `secs` (Unix seconds).
    pub fn at(secs: f64) -> Self {
        let c = Self::default();
        c.set(secs);
        c
    }

    /// Moves the clock to `secs` (negative readings clamp to 0).
    pub fn set(&self, secs: f64) {
        self.0
            .store((secs.max(0.0) * 1000.0) as u64, Ordering::SeqCst);
    }

    /// Moves the clock forward by `secs`.
    pub fn advance(&self, secs: f64) {
        self.set(self.now() + secs);
    }
}

impl Clock for ManualClock {
    fn now(&self) -> f64 {
        self.0.load(Ordering::SeqCst) as f64 / 1000.0
    }
}

/// Why a run started; written into its run record.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Trigger {
    /// `every_sessions` new training sessions arrived.
    Sessions,
    /// A configured time of day passed.
    Schedule,
    /// The operator asked (`hri fleet train-now`).
    Command,
}

/// Parses "HH:MM" into minutes after midnight.
pub fn parse_time_of_day(s: &str) -> Option<u32> {
    let (h, m) = s.split_once(':')?;
    let (h, m): (u32, u32) = (h.parse().ok()?, m.parse().ok()?);
    (h < 24 && m < 60 && s.len() == 5).then_some(h * 60 + m)
}

const DAY: f64 = 86_400.0;

/// The count and clock triggers. `pending` counts training sessions
/// stored since the last run started.
#[derive(Debug, Clone)]
pub struct Schedule {
    every_sessions: usize,
    /// Minutes after midnight UTC, sorted.
    at: Vec<u32>,
    pending: usize,
    /// The last clock reading seen; a configured time in (last, now]
    /// fires once.
    last_check: f64,
}

impl Schedule {
    /// A schedule firing after `every_sessions` sessions (0: never) and at the
    /// minutes after midnight UTC in `at`, counting from clock reading `now`.
    pub fn new(every_sessions: usize, mut at: Vec<u32>, now: f64) -> Self {
        at.sort_unstable();
        at.dedup();
        Self {
            every_sessions,
            at,
            pending: 0,
            last_check: now,
        }
    }

    /// Training sessions stored since the last run started.
    pub fn pending(&self) -> usize {
        self.pending
    }

    /// Counts `n` new training sessions; true when enough have arrived.
    pub fn on_sessions(&mut self, n: usize) -> bool {
        self.pending += n;
        self.every_sessions > 0 && self.pending >= self.every_sessions
    }

    /// True when a configured time of day passed since the last call.
    /// A clock that jumps back only moves the mark back.
    pub fn clock_due(&mut self, now: f64) -> bool {
        let last = std::mem::replace(&mut self.last_check, now);
        if now <= last || self.at.is_empty() {
            return false;
        }
        let day0 = (last / DAY).floor();
        let mut day = day0;
        while day * DAY <= now {
            for m in &self.at {
                let t = day * DAY + f64::from(*m) * 60.0;
                if t > last && t <= now {
                    return true;
                }
            }
            day += 1.0;
        }
        false
    }

    /// A run started: it takes every session counted so far.
    pub fn started(&mut self) {
        self.pending = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_times_of_day_fire() {
        let mut s = Schedule::new(3, vec![parse_time_of_day("03:00").unwrap()], 0.0);
        assert!(!s.on_sessions(2));
        assert!(s.on_sessions(1));
        s.started();
        assert_eq!(s.pending(), 0);
        assert!(!s.clock_due(2.0 * 3600.0));
        assert!(s.clock_due(3.0 * 3600.0));
        assert!(!s.clock_due(3.5 * 3600.0), "fires once");
        assert!(!s.clock_due(DAY + 2.9 * 3600.0));
        assert!(s.clock_due(3.0 * DAY), "a jump over several days fires");
        assert!(!s.clock_due(DAY), "back in time: nothing");
        assert!(!Schedule::new(0, vec![], 0.0).on_sessions(100));
        assert_eq!(parse_time_of_day("23:59"), Some(1439));
        assert_eq!(parse_time_of_day("24:00"), None);
        assert_eq!(parse_time_of_day("3:00"), None);
    }
}
